"""Report part: "Beyond the thesis: how much push each gait takes" (issue 15).

The thesis's walking test is binary (§2.3.2, next to Table 2.2: "No statement
about the maximum admissible disturbance is made but it is easy to show that
for certain configurations of the walking pattern even higher disturbances can
be handled"). This part reads ``cart_walking_robustness`` sweeps
(:mod:`zmpjax.scenarios.cart_robustness`: the largest push every slot and sign
survives, × the worst single-support push m ω r) of the Table 2.2 grid, both
tunings (standard; thesis-matching, preview R 3e-3), and shows

* the profile (largest push vs push time) of Fig. 2.9a's gait, weakest moment marked;
* robustness maps (step size × step time per CoM height, least over f_DS);
* the Table 2.2 box at levels ρ ∈ {0.5, 0.8, 0.9, 0.95, 0.99, 1.0};
* the speed–robustness Pareto front of the grid and the thesis's suggested
  gait (f_DS 50 %, ≤ 2.5 km/h).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from zmpjax.analysis.bounds_table import format_levels
from zmpjax.analysis.maps import plot_map
from zmpjax.analysis.plotting import save_figure
from zmpjax.analysis.report.claims import ClaimSpec, Section
from zmpjax.analysis.report.sweeps import run_dataset, sweep_dir, tiny_sweep
from zmpjax.analysis.walking_figures import FIG_2_9
from zmpjax.optimize.design import pareto_front
from zmpjax.scenarios import get_scenario
from zmpjax.sim.robustness import PHASES
from zmpjax.sweep.execute import run_one

TITLE = "Beyond the thesis: how much push each gait takes"
NAMES = {"standard": "table_2_2_robustness", "thesis-matching": "table_2_2_robustness_thesis"}
LEVELS = (0.5, 0.8, 0.9, 0.95, 0.99, 1.0)
# tiny (tests, CI): short walks at the binary test's 5 ms step, for time (the 1 ms default
# converges the first failure, issue 27; a tiny report's numbers are not the thesis's)
TINY_FIXED = dict(n_steps=1, settle_time=1.5, impulse_every=0.1, sim_substeps=1)
TINY_GRID = dict(
    com_height={"values": [0.5, 0.9]},
    step_size={"values": [0.2, 0.4]},
    step_time={"values": [0.6, 1.0]},
    double_support={"values": [0.2, 0.5]},
)

HIGHER_PUSHES = ClaimSpec(
    "§2.3.2 (Table 2.2): higher disturbances",
    "No statement about the maximum admissible disturbance is made but it is easy to show that "
    "for certain configurations of the walking pattern even higher disturbances can be handled.",
    thresholds={"level": 1.0},  # robustness: x the worst single-support push m ω r
    check=lambda f, t: f["n_above"] > 0,
    why="no gait takes more than the worst single-support push at every moment",
    mechanism=(
        "tests/test_robustness.py::test_standing_robot_takes_the_capture_point_bound (on one "
        "foot's RoT the capture-point bound of eq. 2.25 caps the push at m ω r; every gait "
        "stands on one foot at some moment) and this section's profile figure (other moments "
        "take several times more)"
    ),
)
SUGGESTED_GAIT = ClaimSpec(
    "§2.3.2: the suggested gait",
    "Walking with f_DS 50 % and at most 2.5 km/h (Table 2.2) is robust against the worst "
    "single-support push × 0.99.",
    thresholds={"level": 0.99},
    check=lambda f, t: f["suggested_min"] >= t["level"],
    why=lambda f: f"the weakest suggested gait takes only {f['suggested_min']:.3f} × m ω r",
)


def profile_figure(figs: Path, gait: dict) -> tuple[list[Path], dict]:
    """Largest survivable push vs push time of one gait (record mode), weakest moment marked."""
    import matplotlib.pyplot as plt

    sc = get_scenario("cart_walking_robustness")
    prof = run_one(sc, gait, record=True)["sagittal"]
    t, valid = np.asarray(prof["t"]), np.asarray(prof["valid"], bool)
    rob, phase = np.asarray(prof["robustness"]), np.asarray(prof["phase"])
    fig, ax = plt.subplots(figsize=(10, 4.2), constrained_layout=True)
    for k, name in enumerate(PHASES):
        inside = valid & (phase == k)
        if inside.any() and name == "double_support":
            for tt in t[inside]:
                ax.axvspan(tt - 0.025, tt + 0.025, color="tab:gray", alpha=0.12, lw=0)
    ax.plot(t[valid], rob[0, valid], ".-", color="tab:blue", label="forward push (+)")
    ax.plot(t[valid], rob[1, valid], ".-", color="tab:orange", label="backward push (−)")
    w = np.unravel_index(np.argmin(np.where(valid, rob, np.inf)), rob.shape)
    weakest = dict(time=float(t[w[1]]), sign=1 - 2 * int(w[0]), value=float(rob[w]))
    weakest["phase"] = PHASES[int(phase[w[1]])]
    ax.plot(weakest["time"], weakest["value"], "r*", ms=14, label="weakest moment")
    ax.axhline(0.99, color="k", ls="--", lw=1, label="thesis test (0.99)")
    ax.set_xlabel("push time t [s] (gray: double support)")
    ax.set_ylabel("largest survivable push / m ω r")
    ax.set_title(
        f"Largest push per moment, Fig. 2.9a's gait (z_c {gait['com_height']} m, d_S "
        f"{gait['step_size']} m, T_S {gait['step_time']} s, f_DS {gait['double_support']:.0%});"
        f" m ω r = {float(prof['ss_impulse']):.1f} kg m/s",
        fontsize=9,
    )
    ax.legend(fontsize=8, loc="upper right")
    weakest["push"] = weakest["value"] * float(prof["ss_impulse"])
    weakest["largest"] = float(np.max(np.where(valid, rob, -np.inf)))
    return save_figure(fig, figs, "robustness_profile_fig_2_9a"), weakest


def robustness_maps(df: pd.DataFrame, figs: Path, tuning: str) -> list[Path]:
    return plot_map(
        df,
        x="step_time",
        y="step_size",
        value="robustness",
        agg="min",
        out_dir=figs,
        name=f"robustness_map_{tuning.split('-')[0]}",
        title=f"Robustness (least over f_DS), {tuning} tuning; contours at 0.5/0.8/0.9/0.99",
    )


def pareto_figure(fronts: dict, figs: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    for (tuning, (df, front)), color in zip(fronts.items(), ("tab:blue", "tab:red")):
        ax.scatter(df.speed, df.robustness, s=4, color=color, alpha=0.25)
        ax.plot(front.speed, front.robustness, "-o", ms=3, color=color, label=f"{tuning} front")
    ax.axvline(2.5, color="k", ls=":", lw=1, label="2.5 km/h (Table 2.2)")
    ax.set_xlabel("walking speed [km/h]")
    ax.set_ylabel("robustness (× m ω r)")
    ax.legend(fontsize=8)
    ax.set_title("Speed vs robustness over the Table 2.2 grid", fontsize=10)
    return save_figure(fig, figs, "robustness_pareto")


def section(out: Path, *, quick: bool, quiet: bool, tiny: bool = False) -> Section:
    """The robustness part (module docstring)."""
    out = Path(out)
    figs = out / "figures"
    data, images, tables, fronts = {}, [], {}, {}
    for tuning, name in NAMES.items():
        if tiny:
            fixed = dict(TINY_FIXED, preview_R=3e-3 if tuning != "standard" else 1e-6)
            sweep = tiny_sweep("table_2_2_robustness", out, fixed, TINY_GRID)
            sweep = sweep.rename(sweep.with_name(f"{name}_tiny.yaml"))
        else:
            sweep = sweep_dir(quick) / f"{name}.yaml"
        _, df = run_dataset(sweep, out / "data" / name, quiet)
        df = df.assign(speed=3.6 * df.step_size / df.step_time)
        data[tuning] = df
        images += robustness_maps(df, figs, tuning)
        tables[f"Table 2.2 box per robustness level ρ, {tuning} tuning"] = format_levels(df, LEVELS)
        fronts[tuning] = (df, pareto_front(df))
    images += pareto_figure(fronts, figs)
    gait = dict(FIG_2_9) if not tiny else dict(FIG_2_9, **TINY_FIXED)
    profile, weakest = profile_figure(figs, gait)
    std = data["standard"]
    n_above = int((std.robustness > HIGHER_PUSHES.thresholds["level"]).sum())
    phases = ", ".join(
        f"{name} {int(k)}" for name, k in std.weakest_phase.astype(str).value_counts().items()
    )
    ours = (
        f"Standard tuning: {n_above}/{len(std)} gaits take more than m ω r at every moment "
        f"(max robustness {std.robustness.max():.4f}, min {std.robustness.min():.3f}). The "
        f"weakest moment (by phase: {phases}) is where the robot stands on one foot's RoT "
        "(single support, the start of the acceleration step, the final stance), so the "
        "capture-point bound of eq. 2.25 caps robustness at 1.0 (plus ≤ 0.3 % from the ZMP "
        "limit sampled at the 1 ms step). Much larger pushes survive at other moments: Fig. 2.9a's gait takes up "
        f"to {weakest['largest']:.2f} × m ω r around its weight shifts, and is weakest at t = "
        f"{weakest['time']:.2f} s ({weakest['phase']}, sign {weakest['sign']:+d}: "
        f"{weakest['value']:.3f} × m ω r = {weakest['push']:.1f} kg m/s)."
    )
    claims = [HIGHER_PUSHES.judge(dict(n_above=n_above), ours, tuple(profile) + tuple(images))]
    sug = {}
    for tuning, df in data.items():
        pick = np.isclose(df.double_support, 0.5) & (df.speed <= 2.5 + 1e-9)
        sug[tuning] = df[pick].robustness.min() if pick.any() else np.nan
    facts = dict(suggested_min=float(np.nanmin(list(sug.values()))))
    ours = "; ".join(
        f"{t}: weakest suggested gait (f_DS 50 %, ≤ 2.5 km/h) takes {v:.3f} × m ω r"
        for t, v in sug.items()
    )
    claims.append(SUGGESTED_GAIT.judge(facts, ours + "."))
    front = fronts["standard"][1]
    tables["Speed–robustness Pareto front, standard tuning (grid points)"] = _front_table(front)
    intro = (
        "For every push slot (every 0.05 s) and sign, the first failing impulse from below "
        "under the binary test's rule: a scan from 0 in steps of 0.1 × m ω r, then bisection of "
        "the first failing interval to 0.5 % of the value or 0.002 × m ω r, at a 1 ms "
        "simulation step (the binary test's 5 ms overstates it by up to 2 %; issue 27, "
        "docs/robustness.md). robustness = its least value / m ω r (every push up to it "
        "survives); robustness ≥ 0.99 is the thesis's test. Survival is not monotone in the "
        "push: narrow failing bands under the symmetric basin are counted in `pockets`."
    )
    return Section(TITLE, claims, tables, intro)


def _front_table(front: pd.DataFrame) -> str:
    cols = ["speed", "robustness", "com_height", "step_size", "step_time", "double_support"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in front[cols].itertuples(False):
        lines.append("| " + " | ".join(f"{v:.4g}" for v in row) + " |")
    return "\n".join(lines) + "\n"
