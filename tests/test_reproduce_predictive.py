"""Report section of the second paper's predictive generator (tiny mode: seconds, not minutes)."""

import numpy as np
import pytest

from zmpjax.analysis.report.predictive import TITLE, section


@pytest.mark.slow
def test_predictive_section(tmp_path):
    s = section(tmp_path, quick=True, quiet=True, tiny=True)
    assert s.title == TITLE
    figures = [c.figure for c in s.claims]
    assert {"Seed 2, Fig. 2", "Seed 2, Fig. 3", "Seed 2, Fig. 4"} <= set(figures)
    by = {c.figure: c for c in s.claims}
    # computed verdicts: the QP keeps its bounds, eq. 10 diverges for short horizons
    assert by["Seed 2, Fig. 4"].agrees and by["Seed 2, eq. 12 over the sweep"].agrees
    assert not by["Seed 2, eq. 10 receding horizon"].agrees
    for label in ("Seed 2, Fig. 2", "Seed 2, Fig. 3", "Seed 2, Fig. 4", "Seed 2, robustness"):
        pngs = [p for p in by[label].images if p.suffix == ".png"]
        assert pngs and all(p.is_file() and p.stat().st_size > 10_000 for p in pngs), label
    assert len(s.tables) == 2 and all("|---" in t for t in s.tables.values())
    assert (tmp_path / "data" / "predictive_generators").is_dir()


@pytest.fixture(scope="module")
def records():
    """The part's Fig. 2 and Fig. 4 measures: cart_walking's record mode through the engine."""
    from zmpjax.analysis.report.predictive_records import following, limitation

    return following(None, None)["following"]["Fig. 2"], limitation(None, None)["limitation"]


def _pattern(T, **gait):
    """The thesis gait's desired ZMP (Table 2.1: RoT half-width 0.105 m) on a grid of ``T``."""
    from zmpjax.gait import walking_pattern
    from zmpjax.gait.timing import GaitTiming

    return walking_pattern(T, **dict(GaitTiming().pattern_kwargs(4), rot_half_width=0.105, **gait))


@pytest.mark.slow
def test_records_are_the_generators_at_the_tuning_the_figures_state(records):
    """The recorded references equal the generators called directly at the tuning in the
    figures' titles: Fig. 2 (d_S 0.3 m, T_S 1 s, f_DS 0.5) at T 5 ms, horizon 1.6 s, R/Q 1e-6
    for eq. 10 and Kajita's preview control; Fig. 4 (d_S 0.4 m, f_DS 0.2) at T 50 ms, R/Q
    1e-3, bounds 2 cm inside the RoT for the eq.-12 QP (z_c 0.8 m, g 9.81 m/s^2)."""
    from zmpjax.control import predictive as pr
    from zmpjax.control.preview import preview_gains, preview_reference

    fig2, fig4 = records
    pat = _pattern(0.005, step_size=0.3, step_time=1.0, double_support=0.5)
    assert fig2["t"].size == np.asarray(pat.t).size  # the whole 12 s pattern, 5 ms apart
    np.testing.assert_allclose(fig2["ref"], pat.zmp, atol=1e-12)
    pred, _ = pr.predictive_reference(
        pr.predictive_problem(0.8, 0.005, 1.0, 1e-6, 320, None, 9.81), pat.zmp
    )
    kaj, _ = preview_reference(
        preview_gains(0.8, 0.005, 1.0, 0.0, 1e-6, 320, 9.81), pat.zmp, 0.8, 0.005, 9.81
    )
    np.testing.assert_allclose(fig2["com"], np.asarray(pred)[:, 0], atol=1e-9)
    np.testing.assert_allclose(fig2["kaj"], np.asarray(kaj)[:, 0], atol=1e-9)

    pat = _pattern(0.05, step_size=0.4, step_time=1.0, double_support=0.2)
    prob = pr.predictive_problem(0.8, 0.05, 1.0, 1e-3, 32, None, 9.81)
    lim, _, converged, _ = pr.constrained_reference(prob, pat.zmp, pat.lower, pat.upper, 0.02)
    free, _ = pr.predictive_reference(prob, pat.zmp)
    C = np.array([1.0, 0.0, -0.8 / 9.81])
    np.testing.assert_allclose(fig4["lo"], np.asarray(pat.lower) + 0.02, atol=1e-12)
    np.testing.assert_allclose(fig4["z_lim"], np.asarray(lim) @ C, atol=1e-9)
    np.testing.assert_allclose(fig4["z_free"], np.asarray(free) @ C, atol=1e-9)
    assert fig4["stats"]["converged"] == bool(np.all(converged))
    assert fig4["stats"]["n_qp"] == np.asarray(converged).size


@pytest.mark.slow
def test_recorded_planned_zmp_is_the_cart_table_zmp_of_the_recorded_com(records):
    """Cart-table physics on the record's series: the planned ZMP is x − z_c/g ẍ of the CoM
    recorded beside it (ẍ by central differences of the jerk-input CoM, whose error is
    z_c/g · T/6 · |Δ jerk|: 0.1 mm at 5 ms, 3.5 mm at 50 ms here). Pairing one generator's
    CoM with another's ZMP misses by 3.4 mm (Fig. 2, Kajita's CoM) and 59 mm (Fig. 4)."""
    fig2, fig4 = records
    for com, zmp, T, tol in (
        (fig2["com"], fig2["zmp"], 0.005, 5e-4),
        (fig4["com_lim"], fig4["z_lim"], 0.05, 1e-2),
    ):
        acc = (com[2:] - 2 * com[1:-1] + com[:-2]) / T**2
        assert np.max(np.abs(com[1:-1] - 0.8 / 9.81 * acc - zmp[1:-1])) < tol, T
