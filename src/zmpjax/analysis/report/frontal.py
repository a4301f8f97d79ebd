"""Report part: the frontal plane (thesis §1.3, §2 intro, outlook §4.2; SPEC §4).

The thesis analyses the sagittal plane only and assumes that the frontal plane,
decoupled from it (§1.3), "can be treated the same way". This section does so
with ``cart_frontal`` / ``cart_walking_3d`` (docs/frontal_plane.md):

* time-domain figures of the lateral reference (desired ZMP alternating
  between the feet, planned ZMP, CoM, RoT) and of the pushed runs;
* a check batch (:mod:`.frontal_checks`): mirror symmetry (first support left vs right), lateral pushes
  against the capture-point basin of eq. 2.25 (standing on both feet, the last
  stance foot) and, mid-walk, against the capture point of the time-varying
  support (closed forms evaluated here from the hand timeline of the gait);
* the sweep ``sweeps/frontal_map.yaml`` (both planes over step width × step
  time, standard and thesis-matching preview tuning) and its stability maps.
"""

from __future__ import annotations

from pathlib import Path

import jax
import numpy as np
import pandas as pd

from zmpjax.analysis.maps import plot_map
from zmpjax.analysis.plotting import save_figure
from zmpjax.analysis.report.claims import ClaimSpec, Section, frac
from zmpjax.analysis.report.frontal_checks import THESIS_R, check_batch, columns
from zmpjax.analysis.report.pipeline import Part
from zmpjax.analysis.report.render import markdown
from zmpjax.scenarios import cart_frontal as cf
from zmpjax.sim.push_test import FAILURE_MODES, run_failures
from zmpjax.sweep.engine import run_batch

TITLE = "Beyond the thesis: the frontal plane"
NAME = "frontal_map"
# verdict column -> map panel (the letters order the panels: plot_map sorts them)
PLANES = {
    "sagittal_stable": "a) sagittal",
    "frontal_stable": "b) frontal",
    "stable": "c) both planes",
}
# time-domain figures: the default gait, and a thesis-matching gait that fails laterally
REFERENCE_GAIT = dict(step_width=0.2, step_time=1.0)
PUSHED_GAIT = dict(step_width=0.22, step_time=0.6, preview_R=THESIS_R)


def _plt():
    import matplotlib.pyplot as plt

    return plt


# --- time-domain figures ---------------------------------------------------------------------


def time_domain(data, build) -> dict:
    """Measure: the lateral runs of :data:`REFERENCE_GAIT` and :data:`PUSHED_GAIT` (their
    setups, metrics ``reference`` and ``pushed``, and which pushed runs failed)."""
    cols = columns([REFERENCE_GAIT, PUSHED_GAIT])
    rec = run_batch(cf.SCENARIO, cols)
    setups, metrics = rec["setup"], rec["metrics"]
    runs = [jax.tree.map(lambda a, i=i: np.asarray(a)[i], setups) for i in range(2)]
    m = [{k: np.asarray(v)[i].item() for k, v in metrics.items()} for i in range(2)]
    zmp_exit, not_rec = run_failures(runs[1])
    failed = np.asarray(zmp_exit | not_rec)[:-1]
    return dict(
        time_domain=dict(cols=cols, runs=runs, metrics=m, failed=failed),
        reference=m[0],
        pushed=m[1],
    )


def time_domain_figures(data, facts, figs: Path) -> list[Path]:
    """Lateral reference of the default gait and every pushed run of a failing gait."""
    td = facts["time_domain"]
    cols = td["cols"]
    plt = _plt()
    h = float(cols["preview_T"][0])
    paths = []
    for i, (name, title) in enumerate(
        (
            ("frontal_reference", "Lateral preview reference (standard tuning)"),
            ("frontal_pushes", "Lateral pushes (thesis-matching tuning, R 3e-3)"),
        )
    ):
        s, m = td["runs"][i], td["metrics"][i]
        end = round(float(s.sim_pattern.end) / h) + 1
        t = np.asarray(s.sim_pattern.t)[:end]
        lo, hi = np.asarray(s.sim_pattern.lower)[:end], np.asarray(s.sim_pattern.upper)[:end]
        fig, axes = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
        for ax in axes if i == 1 else axes[:1]:
            ax.fill_between(t, lo, hi, color="tab:green", alpha=0.12, step="post", label="RoT")
            ax.plot(t, lo, color="tab:green", lw=0.8)
            ax.plot(t, hi, color="tab:green", lw=0.8)
            ax.plot(t, np.asarray(s.pattern.zmp)[:end], "k--", lw=1.0, label="desired ZMP")
        traj = s.outcome.trajectory
        if i == 0:
            axes[0].plot(
                t,
                np.asarray(s.planned_zmp)[:end],
                color="tab:orange",
                lw=1.3,
                label="planned ZMP (preview reference)",
            )
            axes[0].plot(
                t, np.asarray(s.reference)[:end, 0], color="tab:blue", lw=1.6, label="reference CoM"
            )
            r = float(s.rot_half_width)
            axes[1].plot(
                t,
                (np.asarray(s.planned_zmp)[:end] - np.asarray(s.pattern.zmp)[:end]) / r * 100,
                color="tab:orange",
            )
            axes[1].set_ylabel("planned − desired ZMP\n[% of r_y]")
            axes[1].set_ylim(-30, 30)
        else:
            failed = td["failed"]
            valid = np.concatenate([np.asarray(s.kick_valid)] * 2)
            for ax, key, label in ((axes[0], "x", "CoM"), (axes[1], "zmp", "ZMP")):
                runs = np.asarray(traj[key])[:end, :-1]
                ok, bad = valid & ~failed, valid & failed
                ax.plot(t, runs[:, ok], color="tab:blue", lw=0.3, alpha=0.25)
                ax.plot(t, runs[:, bad], color="tab:red", lw=0.6, alpha=0.7)
                ax.plot([], [], color="tab:blue", label=f"{label}, survived ({int(ok.sum())})")
                ax.plot([], [], color="tab:red", label=f"{label}, failed ({int(bad.sum())})")
                ax.plot(t, np.asarray(traj[key])[:end, -1], color="k", lw=1.0, label="no push")
                ax.set_ylim(lo.min() - 0.15, hi.max() + 0.15)
            axes[1].set_ylabel("lateral ZMP y [m]")
        axes[0].set_ylabel("lateral position y [m]")
        axes[1].set_xlabel("time t [s]")
        axes[1].set_xlim(t[0], t[-1])
        for ax in axes:
            if ax.get_legend_handles_labels()[0]:
                ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
        verdict = "stable" if m["stable"] else f"unstable ({FAILURE_MODES[m['failure_mode']]})"
        axes[0].set_title(
            f"{title}: z_c {cols['com_height'][i]:.2f} m, w {cols['step_width'][i]:.2f} m, "
            f"T_S {cols['step_time'][i]:.2f} s, f_DS {cols['double_support'][i]:.0%}\npush "
            f"±{m['impulse']:.1f} kg m/s every {cols['impulse_every'][i]:.2f} s: {verdict}, "
            f"{m['n_failed']}/{m['n_impulses']} pushes failed",
            fontsize=9,
        )
        paths += save_figure(fig, figs, name)
    return paths


# --- check batch: mirror symmetry and the capture-point basins --------------------------------


# --- the sweep and its maps -------------------------------------------------------------------


def long_table(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (configuration, plane) with that plane's verdict in ``stable``."""
    keys = ["config_id", "preview_R", "com_height", "step_width", "step_time"]
    parts = [
        df[keys].assign(plane=label, stable=df[col].to_numpy(bool)) for col, label in PLANES.items()
    ]
    return pd.concat(parts, ignore_index=True)


def stability_maps(df: pd.DataFrame, figs: Path) -> list[Path]:
    """Stable fraction over step width × step time, one map per preview tuning."""
    long = long_table(df)
    several = long["com_height"].nunique() > 1
    if several:
        # one row of panels per CoM height (plot_map sorts the panel labels)
        long["plane"] = long["com_height"].map("z_c {:g} m: ".format) + long["plane"]
    paths = []
    for r in sorted(long["preview_R"].unique()):
        rows = long[long.preview_R == r][["step_time", "step_width", "plane", "stable"]]
        tuning = "thesis-matching" if np.isclose(r, THESIS_R) else "standard"
        paths += plot_map(
            rows,
            x="step_time",
            y="step_width",
            panel="plane",
            iso_speeds=(),
            out_dir=figs,
            name=f"{NAME}_R{r:g}",
            title=(
                f"Stable fraction over step width × step time, {tuning} preview tuning (R {r:g}); "
                "f_DS 50 %, sagittal d_S 0.3 m"
            ),
        )
    return paths


def summary_table(df: pd.DataFrame) -> pd.DataFrame:
    """Stable fraction per plane, frontal-only failures and planned margin per tuning and height."""
    g = df.groupby(["preview_R", "com_height"], observed=True)
    return pd.DataFrame(
        {
            "configs": g.size(),
            **{f"{label} stable": g[col].mean().round(3) for col, label in PLANES.items()},
            "frontal-only failures": g.apply(
                lambda d: int((d.sagittal_stable & ~d.frontal_stable).sum()), include_groups=False
            ),
            "worst frontal planned ZMP margin [m]": g["frontal_planned_zmp_margin"].min().round(4),
        }
    )


def boundary_table(df: pd.DataFrame) -> pd.DataFrame:
    """Shortest step time from which every longer one is frontally stable, per step width."""

    def shortest(d: pd.DataFrame) -> float:
        d = d.sort_values("step_time")
        bad = d[~d.frontal_stable]
        longer = d[d.step_time > bad.step_time.max()] if len(bad) else d
        return float(longer.step_time.min()) if len(longer) else np.nan

    rows = (
        df.assign(step_width=df.step_width.round(3))
        .groupby(["preview_R", "com_height", "step_width"], observed=True)
        .apply(shortest, include_groups=False)
    )
    return rows.unstack("step_width").round(2)


# --- the section ------------------------------------------------------------------------------


FRONTAL_PLANE = ClaimSpec(
    "§2 intro, §4.2: the frontal plane",
    "The analysis is done in the sagittal plane only; it is assumed that the frontal plane can be "
    "treated the same way (§2); repeating it for the frontal plane would be straightforward (§4.2).",
    thresholds={"max_frontal_only_failures": 0},  # gaits stable sagittally, failing laterally
    check=lambda f, t: f["frontal_only_failures"] <= t["max_frontal_only_failures"],
    why="the frontal plane fails where the sagittal one survives: a sagittal-only analysis "
    "overstates the stable region (the lateral RoT is narrower, r_y 0.05 vs 0.105 m, and the "
    "lateral ZMP crosses the whole step width every step)",
    mechanism=(
        "tests/test_cart_frontal.py::test_3d_is_stable_iff_both_planes_are (the 3-D verdict is "
        "the conjunction of the planes) and this section's table of the shortest stable step time"
        " per step width"
    ),
)
CAPTURE_BASIN = ClaimSpec(
    "Eq. 2.25 laterally: capture-point basin",
    "A push is survivable iff the capture point x + ẋ/ω stays inside the RoT (eq. 2.25, single "
    "support, sagittal).",
    thresholds={"max_disagreements": 0},  # push-test verdicts that differ from the basin
    check=lambda f, t: all(n - agree <= t["max_disagreements"] for agree, n in f["agreement"]),
    why="verdicts differ from the capture-point basin",
)
MID_WALK_PUSH = ClaimSpec(
    "Frontal plane, mid-walk push",
    "(No thesis statement.) Mid-walk the support switches to the other foot, so the basin is the "
    "capture point of a time-varying RoT: y_cp(t0) ≤ ω∫e^{−ω(s−t0)} upper(s) ds.",
    # a push of at most this multiple of the time-varying bound must already fail
    thresholds={"max_first_fail": 1.02},
    check=lambda f, t: f["mid_first_fail"] <= t["max_first_fail"] + 1e-9 and f["mid_monotone"],
    why="a push beyond the time-varying capture-point bound survived",
)
MIRROR_SYMMETRY = ClaimSpec(
    "Frontal plane, mirror symmetry",
    "(No thesis statement.) Left and right are symmetric.",
    thresholds={},  # margins to 1e-12 m, final CoM to 1e-9 relative (frontal_checks)
    check=lambda f, t: f["mirror"],
    why="the two sides differ",
)
CONJUNCTION = ClaimSpec(
    "cart_walking_3d",
    "§1.3: the dynamics in x and y are decoupled and can be treated separately.",
    thresholds={},
    check=lambda f, t: f["conjunction"],
    why="the combined verdict is not the conjunction",
)


def checks(data, build) -> dict:
    """Measure: the check batch (:func:`.frontal_checks.check_batch`) under ``checks``."""
    return dict(checks=check_batch())


def write(data, facts, images, build) -> Section:
    """Judge the frontal claims on the sweep and the check batch; the tables and text."""
    df, checks, maps, time_images = data[NAME], facts["checks"], images["maps"], images["time"]
    claims = []

    std = df[np.isclose(df.preview_R, 1e-6)]
    thm = df[np.isclose(df.preview_R, THESIS_R)]
    only_frontal = df[df.sagittal_stable & ~df.frontal_stable]
    ref = facts["reference"]
    ours = (
        f"Same push test laterally (foot width 0.14 m, r_y 0.05 m, push 0.99 m ω r_y = "
        f"{ref['impulse']:.1f} kg m/s at z_c 0.8 m, both signs every 0.05 s). Standard tuning: "
        f"frontal stable {frac(std.frontal_stable)}, sagittal {frac(std.sagittal_stable)}; "
        f"thesis-matching tuning (R 3e-3): frontal {frac(thm.frontal_stable)}, sagittal "
        f"{frac(thm.sagittal_stable)}. Gaits stable sagittally that fail laterally: "
        f"{len(only_frontal)}"
        + (
            f", at step times ≤ {only_frontal.step_time.max():.2f} s (wider steps need longer "
            "step times, table below)"
            if len(only_frontal)
            else ""
        )
        + "."
    )
    claims.append(
        FRONTAL_PLANE.judge(
            dict(frontal_only_failures=len(only_frontal)), ours, tuple(maps) + tuple(time_images)
        )
    )
    s_agree, s_total, s_inside = checks["stand"]
    l_agree, l_total = checks["last"]
    ours = (
        f"Lateral push test vs zmpjax.in_zmp_limit_basin: standing on both feet (RoT = hull "
        f"of the feet, 2 step widths × 2 CoM heights × impulses 0.95–1.05 × the bound) "
        f"{s_agree}/{s_total} verdicts agree ({s_inside} inside); outward pushes on the last "
        f"stance foot (3 gaits, 0.9–1.1 × the bound at the foot's outer edge) {l_agree}/"
        f"{l_total} agree. (The exact ZOH boundary lies ~ωh/4 ≈ 0.5 % beyond the continuous "
        "one: tests/test_cart_frontal.py.)"
    )
    claims.append(
        CAPTURE_BASIN.judge(dict(agreement=[(s_agree, s_total), (l_agree, l_total)]), ours)
    )
    ours = (
        f"Outward push on the first support foot at 3.0 s (z_c 0.8 m, w 0.2 m, T_S 1 s, "
        f"f_DS 20 %): bound {checks['mid_bound']:.3f} × m ω r_y; the combined controller "
        f"survives up to {checks['mid_reached']:.3f} × the bound and fails from "
        f"{checks['mid_first_fail']:.3f} ×: it does not reach the bound (its ZMP-limit side "
        "follows the error's divergent component, not the viability of the capture point)."
    )
    claims.append(MID_WALK_PUSH.judge(checks, ours))
    ours = (
        f"First support left vs right (thesis-matching tuning, T_S 0.4 s, w 0.14 m, "
        f"{checks['mirror_failed']} failing push(es)): identical verdicts, every run's outcome "
        "mirrored (margins to 1e-12 m, final CoM negated), first failure sign opposite."
    )
    claims.append(MIRROR_SYMMETRY.judge(checks, ours))
    conjunction = bool((df.stable == (df.sagittal_stable & df.frontal_stable)).all())
    ours = (
        f"Both planes with one gait timing: {frac(df.stable)} stable overall; failing plane: "
        + ", ".join(
            f"{name} {int((df.failing_plane == name).sum())}"
            for name in ("sagittal", "frontal", "both")
        )
        + "; stable = sagittal ∧ frontal on every row."
    )
    claims.append(CONJUNCTION.judge(dict(conjunction=conjunction), ours))
    tables = {
        "Frontal plane: stable fraction per tuning and CoM height (sweep frontal_map)": markdown(
            summary_table(df)
        ),
        "Frontal plane: shortest step time [s] from which every longer one is stable, per step "
        "width [m] (NaN: none)": markdown(boundary_table(df)),
    }
    intro = (
        "The lateral cart y under the same model, controller and gait timing as the sagittal "
        "one; the desired ZMP alternates between the feet at ±w/2 (start and stop in the "
        "middle, both feet's hull as the RoT in double support), pushes from the side with the "
        "worst lateral single-support impulse (docs/frontal_plane.md)."
    )
    return Section(TITLE, claims, tables, intro)


PART = Part(
    name="frontal",
    sweeps={NAME: NAME},  # sweeps/{,quick/,tiny/}frontal_map.yaml
    measures=(time_domain, checks),
    figures={
        "time": time_domain_figures,
        "maps": lambda data, facts, figs: stability_maps(data[NAME], figs),
    },
    claims=(FRONTAL_PLANE, CAPTURE_BASIN, MID_WALK_PUSH, MIRROR_SYMMETRY, CONJUNCTION),
    write=write,
)
section = PART.section
