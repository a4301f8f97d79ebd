"""Basins of attraction of the cart controllers against brute-force simulation.

References are independent of the code under test: the LQR error dynamics are
propagated with ``scipy.linalg.expm`` on a dense time grid, the ZMP-limit force
law with a NumPy exact-ZOH loop, the LQR gains with
``scipy.linalg.solve_continuous_are``, and the largest single-support impulse
with a bisection over closed-loop runs of ``zmpjax.sim.cart.rollout``.

Grid agreement is measured on a G x G grid of initial states; a disagreeing
cell is allowed only next to the brute-force boundary (some cell of its 3 x 3
neighbourhood has the other brute-force label).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.linalg

import zmpjax  # noqa: F401  (float64)
from zmpjax.analysis.cart_figures import simulated_max_impulse
from zmpjax.control.basins import (
    in_lqr_basin_explicit,
    lqr_basin_boundary,
    lqr_basin_switch_angles,
    r_linear,
    r_spiral,
    spiral_params,
    to_polar,
)
from zmpjax.control.lqr import in_lqr_basin, lqr_gains
from zmpjax.control.zmp_limit import in_zmp_limit_basin, max_single_support_impulse

G_LQR = 300  # grid size of the LQR basin checks (300 x 300)
G_CP = 240  # grid size of the capture-point basin checks (240 x 240)
GRAVITY = 9.81
MASS = 88.02


def _scipy_gains(mass=MASS, q=(1.0, 1e-5), r=1e-6):
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0 / mass]])
    P = scipy.linalg.solve_continuous_are(A, B, np.diag(q), np.array([[r]]))
    K = (B.T @ P / r).ravel()
    return K[0], K[1]


KP, KD = _scipy_gains()  # the gains of eq. 2.9 (SciPy CARE), passed to the code under test
XI_LIM = 0.105  # m, Table 2.1


def _explicit(e, e_dot, com_height=0.8):
    return in_lqr_basin_explicit(e, e_dot, com_height, XI_LIM, MASS, GRAVITY, KP, KD)


def _closed(e, e_dot, com_height=0.8):
    return in_lqr_basin(e, e_dot, com_height, XI_LIM, MASS, KP, KD, GRAVITY)


def _spiral(com_height=0.8):
    return spiral_params(com_height, XI_LIM, MASS, GRAVITY, KP, KD)


def _brute_lqr_peak(e, e_dot, com_height, mass=MASS, t_end=3.0, dt=1e-3, chunk=50):
    """max over a dense time grid of |ξ_e(t)| for states (e, ė), via the matrix exponential.

    The first extremum of ξ_e comes before π/ω_d ≈ 1.3 s; t_end = 3 s covers it with margin.
    """
    Kp, Kd = _scipy_gains(mass)
    A = np.array([[0.0, 1.0], [-Kp / mass, -Kd / mass]])
    c = com_height / GRAVITY
    row = np.array([1.0 + c * Kp / mass, c * Kd / mass])  # ξ_e = e − c ë as a row on (e, ė)
    n = round(t_end / dt)
    step = scipy.linalg.expm(A * dt)
    rows = [row]
    for _ in range(n):
        rows.append(rows[-1] @ step)
    rows = np.stack(rows)
    X = np.stack([np.ravel(e), np.ravel(e_dot)])
    peak = np.zeros(X.shape[1])
    for i in range(0, n + 1, chunk):
        peak = np.maximum(peak, np.abs(rows[i : i + chunk] @ X).max(axis=0))
    return peak.reshape(np.shape(e))


def _boundary_cells(label):
    """Cells whose 3 x 3 neighbourhood holds both labels."""
    padded = np.pad(label, 1, mode="edge")
    lo = np.ones_like(label, bool)
    hi = np.zeros_like(label, bool)
    n, m = label.shape
    for di in range(3):
        for dj in range(3):
            window = padded[di : di + n, dj : dj + m]
            lo &= window
            hi |= window
    return lo != hi


def _agreement(candidate, reference):
    disagree = np.asarray(candidate) != reference
    return 1.0 - disagree.mean(), bool(np.all(~disagree | _boundary_cells(reference)))


@pytest.fixture(scope="module", params=[0.8, 0.5])
def lqr_grid(request):
    z_c = request.param
    e, e_dot = np.meshgrid(
        np.linspace(-0.3, 0.3, G_LQR), np.linspace(-1.5, 1.5, G_LQR), indexing="ij"
    )
    brute = _brute_lqr_peak(e, e_dot, z_c) <= 0.105
    return z_c, e, e_dot, brute


def test_lqr_grid_covers_the_basin(lqr_grid):
    _, _, _, brute = lqr_grid
    assert 0.05 < brute.mean() < 0.5
    assert not brute[0].any() and not brute[-1].any()
    assert not brute[:, 0].any() and not brute[:, -1].any()


@pytest.mark.parametrize("form", ["closed", "explicit"])
def test_lqr_basin_matches_brute_force(lqr_grid, form):
    z_c, e, e_dot, brute = lqr_grid
    fn = _closed if form == "closed" else _explicit
    frac, boundary_only = _agreement(fn(e, e_dot, com_height=z_c), brute)
    assert frac >= 0.999, frac
    assert boundary_only


def test_linear_limit_alone_is_rejected(lqr_grid):
    """The brute-force check discriminates: the t = 0 limit alone (no spiral) fails it."""
    z_c, e, e_dot, brute = lqr_grid
    p = _spiral(z_c)
    R, theta = to_polar(e, e_dot, p)
    frac, boundary_only = _agreement(R <= r_linear(theta, 0.105, p), brute)
    assert frac < 0.98
    assert not boundary_only


def _sector_rule(e, e_dot, z_c, swapped):
    """Appendix A's sector rule (A.46–A.47) in the corrected coordinates, θ₁ in (0, π)."""
    p = _spiral(z_c)
    R, theta = (np.asarray(a) for a in to_polar(e, e_dot, p))
    theta = np.where(theta > 0, theta - np.pi, theta)  # π-periodic: reduce to [−π, 0]
    theta1 = float(p.eta) + np.pi
    lin = R <= np.asarray(r_linear(theta, 0.105, p))
    both = R <= np.minimum(np.asarray(r_linear(theta, 0.105, p)), np.asarray(r_spiral(theta, p)))
    first = theta <= theta1 - np.pi
    return np.where(first, both, lin) if swapped else np.where(first, lin, both)


def test_sector_rule_swapped_matches_and_literal_fails(lqr_grid):
    z_c, e, e_dot, brute = lqr_grid
    frac, boundary_only = _agreement(_sector_rule(e, e_dot, z_c, swapped=True), brute)
    assert frac >= 0.999 and boundary_only
    frac, boundary_only = _agreement(_sector_rule(e, e_dot, z_c, swapped=False), brute)
    assert frac < 0.98 and not boundary_only


def test_explicit_basin_jits_and_vmaps():
    e = jnp.linspace(-0.3, 0.3, 7)
    e_dot = jnp.linspace(1.0, -1.0, 7)
    eager = np.asarray(_explicit(e, e_dot))
    assert eager.any() and not eager.all()
    np.testing.assert_array_equal(np.asarray(jax.jit(_explicit)(e, e_dot)), eager)
    heights = jnp.array([0.5, 0.8])
    batched = jax.vmap(lambda z: _explicit(e, e_dot, com_height=z))(heights)
    np.testing.assert_array_equal(np.asarray(batched[1]), eager)
    np.testing.assert_array_equal(np.asarray(batched[0]), np.asarray(_explicit(e, e_dot, 0.5)))


def test_lqr_boundary_curve_lies_on_the_brute_force_boundary():
    e, e_dot = (np.asarray(a) for a in lqr_basin_boundary(181, 0.8, XI_LIM, MASS, GRAVITY, KP, KD))
    peak = _brute_lqr_peak(e, e_dot, 0.8, dt=2e-4)
    np.testing.assert_allclose(peak, 0.105, rtol=1e-5)


def test_switch_angles_are_the_tangency_and_the_crossing():
    p = _spiral()
    angles = lqr_basin_switch_angles(0.8, XI_LIM, MASS, GRAVITY, KP, KD)
    theta1, theta2 = (float(a) for a in angles)
    assert theta1 == pytest.approx(float(p.eta))
    assert float(p.eta) - np.pi < theta2 < float(p.eta)
    # On the crossing, a state on the boundary has its peak at t = 0 and at the extremum.
    R = float(p.B) * np.exp(float(p.k) * (theta1 - theta2))
    xt = R * np.sin(theta2)
    e = R * np.cos(theta2)
    e_dot = -float(p.omega_d) * xt - float(p.sigma) * e
    c = 0.8 / GRAVITY
    Kp, Kd = _scipy_gains()
    xi0 = (1 + c * Kp / MASS) * e + c * Kd / MASS * e_dot
    assert abs(xi0) == pytest.approx(0.105, rel=1e-6)
    assert _brute_lqr_peak(np.array([e]), np.array([e_dot]), 0.8, dt=2e-4)[0] == pytest.approx(
        0.105, rel=1e-5
    )


def _brute_zmp_limit_stays_in_rot(x, x_dot, com_height, xi_neg, xi_pos, h=1e-3, t_end=3.0):
    """Exact-ZOH simulation of the ZMP-limit force law, the limit chosen at every sample on
    the side of the capture point; True where the CoM stays in [xi_neg, xi_pos] throughout."""
    w = np.sqrt(GRAVITY / com_height)
    x = np.array(x, float).ravel()
    v = np.array(x_dot, float).ravel()
    inside = (x >= xi_neg) & (x <= xi_pos)
    centre = 0.5 * (xi_neg + xi_pos)
    for _ in range(int(t_end / h)):
        lim = np.where(x + v / w > centre, xi_pos, xi_neg)
        acc = w**2 * (x - lim)  # F/m with ZMP on the limit (eq. 2.18)
        x, v = x + v * h + 0.5 * acc * h * h, v + acc * h
        inside &= (x >= xi_neg) & (x <= xi_pos)
    return inside.reshape(np.shape(x_dot))


@pytest.mark.parametrize(
    ("com_height", "xi_neg", "xi_pos"), [(0.8, -0.105, 0.105), (0.5, -0.04, 0.18)]
)
def test_capture_point_basin_matches_brute_force(com_height, xi_neg, xi_pos):
    half = 0.5 * (xi_pos - xi_neg)
    x, x_dot = np.meshgrid(
        np.linspace(xi_neg + 0.01 * half, xi_pos - 0.01 * half, G_CP),
        np.linspace(-1.5, 1.5, G_CP),
        indexing="ij",
    )
    brute = _brute_zmp_limit_stays_in_rot(x, x_dot, com_height, xi_neg, xi_pos)
    assert 0.05 < brute.mean() < 0.95
    frac, boundary_only = _agreement(
        in_zmp_limit_basin(x, x_dot, com_height, xi_neg, xi_pos, GRAVITY), brute
    )
    assert frac >= 0.995, frac
    assert boundary_only


@pytest.mark.slow
def test_basins_are_mirror_symmetric():
    """x → −x mirrors the sagittal plane: (e, ė) ↦ (−e, −ė) keeps a state in or out."""
    # even counts: no grid point sits exactly on a knife-edge such as x = ±ξ_lim, ẋ = 0
    e, e_dot = np.meshgrid(np.linspace(-0.3, 0.3, 200), np.linspace(-1.5, 1.5, 200), indexing="ij")
    basins = (
        _closed,
        _explicit,
        lambda e, v: in_zmp_limit_basin(e, v, 0.8, -0.105, 0.105, GRAVITY),
    )
    for fn in basins:
        inside = np.asarray(fn(e, e_dot))
        np.testing.assert_array_equal(inside, inside[::-1, ::-1])
    be, bv = (np.asarray(a) for a in lqr_basin_boundary(721, 0.8, XI_LIM, MASS, GRAVITY, KP, KD))
    # θ ↦ θ + π is the mirror image: 360 samples of the 721 on [−π, π].
    np.testing.assert_allclose(be[360:], -be[:361], atol=1e-12)
    np.testing.assert_allclose(bv[360:], -bv[:361], atol=1e-12)


def test_lqr_gains_match_scipy_care():
    Kp, Kd = lqr_gains(MASS, (1.0, 1e-5), 1e-6)
    Kp_ref, Kd_ref = _scipy_gains()
    assert float(Kp) == pytest.approx(Kp_ref, rel=1e-9)
    assert float(Kd) == pytest.approx(Kd_ref, rel=1e-9)
    assert Kp_ref == pytest.approx(1000.0, rel=1e-6)
    assert Kd_ref == pytest.approx(419.6, abs=0.05)


@pytest.mark.parametrize(("com_height", "xi"), [(0.8, 0.105), (0.5, 0.105), (0.8, 0.06)])
def test_max_single_support_impulse_closed_form_and_simulation(com_height, xi):
    closed = MASS * np.sqrt(GRAVITY / com_height) * xi
    assert float(max_single_support_impulse(com_height, -xi, xi, MASS, GRAVITY)) == pytest.approx(
        closed, rel=1e-12
    )
    simulated = simulated_max_impulse(com_height, xi)
    assert simulated == pytest.approx(closed, rel=2e-3)


def test_max_single_support_impulse_off_centre():
    x0 = 0.03
    closed = MASS * np.sqrt(GRAVITY / 0.8) * (0.105 - x0)
    p_max = max_single_support_impulse(0.8, -0.105, 0.105, MASS, GRAVITY, x0=x0)
    assert float(p_max) == pytest.approx(closed)
