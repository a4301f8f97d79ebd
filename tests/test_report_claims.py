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
    "Table 2.2": (
        t22.TABLE_2_2,
        dict(box=dict(t22.THESIS_TABLE), at_edge=[]),
        dict(box={**t22.THESIS_TABLE, "t_min": 0.5 + 1e-3}, at_edge=[]),
    ),
    "Fig. 3.5b": (
        c3.FIG_3_5B,
        dict(all_stable=True, rms_ratio=1 + EPS),
        dict(all_stable=True, rms_ratio=1 - EPS),
    ),
    "Fig. 3.7b": (
        c3.FIG_3_7B,
        dict(jaccard_inside=[0.9, 0.95], outside_counts=[(3, 4)]),
        dict(jaccard_inside=[0.9 - EPS, 0.95], outside_counts=[(3, 4)]),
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
