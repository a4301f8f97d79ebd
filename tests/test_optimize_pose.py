"""Pose optimisation (issue 7): constraints, surrogate vs brute-force simulation, gradient vs
finite differences, Adam decreases the surrogate, config errors, the optimize-pose CLI."""

import json
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.config import ConfigError
from zmpjax.control import mfc
from zmpjax.control.mfc import mfc_torque
from zmpjax.models import four_link as fl
from zmpjax.optimize import constraints as cons
from zmpjax.optimize import pose_opt as po
from zmpjax.optimize import surrogate as sur
from zmpjax.optimize.config import load_pose_config


@pytest.mark.slow
def test_parametrised_poses_meet_the_com_constraint_and_references_are_admissible():
    us = cons.random_admissible(jax.random.PRNGKey(3), 10, 0.65, params=fl.DEFAULT)
    qs = jax.vmap(lambda u: cons.pose(u, 0.65, params=fl.DEFAULT))(jnp.asarray(us))
    coms = np.asarray(jax.vmap(partial(fl.com, params=fl.DEFAULT))(qs))
    np.testing.assert_allclose(coms, np.tile([0.07, 0.65], (10, 1)), atol=1e-9)
    lo, hi = cons.JOINT_LIMITS
    assert np.all((np.asarray(qs) >= lo) & (np.asarray(qs) <= hi))
    refs = cons.reference_poses(np.array([0.6, 0.7, 0.8]), params=fl.DEFAULT)
    for h, q in zip((0.6, 0.7, 0.8), refs, strict=True):  # energy-optimised poses are admissible
        assert bool(cons.admissible(q, cons.upper_body(q), h, params=fl.DEFAULT))
        assert float(cons.limit_penalty(q, cons.upper_body(q), h, params=fl.DEFAULT)) == 0.0
    # outside the limits: penalty > 0 and not admissible
    q_bad = jnp.asarray(cons.reference_poses(np.array([0.7]), params=fl.DEFAULT)[0]).at[3].set(1.5)
    assert float(cons.limit_penalty(q_bad, cons.upper_body(q_bad), 0.7, params=fl.DEFAULT)) > 0
    assert not bool(cons.admissible(q_bad, cons.upper_body(q_bad), 0.7, params=fl.DEFAULT))


@pytest.mark.slow
def test_closed_form_mfc_response_matches_brute_force_simulation():
    """The continuous-MFC closed form (surrogate 'linear' is its derivative) vs RK4 at 0.1 ms."""
    q = jnp.asarray(cons.reference_poses(np.array([0.7]), params=fl.DEFAULT)[0])
    p, dt, n = 4.0, 1e-4, 3000
    ts = jnp.arange(n) * dt
    xi_closed = np.asarray(sur.mfc_response(q, p, ts, kp=mfc.KP, kd=mfc.KD, params=fl.DEFAULT))
    zero = jnp.zeros(4)

    def step(state, _):
        x, v = state
        tau = mfc_torque(x, v, q, zero, zero, kp=mfc.KP, kd=mfc.KD, params=fl.DEFAULT)
        xi = fl.zmp(x, v, tau, params=fl.DEFAULT)
        return fl.rk4_step(x, v, tau, dt, params=fl.DEFAULT), xi

    v0 = fl.impulse_velocity(q, p, params=fl.DEFAULT)
    _, xi_sim = jax.jit(lambda: jax.lax.scan(step, (q, v0), None, n))()
    excursion = np.max(np.abs(np.asarray(xi_sim) - 0.07))
    assert excursion > 0.05  # a real push
    np.testing.assert_allclose(xi_closed, np.asarray(xi_sim), atol=2e-3 * excursion)
    # the linearised response extrapolates the excursion (quadratic terms small at 4 kg m/s)
    g = np.asarray(sur.linear_response(q, ts, kp=mfc.KP, kd=mfc.KD, params=fl.DEFAULT))
    np.testing.assert_allclose(p * g, np.asarray(xi_sim) - 0.07, atol=0.03 * excursion)


@pytest.mark.parametrize("name", ["linear", "capture"])
@pytest.mark.slow
def test_gradient_matches_finite_differences(name):
    u = jnp.asarray(
        cons.upper_body(cons.reference_poses(np.array([0.7]), params=fl.DEFAULT)[0])
    ) + jnp.array([0.05, 0.3])
    limits = tuple(jnp.asarray(x) for x in cons.JOINT_LIMITS)

    def f(u):
        return po.objective(u, 0.7, name, 1e3, limits, None, 5.0)[0]

    grad = np.asarray(jax.jit(jax.grad(f))(u))
    fj = jax.jit(f)
    h = 1e-5
    fd = np.array([(fj(u + h * e) - fj(u - h * e)) / (2 * h) for e in np.eye(2)])
    assert np.all(np.abs(grad) > 1e-3)
    np.testing.assert_allclose(grad, fd, rtol=1e-4)


@pytest.mark.slow
def test_adam_decreases_the_surrogate_on_a_fixed_seed():
    h = 0.7
    u0 = np.concatenate(
        [
            np.asarray(cons.upper_body(cons.reference_poses(np.array([h]), params=fl.DEFAULT)[0]))[
                None
            ],
            cons.random_admissible(jax.random.PRNGKey(0), 3, h, params=fl.DEFAULT),
        ]
    )
    res = po.optimise(u0, np.full(4, h), "linear", n_iter=120, learning_rate=0.01)
    loss = np.asarray(res.loss)  # (121, 4)
    mean = loss.mean(axis=1)
    blocks = mean[1:].reshape(6, 20).mean(axis=1)  # average over starts and 20-iteration blocks
    assert np.all(np.diff(blocks) <= 1e-9), blocks
    assert np.all(loss[-1] < loss[0])
    assert np.all(np.asarray(res.capacity)[-1] > np.asarray(res.capacity)[0])
    adm = jax.vmap(lambda q, u: cons.admissible(q, u, h, params=fl.DEFAULT))(res.q, res.u)
    assert np.all(np.asarray(adm))


def test_config_errors_are_one_line_and_name_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("n_iterr: 3\n")
    with pytest.raises(
        ConfigError, match=r"bad.yaml: n_iterr: unknown key \(did you mean 'n_iter'"
    ):
        load_pose_config(bad)
    bad.write_text("com_heights: [0.7, 0.95]\n")
    with pytest.raises(ConfigError, match=r"0.95 outside \[0.55, 0.85\]"):
        load_pose_config(bad)
    bad.write_text("controllers: [mpc]\n")
    with pytest.raises(ConfigError, match=r"controllers.0: input should be 'mfc' or 'atr'"):
        load_pose_config(bad)
    bad.write_text("verify: {resolution: -1}\n")
    with pytest.raises(
        ConfigError, match=r"verify.resolution: input should be greater than 0"
    ) as e:
        load_pose_config(bad)
    assert "\n" not in str(e.value)


@pytest.mark.slow
def test_optimize_pose_cli_writes_summary_and_figures(tmp_path, capsys):
    from zmpjax.cli import main

    cfg = tmp_path / "opt.yaml"
    cfg.write_text(
        "controllers: [mfc]\ncom_heights: [0.7]\nn_starts: 2\nn_iter: 40\n"
        "verify: {resolution: 0.05}\ncorrelation: null\n"
    )
    assert main(["optimize-pose", str(cfg), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    (rec,) = summary["records"]
    assert rec["controller"] == "mfc" and rec["com_height"] == 0.7
    for k in ("q_before", "q_after", "max_impulse_before", "max_impulse_after"):
        assert k in rec
    # the energy-optimised pose's exact value (thesis setting, see test_four_link_max_impulse)
    assert 6.0 < rec["max_impulse_before"] < 7.0
    assert rec["max_impulse_after"] > rec["max_impulse_before"]
    assert rec["com_error_m"] < 1e-3 and rec["within_joint_limits"]
    for name in ("poses_before_after.png", "loss_trace.png"):
        assert (tmp_path / "o" / name).stat().st_size > 1000
    assert len(json.loads((tmp_path / "o" / "poses.json").read_text())["mfc"]["q"]) == 2
    assert "mfc y_c 0.70 m" in capsys.readouterr().out
    assert main(["optimize-pose", str(tmp_path / "missing.yaml")]) == 2
