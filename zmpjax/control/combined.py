"""Combined LQR / ZMP-limit-force controller of the cart (thesis §2.2, Fig. 2.4).

SPEC §2.3: LQR tracking (eq. 2.5) while the tracking error (e, ė) lies in the
LQR basin computed for the RoT half-width reduced by the LQR margin
(20 %, thesis Fig. 2.6b); otherwise the ZMP-limit force (eq. 2.18) toward
the RoT limit on the side of the error's divergent component e + ė/ω
(ahead → the front limit, which decelerates). The choice is made afresh at
every control sample, so the controller returns to LQR as soon as the error
re-enters the reduced basin.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.lqr import lqr_zmp_peak
from zmpjax.control.zmp_limit import omega, zmp_limit_force

GRAVITY = 9.81


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CombinedController:
    """Parameters of the combined controller (all traced scalars, SI units).

    mass [kg], com_height [m], Kp [N/m], Kd [N s/m], lqr_xi_lim [m]: the
    ZMP-error bound defining the (reduced) LQR basin.
    """

    mass: Array
    com_height: Array
    Kp: Array
    Kd: Array
    lqr_xi_lim: Array


def combined_force(
    ctrl: CombinedController,
    x: Array,
    x_dot: Array,
    x_ref: Array,
    x_dot_ref: Array,
    x_ddot_ref: Array,
    lower: Array,
    upper: Array,
) -> tuple[Array, Array]:
    """Force [N] and ZMP-limit flag for cart state (x, ẋ) and reference (x, ẋ, ẍ)_ref.

    lower/upper: RoT bounds [m] the ZMP-limit force pushes the ZMP onto.
    Broadcasts over arrays of states.
    """
    e = x - x_ref
    e_dot = x_dot - x_dot_ref
    peak = lqr_zmp_peak(e, e_dot, ctrl.com_height, ctrl.mass, ctrl.Kp, ctrl.Kd)
    limit_mode = peak > ctrl.lqr_xi_lim
    f_lqr = -ctrl.Kp * e - ctrl.Kd * e_dot + ctrl.mass * x_ddot_ref
    divergent = e + e_dot / omega(ctrl.com_height)
    xi_lim = jnp.where(divergent > 0, upper, lower)
    f_limit = zmp_limit_force(x, xi_lim, ctrl.com_height, ctrl.mass)
    return jnp.where(limit_mode, f_limit, f_lqr), limit_mode
