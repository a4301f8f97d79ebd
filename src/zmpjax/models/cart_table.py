"""Cart-on-table plant: exact zero-order-hold integration, ZMP, impulses.

Thesis §2.1, eq. 2.1–2.4; SPEC §2.3. State [x, ẋ] of the CoM at constant
height z_c, input the horizontal force F held constant over each step:

    x⁺ = x + ẋ h + F h²/(2m),   ẋ⁺ = ẋ + F h/m          (exact for constant F)
    ξ  = x − z_c F/(m g)                                  (eq. 2.2)

An impulse p is a velocity jump Δẋ = p/m (eq. 2.3–2.4). :class:`CartModel`
declares the model's sweepable parameters (thesis Table 2.1, defaults from
``zmpjax/data/configs/atlas_cart.yaml``), shared whole by every cart scenario and both
planes.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.config import cart_defaults
from zmpjax.params import param

_D = cart_defaults()
_POS = dict(low=0.0, low_open=True)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CartModel:
    """The cart-on-table model and its foot (thesis Table 2.1; traced scalars, SI units).

    ``safety_margin`` [m] is the inset of the region of trust (RoT) from the
    foot's edge, in both planes; the foot sizes are :class:`Foot` (sagittal)
    and the frontal plane's ``foot_width``.
    """

    com_height: Array = param(_D["com_height"], "m", "CoM height z_c", low=0.3, high=1.5)
    mass: Array = param(_D["mass"], "kg", "robot mass", **_POS)
    gravity: Array = param(_D["gravity"], "m/s^2", "gravity", **_POS)
    safety_margin: Array = param(_D["safety_margin"], "m", "RoT safety margin", low=0.0)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class Foot:
    """The foot along the sagittal axis (Table 2.1): support_polygon, its length [m]."""

    support_polygon: Array = param(_D["support_polygon"], "m", "foot length", **_POS)

    def rot_half_width(self, safety_margin: Array) -> Array:
        """r = support_polygon/2 − safety_margin [m], the RoT half-width about the foot centre."""
        return self.support_polygon / 2 - safety_margin


def step(model: CartModel, state: tuple[Array, Array], force: Array, dt: Array):
    """Plant step of the protocol (:mod:`zmpjax.sim.protocol`): exact ZOH over dt [s].

    state: (x [m], ẋ [m/s]), any matching shapes; force [N] held over the step.
    Written with the folded gains h²/(2m), h/m (loop invariants of a rollout).
    """
    x, v = state
    return x + v * dt + (0.5 * dt * dt / model.mass) * force, v + (dt / model.mass) * force


def zoh_step(x: Array, x_dot: Array, force: Array, mass: Array, h: Array) -> tuple[Array, Array]:
    """Advance the cart by h [s] under a constant force [N]; returns (x, ẋ)."""
    acc = force / mass
    return x + x_dot * h + 0.5 * acc * h * h, x_dot + acc * h


def cart_zmp(x: Array, force: Array, com_height: Array, mass: Array, gravity: Array) -> Array:
    """ZMP ξ = x − z_c F/(m g) [m] (eq. 2.2) of the cart at x [m] under force F [N]."""
    return x - com_height * force / (mass * gravity)


def impulse_velocity(impulse: Array, mass: Array) -> Array:
    """Velocity jump Δẋ = p/m [m/s] of an impulse p [kg m/s] (eq. 2.4)."""
    return impulse / mass


def cart_table_matrices(com_height: Array, T: Array, gravity: Array):
    """Discrete cart-table model (A (3,3), B (3,), C (3,)) at sampling time T [s], CoM
    height z_c [m], gravity g [m/s²]."""
    T = jnp.asarray(T, dtype=float)
    one, zero = jnp.ones_like(T), jnp.zeros_like(T)
    A = jnp.array([[one, T, T**2 / 2], [zero, one, T], [zero, zero, one]])
    B = jnp.array([T**3 / 6, T**2 / 2, T])
    C = jnp.array([one, zero, -jnp.asarray(com_height, dtype=float) / gravity])
    return A, B, C
