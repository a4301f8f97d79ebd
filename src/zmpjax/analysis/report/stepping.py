"""Report part: "Beyond the thesis: how much stepping buys" (issue 32), declared as data.

With its footholds fixed, the cart-table walker never takes more than the worst
single-support push P = m ω r at every moment (eq. 2.25; the robustness part). This
part lets it step (:mod:`zmpjax.control.stepping`: the foot on the capture point,
clipped to ``max_step_length``, at the earliest ``min_step_time`` after lift-off). Its
sweeps (:data:`PART`; one file per tier folder each) are the Table 2.2 gaits with fixed
footholds (``table_2_2_stepping_m0``, ``max_steps`` 0: at the tiny tier the robustness
part's sweep, run once for both), the same gaits with one capture step
(``table_2_2_stepping_m1``) and the standing robot (``stepping_standing``). It shows
(:mod:`zmpjax.analysis.stepping`):

* the ratio map: robustness with stepping / with fixed footholds per gait;
* the Table 2.2 box per robustness level ρ ∈ {0.5, 0.9, 0.99, 1.5, 2.0} with and without
  stepping (fixed footholds cap robustness near 1, so only stepping reaches the last two);
* the standing robot against Koolen et al. 2012's N-step capturability: its robustness
  column against d_N / r, d_0 = r, d_N = (d_{N−1} − r + ℓ_max) e^{−ω Δt_s} + r
  (:mod:`zmpjax.control.capturability`);
* the cost (:func:`cost`): the stepping map's run seconds over the fixed map's, as the
  sweeps recorded them in their datasets' manifests (wall time minus compile time in
  process; compile time apart), beside the push evaluations per lane (the datasets'
  ``evaluations`` column; issue 32's target ≤ 3×; ``benchmarks/bench_stepping.py``
  measures it in CPU time, both maps in one process).

A captured run stands at rest on its last foothold: the walk is not resumed (Koolen's
capturability is the ability to come to a stop in N steps; docs/robustness.md).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from zmpjax.analysis.report.claims import ClaimSpec, Section
from zmpjax.analysis.report.pipeline import Part
from zmpjax.analysis.stepping import LEVELS, format_boxes, ratio_map, stepping_boxes, stepping_ratio
from zmpjax.control.capturability import standing_bound

TITLE = "Beyond the thesis: how much stepping buys"
FIXED, STEPPED, STANDING = "table_2_2_stepping_m0", "table_2_2_stepping_m1", "stepping_standing"

CAPTURABILITY = ClaimSpec(
    "Koolen et al. 2012: N-step capturability (standing robot)",
    "A linear inverted pendulum with a foot of edge distance r, steps of at most ℓ_max at "
    "least Δt_s apart, is N-step capturable iff its capture point lies within d_N of the "
    "foot's centre, d_N = (d_{N−1} − r + ℓ_max) e^{−ω Δt_s} + r: the largest push is m ω d_N.",
    thresholds={"below": 1e-3, "above": 0.01},  # relative; the sampled ZMP lies a little above
    check=lambda f, t: -t["below"] <= f["rel_min"] and f["rel_max"] <= t["above"],
    why=lambda f: f"simulated / closed form − 1 spans {f['rel_min']:+.4f} … {f['rel_max']:+.4f}",
)
NEVER_COSTS = ClaimSpec(
    "Issue 32: stepping never costs robustness",
    "A stepping stabiliser that gives up the planned walk only once no ZMP inside the planned "
    "supports can capture the robot survives every push the fixed-foothold walk survives.",
    thresholds={"resolution": 0.01},  # the search's relative resolution (and 0.01 P)
    check=lambda f, t: f["worst_loss"] <= t["resolution"] * (1 + f["fixed_at_worst"]),
    why=lambda f: f"one gait loses {f['worst_loss']:.3f} × m ω r with stepping",
)
COST = ClaimSpec(
    "Issue 32: the cost of stepping",
    "The robustness map with stepping costs at most 3× the one with fixed footholds (run "
    "time, compile apart).",
    thresholds={"ratio": 3.0},
    check=lambda f, t: f["cost_ratio"] <= t["ratio"],
    why=lambda f: f"the stepping map's runs took {f['cost_ratio']:.2f}× the fixed map's",
    mechanism=(
        "benchmarks/RESULTS.md rows 28 and 35 (bench_stepping.py, 24 gaits at 1 ms, max_steps "
        "2, both maps in one process: after the proofs that end capturing runs early, run "
        "wall 2.29–4.43× (median 3.20× of 7), process CPU 2.78–3.81×; before them 4.8–8.4×; a "
        "stepping push evaluation costs 2–3× a fixed one, and the search needs more of them: "
        "push evaluations per lane 14.0 vs 22.1, the column `evaluations`)"
    ),
)


def _manifest(folder: Path) -> dict:
    return json.loads((Path(folder) / "manifest.json").read_text())


def maps(data, build) -> dict:
    """Measure: from both maps' rows, the ratio per gait (``ratio``, N capture steps
    ``n``), the boxes per level (``boxes``), the step limits (``limits``, text) and the
    facts of :data:`NEVER_COSTS` (``worst_loss``, ``fixed_at_worst``: the largest loss
    × P with stepping and the fixed robustness of that gait)."""
    fixed = data[FIXED]
    if "max_steps" not in fixed:  # an identical sweep's dataset that does not name it
        fixed = fixed.assign(
            max_steps=int(_manifest(build.folders[FIXED])["constants"]["max_steps"])
        )
    rows = pd.concat([fixed, data[STEPPED]], ignore_index=True)
    ratio = stepping_ratio(rows)
    c = _manifest(build.folders[STEPPED])["constants"]
    loss = ratio.fixed - ratio.stepping
    worst = int(np.argmax(loss.to_numpy()))
    return dict(
        ratio=ratio,
        n=int(ratio.max_steps.iloc[0]),
        boxes=stepping_boxes(rows, LEVELS),
        limits=f"ℓ_max {c['max_step_length']:g} m, Δt_s {c['min_step_time']:g} s",
        worst_loss=float(loss.iloc[worst]),
        fixed_at_worst=float(ratio.fixed[worst]),
    )


def standing(data, build) -> dict:
    """Measure: the standing robot's robustness column beside d_N / r per (z_c, ℓ_max,
    Δt_s, N) (``standing``, a table) and the facts of :data:`CAPTURABILITY` (``rel_min``,
    ``rel_max``: simulated / closed form − 1; ``capped``: a search hit its cap)."""
    df = data[STANDING]
    c = _manifest(build.folders[STANDING])["constants"]
    g = c["gravity"]
    w = np.sqrt(g / df.com_height.to_numpy(float))
    r = df.ss_impulse.to_numpy(float) / (c["mass"] * w)  # the foot's edge distance: P = m ω r
    want = np.array(
        [
            float(standing_bound(int(n), ri, ell, dt, z, g))
            for n, ri, ell, dt, z in zip(
                df.max_steps, r, df.max_step_length, df.min_step_time, df.com_height
            )
        ]
    )
    table = df[["max_steps", "com_height", "max_step_length", "min_step_time"]].assign(
        r=r, closed_form=want, simulated=df.robustness.to_numpy(float)
    )
    table["rel"] = table.simulated / table.closed_form - 1
    table = table.sort_values(["max_steps", "com_height"]).reset_index(drop=True)
    return dict(
        standing=table,
        rel_min=float(table.rel.min()),
        rel_max=float(table.rel.max()),
        capped=bool(df.robustness_capped.any()),
    )


def cost(data, build) -> dict:
    """Measure: what each map cost its sweep, from its dataset's manifest (every run of the
    sweep, a resumed one's too): ``run_seconds`` {max_steps: wall − compile [s]; on Dask
    the wall}, ``compile_seconds`` {max_steps: [s]}, ``backends`` (where they ran),
    ``evaluations`` {max_steps: push evaluations per lane, the rows' mean} and
    ``cost_ratio`` (the stepping map's run seconds / the fixed map's)."""
    n = int(data[STEPPED].max_steps.iloc[0])
    runs = {k: _manifest(build.folders[name])["runs"] for k, name in ((0, FIXED), (n, STEPPED))}
    run_s = {k: sum(float(r["exec_seconds"]) for r in rs) for k, rs in runs.items()}
    compile_s = {k: sum(float(r["compile_seconds"]) for r in rs) for k, rs in runs.items()}
    return dict(
        run_seconds=run_s,
        compile_seconds=compile_s,
        backends=sorted({r.get("backend", "in-process") for rs in runs.values() for r in rs}),
        evaluations={
            0: float(data[FIXED].evaluations.mean()),
            n: float(data[STEPPED].evaluations.mean()),
        },
        cost_ratio=run_s[n] / max(run_s[0], 1e-9),
    )


def ratio_figure(data, facts, figs: Path) -> list[Path]:
    """The ratio map (:func:`zmpjax.analysis.stepping.ratio_map`)."""
    return ratio_map(facts["ratio"], figs)


def write(data, facts, images, build) -> Section:
    """Judge :data:`CAPTURABILITY`, :data:`NEVER_COSTS` and :data:`COST`; the tables."""
    table, ratio, n, limits = facts["standing"], facts["ratio"], facts["n"], facts["limits"]
    ours = (
        f"{len(table)} standing configurations (N ∈ "
        f"{sorted(set(table.max_steps.astype(int)))}): simulated / closed form − 1 from "
        f"{facts['rel_min']:+.4f} to {facts['rel_max']:+.4f}"
        + (" (some searches capped: lower bounds)" if facts["capped"] else "")
        + "."
    )
    claims = [CAPTURABILITY.judge(facts, ours)]
    ours = (
        f"{len(ratio)} gaits, ≤ {n} capture step(s), {limits}: ratio stepping / fixed min "
        f"{ratio.ratio.min():.2f}, median {ratio.ratio.median():.2f}, max "
        f"{ratio.ratio.max():.2f}; robustness fixed {ratio.fixed.min():.3f}–"
        f"{ratio.fixed.max():.3f}, stepping {ratio.stepping.min():.3f}–"
        f"{ratio.stepping.max():.3f} × m ω r."
    )
    claims.append(NEVER_COSTS.judge(facts, ours, tuple(images["ratio"])))
    claims.append(COST.judge(facts, _cost_text(facts, n)))
    tables = {
        f"Robustness per gait without and with stepping (≤ {n} step(s), {limits})": _ratio_table(
            ratio
        ),
        "Table 2.2 box per robustness level ρ, fixed footholds (max_steps 0) and with "
        f"stepping (max_steps {n})": format_boxes(facts["boxes"]),
        "The standing robot: robustness column vs N-step capturability": _standing_table(table),
    }
    return Section(TITLE, claims, tables, INTRO)


def _cost_text(facts, n: int) -> str:
    run0, run1 = (facts["run_seconds"][k] for k in (0, n))
    c0, c1 = (facts["compile_seconds"][k] for k in (0, n))
    ev0, ev1 = (facts["evaluations"][k] for k in (0, n))
    return (
        f"run time (wall − compile in process, the wall on Dask) fixed {run0:.1f} s, "
        f"stepping {run1:.1f} s: {facts['cost_ratio']:.2f}×; compile apart {c0:.1f} s vs "
        f"{c1:.1f} s; push evaluations per lane {ev0:.1f} vs {ev1:.1f} ({ev1 / ev0:.2f}×). "
        f"As each map's sweep recorded it in its dataset's manifest "
        f"({', '.join(facts['backends'])}; wall time: the load of other processes, other "
        "sweeps of the report among them, moves it)."
    )


def _standing_table(t: pd.DataFrame) -> str:
    """Rows of the standing robot's measure: N, z_c, ℓ_max, Δt_s, d_N / r, simulated, rel."""
    lines = [
        "| N | z_c [m] | ℓ_max [m] | Δt_s [s] | d_N / r (closed form) | simulated | rel. diff. |",
        "|" + "---|" * 7,
    ]
    for r in t.itertuples():
        lines.append(
            f"| {r.max_steps} | {r.com_height:g} | {r.max_step_length:g} | {r.min_step_time:g} "
            f"| {r.closed_form:.4f} | {r.simulated:.4f} | {r.rel:+.4f} |"
        )
    return "\n".join(lines) + "\n"


def _ratio_table(ratio: pd.DataFrame) -> str:
    """Rows of :func:`zmpjax.analysis.stepping.stepping_ratio`: gait, fixed, stepping, ratio."""
    lines = [
        "| z_c [m] | d_S [m] | T_S [s] | f_DS [%] | fixed | stepping | ratio | weakest (stepping) |",
        "|" + "---|" * 8,
    ]
    for r in ratio.itertuples():
        phase = getattr(r, "weakest_phase_stepping", "")
        lines.append(
            f"| {r.com_height:g} | {r.step_size:g} | {r.step_time:g} | "
            f"{100 * r.double_support:g} | {r.fixed:.3f} | {r.stepping:.3f} | {r.ratio:.2f} "
            f"| {phase} |"
        )
    return "\n".join(lines) + "\n"


INTRO = (
    "Robustness (the largest a with every push up to a × m ω r surviving at every 0.05 s "
    "slot and sign, as in the robustness part) with fixed footholds and with step "
    "adjustment: a run whose capture point leaves the fixed footholds' capture interval "
    "gives up the planned walk, holds its ZMP on the support's edge and puts its next foot "
    "on the capture point (at most ℓ_max away, at the earliest Δt_s after lift-off, or "
    "the planned touchdown if sooner: the step is taken early), up to N steps; it "
    "survives iff its ZMP stays inside its own support, its steps keep their limits and it "
    "ends at rest (CoM and capture point) inside its last foot's RoT. A captured run is "
    "not walked on: it stands (Koolen et al. 2012's capture, coming to rest within N "
    "steps). The quick tier runs at the binary test's 5 ms step (both maps alike)."
)

PART = Part(
    name="stepping",
    sweeps={name: name for name in (FIXED, STEPPED, STANDING)},  # sweeps/{,quick/,tiny/}<name>.yaml
    measures=(maps, standing, cost),
    figures={"ratio": ratio_figure},
    claims=(CAPTURABILITY, NEVER_COSTS, COST),
    write=write,
)
section = PART.section
