"""Preview control (SPEC §2.1): DARE, gains vs SciPy, gradients, ZMP tracking."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.linalg as sl

import zmpjax as zj
from zmpjax.control.dare import dare_residual
from zmpjax.control.preview import preview_reference
from zmpjax.gait import walking_pattern
from zmpjax.gait.timing import GaitTiming, SagittalGait
from zmpjax.models.cart_table import CartModel, Foot, cart_table_matrices

R_HALF = Foot().rot_half_width(CartModel().safety_margin)  # 0.105 m, Table 2.1
# walking_pattern's arguments at their declared defaults (GaitTiming, SagittalGait, the
# Foot's RoT half-width; max_steps None: n_steps slots), overridden per test
GAIT = dict(
    GaitTiming().pattern_kwargs(max_steps=None),
    step_size=SagittalGait().step_size,
    rot_half_width=R_HALF,
)


def scipy_preview_gains(zc, T, Qe=1.0, Qx=0.0, R=1e-6, n_preview=320, g=9.81):
    """Katayama gains from scipy.linalg.solve_discrete_are (independent of zmpjax)."""
    A = np.array([[1, T, T**2 / 2], [0, 1, T], [0, 0, 1]])
    B = np.array([[T**3 / 6], [T**2 / 2], [T]])
    C = np.array([[1, 0, -zc / g]])
    At = np.block([[np.eye(1), C @ A], [np.zeros((3, 1)), A]])
    Bt = np.vstack([C @ B, B])
    Qt = np.diag([Qe, Qx, Qx, Qx])
    P = sl.solve_discrete_are(At, Bt, Qt, np.array([[R]]))
    S = R + (Bt.T @ P @ Bt).item()
    K = (Bt.T @ P @ At) / S
    Ac = At - Bt @ K
    X = -Ac.T @ P @ np.array([[1.0], [0], [0], [0]])
    Gp = [-K[0, 0]]
    for _ in range(n_preview - 1):
        Gp.append((Bt.T @ X).item() / S)
        X = Ac.T @ X
    return K[0, 0], K[0, 1:], np.array(Gp)


def preview_gains(zc, T=0.005, n_preview=320):
    """zmpjax's gains at SPEC §2.1's tuning (Qe 1, Qx 0, R 1e-6, g 9.81)."""
    return zj.preview_gains(zc, T, 1.0, 0.0, 1e-6, n_preview, 9.81)


@pytest.mark.parametrize("zc", [0.5, 0.8, 0.9])
@pytest.mark.parametrize("T", [0.005, 0.01])
def test_gains_match_scipy(zc, T):
    n = round(1.6 / T)
    Gi, Gx, Gp = scipy_preview_gains(zc, T, n_preview=n)
    g = preview_gains(zc, T=T, n_preview=n)
    np.testing.assert_allclose(g.Gi, Gi, rtol=1e-6)
    np.testing.assert_allclose(g.Gx, Gx, rtol=1e-6)
    np.testing.assert_allclose(g.Gp, Gp, rtol=1e-6, atol=1e-6 * np.abs(Gp).max())


def test_reference_values_of_notes():
    # NOTES.md: z_c 0.8, T 5 ms, R 1e-6: G_i ≈ 621.16, G_x ≈ (72402, 21279, 175.7)
    g = preview_gains(0.8)
    assert float(g.Gi) == pytest.approx(621.16, abs=0.01)
    np.testing.assert_allclose(g.Gx, [72402, 21279, 175.7], rtol=2e-4)
    assert float(g.Gp[0]) == pytest.approx(-float(g.Gi))


def test_dare_matches_scipy_and_residual():
    rng = np.random.default_rng(0)
    for _ in range(5):
        A = rng.normal(size=(4, 4))
        B = rng.normal(size=(4, 2))
        Q = np.eye(4)
        R = np.eye(2)
        P = zj.dare(A, B, Q, R)
        np.testing.assert_allclose(P, sl.solve_discrete_are(A, B, Q, R), rtol=1e-8, atol=1e-8)
        assert float(dare_residual(P, A, B, Q, R)) < 1e-10


def test_gains_vmap_over_height_and_T():
    zc = jnp.array([0.5, 0.7, 0.9])
    T = jnp.array([0.005, 0.008, 0.01])
    batched = jax.jit(jax.vmap(lambda z, t: preview_gains(z, T=t, n_preview=100)))(zc, T)
    for i in range(3):
        single = preview_gains(float(zc[i]), T=float(T[i]), n_preview=100)
        np.testing.assert_allclose(batched.Gx[i], single.Gx, rtol=1e-12)
        np.testing.assert_allclose(batched.Gp[i], single.Gp, rtol=1e-12)


@pytest.mark.parametrize("which", ["Gi", "Gx0", "Gp10"])
def test_gain_gradient_matches_finite_difference(which):
    def gain(zc):
        g = preview_gains(zc)
        return {"Gi": g.Gi, "Gx0": g.Gx[0], "Gp10": g.Gp[10]}[which]

    grad = float(jax.grad(gain)(0.8))
    h = 1e-4
    fd = (float(gain(0.8 + h)) - float(gain(0.8 - h))) / (2 * h)  # O(h²) central difference
    assert np.isfinite(grad)
    assert grad == pytest.approx(fd, rel=1e-5)


def test_planned_zmp_follows_desired():
    """The reference's ZMP (C x) tracks the desired ZMP; the overshoot is small (thesis Fig. 2.6a)."""
    T, zc = 0.005, 0.8
    pattern = walking_pattern(
        T, 2400, **dict(GAIT, step_size=0.3, step_time=1.0, double_support=0.3)
    )
    states, jerk = preview_reference(preview_gains(zc), pattern.zmp, zc, T, 9.81)
    C = np.asarray(cart_table_matrices(zc, T, 9.81)[2])
    planned = np.asarray(states) @ C
    err = np.abs(planned - np.asarray(pattern.zmp))
    # measured: 4.0 % of the RoT half-width at start-up, 1.5 % during the steps (f_DS 0.3)
    assert err.max() < 0.05 * 0.105
    assert err[200:].max() < 0.02 * 0.105
    # the CoM ends at rest over the last foothold
    assert abs(float(states[-1, 0]) - 1.8) < 1e-4 and abs(float(states[-1, 1])) < 1e-4
    # the generator's state obeys the jerk-input model exactly
    A, B, _ = (np.asarray(m) for m in cart_table_matrices(zc, T, 9.81))
    np.testing.assert_allclose(
        np.asarray(states[1:]), np.asarray(states[:-1]) @ A.T + np.outer(jerk[:-1], B), atol=1e-12
    )


def test_longer_preview_reduces_overshoot():
    T, zc = 0.005, 0.8
    pattern = walking_pattern(T, 2400, **dict(GAIT, double_support=0.2))
    C = np.asarray(cart_table_matrices(zc, T, 9.81)[2])
    errs = []
    for n in (100, 200, 320):
        states, _ = preview_reference(preview_gains(zc, n_preview=n), pattern.zmp, zc, T, 9.81)
        errs.append(np.abs(np.asarray(states) @ C - np.asarray(pattern.zmp))[200:].max())
    assert errs[0] > errs[1] > errs[2]
