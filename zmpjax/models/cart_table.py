"""Cart-on-table plant: exact zero-order-hold integration, ZMP, impulses.

Thesis §2.1, eq. 2.1–2.4; SPEC §2.3. State [x, ẋ] of the CoM at constant
height z_c, input the horizontal force F held constant over each step:

    x⁺ = x + ẋ h + F h²/(2m),   ẋ⁺ = ẋ + F h/m          (exact for constant F)
    ξ  = x − z_c F/(m g)                                  (eq. 2.2)

An impulse p is a velocity jump Δẋ = p/m (eq. 2.3–2.4).
"""

from __future__ import annotations

import jax.numpy as jnp
from jax import Array

from zmpjax.constants import GRAVITY


def zoh_step(x: Array, x_dot: Array, force: Array, mass: Array, h: Array) -> tuple[Array, Array]:
    """Advance the cart by h [s] under a constant force [N]; returns (x, ẋ)."""
    acc = force / mass
    return x + x_dot * h + 0.5 * acc * h * h, x_dot + acc * h


def cart_zmp(
    x: Array, force: Array, com_height: Array, mass: Array, gravity: float = GRAVITY
) -> Array:
    """ZMP ξ = x − z_c F/(m g) [m] (eq. 2.2)."""
    return x - com_height * force / (mass * gravity)


def impulse_velocity(impulse: Array, mass: Array) -> Array:
    """Velocity jump Δẋ = p/m [m/s] of an impulse p [kg m/s] (eq. 2.4)."""
    return impulse / mass


def cart_table_matrices(com_height: Array, T: Array, gravity: float = GRAVITY):
    """Discrete cart-table model (A (3,3), B (3,), C (3,)) at sampling time T [s]."""
    T = jnp.asarray(T, dtype=float)
    one, zero = jnp.ones_like(T), jnp.zeros_like(T)
    A = jnp.array([[one, T, T**2 / 2], [zero, one, T], [zero, zero, one]])
    B = jnp.array([T**3 / 6, T**2 / 2, T])
    C = jnp.array([one, zero, -jnp.asarray(com_height, dtype=float) / gravity])
    return A, B, C
