"""Qualitative findings of thesis §2.3 on small grids (issue 4).

Single support (Fig. 2.5): lower CoM and a larger support polygon give a
larger admissible impulse. Walking (Fig. 2.8, 2.9): removing the
acceleration/stopping steps makes the Fig. 2.9 configuration unstable; very
short double support fails at low CoM height — with the thesis-matching
preview weight (configs/thesis_match.yaml: preview_R 3e-3) at exactly the
thesis's thresholds (30 % at z_c 0.5 m, 20 % at 0.9 m), while Kajita's
standard tuning survives them (docs/thesis_match.md).
"""

from pathlib import Path

import jax
import numpy as np
import pytest

from zmpjax.config import load_config
from zmpjax.scenarios import get_scenario

REPO = Path(__file__).resolve().parents[1]


def run(name, overrides, n):
    scenario = get_scenario(name)
    cols = scenario.columns(overrides, n=n)
    params = scenario.make_params(cols, scenario.static_sizes(cols))
    return jax.device_get(jax.jit(jax.vmap(scenario.run))(params))


def test_single_support_bound_grows_as_com_lowers_and_foot_grows():
    z = np.array([0.5, 0.6, 0.7, 0.8, 0.9, 0.8, 0.8, 0.8])
    sp = np.array([0.25, 0.25, 0.25, 0.25, 0.25, 0.15, 0.2, 0.3])
    out = run("cart_single_support", dict(com_height=z, support_polygon=sp, sim_time=2.0), 8)
    sim = np.minimum(out["sim_max_impulse_pos"], out["sim_max_impulse_neg"])
    assert np.all(np.diff(sim[:5]) < 0)  # higher CoM, smaller admissible push
    assert np.all(np.diff(sim[[5, 6, 3, 7]]) > 0)  # larger foot, larger admissible push


def test_removing_acceleration_and_stopping_steps_destabilises_fig_2_9():
    fig = dict(com_height=0.5, double_support=0.5, step_size=0.3, step_time=1.0)
    steps = np.array([2.5, 0.0])
    out = run("cart_walking", {**fig, "accel_step_time": steps, "stop_step_time": steps}, 2)
    assert list(out["stable"]) == [True, False]


@pytest.fixture(scope="module")
def short_double_support():
    """z_c 0.5 m at f_DS 0.3 / 0.4 and 0.9 m at 0.2 / 0.3 (d_S 0.3 m, T_S 0.5 s), both tunings."""
    match = load_config(REPO / "configs" / "thesis_match.yaml")
    z = np.array([0.5, 0.5, 0.9, 0.9] * 2)
    f = np.array([0.3, 0.4, 0.2, 0.3] * 2)
    R = np.array([match["preview_R"]] * 4 + [1e-6] * 4)
    return run(
        "cart_walking",
        dict(com_height=z, double_support=f, preview_R=R, step_size=0.3, step_time=0.5),
        8,
    )


def test_thesis_matching_tuning_fails_at_the_thesis_thresholds(short_double_support):
    stable = list(short_double_support["stable"][:4])
    assert stable == [False, True, False, True]


def test_standard_tuning_survives_those_gaits(short_double_support):
    assert short_double_support["stable"][4:].all()
    # the reason: the standard tuning's reference barely overshoots the desired ZMP
    assert short_double_support["planned_zmp_error"][4:].max() < 0.1
    assert short_double_support["planned_zmp_error"][:4].min() > 0.3
