"""The claims of thesis chapter 2 read from its sweeps' datasets (Fig. 2.5–2.9).

Each claim is a :class:`ClaimSpec`: the thesis's statement with its thresholds as data.
``measure_*`` turns a dataset into the facts that the spec's check compares with them;
``read_*`` gives, for one dataset, each of its claims as a :data:`Finding` (spec, facts,
our text), which :mod:`.chapter2` judges with the figures that show it. Fig. 2.2–2.4's
claim is in :mod:`.single_support` (judged on the runs its figures draw), Table 2.2's in
:mod:`.table_2_2`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from zmpjax.analysis.report.claims import ClaimSpec, Facts, frac

Finding = tuple[ClaimSpec, Facts, str]  # a claim's spec, its measured facts and their text
EPS = 1e-9  # grid values are compared with thresholds to this tolerance


def _why_fig_2_6b(f: Facts) -> str:
    why = []
    if not f["threshold_ok"]:
        why.append(
            f"at margin 0.2 the stable double-support fractions are {f['stable_ds']}, not exactly "
            "f_DS ≥ 0.3"
        )
    if not f["margin_needed"]:
        why.append(
            "no LQR margin is needed: wherever margin 0.2 is stable, margin 0 is too (the region "
            "basin already measures from the planned ZMP)"
        )
    return "; ".join(why)


FIG_2_5A = ClaimSpec(
    "Fig. 2.5a",
    "Lower CoM heights give higher robustness.",
    thresholds={"support_polygon": 0.25, "max_sim_rel_error": 0.01},
    check=lambda f, t: f["decreasing"] and f["sim_rel_error"] < t["max_sim_rel_error"],
    why="not monotone or simulation disagrees",
)
FIG_2_5B = ClaimSpec(
    "Fig. 2.5b",
    "A larger support polygon increases the robustness.",
    thresholds={},
    check=lambda f, t: f["increasing"],
    why="not monotone",
)
FIG_2_6B = ClaimSpec(
    "Fig. 2.6b",
    "A reduction of the trusted region by 20 % leads to stable walking for f_DS ≥ 30 % (and not "
    "below); the margin is needed because of the reference's ZMP overshoot (~20 % at f_DS 0.3).",
    thresholds={"lqr_margin": 0.2, "f_ds_min": 0.3},
    check=lambda f, t: f["threshold_ok"] and f["margin_needed"],
    why=_why_fig_2_6b,
    mechanism=(
        "tests/test_preview.py::test_planned_zmp_follows_desired (the reference's ZMP overshoot "
        "is small, so no LQR margin is needed) and "
        "tests/test_chapter2_findings.py::test_standard_tuning_survives_those_gaits (Kajita's "
        "standard preview tuning barely overshoots the desired ZMP, so it survives gaits the "
        "thesis's tuning fails; docs/thesis_match.md)"
    ),
)
FIG_2_7 = ClaimSpec(
    "Fig. 2.7",
    "Assuming T_S ≥ 0.5 s and setting speed ≤ 2.5 km/h leads to stable walking for all "
    "configurations (f_DS 50 %); at higher z_c up to 3.25 km/h if d_S ≤ 0.45 m.",
    thresholds={"t_min": 0.5, "v_max": 2.5, "z_high": 0.9, "v_max_high": 3.25, "s_max_high": 0.45},
    # the thesis set both bounds ("assuming", "setting", §2.3.2): the push test must confirm
    # that they suffice; instabilities beyond them are shown, not required
    check=lambda f, t: f["inside_ok"] and f["high_ok"],
    why="configurations inside the thesis's bounds fail the push test",
)


MECHANISM_STANDARD_TUNING = (
    "tests/test_chapter2_findings.py::test_standard_tuning_survives_those_gaits (Kajita's "
    "standard preview tuning barely overshoots the desired ZMP, so it survives gaits the thesis's"
    " tuning fails; docs/thesis_match.md)"
)


def _fig_2_8_critical(z: float, f_crit: float) -> ClaimSpec:
    return ClaimSpec(
        f"Fig. 2.8 (z_c {z} m)",
        f"{f_crit:.0%} double support leads to unstable walking at z_c {z} m.",
        thresholds={"com_height": z, "double_support": f_crit},
        check=lambda f, t: f["critical_unstable"] > 0,
        why="the textbook model survives the worst single-support push at this double support",
        mechanism=MECHANISM_STANDARD_TUNING,
    )


FIG_2_8_CRITICAL = (_fig_2_8_critical(0.5, 0.3), _fig_2_8_critical(0.9, 0.2))
FIG_2_8_BAND = ClaimSpec(
    "Fig. 2.8 (40–80 %)",
    "Stable for all CoM heights for double support 40–80 % (step time ≥ 0.5 s, Table 2.2).",
    thresholds={"f_lo": 0.4, "f_hi": 0.8, "t_min": 0.5},
    check=lambda f, t: f["band_unstable"] == 0,
    why="failures inside 40–80 %",
)
FIG_2_9 = ClaimSpec(
    "Fig. 2.9",
    "With the acceleration and stopping steps the configuration (z_c 0.5 m, f_DS 50 %, d_S 0.3 m, "
    "T_S 1 s) is stable; without them it is unstable at start and end.",
    thresholds={"step_time": 1.0},
    check=lambda f, t: f["with_ok"] and f["without_all_unstable"],
    why="see the time-domain plots",
)


def read_fig_2_5(df: pd.DataFrame) -> list[Finding]:
    """Fig. 2.5a/b from the ``fig_2_5`` dataset (p_max over z_c and support polygon)."""
    by_z = df[np.isclose(df.support_polygon, FIG_2_5A.thresholds["support_polygon"])]
    by_z = by_z.sort_values("com_height")
    if by_z.empty:
        by_z = df.groupby("com_height", as_index=False).max_impulse.mean()
    by_sp = df.groupby("support_polygon").max_impulse.mean()
    a = dict(
        decreasing=bool(np.all(np.diff(by_z.max_impulse.to_numpy()) < 0)),
        sim_rel_error=float(df.sim_rel_error.max()),
    )
    b = dict(increasing=bool(np.all(np.diff(by_sp.to_numpy()) > 0)))
    return [
        (
            FIG_2_5A,
            a,
            f"p_max falls monotonically with z_c: {by_z.max_impulse.iloc[0]:.1f} kg m/s at "
            f"{by_z.com_height.iloc[0]:.2f} m to {by_z.max_impulse.iloc[-1]:.1f} kg m/s at "
            f"{by_z.com_height.iloc[-1]:.2f} m; simulation within {a['sim_rel_error']:.2%} of the "
            "closed form.",
        ),
        (
            FIG_2_5B,
            b,
            f"p_max rises monotonically with the support polygon ({by_sp.iloc[0]:.1f} → "
            f"{by_sp.iloc[-1]:.1f} kg m/s).",
        ),
    ]


def measure_fig_2_6b(df: pd.DataFrame, t=FIG_2_6B.thresholds) -> Facts:
    """Stable f_DS at the thesis's margin, and whether any margin at all is needed."""
    at = df[np.isclose(df.lqr_margin, t["lqr_margin"])]
    low = at.double_support < t["f_ds_min"] - EPS
    at0 = df[np.isclose(df.lqr_margin, 0.0)].set_index("double_support").stable
    need = df[df.stable].groupby("double_support").lqr_margin.min()
    return dict(
        stable_ds=sorted(np.round(at[at.stable].double_support, 3).tolist()),
        threshold_ok=bool(at[~low].stable.all()) and bool((~at[low].stable).all()),
        margin_needed=bool(
            ((~at0) & at.set_index("double_support").stable.reindex(at0.index)).any()
        ),
        need=dict(zip(np.round(need.index, 3).tolist(), np.round(need.to_numpy(), 2).tolist())),
        overshoot=float(df.planned_zmp_error.max()),
    )


def read_fig_2_6b(df: pd.DataFrame) -> list[Finding]:
    """Fig. 2.6b from the ``fig_2_6b`` dataset (double support × LQR margin)."""
    f = measure_fig_2_6b(df)
    ours = (
        f"At lqr_margin 0.2 stable for f_DS in {f['stable_ds']}; smallest stable margin per f_DS: "
        f"{f['need']}; max planned-ZMP overshoot {f['overshoot']:.1%} of the RoT half-width."
    )
    return [(FIG_2_6B, f, ours)]


def measure_fig_2_7(df: pd.DataFrame, t=FIG_2_7.thresholds) -> tuple[Facts, str]:
    """Stability inside the thesis's (step time, speed) box, at 0.9 m, and outside it."""
    speed = df.step_size / df.step_time * 3.6
    box = (df.step_time >= t["t_min"] - EPS) & (speed <= t["v_max"] + EPS)
    high = df[
        (df.com_height >= t["z_high"] - EPS)
        & (speed <= t["v_max_high"] + EPS)
        & (df.step_size <= t["s_max_high"] + EPS)
        & (df.step_time >= t["t_min"] - EPS)
    ]
    outside_unstable = int((~df[~box].stable).sum())
    facts = dict(
        inside_ok=bool(df[box].stable.all()),
        high_ok=bool(high.stable.all()),
        outside_unstable=outside_unstable,
    )
    ours = (
        f"Stable inside the 2.5 km/h box: {frac(df[box].stable)}; at 0.9 m within 3.25 km/h, "
        f"d_S ≤ 0.45 m: {frac(high.stable)}; unstable outside the box: "
        f"{outside_unstable}/{int((~box).sum())}."
    )
    return facts, ours


def read_fig_2_7(df: pd.DataFrame) -> list[Finding]:
    """Fig. 2.7 from the ``fig_2_7`` dataset (step time × step size per CoM height)."""
    return [(FIG_2_7, *measure_fig_2_7(df))]


def measure_fig_2_8_band(df: pd.DataFrame, t=FIG_2_8_BAND.thresholds) -> tuple[Facts, str]:
    """Failures with f_DS in [f_lo, f_hi] inside the thesis's domain (step time ≥ t_min)."""
    band = (df.double_support >= t["f_lo"] - EPS) & (df.double_support <= t["f_hi"] + EPS)
    mid = df[band & (df.step_time >= t["t_min"] - EPS)]
    short = df[band & (df.step_time < t["t_min"] - EPS)]
    extra = (
        f"; at step times below 0.5 s (outside Table 2.2): unstable {frac(~short.stable)}"
        if len(short)
        else ""
    )
    ours = f"Stable with f_DS in [0.4, 0.8] and T_S ≥ 0.5 s: {frac(mid.stable)}{extra}."
    return dict(band_unstable=int((~mid.stable).sum())), ours


def read_fig_2_8(df: pd.DataFrame) -> list[Finding]:
    """Fig. 2.8 from the ``fig_2_8`` dataset (double support × step time per CoM height)."""
    out = []
    for spec in FIG_2_8_CRITICAL:
        sub = df[np.isclose(df.com_height, spec.thresholds["com_height"])]
        crit = sub[np.isclose(sub.double_support, spec.thresholds["double_support"])]
        ours = (
            f"Unstable at f_DS {spec.thresholds['double_support']:.0%}: {frac(~crit.stable)} "
            f"configurations; unstable over all f_DS: {frac(~sub.stable)}."
        )
        out.append((spec, dict(critical_unstable=int((~crit.stable).sum())), ours))
    out.append((FIG_2_8_BAND, *measure_fig_2_8_band(df)))
    return out


def read_fig_2_9(df: pd.DataFrame) -> list[Finding]:
    """Fig. 2.9 from the ``fig_2_9`` dataset (with and without acceleration/stopping steps)."""
    at = np.isclose(df.step_time, FIG_2_9.thresholds["step_time"])
    fig = df[at] if at.any() else df
    with_steps = fig[fig.accel_step_time > 0]
    without = fig[fig.accel_step_time == 0]
    others = df[(df.accel_step_time == 0) & ~at]
    trend = (
        "; without them at other step times: unstable at T_S "
        f"{sorted(np.round(others[~others.stable].step_time, 2).tolist())}, stable at "
        f"{sorted(np.round(others[others.stable].step_time, 2).tolist())}"
        if len(others)
        else ""
    )
    facts = dict(
        with_ok=bool(with_steps.stable.all()), without_all_unstable=bool((~without.stable).all())
    )
    ours = (
        f"T_S 1 s with: stable {frac(with_steps.stable)}; without: unstable "
        f"{frac(~without.stable)}, first failure at t = {without.first_failure_time.min():.2f} "
        f"s{trend}."
    )
    return [(FIG_2_9, facts, ours)]


READ = {  # dataset -> the reader of its claims
    "fig_2_5": read_fig_2_5,
    "fig_2_6b": read_fig_2_6b,
    "fig_2_7": read_fig_2_7,
    "fig_2_8": read_fig_2_8,
    "fig_2_9": read_fig_2_9,
}
