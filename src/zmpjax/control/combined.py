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

As a stabiliser (``controller`` ``combined``, the cart scenarios' default and the push
test's) it is :data:`SPEC`: :func:`make` folds the law, its reference carries the
allowed band (:func:`allowed_band`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.config import cart_defaults
from zmpjax.control.lqr import ExtremesCoeffs, extremes_coeffs, extremes_from, lqr_gains
from zmpjax.control.registry import StabiliserInput, StabiliserSpec
from zmpjax.control.zmp_limit import omega
from zmpjax.params import category_names, param


class LQRBasin(IntEnum):
    """The ``lqr_basin`` codes (module docstring)."""

    REGION = 0
    SYMMETRIC = 1


LQR_BASINS = category_names(LQRBasin)
_D = cart_defaults()


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class LQRTuning:
    """Tuning of the combined controller's LQR part (thesis eq. 2.9, Fig. 2.6b); sweep
    columns ``lqr_<field>`` (``group(LQRTuning, prefix="lqr_")``). Traced scalars."""

    margin: Array = param(
        _D["lqr_margin"], "", "LQR RoT reduction", low=0.0, high=1.0, high_open=True
    )
    Q_pos: Array = param(_D["lqr_Q_pos"], "", "LQR position weight", low=0.0, low_open=True)
    Q_vel: Array = param(_D["lqr_Q_vel"], "", "LQR velocity weight", low=0.0)
    R: Array = param(_D["lqr_R"], "", "LQR force weight", low=0.0, low_open=True)
    basin: Array = param(_D["lqr_basin"], "", "LQR basin definition", choices=LQR_BASINS)

    def __post_init__(self):
        if isinstance(self.basin, str):  # the declared default is the category's name
            object.__setattr__(self, "basin", LQR_BASINS.index(self.basin))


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
    lqr_shrink: Array
    region_basin: Array
    gravity: Array


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CombinedLaw:
    """:class:`CombinedController` folded into the constants of the control law.

    Computed once per configuration outside the time loop (:func:`combined_law`),
    so the per-sample work is multiply-adds, one exp, one sqrt and two divisions
    (:func:`zmpjax.control.lqr.extremes_from`). c = z_c/g; zmp_gain = z_c/(m g);
    limit_gain = m g/z_c (eq. 2.18); inv_omega = 1/ω.
    """

    extremes: ExtremesCoeffs
    Kp: Array
    Kd: Array
    mass: Array
    c: Array
    zmp_gain: Array
    limit_gain: Array
    inv_omega: Array
    lqr_xi_lim: Array
    lqr_shrink: Array
    region_basin: Array


def combined_controller(model, lqr: LQRTuning, rot_half_width: Array) -> CombinedController:
    """The combined controller of a cart model and its LQR tuning.

    model: :class:`zmpjax.models.cart_table.CartModel` (mass [kg], com_height [m],
    gravity [m/s²]); lqr: :class:`LQRTuning`; rot_half_width: r [m] of the foot's RoT,
    which the LQR margin reduces. Broadcasts over batched fields.
    """
    Kp, Kd = lqr_gains(model.mass, (lqr.Q_pos, lqr.Q_vel), lqr.R)
    r = rot_half_width
    return CombinedController(
        model.mass,
        model.com_height,
        Kp,
        Kd,
        (1.0 - lqr.margin) * r,
        lqr.margin * r,
        lqr.basin == LQRBasin.REGION,
        model.gravity,
    )


def combined_law(ctrl: CombinedController) -> CombinedLaw:
    """The constants of :func:`combined_control` for ``ctrl``."""
    mg = ctrl.mass * ctrl.gravity
    return CombinedLaw(
        extremes=extremes_coeffs(ctrl.com_height, ctrl.mass, ctrl.Kp, ctrl.Kd, ctrl.gravity),
        Kp=ctrl.Kp,
        Kd=ctrl.Kd,
        mass=ctrl.mass,
        c=ctrl.com_height / ctrl.gravity,
        zmp_gain=ctrl.com_height / mg,
        limit_gain=mg / ctrl.com_height,
        inv_omega=1.0 / omega(ctrl.com_height, ctrl.gravity),
        lqr_xi_lim=ctrl.lqr_xi_lim,
        lqr_shrink=ctrl.lqr_shrink,
        region_basin=ctrl.region_basin,
    )


def allowed_band(
    law: CombinedLaw, x_ref: Array, x_ddot_ref: Array, lower: Array, upper: Array
) -> tuple[Array, Array]:
    """(low, high) bounds on the ZMP error ξ_e the LQR may reach (module docstring).

    Depends on the reference and the RoT only, so a simulation computes it for
    every sample ahead of the time loop.
    """
    p_plan = x_ref - law.c * x_ddot_ref
    hi = jnp.where(law.region_basin, upper - p_plan - law.lqr_shrink, law.lqr_xi_lim)
    lo = jnp.where(law.region_basin, lower - p_plan + law.lqr_shrink, -law.lqr_xi_lim)
    return lo, hi


def limit_mode(law: CombinedLaw, e: Array, e_dot: Array, band: tuple[Array, Array]) -> Array:
    """True where the error (e, ė) lies outside the LQR basin of the allowed ``band``."""
    err_lo, err_hi = extremes_from(law.extremes, e, e_dot)
    return (err_hi > band[1]) | (err_lo < band[0])


def apply_law(
    law: CombinedLaw,
    mode: Array,
    x: Array,
    e: Array,
    e_dot: Array,
    x_ddot_ref: Array,
    lower: Array,
    upper: Array,
) -> tuple[Array, Array]:
    """Force [N] and ZMP [m] in the given mode (True: ZMP limit), for CoM x and error (e, ė)."""
    f_lqr = -law.Kp * e - law.Kd * e_dot + law.mass * x_ddot_ref
    xi_lim = jnp.where(e + e_dot * law.inv_omega > 0, upper, lower)
    f_limit = law.limit_gain * (x - xi_lim)
    force = jnp.where(mode, f_limit, f_lqr)
    return force, jnp.where(mode, xi_lim, x - law.zmp_gain * f_lqr)


def _materialise(mode: Array) -> Array:
    """``mode`` unchanged, computed once per sample.

    XLA:CPU copies a cheap producer into each of its consumers' loops; the
    ZMP-limit mode has four in a rollout (position, velocity, margin, limit
    time), so its ~100-op computation ran four times per sample. A square root
    (exact on 0/1) counts as expensive, which XLA does not duplicate: the mode
    is then stored once (cart_walking: 913 → 622 HLO ops per lane and sample,
    measured; benchmarks/RESULTS.md).
    """
    return jnp.sqrt(mode.astype(jnp.float64)) > 0.5


def init(law: CombinedLaw, x0: tuple[Array, Array]) -> tuple:
    """Controller protocol (:mod:`zmpjax.sim.protocol`): stateless, ``()``.

    The mode is chosen afresh at every sample (module docstring)."""
    return ()


def step(law: CombinedLaw, cstate: tuple, x: tuple[Array, Array], ref) -> tuple:
    """Controller protocol step: force [N] for the cart state x = (x [m], ẋ [m/s]).

    law: :func:`combined_law` of the controller (folded once per configuration).
    ref: this sample's :class:`zmpjax.sim.cart.CartReference` (states (3,) [x, ẋ, ẍ]
    [m, m/s, m/s²], lower/upper [m], band: :func:`allowed_band`). Broadcasts over
    runs. Returns (force, cstate, {"zmp": ZMP [m], "limit": ZMP-limit mode}).
    """
    pos, vel = x
    r = ref.states
    e, e_dot = pos - r[0], vel - r[1]
    mode = _materialise(limit_mode(law, e, e_dot, ref.band))
    force, zmp = apply_law(law, mode, pos, e, e_dot, r[2], ref.lower, ref.upper)
    return force, cstate, dict(zmp=zmp, limit=mode)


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
    the ZMP-exit test. Broadcasts over arrays of states. A time loop should
    build :func:`combined_law` once and call :func:`limit_mode` and
    :func:`apply_law` (as :func:`step` does in :func:`zmpjax.sim.cart.rollout`).
    """
    law = combined_law(ctrl)
    e = x - x_ref
    e_dot = x_dot - x_dot_ref
    mode = limit_mode(law, e, e_dot, allowed_band(law, x_ref, x_ddot_ref, lower, upper))
    force, zmp = apply_law(law, mode, x, e, e_dot, x_ddot_ref, lower, upper)
    return force, mode, zmp


def make(i: StabiliserInput) -> CombinedLaw:
    """The combined controller of a configuration, folded into its law (:func:`combined_law`)."""
    return combined_law(combined_controller(i.model, i.lqr, i.rot_half_width))


SPEC = StabiliserSpec(
    "combined",
    init,
    step,
    make,
    band=allowed_band,
    doc="LQR inside its reduced basin, else the ZMP-limit force (thesis §2.2, Fig. 2.4)",
)
"""The combined controller as a stabiliser (:data:`zmpjax.control.registry.STABILISERS`):
its reference carries the allowed band (:func:`allowed_band`)."""
