"""Combined LQR / ZMP-limit-force controller of the cart (thesis §2.2, Fig. 2.4).

SPEC §2.3: LQR tracking (eq. 2.5) while the tracking error (e, ė) lies in the
LQR basin computed for the RoT reduced by the LQR margin (20 %, thesis
Fig. 2.6b); otherwise the ZMP-limit force (eq. 2.18) toward
the RoT limit on the side of the error's divergent component e + ė/ω
(ahead → the front limit, which decelerates). The choice is made afresh at
every control sample, so the controller returns to LQR as soon as the error
re-enters the reduced basin.

Which basin (``lqr_basin``):

* ``symmetric`` (the thesis's): |ξ_e(t)| ≤ (1 − margin)·r for all t, r the RoT
  half-width — the single-support basin of Appendix A, used everywhere;
* ``region`` (default): the predicted ZMP p_plan + ξ_e(t), p_plan = x_ref −
  (z_c/g) ẍ_ref the reference's own ZMP, stays inside the *current* RoT
  shrunk by margin·r on each side. It equals ``symmetric`` when the planned
  ZMP is at the foot centre of a single support, and stays correct when it
  is not (a CoM standing off-centre, the double-support hull), where the
  symmetric basin lets LQR drive the ZMP out of the RoT.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.lqr import lqr_zmp_extremes
from zmpjax.control.zmp_limit import omega, zmp_limit_force

GRAVITY = 9.81
LQR_BASINS = ("region", "symmetric")


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CombinedController:
    """Parameters of the combined controller (all traced scalars, SI units).

    mass [kg], com_height [m], Kp [N/m], Kd [N s/m], lqr_xi_lim [m]: the
    ZMP-error bound of the symmetric basin, (1 − margin)·r; lqr_shrink [m]:
    margin·r, the RoT reduction of the region basin; region_basin: bool,
    True for the ``region`` basin (module docstring).
    """

    mass: Array
    com_height: Array
    Kp: Array
    Kd: Array
    lqr_xi_lim: Array
    lqr_shrink: Array = 0.0
    region_basin: Array = False
    gravity: Array = GRAVITY


def combined_control(
    ctrl: CombinedController,
    x: Array,
    x_dot: Array,
    x_ref: Array,
    x_dot_ref: Array,
    x_ddot_ref: Array,
    lower: Array,
    upper: Array,
) -> tuple[Array, Array, Array]:
    """Force [N], ZMP-limit flag and the resulting ZMP [m] for cart state (x, ẋ).

    Reference (x, ẋ, ẍ)_ref; lower/upper: RoT bounds [m] the ZMP-limit force
    pushes the ZMP onto. In ZMP-limit mode the ZMP *is* that bound (eq. 2.18
    by construction); returning it exactly, rather than x − z_c F/(m g),
    keeps the round-off of a cart that has run far away (|x| ≫ 1 m) out of
    the ZMP-exit test. Broadcasts over arrays of states.
    """
    e = x - x_ref
    e_dot = x_dot - x_dot_ref
    err_lo, err_hi = lqr_zmp_extremes(e, e_dot, ctrl.com_height, ctrl.mass, ctrl.Kp, ctrl.Kd)
    p_plan = x_ref - ctrl.com_height / ctrl.gravity * x_ddot_ref
    allowed_hi = jnp.where(ctrl.region_basin, upper - p_plan - ctrl.lqr_shrink, ctrl.lqr_xi_lim)
    allowed_lo = jnp.where(ctrl.region_basin, lower - p_plan + ctrl.lqr_shrink, -ctrl.lqr_xi_lim)
    limit_mode = (err_hi > allowed_hi) | (err_lo < allowed_lo)
    f_lqr = -ctrl.Kp * e - ctrl.Kd * e_dot + ctrl.mass * x_ddot_ref
    divergent = e + e_dot / omega(ctrl.com_height, ctrl.gravity)
    xi_lim = jnp.where(divergent > 0, upper, lower)
    f_limit = zmp_limit_force(x, xi_lim, ctrl.com_height, ctrl.mass, ctrl.gravity)
    force = jnp.where(limit_mode, f_limit, f_lqr)
    zmp_lqr = x - ctrl.com_height * f_lqr / (ctrl.mass * ctrl.gravity)
    return force, limit_mode, jnp.where(limit_mode, xi_lim, zmp_lqr)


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
    """Force [N] and ZMP-limit flag of :func:`combined_control`."""
    force, limit_mode, _ = combined_control(
        ctrl, x, x_dot, x_ref, x_dot_ref, x_ddot_ref, lower, upper
    )
    return force, limit_mode
