"""N-step capturability of the linear inverted pendulum with a finite foot (issue 32).

Koolen, de Boer, Rebula, Goswami and Pratt, "Capturability-based analysis and
control of legged locomotion, Part 1: Theory and application to three simple
gait models", IJRR 31(9), 2012: the sections on the 3D-LIPM with a point foot
and with a finite-sized foot. Their model, in one horizontal axis: a
linear inverted pendulum ẍ = ω²(x − p), ω = √(g/z_c), whose centre of pressure
p may lie anywhere in the stance foot [F − r, F + r] (r: the foot's edge
distance; here the project's RoT half-width), and which may move its foot by at
most ℓ_max per step, the steps at least Δt_s apart (instantaneous support
transfer, no double support). With the instantaneous capture point
ξ = x + ẋ/ω (ξ̇ = ω(ξ − p)), the state is N-step capturable iff

    |ξ − F| ≤ d_N,   d_0 = r,   d_N = (d_{N−1} − r + ℓ_max) e^{−ω Δt_s} + r,

the paper's recursion for the N-step capture regions of the finite-foot model
(written there in time normalised by 1/ω; its point-foot model is r = 0).
The recursion is the optimal strategy played backwards: hold the CoP on the
edge r, step the full ℓ_max at the earliest time Δt_s. Summed,
d_N = r + ℓ_max (b + b² + … + b^N), b = e^{−ω Δt_s}, and d_∞ = r + ℓ_max b/(1 − b).

Two generalisations used by the push test, both the same argument:

* a first step that can land after t_1 ≠ Δt_s (a robot in mid single support
  whose swing foot lifted ``elapsed`` seconds ago: t_1 = max(Δt_s − elapsed, 0));
* a current support of edge distance r_0 ≠ r (e.g. standing on both feet):

      d_N(t_1, r_0) = (d_{N−1} − r_0 + ℓ_max) e^{−ω t_1} + r_0,  d_0(·, r_0) = r_0.

The largest capturable velocity jump from a state whose capture point sits
ξ_0 − F ahead of the support centre is ω (d_N − (ξ_0 − F)), an impulse
m ω (d_N − (ξ_0 − F)); from rest at the foot centre it is m ω d_N, which is the
project's single-support bound m ω r (thesis eq. 2.25,
:func:`zmpjax.control.zmp_limit.max_single_support_impulse`) at N = 0.

Pure ``jnp`` functions for one configuration; ``n`` (the number of steps) is a
static Python int. Tests: tests/test_capturability.py (SymPy closed form and a
brute-force NumPy LIPM search).
"""

from __future__ import annotations

import jax.numpy as jnp
from jax import Array

from zmpjax.control.zmp_limit import omega as lipm_omega


def step_decay(omega: Array, dt: Array) -> Array:
    """e^{−ω Δt}: how much of a capture-point offset one step of duration dt [s] absorbs
    per metre of step (ω [1/s])."""
    return jnp.exp(-omega * dt)


def capture_distance(
    n: int,
    r: Array,
    l_max: Array,
    dt_s: Array,
    omega: Array,
    t_first: Array | None = None,
    r_stance: Array | None = None,
) -> Array:
    """d_n [m]: the largest capture-point offset from the support centre that is
    n-step capturable (module docstring, Koolen et al. 2012's recursion).

    n: static number of steps (≥ 0); r: foot edge distance [m] (the RoT half-width);
    l_max: maximum step length [m]; dt_s: minimum step time [s]; omega: √(g/z_c)
    [1/s]; t_first: when the first step can land [s] (default dt_s); r_stance:
    edge distance of the current support [m] (default r). Broadcasts.
    """
    t_first = dt_s if t_first is None else t_first
    r_stance = r if r_stance is None else r_stance
    if n == 0:
        return jnp.asarray(r_stance) + 0.0 * jnp.asarray(r)
    d = jnp.asarray(r) + 0.0 * l_max
    for _ in range(n - 1):  # the n − 1 steps after the first, from a foot of edge r
        d = (d - r + l_max) * step_decay(omega, dt_s) + r
    return (d - r_stance + l_max) * step_decay(omega, t_first) + r_stance


def capture_distance_limit(r: Array, l_max: Array, dt_s: Array, omega: Array) -> Array:
    """d_∞ = r + ℓ_max b/(1 − b), b = e^{−ω Δt_s} [m]: the ∞-step capture region
    (the fixed point of the recursion)."""
    b = step_decay(omega, dt_s)
    return r + l_max * b / (1.0 - b)


def first_step_delay(min_step_time: Array, elapsed: Array) -> Array:
    """t_1 = max(Δt_s − elapsed, 0) [s]: when a swing foot lifted ``elapsed`` s ago
    may land at the earliest (the mid-single-support robot)."""
    return jnp.maximum(min_step_time - elapsed, 0.0)


def max_capturable_push(
    n: int,
    mass: Array,
    com_height: Array,
    gravity: Array,
    r: Array,
    l_max: Array,
    dt_s: Array,
    xi_offset: Array = 0.0,
    t_first: Array | None = None,
    r_stance: Array | None = None,
) -> Array:
    """The largest impulse [kg m/s] in the direction of ``xi_offset`` after which the
    pendulum is still n-step capturable: m ω (d_n − xi_offset), xi_offset [m] the
    capture point's offset from the support centre before the push (0: at rest at the
    centre), other arguments as :func:`capture_distance` (mass m [kg], com_height
    z_c [m], gravity g [m/s²]). At n = 0 from rest: m ω r, thesis eq. 2.25."""
    w = lipm_omega(com_height, gravity)
    d = capture_distance(n, r, l_max, dt_s, w, t_first, r_stance)
    return mass * w * (d - xi_offset)


def standing_bound(
    n: int, r: Array, l_max: Array, dt_s: Array, com_height: Array, gravity: Array
) -> Array:
    """d_n / r: the standing robot's largest capturable push with n steps in units of
    the single-support push m ω r (the ``robustness`` column's unit)."""
    return capture_distance(n, r, l_max, dt_s, lipm_omega(com_height, gravity)) / r
