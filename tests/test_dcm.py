"""The DCM pattern generator (zmpjax.control.dcm, generator ``dcm``) against closed forms
computed here, independently of the code under test:

* the planned DCM ξ_d(t_k) = ω ∫_{t_k}^∞ e^{−ω(s−t_k)} v(s) ds of the piecewise linear VRP
  (a forward sum of segment integrals, not the module's backward recursion);
* the CoM from rest, x(t_{j+1}) = e^{−ωT} x(t_j) + ω ∫ e^{−ω(t_{j+1}−s)} ξ(s) ds with
  ξ = ξ_d + e_0 e^{−k_ξ t} (the segment integral derived by SymPy), its velocity from the
  DCM definition ẋ = ω(ξ − x) and its acceleration from the LIPM ẍ = ω²(x − r), r the
  ZMP of the VRP law r = v + (1 + k_ξ/ω) e;
* end-of-step points (eq. 18) on the single supports of constant VRP.

The unpushed closed loop on the quick Table 2.2 gaits: tests/test_generators_closed_loop.py.
"""

import functools

import jax
import numpy as np
import pytest
import sympy as sp

from zmpjax.control import dcm
from zmpjax.gait import walking_pattern
from zmpjax.gait.timing import GaitTiming
from zmpjax.models.cart_table import CartModel, Foot

G = 9.81
R_HALF = Foot().rot_half_width(CartModel().safety_margin)  # 0.105 m, Table 2.1
GAITS = [  # (z_c, T, step_size, step_time, f_DS, accel_step_time)
    (0.8, 0.005, 0.3, 1.0, 0.5, 2.5),
    (0.5, 0.005, 0.45, 0.5, 0.1, 2.5),
    (0.9, 0.05, 0.2, 1.5, 0.8, 2.5),
    (0.7, 0.01, 0.3, 0.75, 0.3, 0.0),  # no acceleration step: a large initial DCM error
]


def numpy_dcm(v, omega, T):
    """ξ_d(t_k) by the integral over every later segment (forward sum, O(n²))."""
    n = len(v)
    s = np.diff(v) / T
    q = np.exp(-omega * T)
    seg = v[:-1] * (1 - q) + s * ((1 - q) / omega - T * q)  # segment j seen from t_j
    j = np.arange(n - 1)
    k = np.arange(n)[:, None]
    W = np.where(j[None, :] >= k, np.exp(-omega * T * np.clip(j[None, :] - k, 0, None)), 0.0)
    tail = np.exp(-omega * T * (n - 1 - np.arange(n))) * v[-1]
    return W @ seg + tail


@functools.cache
def com_segment(equal_rates: bool):
    """x(T) on one segment from x(0), by SymPy: ẋ = −ω(x − ξ), ξ(τ) = ξ_d(τ) + e_j e^{−kτ},
    ξ_d(τ) = ω ∫_τ^T e^{−ω(σ−τ)}(v + sσ)dσ + e^{−ω(T−τ)} ξ_1 (the plan inside the segment)."""
    x0, v, s, xi1, ej = sp.symbols("x0 v s xi1 ej", real=True)
    T, w, k, tau, sig = sp.symbols("T w k tau sig", positive=True)
    xi_d = w * sp.integrate(sp.exp(-w * (sig - tau)) * (v + s * sig), (sig, tau, T))
    xi_d += sp.exp(-w * (T - tau)) * xi1
    rate = w if equal_rates else k
    xi = xi_d + ej * sp.exp(-rate * tau)
    xT = sp.exp(-w * T) * x0 + w * sp.integrate(sp.exp(-w * (T - tau)) * xi, (tau, 0, T))
    if not equal_rates:  # the generic branch (k ≠ ω); no simplify (it garbled the cases)
        xT = xT.replace(sp.Piecewise, lambda *args: args[0][0])
    return sp.lambdify((x0, v, s, T, w, xi1, ej, k), xT, "numpy")


def numpy_com(v, omega, T, gain):
    """(n, 3) CoM [x, ẋ, ẍ] from rest at v[0] under the VRP law (module docstring)."""
    xi_d = numpy_dcm(v, omega, T)
    t = np.arange(len(v)) * T
    e = (v[0] - xi_d[0]) * np.exp(-gain * t)
    f = com_segment(bool(gain == omega))
    s = np.diff(v) / T
    x = np.empty(len(v))
    x[0] = v[0]
    for j in range(len(v) - 1):
        x[j + 1] = f(x[j], v[j], s[j], T, omega, xi_d[j + 1], e[j], gain)
    xi = xi_d + e
    zmp = v + (1 + gain / omega) * e
    return np.stack([x, omega * (xi - x), omega**2 * (x - zmp)], axis=1), xi_d


def pattern(zc, T, d, ts, f, accel):
    """The sagittal pattern: the declared gait defaults (GaitTiming) with these, 3 steps."""
    gait = dict(step_size=d, step_time=ts, double_support=f, n_steps=3, accel_step_time=accel)
    timing = GaitTiming().pattern_kwargs(max_steps=None)  # None: n_steps slots
    return walking_pattern(T, **dict(timing, rot_half_width=R_HALF, **gait))


run = jax.jit(dcm.dcm_reference)


@pytest.mark.parametrize("gait", GAITS)
@pytest.mark.parametrize("gain", [3.0, None])  # None: k_ξ = ω, the limit form
@pytest.mark.slow
def test_matches_closed_form(gait, gain):
    zc, T = gait[:2]
    omega = np.sqrt(G / zc)
    gain = omega if gain is None else gain
    pat = pattern(*gait)
    v = np.asarray(pat.zmp)
    exact = np.asarray(run(pat.zmp, zc, T, gain, G)[2])
    ref, xi_ref = numpy_com(v, omega, T, gain)
    xi = np.asarray(dcm.dcm_plan(pat.zmp, omega, T))
    assert np.max(np.abs(xi - xi_ref)) < 1e-9
    err = np.max(np.abs(exact - ref), axis=0)
    assert np.all(err < [1e-9, 1e-9, 1e-9]), err
    # starts at rest on the first foothold, ends at rest on the last
    np.testing.assert_allclose(exact[0, :2], [v[0], 0.0], atol=1e-15)
    assert abs(exact[-1, 0] - v[-1]) < 1e-4 and abs(exact[-1, 1]) < 1e-4


@pytest.mark.parametrize("gait", GAITS[:3])
def test_end_of_step_recursion(gait):
    """Eq. 18 on every single support (constant VRP p from t_a to t_b):
    ξ(t_a) = p + e^{−ω(t_b − t_a)} (ξ(t_b) − p)."""
    zc, T = gait[:2]
    omega = np.sqrt(G / zc)
    pat = pattern(*gait)
    v = np.asarray(pat.zmp)
    xi = np.asarray(dcm.dcm_plan(pat.zmp, omega, T))
    const = np.concatenate([np.diff(v) == 0, [False]])
    starts = np.flatnonzero(const & ~np.concatenate([[False], const[:-1]]))
    checked = 0
    for a in starts:
        b = a
        while const[b]:
            b += 1
        if b - a < 2:
            continue
        p = v[a]
        expect = p + np.exp(-omega * T * (b - a)) * (xi[b] - p)
        assert abs(xi[a] - expect) < 1e-12
        checked += 1
    assert checked >= 4  # acceleration step, 3 regular steps, stopping step


@pytest.mark.parametrize(
    "T, bounds",  # measured: 3.0e-9 m, 5.3e-8 m/s, 6.8e-5 m/s², ZMP 5.5e-6 m at 5 ms;
    # 2.6e-5 m, 3.5e-4 m/s, 1.1e-2 m/s², ZMP 0.95 mm at 50 ms
    [(0.005, (1e-8, 2e-7, 2e-4, 2e-5)), (0.05, (1e-4, 1e-3, 3e-2, 2.5e-3))],
)
def test_jerk_form(T, bounds):
    """The cart-table form is exactly the jerk integration (thesis eq. 1.14) and stays
    within the stated distance of the exact LIPM samples (no drift over the walk)."""
    zc = 0.8
    pat = pattern(zc, T, 0.45, 0.5, 0.3, 2.5)
    states, jerk, exact = map(np.asarray, run(pat.zmp, zc, T, 3.0, G))
    A = np.array([[1, T, T**2 / 2], [0, 1, T], [0, 0, 1]])
    B = np.array([T**3 / 6, T**2 / 2, T])
    step = states[:-1] @ A.T + jerk[:-1, None] * B
    np.testing.assert_allclose(step, states[1:], rtol=0, atol=1e-11)
    err = np.max(np.abs(states - exact), axis=0)
    C = np.array([1, 0, -zc / G])
    zmp_err = np.max(np.abs((states - exact) @ C))
    assert np.all(err < bounds[:3]) and zmp_err < bounds[3], (err, zmp_err)


def test_parameter_errors():
    from zmpjax.scenarios.cart_walking import SCENARIO

    with pytest.raises(ValueError, match="dcm_gain"):
        SCENARIO.columns({"generator": "dcm", "dcm_gain": 0.0})
    cols = SCENARIO.columns({"generator": "dcm", "dcm_gain": 5.0})  # no horizon, no QP
    assert cols["dcm_gain"] == 5.0
