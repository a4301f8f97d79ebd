"""Four-link joint references from a CoM motion (thesis §3.3.1; SPEC §3.5).

* :func:`cart_reference`: the cart-on-table closed loop (mass m_tot, height y_c)
  under the combined LQR / ZMP-limit controller (:mod:`zmpjax.control.combined`,
  the ``region`` LQR basin with the 20 % margin, RoT [−0.04, 0.18] m) standing
  at x_c, started at (x0, ẋ0); exact ZOH at dt
  (:func:`zmpjax.models.cart_table.zoh_step`). Its trajectory is the CoM
  reference of the four-link basin (thesis: "from the cart-on-table analysis the
  CoM trajectory for any initial state is known").
* :func:`mapped`: (q_ref, q̇_ref, q̈_ref)(t) from a CoM trajectory through the
  quadratic mapping (eq. 3.5–3.6, :func:`zmpjax.models.poses.map_com`).
"""

from __future__ import annotations

from enum import IntEnum

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.combined import LQRTuning, combined_control, combined_controller
from zmpjax.models import four_link as fl
from zmpjax.models.cart_table import CartModel, zoh_step
from zmpjax.models.four_link import ROT
from zmpjax.models.poses import Mapping, map_com
from zmpjax.params import category_names


class MappingVariant(IntEnum):
    """The upper-body mapping variants (the ``mapping`` parameter; :func:`make_mapping`'s
    counter flag)."""

    CONSTANT = 0
    COUNTER = 1


MAPPINGS = category_names(MappingVariant)


def cart_controller(model: fl.FourLinkParams, com_height: Array, lqr: LQRTuning):
    """The combined controller (:class:`zmpjax.control.combined.CombinedController`) of the
    cart with the four-link robot's total mass and gravity at height com_height [m], on
    the four-link RoT, with the LQR tuning ``lqr``."""
    cart = CartModel(mass=fl.total_mass(model), com_height=com_height, gravity=model.gravity)
    return combined_controller(cart, lqr, 0.5 * (ROT[1] - ROT[0]))


def cart_reference(
    model: fl.FourLinkParams,
    lqr: LQRTuning,
    com_height: Array,
    x0: Array,
    v0: Array,
    x_c: Array,
    dt: Array,
    n_steps: int,
) -> tuple[Array, Array, Array, Array]:
    """Cart closed loop from (x0 [m], v0 [m/s]) to standing at x_c [m], n_steps (static) of
    dt [s]: (x, ẋ, ẍ, ZMP), each (n_steps,) [m, m/s, m/s², m], the state before each step.
    model: the four-link robot (its total mass and gravity); lqr: the cart's LQR tuning."""
    ctrl = cart_controller(model, com_height, lqr)
    mass = ctrl.mass
    zero = jnp.zeros_like(x_c)

    def step(state, _):
        x, v = state
        force, _, zmp = combined_control(ctrl, x, v, x_c, zero, zero, ROT[0], ROT[1])
        return zoh_step(x, v, force, mass, dt), (x, v, force / mass, zmp)

    _, (x, v, a, zmp) = jax.lax.scan(step, (x0 + zero, v0 + zero), None, length=n_steps)
    return x, v, a, zmp


def mapped(mapping: Mapping, x: Array, v: Array, a: Array) -> tuple[Array, Array, Array]:
    """(q_ref, q̇_ref, q̈_ref), each (n, 4) [rad, rad/s, rad/s²], of the CoM trajectory
    x, ẋ, ẍ (n,) [m, m/s, m/s²] through ``mapping``."""
    return jax.vmap(lambda xi, vi, ai: map_com(mapping, xi, vi, ai))(x, v, a)
