"""A push test whose state becomes non-finite is unstable with its own failure mode (issue 13).

A near-zero mass or gravity is inside the allowed ranges (both only need to be > 0) but
makes the LQR gains and the capture point overflow; such a configuration used to be
reported stable with ``final_capture_point: nan``.
"""

import numpy as np
import pytest

import zmpjax as zj
from zmpjax.sim.push_test import FAILURE_MODES
from zmpjax.sweep.engine import run_one


@pytest.mark.parametrize("scenario", ["cart_walking", "cart_frontal"])
@pytest.mark.parametrize("override", [{"mass": 1e-6}, {"gravity": 0.001}])
def test_non_finite_runs_are_never_stable(scenario, override):
    m = run_one(zj.get_scenario(scenario), override, record=False)
    assert np.isnan(m["final_capture_point"])  # the physics did overflow
    assert not m["stable"]
    assert FAILURE_MODES[int(m["failure_mode"])] == "non_finite"
    assert m["n_failed"] == m["n_impulses"]


def test_finite_runs_keep_their_verdict():
    m = run_one(zj.get_scenario("cart_walking"), {}, record=False)
    assert m["stable"] and FAILURE_MODES[int(m["failure_mode"])] == "none"
    assert np.isfinite(m["final_capture_point"])
