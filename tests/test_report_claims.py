"""Report claims are data: each verdict follows from the thresholds stored with its claim.

For every claim spec with a threshold, synthetic facts just on either side of it
give the two verdicts; for the chapter-2 claims whose thresholds select rows of
a dataset, a synthetic dataset with one failing configuration on either side of
the thesis's bound does the same.
"""

import numpy as np
import pandas as pd
import pytest

from zmpjax.analysis.report import chapter2 as c2
from zmpjax.analysis.report import chapter3 as c3
from zmpjax.analysis.report import frontal, pose, predictive
from zmpjax.analysis.report import table_2_2 as t22
from zmpjax.analysis.report.claims import ClaimSpec

EPS = 1e-6

# the other facts of the Fig. 3.5b and 3.7b claims (their texts only)
TRACKING = dict(all_stable=True, rms_ratio_mapped=46.0, rms_mapped_mfc=3e-6, mapping_rms=3e-4)
BASIN = dict(jaccard_inside_heel=[0.92, 0.99], lost_inside=[("mfc", 2, 2, 2.8), ("mpc", 0, 0, 0)])

# (spec, facts with the measured value just inside its threshold, the same just outside)
CASES = {
    "Fig. 2.5a": (
        c2.FIG_2_5A,
        dict(decreasing=True, sim_rel_error=0.01 - EPS),
        dict(decreasing=True, sim_rel_error=0.01 + EPS),
    ),
    "Fig. 2.8 critical": (
        c2.FIG_2_8_CRITICAL[0],
        dict(critical_unstable=1),
        dict(critical_unstable=0),
    ),
    "Fig. 2.8 band": (c2.FIG_2_8_BAND, dict(band_unstable=0), dict(band_unstable=1)),
    "Table 2.2 set bounds": (
        t22.TABLE_2_2,
        dict(inside=40, failing_inside=0),
        dict(inside=40, failing_inside=1),
    ),
    "Table 2.2 d_S from the push test": (
        t22.PUSH_BOUND_SPECS["s_max"],
        dict(box=dict(t22.THESIS_TABLE), shown="0.45 m", at_edge=False, limit=3),
        dict(box={**t22.THESIS_TABLE, "s_max": 0.5}, shown="0.5 m", at_edge=True, limit=None),
    ),
    "Table 2.2 f_DS from the push test": (
        t22.PUSH_BOUND_SPECS["f_lo"],
        dict(box=dict(t22.THESIS_TABLE), shown="40 %", at_edge=False, limit=3),
        dict(box={**t22.THESIS_TABLE, "f_lo": 0.3}, shown="30 %", at_edge=False, limit=7),
    ),
    "Fig. 3.5b lower": (
        c3.FIG_3_5B,
        dict(TRACKING, rms_ratio=2 + EPS),
        dict(TRACKING, rms_ratio=2 - EPS),
    ),
    "Fig. 3.5b upper": (
        c3.FIG_3_5B,
        dict(TRACKING, rms_ratio=4.5 - EPS),
        dict(TRACKING, rms_ratio=4.5 + EPS),
    ),
    "Fig. 3.7b": (
        c3.FIG_3_7B,
        dict(BASIN, jaccard_inside=[0.9, 0.95], outside_counts=[(3, 4)]),
        dict(BASIN, jaccard_inside=[0.9 - EPS, 0.95], outside_counts=[(3, 4)]),
    ),
    "Fig. 3.8a ratios, MPC/MFC above": (
        c3.FIG_3_8A_RATIOS,
        dict(max_ratio=dict(mpc_mfc=4.9 * 1.1 - EPS, mpc_atr=1.2, atr_mfc=4.5)),
        dict(max_ratio=dict(mpc_mfc=4.9 * 1.1 + EPS, mpc_atr=1.2, atr_mfc=4.5)),
    ),
    "Fig. 3.8a ratios, ATR/MFC below": (
        c3.FIG_3_8A_RATIOS,
        dict(max_ratio=dict(mpc_mfc=4.9, mpc_atr=1.2, atr_mfc=4.5 * 0.9 + EPS)),
        dict(max_ratio=dict(mpc_mfc=4.9, mpc_atr=1.2, atr_mfc=4.5 * 0.9 - EPS)),
    ),
    "Fig. 3.8a cart": (
        c3.FIG_3_8A_CART,
        dict(mpc_over_cart=[1 + EPS, 1.2]),
        dict(mpc_over_cart=[1 - EPS, 1.2]),
    ),
    "Fig. 3.8b": (
        c3.FIG_3_8B,
        dict(max_impulse_fwd=[(20.0, 35.0, 40.0)]),
        dict(max_impulse_fwd=[(20.0, 35.0 - EPS, 40.0)]),
    ),
    "Table 3.2": (c3.TABLE_3_2, dict(speedup=100.0), dict(speedup=100.0 - EPS)),
    "pose outlook": (pose.OUTLOOK, dict(improvement=0.15), dict(improvement=0.15 - EPS)),
    "pose constraints": (
        pose.CONSTRAINTS,
        dict(poses=[(1e-3, True)]),
        dict(poses=[(1e-3 + EPS, True)]),
    ),
    "pose surrogate": (
        pose.SURROGATE,
        dict(configured_rho=[0.9], best={}),
        dict(configured_rho=[0.9 - EPS], best={}),
    ),
    "predictive following": (
        predictive.FOLLOWING,
        dict(zmp_error=0.1 * predictive.R_HALF - EPS, com_end=1e-3 - EPS),
        dict(zmp_error=0.1 * predictive.R_HALF + EPS, com_end=1e-3 - EPS),
    ),
    "predictive Fig. 4": (
        predictive.LIMITATION,
        dict(lim_excess=1e-6, converged=True, free_excess=0.01),
        dict(lim_excess=2e-6, converged=True, free_excess=0.01),
    ),
    "predictive eq. 10": (
        predictive.RECEDING,
        dict(max_radius=1 - EPS),
        dict(max_radius=1 + EPS),
    ),
    "frontal mid-walk": (
        frontal.MID_WALK_PUSH,
        dict(mid_first_fail=1.02, mid_monotone=True),
        dict(mid_first_fail=1.02 + EPS, mid_monotone=True),
    ),
    "frontal plane": (
        frontal.FRONTAL_PLANE,
        dict(frontal_only_failures=0),
        dict(frontal_only_failures=1),
    ),
}


@pytest.mark.parametrize("name", CASES)
def test_verdict_follows_stored_threshold(name):
    spec, inside, outside = CASES[name]
    assert isinstance(spec, ClaimSpec) and spec.thresholds
    agree, differ = spec.judge(inside, "ours"), spec.judge(outside, "ours")
    assert agree.agrees and agree.verdict == "agrees"
    assert not differ.agrees and differ.verdict.startswith("differs: ") and differ.why
    assert dict(agree.thresholds) == dict(spec.thresholds)  # the claim carries its thresholds


def test_thresholds_are_read_only():
    with pytest.raises(TypeError):
        c2.FIG_2_7.thresholds["t_min"] = 0.4


def _walks(rows) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=["com_height", "step_size", "step_time", "stable"])


def test_fig_2_7_box_edge_from_thresholds():
    """An unstable gait just inside the thesis's box fails the claim, just outside it does not."""
    t_min, v_max = c2.FIG_2_7.thresholds["t_min"], c2.FIG_2_7.thresholds["v_max"]
    s_edge = v_max / 3.6 * t_min  # step size at the speed bound [m]
    base = [(0.5, 0.2, 1.0, True), (0.9, 0.3, 1.0, True), (0.5, 0.5, 0.3, False)]
    inside = _walks([*base, (0.5, s_edge - 1e-3, t_min, False)])
    outside = _walks([*base, (0.5, s_edge, t_min - 1e-3, False)])
    assert not c2.FIG_2_7.agrees(c2.measure_fig_2_7(inside)[0])
    assert c2.FIG_2_7.agrees(c2.measure_fig_2_7(outside)[0])


def test_fig_2_8_band_from_thresholds():
    """A failure at the band's lower edge f_lo counts; one just below it does not."""
    f_lo = c2.FIG_2_8_BAND.thresholds["f_lo"]

    def df(f_fail):
        return pd.DataFrame(
            dict(
                double_support=[0.5, 0.6, f_fail],
                step_time=[1.0, 1.0, 1.0],
                stable=[True, True, False],
            )
        )

    assert not c2.FIG_2_8_BAND.agrees(c2.measure_fig_2_8_band(df(f_lo))[0])
    assert c2.FIG_2_8_BAND.agrees(c2.measure_fig_2_8_band(df(f_lo - 0.01))[0])


def test_fig_2_6b_from_thresholds():
    """Stable exactly from f_ds_min at the thesis's margin, and margin 0 not enough: agrees."""
    t = c2.FIG_2_6B.thresholds
    fds = np.round(np.arange(0.1, 0.6, 0.1), 3)
    rows = []
    for f in fds:
        rows.append(dict(double_support=f, lqr_margin=t["lqr_margin"], stable=f >= t["f_ds_min"]))
        rows.append(dict(double_support=f, lqr_margin=0.0, stable=False))
    df = pd.DataFrame(rows).assign(planned_zmp_error=0.2)
    assert c2.FIG_2_6B.agrees(c2.measure_fig_2_6b(df))
    shifted = c2.measure_fig_2_6b(df, {**t, "f_ds_min": t["f_ds_min"] + 0.1})
    assert not c2.FIG_2_6B.agrees(shifted)
    assert "not exactly f_DS" in c2.FIG_2_6B.judge(shifted, "").why


def test_table_2_2_every_bound_has_an_origin_and_the_box_edges_count():
    """Each Table 2.2 bound is either set by the thesis or derived from its push test
    (§2.3.2), and a gait on a bound is inside the thesis's box, one grid step beyond is not."""
    assert set(t22.ORIGIN) == set(t22.THESIS_TABLE)
    assert set(t22.SET_BOUNDS) | set(t22.PUSH_BOUNDS) == set(t22.THESIS_TABLE)
    assert set(t22.PUSH_BOUNDS) == {"s_max", "f_lo"}
    # a gait on every bound at once: z 0.9, d_S 0.45, T_S 0.648 (= 0.45 m at 2.5 km/h), f 0.8
    t_at_vmax = 0.45 / (2.5 / 3.6)
    on = dict(com_height=0.9, step_size=0.45, step_time=t_at_vmax, double_support=0.8)
    beyond = [
        {**on, "com_height": 0.95},
        {**on, "com_height": 0.45},
        {**on, "step_size": 0.46, "step_time": 1.0},
        {**on, "step_time": t_at_vmax - 1e-3},
        {**on, "step_size": 0.2, "step_time": 0.45},
        {**on, "double_support": 0.85},
        {**on, "double_support": 0.35},
    ]
    df = pd.DataFrame([on, *beyond])
    assert t22.inside_thesis_box(df).tolist() == [True] + [False] * len(beyond)
