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
from zmpjax.analysis.report.pipeline import Part
from zmpjax.analysis.walking_figures import FIG_2_9
from zmpjax.optimize.design import pareto_front
from zmpjax.scenarios import get_scenario
from zmpjax.sim.robustness import PHASES
from zmpjax.sweep.execute import run_one

TITLE = "Beyond the thesis: how much push each gait takes"
NAMES = {"standard": "table_2_2_robustness", "thesis-matching": "table_2_2_robustness_thesis"}
LEVELS = (0.5, 0.8, 0.9, 0.95, 0.99, 1.0)
# tiny (tests, CI): the record-mode profile's walk is as short as the tiny sweeps'
# (sweeps/tiny/table_2_2_robustness*.yaml), at the binary test's 5 ms step
TINY_FIXED = dict(n_steps=1, settle_time=1.5, impulse_every=0.1, sim_substeps=1)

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


def profile(data, build) -> dict:
    """Measure: the largest survivable push per push time of Fig. 2.9a's gait (the
    scenario's record mode) and its weakest moment (``weakest``: time, sign, value, phase,
    push [kg m/s], largest)."""
    gait = dict(FIG_2_9) if build.tier != "tiny" else dict(FIG_2_9, **TINY_FIXED)
    prof = run_one(get_scenario("cart_walking_robustness"), gait, record=True)["sagittal"]
    t, valid = np.asarray(prof["t"]), np.asarray(prof["valid"], bool)
    rob, phase = np.asarray(prof["robustness"]), np.asarray(prof["phase"])
    w = np.unravel_index(np.argmin(np.where(valid, rob, np.inf)), rob.shape)
    weakest = dict(time=float(t[w[1]]), sign=1 - 2 * int(w[0]), value=float(rob[w]))
    weakest["phase"] = PHASES[int(phase[w[1]])]
    weakest["push"] = weakest["value"] * float(prof["ss_impulse"])
    weakest["largest"] = float(np.max(np.where(valid, rob, -np.inf)))
    return dict(gait=gait, profile=prof, weakest=weakest)


def profile_figure(data, facts, figs: Path) -> list[Path]:
    """Largest survivable push vs push time of one gait (record mode), weakest moment marked."""
    import matplotlib.pyplot as plt

    prof, gait, weakest = facts["profile"], facts["gait"], facts["weakest"]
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
    return save_figure(fig, figs, "robustness_profile_fig_2_9a")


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


def maps_figure(data, facts, figs: Path) -> list[Path]:
    """The robustness maps of both tunings (:func:`robustness_maps`)."""
    return [p for tuning, df in facts["gaits"].items() for p in robustness_maps(df, figs, tuning)]


def pareto_figure(data, facts, figs: Path) -> list[Path]:
    import matplotlib.pyplot as plt

    fronts = facts["fronts"]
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


def gaits(data, build) -> dict:
    """Measure: each tuning's gaits with their speed [km/h], its Pareto front, the gaits above
    the worst single-support push (``n_above``, standard tuning) and the weakest suggested
    gait's robustness (``suggested``: per tuning; ``suggested_min``)."""
    dfs = {
        t: data[n].assign(speed=3.6 * data[n].step_size / data[n].step_time)
        for t, n in NAMES.items()
    }
    std = dfs["standard"]
    sug = {}
    for tuning, df in dfs.items():
        pick = np.isclose(df.double_support, 0.5) & (df.speed <= 2.5 + 1e-9)
        sug[tuning] = df[pick].robustness.min() if pick.any() else np.nan
    return dict(
        gaits=dfs,
        fronts={t: (df, pareto_front(df)) for t, df in dfs.items()},
        n_above=int((std.robustness > HIGHER_PUSHES.thresholds["level"]).sum()),
        suggested=sug,
        suggested_min=float(np.nanmin(list(sug.values()))),
    )


def write(data, facts, images, build) -> Section:
    """Judge :data:`HIGHER_PUSHES` and :data:`SUGGESTED_GAIT`; the tables and text."""
    std, weakest, n_above = facts["gaits"]["standard"], facts["weakest"], facts["n_above"]
    tables = {
        f"Table 2.2 box per robustness level ρ, {tuning} tuning": format_levels(df, LEVELS)
        for tuning, df in facts["gaits"].items()
    }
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
    shown = (*images["profile"], *images["maps"], *images["pareto"])
    claims = [HIGHER_PUSHES.judge(dict(n_above=n_above), ours, shown)]
    ours = "; ".join(
        f"{t}: weakest suggested gait (f_DS 50 %, ≤ 2.5 km/h) takes {v:.3f} × m ω r"
        for t, v in facts["suggested"].items()
    )
    claims.append(SUGGESTED_GAIT.judge(dict(suggested_min=facts["suggested_min"]), ours + "."))
    front = facts["fronts"]["standard"][1]
    tables["Speed–robustness Pareto front, standard tuning (grid points)"] = _front_table(front)
    return Section(TITLE, claims, tables, INTRO)


INTRO = (
    "For every push slot (every 0.05 s) and sign, the first failing impulse from below "
    "under the binary test's rule: a scan from 0 in steps of 0.1 × m ω r, then bisection of "
    "the first failing interval to 0.5 % of the value or 0.002 × m ω r, at a 1 ms "
    "simulation step (the binary test's 5 ms overstates it by up to 2 %; issue 27, "
    "docs/robustness.md). robustness = its least value / m ω r (every push up to it "
    "survives); robustness ≥ 0.99 is the thesis's test. Survival is not monotone in the "
    "push: narrow failing bands under the symmetric basin are counted in `pockets`."
)


def _front_table(front: pd.DataFrame) -> str:
    cols = ["speed", "robustness", "com_height", "step_size", "step_time", "double_support"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in front[cols].itertuples(False):
        lines.append("| " + " | ".join(f"{v:.4g}" for v in row) + " |")
    return "\n".join(lines) + "\n"


PART = Part(
    name="robustness",
    sweeps={name: name for name in NAMES.values()},  # sweeps/{,quick/,tiny/}<name>.yaml
    measures=(gaits, profile),
    figures={"profile": profile_figure, "maps": maps_figure, "pareto": pareto_figure},
    claims=(HIGHER_PUSHES, SUGGESTED_GAIT),
    write=write,
)
section = PART.section
