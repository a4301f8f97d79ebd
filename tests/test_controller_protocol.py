"""A new four-link controller is one small implementation plus one registry line.

Joint PD with gravity compensation, τ = G(q) + K_p (q_ref − q) + K_d (q̇_ref − q̇),
registered as ``CONTROLLERS["pd"]`` and run through the one rollout
(:func:`zmpjax.sim.four_link.rollout`) and the push test
(:func:`zmpjax.sim.four_link_push.survives`), checked against physics and an
independent NumPy RK4 integration of the same closed loop.
"""

from dataclasses import dataclass
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import zmpjax  # noqa: F401  (float64)
from zmpjax.models import four_link as fl
from zmpjax.models.poses import reference_pose
from zmpjax.sim import four_link as sim
from zmpjax.sim.four_link_push import survives
from zmpjax.sim.protocol import Controller

# ----------------------------------------------------------------------------- the controller


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PDController:
    kp: jax.Array = 2000.0  # N m / rad
    kd: jax.Array = 200.0  # N m s / rad
    params: fl.FourLinkParams = fl.DEFAULT


def pd_init(ctrl, x0):
    return ()


def pd_step(ctrl, cstate, x, ref):
    (q, v), (q_ref, v_ref, _) = x, ref
    tau = fl.gravity_torque(q, ctrl.params) + ctrl.kp * (q_ref - q) + ctrl.kd * (v_ref - v)
    return tau, cstate, ()


@pytest.fixture(autouse=True)
def registered(monkeypatch):
    # the one registry line (scoped to the test here, not in sim/four_link_controllers.py)
    monkeypatch.setitem(sim.CONTROLLERS, "pd", Controller(pd_init, pd_step))


# ----------------------------------------------------------------------------- checks

DT, N = 1e-3, 300
Q_POSE = np.asarray(reference_pose(0.7, params=fl.DEFAULT))
CTRL = PDController()


@jax.jit
def _run(v0):
    ref = sim.standing("pd", CTRL, jnp.asarray(Q_POSE))
    return sim.rollout(
        sim.CONTROLLERS["pd"],
        CTRL,
        (jnp.asarray(Q_POSE), v0),
        ref,
        N,
        1,
        DT,
        record=True,
        params=fl.DEFAULT,
    )


def test_holds_the_pose_unpushed_and_static_zmp_is_the_com():
    run = _run(jnp.zeros(4))
    np.testing.assert_allclose(run.trace.q, np.broadcast_to(Q_POSE, (N, 4)), atol=1e-10)
    np.testing.assert_allclose(run.q_dot_end, 0.0, atol=1e-9)
    # standing still: ξ = τ1 / (m g) with τ1 the ankle's gravity torque = m g x_CoM
    np.testing.assert_allclose(run.zmp, run.trace.com[:, 0], atol=1e-10)
    assert bool(run.converged)


def test_small_push_is_stable_large_push_is_not():
    args = (N * 6, 1, DT, 0.5)  # 1.8 s
    assert bool(
        jax.jit(lambda p: survives("pd", CTRL, jnp.asarray(Q_POSE), p, *args, fl.DEFAULT))(2.0)
    )
    assert not bool(
        jax.jit(lambda p: survives("pd", CTRL, jnp.asarray(Q_POSE), p, *args, fl.DEFAULT))(80.0)
    )


def _numpy_closed_loop(q, v, n):
    """Independent RK4 of the PD closed loop, torque held over each step (NumPy)."""
    fd = jax.jit(partial(fl.forward_dynamics, params=fl.DEFAULT))
    gravity = jax.jit(partial(fl.gravity_torque, params=fl.DEFAULT))
    ydd = jax.jit(lambda q, v, a: fl.com_acceleration(q, v, a, params=fl.DEFAULT)[1])
    m, g = float(fl.total_mass(params=fl.DEFAULT)), float(fl.DEFAULT.gravity)

    def f(q, v, tau):
        return v, np.asarray(fd(q, v, tau))

    qs, zmps = [], []
    for _ in range(n):
        tau = np.asarray(gravity(q)) + 2000.0 * (Q_POSE - q) - 200.0 * v
        a = np.asarray(fd(q, v, tau))
        qs.append(q.copy())
        zmps.append(tau[0] / (m * (g + float(ydd(q, v, a)))))
        k1 = f(q, v, tau)
        k2 = f(q + 0.5 * DT * k1[0], v + 0.5 * DT * k1[1], tau)
        k3 = f(q + 0.5 * DT * k2[0], v + 0.5 * DT * k2[1], tau)
        k4 = f(q + DT * k3[0], v + DT * k3[1], tau)
        q = q + DT / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + DT / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return np.asarray(qs), np.asarray(zmps), q


def test_rollout_equals_independent_numpy_rk4():
    v0 = np.asarray(fl.impulse_velocity(jnp.asarray(Q_POSE), 5.0, params=fl.DEFAULT))
    run = _run(jnp.asarray(v0))
    n = 100
    qs, zmps, _ = _numpy_closed_loop(Q_POSE.copy(), v0.copy(), n)
    np.testing.assert_allclose(np.asarray(run.trace.q[:n]), qs, rtol=0, atol=1e-10)
    np.testing.assert_allclose(np.asarray(run.zmp[:n]), zmps, rtol=0, atol=1e-10)
    assert np.max(np.abs(qs[-1] - Q_POSE)) > 1e-3  # the push moved the robot
