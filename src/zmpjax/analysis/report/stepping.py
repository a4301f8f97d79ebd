"""Report part: "Beyond the thesis: how much stepping buys" (issue 32).

With its footholds fixed, the cart-table walker never takes more than the worst
single-support push P = m ω r at every moment (eq. 2.25; the robustness part). This
part lets it step (:mod:`zmpjax.control.stepping`: the foot on the capture point,
clipped to ``max_step_length``, at the earliest ``min_step_time`` after lift-off) and
shows, from the sweep ``sweeps/table_2_2_stepping.yaml`` (``max_steps`` 0 and N over
the Table 2.2 gaits; :mod:`zmpjax.analysis.stepping`):

* the ratio map: robustness with stepping / with fixed footholds per gait;
* the Table 2.2 box per robustness level ρ ∈ {0.5, 0.9, 0.99, 1.5, 2.0} with and without
  stepping (fixed footholds cap robustness near 1, so only stepping reaches the last two);
* the standing robot against Koolen et al. 2012's N-step capturability (``sweeps/
  stepping_standing.yaml``): its robustness column against d_N / r, d_0 = r,
  d_N = (d_{N−1} − r + ℓ_max) e^{−ω Δt_s} + r (:mod:`zmpjax.control.capturability`);
* the cost: the stepping map's process CPU time over the fixed map's (compile
  included), the two run one after the other in this process (issue 32's target ≤ 3×;
  CPU, not wall time, so that other processes' load does not move it;
  ``benchmarks/bench_stepping.py`` measures it at 1 ms with compile and run apart).

A captured run stands at rest on its last foothold: the walk is not resumed (Koolen's
capturability is the ability to come to a stop in N steps; docs/robustness.md).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from zmpjax.analysis.report.claims import ClaimSpec, Section
from zmpjax.analysis.report.sweeps import run_dataset, tier_dir
from zmpjax.analysis.stepping import LEVELS, format_boxes, ratio_map, stepping_boxes, stepping_ratio
from zmpjax.config import read_yaml
from zmpjax.control.capturability import standing_bound

TITLE = "Beyond the thesis: how much stepping buys"
NAME = "table_2_2_stepping"
STANDING = "stepping_standing"
# tiny (tests, CI): sweeps/tiny/table_2_2_stepping.yaml has the robustness part's tiny
# gaits and walks (its fixed-foothold program, compiled once for both parts by a
# persistent compilation cache), sweeps/tiny/stepping_standing.yaml one step only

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
    "The robustness map with stepping costs at most 3× the one with fixed footholds.",
    thresholds={"ratio": 3.0},
    check=lambda f, t: f["cost_ratio"] <= t["ratio"],
    why=lambda f: f"the stepping map took {f['cost_ratio']:.2f}× the fixed map's CPU time",
    mechanism=(
        "benchmarks/RESULTS.md row 28 (bench_stepping.py, 24 gaits at 1 ms, max_steps 2: "
        "the runs alone 6.9–8.0× in CPU time, 3.8× with the compiles; a stepping push "
        "evaluation costs 2.1–2.7× a fixed one, 21 fused loops per sample against 14, and "
        "the search needs more of them: the column `evaluations`)"
    ),
)


def _per_max_steps(sweep: Path, out: Path) -> dict[int, Path]:
    """One sweep file per ``max_steps`` value of ``sweep``'s grid, written under
    ``out/sweeps`` (same rows; each its own dataset, so each map's run time is measured
    apart from the other's)."""
    spec = read_yaml(sweep)
    spec["config"] = str((Path(sweep).parent / spec["config"]).resolve())
    paths = {}
    for n in spec["grid"]["max_steps"]["values"]:
        one = dict(spec, name=f"{spec['name']}_m{n}")
        one["grid"] = dict(spec["grid"], max_steps={"values": [n]})
        path = out / "sweeps" / f"{Path(sweep).stem}_m{n}.yaml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(yaml.safe_dump(one, sort_keys=False))
        paths[int(n)] = path
    return paths


def _cpu_run(sweep: Path, folder: Path, quiet: bool) -> tuple[Path, pd.DataFrame, float]:
    """:func:`run_dataset` and the process CPU seconds [s] of its runs (compile and run,
    every thread of this process): this call's, added to a record beside the dataset
    (``<folder>.cpu.json``) so that a resumed or finished dataset keeps its first runs'."""
    record = folder.with_name(folder.name + ".cpu.json")
    before = json.loads(record.read_text())["cpu_seconds"] if record.is_file() else 0.0
    t0 = time.process_time()
    folder, df = run_dataset(sweep, folder, quiet)
    total = before + time.process_time() - t0
    record.write_text(json.dumps(dict(cpu_seconds=total)))
    return folder, df, total


def _exec_seconds(folder: Path) -> float:
    """Run time [s] of a dataset (its runs' wall minus compile, :mod:`zmpjax.sweep.engine`)."""
    runs = json.loads((folder / "manifest.json").read_text())["runs"]
    return float(sum(r["exec_seconds"] for r in runs))


def _constants(folder: Path) -> dict:
    return json.loads((folder / "manifest.json").read_text())["constants"]


def walking_maps(out: Path, quick: bool, quiet: bool, tiny: bool):
    """(rows of both maps, {max_steps: (CPU seconds, run wall seconds)}, the sweep file)."""
    sweep = tier_dir("tiny" if tiny else "quick" if quick else "full") / f"{NAME}.yaml"
    frames, seconds = [], {}
    for n, path in _per_max_steps(sweep, out).items():
        folder, df, cpu = _cpu_run(path, out / "data" / path.stem, quiet)
        frames.append(df)
        seconds[n] = (cpu, _exec_seconds(folder))
    return pd.concat(frames, ignore_index=True), seconds, sweep


def standing_check(out: Path, quick: bool, quiet: bool, tiny: bool) -> tuple[pd.DataFrame, dict]:
    """The standing robot's robustness column beside d_N / r per (z_c, ℓ_max, Δt_s, N),
    and the facts of :data:`CAPTURABILITY`."""
    sweep = tier_dir("tiny" if tiny else "quick" if quick else "full") / f"{STANDING}.yaml"
    folder, df = run_dataset(sweep, out / "data" / sweep.stem, quiet)
    c = _constants(folder)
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
    capped = bool(df.robustness_capped.any())
    facts = dict(rel_min=float(table.rel.min()), rel_max=float(table.rel.max()), capped=capped)
    return table, facts


def _standing_table(t: pd.DataFrame) -> str:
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


def section(out: Path, *, quick: bool, quiet: bool, tiny: bool = False) -> Section:
    """The stepping part (module docstring)."""
    out = Path(out)
    figs = out / "figures"
    df, seconds, sweep = walking_maps(out, quick, quiet, tiny)
    ratio = stepping_ratio(df)
    n = int(ratio.max_steps.iloc[0])
    images = ratio_map(ratio, figs)
    boxes = stepping_boxes(df, LEVELS)
    standing, facts = standing_check(out, quick, quiet, tiny)
    fixed_spec = read_yaml(sweep)["fixed"]
    limits = (
        f"ℓ_max {fixed_spec.get('max_step_length', 0.4):g} m, Δt_s "
        f"{fixed_spec.get('min_step_time', 0.3):g} s"
    )
    ours = (
        f"{len(standing)} standing configurations (N ∈ "
        f"{sorted(set(standing.max_steps.astype(int)))}): simulated / closed form − 1 from "
        f"{facts['rel_min']:+.4f} to {facts['rel_max']:+.4f}"
        + (" (some searches capped: lower bounds)" if facts["capped"] else "")
        + "."
    )
    claims = [CAPTURABILITY.judge(facts, ours)]
    loss = ratio.fixed - ratio.stepping
    worst = int(np.argmax(loss.to_numpy()))
    f_never = dict(worst_loss=float(loss.iloc[worst]), fixed_at_worst=float(ratio.fixed[worst]))
    ours = (
        f"{len(ratio)} gaits, ≤ {n} capture step(s), {limits}: ratio stepping / fixed min "
        f"{ratio.ratio.min():.2f}, median {ratio.ratio.median():.2f}, max "
        f"{ratio.ratio.max():.2f}; robustness fixed {ratio.fixed.min():.3f}–"
        f"{ratio.fixed.max():.3f}, stepping {ratio.stepping.min():.3f}–"
        f"{ratio.stepping.max():.3f} × m ω r."
    )
    claims.append(NEVER_COSTS.judge(f_never, ours, tuple(images)))
    (cpu0, run0), (cpu1, run1) = seconds[0], seconds[n]
    cost = cpu1 / max(cpu0, 1e-9)
    evals = df.groupby("max_steps").evaluations.mean()
    ours = (
        f"process CPU time (compile and run) fixed {cpu0:.1f} s, stepping {cpu1:.1f} s: "
        f"{cost:.2f}×; run wall time (wall − compile) {run0:.1f} s vs {run1:.1f} s "
        f"({run1 / max(run0, 1e-9):.2f}×); push evaluations per lane {evals[0]:.1f} vs "
        f"{evals[n]:.1f} ({evals[n] / evals[0]:.2f}×). Measured in this run, one map after "
        "the other (CPU time: other processes' load moves it far less than wall time; with "
        "the compiles, which a small grid's cost is mostly: the runs alone cost more, row 28)."
    )
    claims.append(COST.judge(dict(cost_ratio=cost), ours))
    tables = {
        f"Robustness per gait without and with stepping (≤ {n} step(s), {limits})": _ratio_table(
            ratio
        ),
        "Table 2.2 box per robustness level ρ, fixed footholds (max_steps 0) and with "
        f"stepping (max_steps {n})": format_boxes(boxes),
        "The standing robot: robustness column vs N-step capturability": _standing_table(standing),
    }
    intro = (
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
    return Section(TITLE, claims, tables, intro, timings=dict(cpu_seconds_fixed=cpu0))
