"""The cart controllers of the protocol (init/step) in the one cart rollout.

References are independent of the code under test: a NumPy loop of the LQR law
(eq. 2.5) under the exact zero-order hold, and the closed-form stopping time
of the ZMP-limit law (thesis eq. 2.22).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import zmpjax  # noqa: F401  (float64)
from zmpjax.control.combined import LQRTuning
from zmpjax.models.cart_table import CartModel
from zmpjax.sim.cart import CONTROLLERS, Pushes, cart_controller, controller_reference, rollout

H, N, R = 1e-3, 3000, 0.105
MODEL = CartModel(*(jnp.asarray(v) for v in (0.8, 88.02, 9.81, 0.02)))
TUNING = LQRTuning(*(jnp.asarray(v) for v in (0.2, 1.0, 1e-5, 1e-6)), jnp.asarray(0))


@jax.jit
def _runs(v0):
    """Every controller from rest at the foot centre, one run per initial velocity v0 (k,)."""
    states = jnp.zeros((N, 3))
    lower, upper = jnp.full(N, -R), jnp.full(N, R)
    pushes = Pushes(v0, jnp.zeros(v0.shape, jnp.int32), jnp.asarray(N - 1))
    out = {}
    for kind in CONTROLLERS:
        controller, ctrl = cart_controller(kind, MODEL, TUNING, jnp.asarray(R))
        ref = controller_reference(kind, ctrl, states, lower, upper)
        out[kind] = rollout(controller, ctrl, MODEL, H, (0.0, 0.0), ref, pushes, record=True)
    return out


@pytest.fixture(scope="module")
def runs():
    v0 = np.array([0.2, -0.2, 0.33])
    return v0, jax.device_get(_runs(jnp.asarray(v0)))


def test_lqr_matches_a_numpy_loop(runs):
    v0, out = runs
    m, z, g = 88.02, 0.8, 9.81
    Kp, Kd = np.sqrt(1.0 / 1e-6), np.sqrt((1e-5 + 2 * m * np.sqrt(1e-6)) / 1e-6)
    x, v = np.zeros_like(v0), v0.copy()
    xs, zmps = [], []
    for _ in range(N):
        f = -Kp * x - Kd * v
        xs.append(x.copy())
        zmps.append(x - z * f / (m * g))
        x, v = x + v * H + f * H * H / (2 * m), v + f * H / m
    traj = out["lqr"].trajectory
    np.testing.assert_allclose(traj["x"], np.array(xs), atol=1e-12)
    np.testing.assert_allclose(traj["zmp"], np.array(zmps), atol=1e-12)
    assert not traj["limit"].any()


def test_zmp_limit_holds_the_limit_opposing_the_push_and_stops_at_t_c(runs):
    v0, out = runs
    traj = out["zmp_limit"].trajectory
    side = np.sign(v0)
    np.testing.assert_array_equal(traj["zmp"], np.broadcast_to(side * R, traj["zmp"].shape))
    assert traj["limit"].all()
    w = np.sqrt(9.81 / 0.8)
    for i in (0, 2):  # eq. 2.22: the CoM stops at t_c = ln(c2/c1) / (2ω)
        c1, c2 = 0.5 * (-R + v0[i] / w), 0.5 * (-R - v0[i] / w)
        t_c = 0.5 / w * np.log(c2 / c1)
        k = int(np.argmax(traj["x_dot"][:, i] <= 0))
        assert abs(k * H - t_c) <= 2 * H


def test_combined_recovers_and_mirrors(runs):
    """±0.2 m/s (inside the basins) are recovered with mirrored runs; the combined
    controller enters ZMP-limit mode for 0.33 m/s and still recovers."""
    _, out = runs
    o = out["combined"]
    assert np.all(o.min_margin >= -1e-6) and np.all(np.abs(o.x_end) <= R)
    np.testing.assert_allclose(o.trajectory["x"][:, 0], -o.trajectory["x"][:, 1], atol=1e-15)
    assert o.trajectory["limit"][:, 2].any() and o.limit_time[2] > 0
