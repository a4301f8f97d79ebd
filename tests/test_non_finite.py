"""A push test whose state becomes non-finite is unstable with its own failure mode (issue 13).

A near-zero mass or gravity is inside the allowed ranges (both only need to be > 0) but
can make the state or the capture point overflow; such a configuration used to be
reported stable with ``final_capture_point: nan``.

A mass of 1e-6 kg overflows by construction: the LQR's K_p = √(q_x/R) = 1000 N/m does not
scale with the mass, so the closed loop's ω² = K_p/m = 1e9 s⁻² and each 5 ms step
multiplies the state by ~3e4 (NaN after ~70 steps) whatever the CPU's rounding. A gravity
of 0.001 or 0.01 m/s² (ω = √(g/z_c) ≈ 0.035–0.11 rad/s) sits on the edge: the state
overflows on some CPUs and settings and stays finite on others. Since the push scales
with √g (issue 29; before, the Earth-sized push hit every gravity) the frontal walk at
0.001 m/s² takes its 0.15 kg m/s push and ends 4.5 cm from its foothold: stable, and
rightly (AVX2, 2026-12-22), while at 0.01 m/s² its state overflows. So the property
checked is the rule, not a verdict: a non-finite run is never stable and has its own
mode; a stable run is finite, with no failing run.
"""

import numpy as np
import pytest

import zmpjax as zj
from zmpjax.sim.push_test import FAILURE_MODES
from zmpjax.sweep.engine import run_one


@pytest.mark.parametrize("scenario", ["cart_walking", "cart_frontal"])
@pytest.mark.parametrize("override", [{"mass": 1e-6}, {"gravity": 0.001}, {"gravity": 0.01}])
@pytest.mark.slow
def test_non_finite_runs_are_never_stable(scenario, override):
    m = run_one(zj.get_scenario(scenario), override, record=False)
    cp = float(m["final_capture_point"])
    if "mass" in override:  # non-finite by construction (module docstring)
        assert np.isnan(cp)
    if m["stable"]:  # stable only if finite, with no failing run
        assert np.isfinite(cp) and np.isfinite(float(m["worst_zmp_margin"]))
        assert m["n_failed"] == 0 and FAILURE_MODES[int(m["failure_mode"])] == "none"
        return
    if not np.isfinite(cp):  # the physics did overflow: its own mode, every push fails
        assert FAILURE_MODES[int(m["failure_mode"])] == "non_finite"
        assert m["n_failed"] == m["n_impulses"]
    else:  # finite but diverged: far outside the foot, a physical failure mode
        assert abs(cp) > 1.0
        assert FAILURE_MODES[int(m["failure_mode"])] in ("zmp_exit", "com_not_recovered")
        assert 0 < m["n_failed"] <= m["n_impulses"]


def test_finite_runs_keep_their_verdict():
    m = run_one(zj.get_scenario("cart_walking"), {}, record=False)
    assert m["stable"] and FAILURE_MODES[int(m["failure_mode"])] == "none"
    assert np.isfinite(m["final_capture_point"])
