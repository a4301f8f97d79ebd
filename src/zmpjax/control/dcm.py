"""DCM pattern generator: Divergent Component of Motion planning and tracking on the LIPM.

Englsberger, Ott, Albu-Schäffer, "Three-dimensional bipedal walking control using
Divergent Component of Motion", IROS 2013, and the T-RO 2015 paper of the same
title (equation numbers below are the 2013 paper's, as cited by
isri-aist/CentroidalControlCollection's ``DcmTracking``). Sagittal plane, ω = √(g/z_c),
b = 1/ω; the VRP is the ZMP of the cart-table (flat ground, constant height):

    ξ = x + ẋ/ω                     (DCM)
    ξ̇ = ω (ξ − v)                    (DCM dynamics, v the VRP / ZMP)
    ẋ = −ω (x − ξ)                   (the CoM follows the DCM, stable)

**Plan** (backward recursion). The VRP plan v(t) is piecewise linear between waypoints
v_k at t_k = k T (the double-support interpolation chosen here is the piecewise linear
VRP ramp, Hopkins, Hong, Leonessa 2014 "Humanoid locomotion on uneven terrain using
the time-varying divergent component of motion"; Englsberger, Mesesan, Ott 2017
"Smooth trajectory generation and push-recovery based on DCM" generalise it). On
[t_k, t_{k+1}] with slope s_k = (v_{k+1} − v_k)/T the bounded solution of ξ̇ = ω(ξ − v) is

    ξ(t) = v(t) + b s_k + e^{ω (t − t_{k+1})} (ξ_{k+1} − v_{k+1} − b s_k),

so ξ_k = v_k + b s_k + e^{−ωT} (ξ_{k+1} − v_{k+1} − b s_k), from ξ_{n−1} = v_{n−1} (at
rest on the last foothold; v is held past the end). Over a single support of constant
VRP p (s = 0) this composes to the end-of-step recursion of eq. (18),
ξ_eos,i = p_{i+1} + e^{−ω T_step} (ξ_eos,i+1 − p_{i+1}), and inside the step to eq. (19),
ξ(t) = p + e^{ω (t − t_eos)} (ξ_eos − p).

**Tracking** from rest. The walk starts with the CoM at rest at x_0 = v_0, so ξ(0) = x_0
differs from the plan's ξ_d(0) (by e^{−ω T_SS} of the first transfer's DCM offset:
≈ 1 mm after the 2.5 s acceleration step, centimetres without it). The VRP law of
eq. (24), v = v_d + (1 + k_ξ/ω)(ξ − ξ_d), gives ė = −k_ξ e for e = ξ − ξ_d, and the CoM
x = x_d + δ with ẋ_d = −ω(x_d − ξ_d), x_d(0) = x_0, and δ̇ = −ω(δ − e), δ(0) = 0:

    e(t) = e_0 e^{−k_ξ t},   δ(t) = ω e_0 (e^{−k_ξ t} − e^{−ω t}) / (ω − k_ξ),

its ZMP v_d + (1 + k_ξ/ω) e_0 e^{−k_ξ t}. On each segment x_d = v + α e^{ωτ} + β e^{−ωτ}
(τ = t − t_k, α = (ξ_d,k − v_k − b s_k)/2, β = x_d,k − v_k − α) in closed form.

**Cart-table form** (:func:`jerk_states`). The generators hand over states
[x, ẋ, ẍ] and a jerk held per sample with states_{k+1} = A states_k + B u_k (thesis
eq. 1.14); the LIPM CoM is not piecewise cubic, so u_k = (ẍ*_{k+1} − ẍ*_k)/T − K (s_k −
s*_k) with the deadbeat gain K = [1/T³, 2/T², 11/(6T)] of (A, B) ((A − BK)³ = 0) keeps the
jerk-integrated states within a few one-sample truncation errors of the exact LIPM
samples s*_k (no drift; tests/test_dcm.py states the error).

Pure functions of one configuration, jittable and vmappable.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.constants import GRAVITY
from zmpjax.models.cart_table import cart_table_matrices


def dcm_plan(vrp: Array, omega: Array, T: Array) -> Array:
    """Planned DCM ξ_d (n,) [m] at t_k = kT of the piecewise linear VRP ``vrp`` (n,) [m]
    (held past the end), by the backward recursion of the module docstring; ω [1/s]."""
    b = 1.0 / omega
    decay = jnp.exp(-omega * T)
    slope = jnp.diff(vrp) / T  # s_k on [t_k, t_{k+1}]

    def back(xi_next, seg):
        v_k, v_next, s = seg
        xi = v_k + b * s + decay * (xi_next - v_next - b * s)
        return xi, xi

    _, xi = jax.lax.scan(back, vrp[-1], (vrp[:-1], vrp[1:], slope), reverse=True)
    return jnp.concatenate([xi, vrp[-1:]])


def lipm_states(vrp: Array, xi: Array, x0: Array, omega: Array, T: Array) -> Array:
    """CoM states (n, 3) [x, ẋ, ẍ] at t_k of ẋ = −ω(x − ξ_d) from x(0) = ``x0`` [m], ξ_d the
    plan of :func:`dcm_plan` on the VRP ``vrp`` (closed form per segment, module docstring)."""
    b = 1.0 / omega
    grow, decay = jnp.exp(omega * T), jnp.exp(-omega * T)
    slope = jnp.diff(vrp) / T

    def seg_start(x, v, xi_k, s):
        alpha = (xi_k - v - b * s) / 2
        beta = x - v - alpha
        return alpha, beta

    def fwd(x, seg):
        v_k, xi_k, s = seg
        alpha, beta = seg_start(x, v_k, xi_k, s)
        state = jnp.stack([x, s + omega * (alpha - beta), omega**2 * (alpha + beta)])  # at τ = 0
        return v_k + s * T + alpha * grow + beta * decay, state

    x_last, states = jax.lax.scan(fwd, x0, (vrp[:-1], xi[:-1], slope))
    # last sample: the VRP is held (s = 0) past the end
    alpha, beta = seg_start(x_last, vrp[-1], xi[-1], 0.0)
    last = jnp.stack([x_last, omega * (alpha - beta), omega**2 * (alpha + beta)])
    return jnp.concatenate([states, last[None]])


def tracking_offset(t: Array, e0: Array, omega: Array, gain: Array) -> Array:
    """δ, δ̇, δ̈ (n, 3) [m, m/s, m/s²] of the CoM under the VRP law of eq. (24) with gain
    ``gain`` = k_ξ [1/s] from the DCM error e_0 [m] at t = 0 (module docstring); the
    form E = (e^{−k t} − e^{−ω t})/(ω − k) = t e^{−ωt} expm1(dt)/(dt) is exact at k = ω."""
    d = omega - gain
    y = d * t
    small = jnp.abs(y) < 1e-8
    phi = jnp.where(small, 1.0 + y / 2, jnp.expm1(y) / jnp.where(small, 1.0, y))
    e_w = jnp.exp(-omega * t)
    E = t * e_w * phi
    return (omega * e0) * jnp.stack(
        [E, e_w - gain * E, gain**2 * E - (gain + omega) * e_w], axis=-1
    )


def jerk_states(exact: Array, T: Array) -> tuple[Array, Array]:
    """The cart-table form (module docstring): jerk (n,) [m/s³] held per sample and the
    states (n, 3) it integrates to from exact[0], tracking ``exact`` (n, 3) deadbeat."""
    A, B, _ = cart_table_matrices(1.0, T, GRAVITY)  # A, B do not depend on z_c or g
    K = jnp.stack([1.0 / T**3, 2.0 / T**2, 11.0 / (6.0 * T)])
    ff = jnp.diff(exact[:, 2]) / T
    ff = jnp.concatenate([ff, jnp.zeros(1)])  # at rest past the end

    def step(s, inp):
        target, u_ff = inp
        u = u_ff - K @ (s - target)
        return A @ s + B * u, (s, u)

    _, (states, jerk) = jax.lax.scan(step, exact[0], (exact, ff))
    return states, jerk


def dcm_reference(
    vrp: Array, com_height: Array, T: Array, gain: Array, gravity: Array
) -> tuple[Array, Array, Array]:
    """The DCM generator of one configuration on the grid t_k = kT [s].

    Args:
      vrp: (n,) VRP / ZMP waypoints [m] (the desired ZMP pattern).
      com_height: z_c [m].  T: sample time [s].  gain: k_ξ [1/s] of eq. (24).

    Returns:
      states (n, 3) and jerk (n,) in the cart-table form (:func:`jerk_states`), and the
      exact LIPM states (n, 3) they follow (the CoM starts at rest at vrp[0]).
    """
    omega = jnp.sqrt(gravity / com_height)
    xi = dcm_plan(vrp, omega, T)
    x0 = vrp[0]
    t = jnp.arange(vrp.shape[0]) * T
    exact = lipm_states(vrp, xi, x0, omega, T) + tracking_offset(t, x0 - xi[0], omega, gain)
    states, jerk = jerk_states(exact, T)
    return states, jerk, exact
