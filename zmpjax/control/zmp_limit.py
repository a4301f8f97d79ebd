"""ZMP limit force control and its capture-point basin.

Thesis §2.2.2, eq. 2.18–2.25; SPEC §2.3.

The force that holds the ZMP ξ = x − z_c F/(m g) exactly on a limit ξ_lim:

    F = m g (x − ξ_lim) / z_c                                   (eq. 2.18)

Under it x(t) = C₁e^{ωt} + C₂e^{−ωt} + ξ_lim, ω = √(g/z_c) (eq. 2.19); the CoM
stops before crossing the limit iff the instantaneous capture point
x + ẋ/ω stays on the near side, giving the basin (eq. 2.25)

    ω (ξ_neg − x) < ẋ < ω (ξ_pos − x).

The largest impulse admissible from rest at x₀ is therefore
p_max = m ω min(ξ_pos − x₀, x₀ − ξ_neg) (thesis Fig. 2.5).
"""

from __future__ import annotations

import jax.numpy as jnp
from jax import Array

from zmpjax.constants import GRAVITY


def omega(com_height: Array, gravity: float = GRAVITY) -> Array:
    """Natural frequency √(g/z_c) [1/s] of the linear inverted pendulum."""
    return jnp.sqrt(gravity / com_height)


def zmp_limit_force(
    x: Array, xi_lim: Array, com_height: Array, mass: Array, gravity: float = GRAVITY
) -> Array:
    """Force [N] that puts the ZMP exactly on xi_lim (eq. 2.18)."""
    return mass * gravity * (x - xi_lim) / com_height


def capture_point(
    x: Array, x_dot: Array, com_height: Array = 0.8, gravity: float = GRAVITY
) -> Array:
    """Instantaneous capture point x + ẋ/ω [m]."""
    return x + x_dot / omega(com_height, gravity)


def in_zmp_limit_basin(
    x: Array, x_dot: Array, com_height: Array = 0.8, xi_neg: Array = -0.105, xi_pos: Array = 0.105
) -> Array:
    """True inside the ZMP-limit basin of eq. 2.25 (broadcasts)."""
    w = omega(com_height)
    return (x_dot > w * (xi_neg - x)) & (x_dot < w * (xi_pos - x))


def max_single_support_impulse(
    com_height: Array = 0.8,
    xi_neg: Array = -0.105,
    xi_pos: Array = 0.105,
    mass: Array = 88.02,
    x0: Array = 0.0,
) -> Array:
    """Largest impulse [kg m/s] admissible in either direction from rest at x0 [m] (Fig. 2.5)."""
    return mass * omega(com_height) * jnp.minimum(xi_pos - x0, x0 - xi_neg)
