"""Report part: "Beyond the thesis: which pattern generator takes the largest push" (issue 28).

One sweep file for the robot (``sweeps/generator_comparison.yaml``, the cart of
``configs/atlas_cart.yaml``; quick: ``sweeps/quick/generator_comparison.yaml``) runs
every registered cart generator (:mod:`zmpjax.control.generators`: Kajita's preview
control, thesis eq. 1.14–1.20; the second paper's analytic and ZMP-limited predictive
generators, its eq. 10 and 12; DCM planning and tracking, Englsberger et al. 2013 eq.
18, 19, 24; Wieber's 2006 linear MPC) on the same gaits through the same robustness test
(:mod:`zmpjax.scenarios.cart_robustness`: the largest push every slot and sign survives,
in units of the worst single-support push m ω r, eq. 2.25). From that one dataset:

* the robustness maps side by side (least over the axes not drawn);
* the Table 2.2 box (§2.5) at levels ρ = 0.5 / 0.9 / 0.99 per generator
  (``zmpjax bounds DATASET --level 0.5,0.9,0.99 --where generator=NAME``);
* the fastest swept gait that takes a push of ρ × m ω r per generator (``zmpjax design
  SWEEP --push P`` searches between the grid points for the same generators);
* the cost per configuration from the dataset's manifest;
* where each generator is weakest: phase of the step and sign of the least-robust slot.

The thesis compares no generators (it has Kajita's only): every number here is beyond
the thesis and no verdict is drawn. The stabiliser is the sweep's ``controller`` axis
(thesis §2.2: the combined LQR / ZMP-limit controller, the default, and LQR tracking
alone, eq. 2.5); the tables above are the thesis's stabiliser's, and where the dataset
holds several stabilisers :func:`stabiliser_table` gives the robustness per generator ×
stabiliser (``zmpjax bounds DATASET --level 0.9 --where controller=lqr``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from zmpjax.analysis.bounds_table import level_frame
from zmpjax.analysis.maps import plot_map
from zmpjax.analysis.report.claims import Section
from zmpjax.analysis.report.pipeline import Part
from zmpjax.analysis.report.render import markdown
from zmpjax.sim.cart import DEFAULT_STABILISER

TITLE = "Beyond the thesis: which pattern generator takes the largest push"
NAME = "generator_comparison"
LEVELS = (0.5, 0.9, 0.99)  # robustness levels of the boxes and of the fastest gaits
KMH = 3.6


def _order(df: pd.DataFrame, column: str = "generator") -> list[str]:
    """The generators (or another category ``column``'s values) of the dataset in the
    sweep file's order."""
    col = df[column]
    names = col.cat.categories if col.dtype == "category" else pd.unique(col)
    present = set(col.astype(str))
    return [str(g) for g in names if str(g) in present]


def stabilisers(df: pd.DataFrame) -> list[str]:
    """The stabilisers of the dataset (its ``controller`` column), else the default one."""
    return _order(df, "controller") if "controller" in df.columns else [DEFAULT_STABILISER]


def thesis_rows(df: pd.DataFrame) -> pd.DataFrame:
    """The rows of the thesis's stabiliser (all rows of a dataset without a ``controller``
    column, where it is the only one)."""
    if "controller" not in df.columns:
        return df
    return df[df.controller.astype(str) == DEFAULT_STABILISER]


def stabiliser_table(df: pd.DataFrame, level: float = 0.9) -> pd.DataFrame:
    """Per generator × stabiliser: gaits, median and least robustness, gaits ≥ ``level``
    and the Table 2.2 box at ``level`` (:func:`~zmpjax.analysis.bounds_table.level_frame`)."""
    rows = []
    for g in _order(df):
        for c in stabilisers(df):
            mine = df[df.generator.astype(str) == g]
            if "controller" in df.columns:
                mine = mine[mine.controller.astype(str) == c]
            if mine.empty:
                continue
            f = level_frame(mine, (level,)).iloc[0]

            def cell(lo, hi, f=f):
                return "none" if np.isnan(f[lo]) else f"{f[lo]:.4g}–{f[hi]:.4g}"

            rows.append(
                {
                    "generator": g,
                    "stabiliser": c,
                    "gaits": len(mine),
                    "median robustness": round(float(mine.robustness.median()), 4),
                    "least robustness": round(float(mine.robustness.min()), 4),
                    f"gaits ≥ {level:g}": int(f.n_stable),
                    f"box at {level:g}: z_c [m]": cell("z_lo", "z_hi"),
                    "v_max [km/h]": round(float(f.v_max_kmh), 3),
                    "d_S max [m]": f.s_max,
                    "T_S min [s]": f.t_min,
                    "f_DS [%]": cell("f_lo_pct", "f_hi_pct"),
                    "gaits inside": int(f.n_inside),
                }
            )
    return pd.DataFrame(rows).set_index(["generator", "stabiliser"])


def _constant(df: pd.DataFrame, folder: Path, name: str) -> float:
    """A value the sweep does not vary: its column, else the manifest's constants."""
    if name in df.columns:
        return float(df[name].iloc[0])
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    return float(manifest["constants"][name])


def box_table(df: pd.DataFrame, levels=LEVELS) -> pd.DataFrame:
    """The Table 2.2 box (:func:`zmpjax.analysis.bounds_table.level_frame`) per generator
    and level: rows (generator, level ρ)."""
    frames = []
    for g in _order(df):
        f = level_frame(df[df.generator.astype(str) == g], levels)
        frames.append(f.assign(generator=g))
    f = pd.concat(frames, ignore_index=True)

    def cell(r, lo, hi, digits=4):
        return "none" if np.isnan(r[lo]) else f"{r[lo]:.{digits}g}–{r[hi]:.{digits}g}"

    out = pd.DataFrame(
        {
            "generator": f.generator,
            "level ρ": f.level,
            "z_c [m]": [cell(r, "z_lo", "z_hi") for _, r in f.iterrows()],
            "v_max [km/h]": f.v_max_kmh.round(3),
            "d_S max [m]": f.s_max,
            "T_S min [s]": f.t_min,
            "f_DS [%]": [cell(r, "f_lo_pct", "f_hi_pct") for _, r in f.iterrows()],
            "gaits inside": f.n_inside,
            "gaits ≥ ρ": f.n_stable,
            "gaits": f.n_rows,
        }
    )
    return out.set_index(["generator", "level ρ"])


def fastest_table(df: pd.DataFrame, levels=LEVELS) -> pd.DataFrame:
    """Per generator and level ρ: the fastest swept gait whose robustness is ≥ ρ (it takes
    every push up to ρ × m ω r at every slot and sign), or none."""
    rows = []
    df = df.assign(speed=KMH * df.step_size / df.step_time)
    for g in _order(df):
        mine = df[df.generator.astype(str) == g]
        for level in levels:
            ok = mine[mine.robustness >= level]
            row = {"generator": g, "level ρ": level, "gaits ≥ ρ": len(ok)}
            if len(ok):
                best = ok.sort_values(["speed", "robustness"], ascending=False).iloc[0]
                row.update(
                    {
                        "push ρ m ω r [kg m/s]": round(level * float(best.ss_impulse), 2),
                        "speed [km/h]": round(float(best.speed), 3),
                        "z_c [m]": best.com_height,
                        "d_S [m]": best.step_size,
                        "T_S [s]": best.step_time,
                        "f_DS": best.double_support,
                        "robustness": round(float(best.robustness), 4),
                    }
                )
            rows.append(row)
    return pd.DataFrame(rows).set_index(["generator", "level ρ"])


def weakest_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per generator: the least-robust gait (its robustness, the phase, sign and time of
    its weakest slot) and how the weakest slots of all its gaits fall by (phase, sign)."""
    rows = []
    for g in _order(df):
        mine = df[df.generator.astype(str) == g]
        w = mine.loc[mine.robustness.idxmin()]
        where = (
            mine.weakest_phase.astype(str) + " " + np.where(mine.weakest_sign > 0, "+", "−")
        ).value_counts()
        rows.append(
            {
                "generator": g,
                "least robustness": round(float(w.robustness), 4),
                "at gait (d_S, T_S, f_DS, z_c)": (
                    f"{w.step_size:g} m, {w.step_time:g} s, {w.double_support:g}, "
                    f"{w.com_height:g} m"
                ),
                "its weakest slot": (
                    f"{w.weakest_phase}, push {'+' if w.weakest_sign > 0 else '−'}, "
                    f"t = {w.weakest_time:.2f} s"
                ),
                "weakest slots of all gaits (phase sign: gaits)": ", ".join(
                    f"{k}: {v}" for k, v in where.items()
                ),
                "median robustness": round(float(mine.robustness.median()), 4),
                "non-monotone lanes (pockets)": int(mine.pockets.sum()),
            }
        )
    return pd.DataFrame(rows).set_index("generator")


def cost_table(df: pd.DataFrame, folder: Path) -> tuple[pd.DataFrame, dict]:
    """Per generator: rounds of the robustness search per gait (``evaluations``: each
    round is a push test of every slot and sign, from the rows); the run's compile and
    execution totals (manifest)."""
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    rows = []
    for g in _order(df):
        mine = df[df.generator.astype(str) == g]
        rows.append(
            {
                "generator": g,
                "gaits": len(mine),
                "search rounds per gait": round(float(mine.evaluations.mean()), 1),
                "fewest": int(mine.evaluations.min()),
                "most": int(mine.evaluations.max()),
            }
        )
    runs = manifest.get("runs", [])
    totals = dict(
        compile_count=int(sum(r.get("compile_count", 0) for r in runs)),
        compile_seconds=float(sum(r.get("compile_seconds", 0.0) for r in runs)),
        exec_seconds=float(sum(r.get("exec_seconds", 0.0) for r in runs)),
        rows=len(df),
        device=manifest.get("device", {}),
    )
    return pd.DataFrame(rows).set_index("generator"), totals


def frames(data, build) -> dict:
    """Measure: the thesis-stabiliser rows (``df``, the maps and the tables up to the
    stabiliser table), every row (``everything``), the stabilisers, the cost totals."""
    everything, folder = data[NAME], build.folders[NAME]
    df = thesis_rows(everything)
    costs, totals = cost_table(df, folder)
    totals["rows"] = len(everything)  # the manifest's run covers every stabiliser's rows
    constants = ("preview_T", "sim_substeps", "predictive_horizon", "zmp_bound_margin")
    return dict(
        everything=everything,
        df=df,
        kinds=stabilisers(everything),
        costs=costs,
        totals=totals,
        constants={k: _constant(df, folder, k) for k in constants},
    )


def maps_figure(data, facts, figs: Path) -> list[Path]:
    """Robustness maps, one panel per generator (least over the axes not drawn)."""
    return plot_map(
        facts["df"],
        x="double_support",
        y="step_size",
        panel="generator",
        value="robustness",
        agg="min",
        iso_speeds=(),
        out_dir=figs,
        name=f"{NAME}_maps",
        title="Robustness (× m ω r; least over the axes not drawn) per pattern generator",
    )


def write(data, facts, images, build) -> Section:
    """The tables and text (no claim: the thesis has one generator)."""
    out, df, everything, kinds = build.out, facts["df"], facts["everything"], facts["kinds"]
    names, images, sweep = _order(df), images["maps"], build.files[NAME]
    costs, totals = facts["costs"], facts["totals"]
    png = next(p for p in images if p.suffix == ".png")
    tables = {
        "Robustness maps side by side, one panel per generator": (
            f"![robustness per generator]({png.relative_to(out).as_posix()})"
        ),
        "Table 2.2 box per level ρ and generator (every gait inside takes ρ × m ω r)": markdown(
            box_table(df)
        ),
        "Fastest swept gait that takes ρ × m ω r, per generator": markdown(fastest_table(df)),
        "Where each generator is weakest (phase of the step, push sign)": markdown(
            weakest_table(df)
        ),
        **(
            {
                "Robustness per generator × stabiliser (median, least; the Table 2.2 box at "
                "level 0.9)": markdown(stabiliser_table(everything))
            }
            if len(kinds) > 1
            else {}
        ),
        "Cost per configuration (from the dataset and its manifest)": markdown(costs)
        + (
            f"\n\nThe run (manifest): {totals['compile_count']} compiles (one per generator "
            f"and stabiliser: both are static parameters) in {totals['compile_seconds']:.0f} s wall, execution "
            f"{totals['exec_seconds']:.0f} s wall for {totals['rows']} gaits "
            f"({totals['exec_seconds'] / max(totals['rows'], 1):.2f} s per gait, all generators "
            "and stabilisers) "
            f"on {totals['device'].get('count', '?')} {totals['device'].get('platform', '?')} "
            "device(s) of a shared machine. The manifest does not split execution by generator "
            "(the engine runs a chunk while it compiles the next generator's program, so a "
            "chunk's seconds hold part of that compile): the search rounds are the count behind "
            "each generator's cost, and benchmarks/bench_generators.py times the generators "
            "side by side."
        ),
    }
    T, substeps, horizon, margin = facts["constants"].values()
    step_ms = 1e3 * T / substeps
    intro = (
        f"Generators {', '.join(names)} on the same gaits of one sweep file "
        f"(`{Path(sweep).name}`), the same {T * 1e3:g} ms generator grid (the QP generators' "
        f"{horizon:g} s horizon is {round(horizon / T)} samples), the same {step_ms:g} ms "
        f"simulation step, the QP bounds the RoT shrunk by {margin * 100:g} cm, and the "
        "thesis's stabiliser (combined LQR / ZMP-limit controller, §2.2) for "
        "all in the maps and the tables up to the stabiliser table: robustness = the largest "
        "push every slot and sign survives, × m ω r (eq. 2.25). "
        "Beyond the thesis: it has one generator (Kajita's preview control), so no verdict is "
        "drawn; the tables are the dataset's numbers. The same dataset answers `zmpjax bounds "
        "DATASET --level 0.5,0.9,0.99 --where generator=NAME` and the sweep file answers "
        "`zmpjax design SWEEP --push P` (its config, fixed values, generators and axis "
        "ranges; nested grids between the swept points). "
        + (
            f"Stabilisers of this dataset: {', '.join(kinds)} (the sweep's `controller` axis; "
            "`--where controller=NAME` selects one for `zmpjax bounds`). "
            if len(kinds) > 1
            else "This dataset has one stabiliser, the thesis's (the full sweep file adds "
            "LQR tracking alone as a `controller` axis; the quick one keeps its cost). "
        )
        + "Limitations: the stabilisers are the thesis's (LQR tracking, eq. 2.5, with or "
        "without the ZMP-limit force of eq. 2.18); the ZMP-limit force alone is not one, "
        "since it holds the ZMP on one RoT edge from the first sample (thesis Fig. 2.3) and "
        "so does not track a walk (its unpushed walks fail); a generator's robustness here "
        "is with those, not with the stabiliser it is usually paired with (e.g. DCM tracking "
        "for the DCM generator)."
    )
    return Section(TITLE, [], tables, intro)


PART = Part(
    name="generator_comparison",
    sweeps={NAME: NAME},  # sweeps/{,quick/,tiny/}generator_comparison.yaml
    measures=(frames,),
    figures={"maps": maps_figure},
    claims=(),
    write=write,
)
section = PART.section
