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

The controller of the protocol (:func:`init`, :func:`step`) picks the limit
opposing the push once, at its first sample, by the sign of the divergent
component e + ė/ω of the tracking error, and holds it (its state): alone, the
law stops the CoM and lets it fall back (thesis Fig. 2.3). As a stabiliser of the
cart scenarios (``controller`` ``zmp_limit``) it is :data:`SPEC`.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.registry import StabiliserInput, StabiliserSpec
from zmpjax.params import check_arg

_POS = dict(low=0.0, low_open=True)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class ZMPLimitController:
    """ZMP-limit force control (traced scalars): mass [kg], com_height [m], gravity [m/s²]."""

    mass: Array
    com_height: Array
    gravity: Array


def init(ctrl: ZMPLimitController, x0: tuple[Array, Array]) -> Array:
    """Controller protocol (:mod:`zmpjax.sim.protocol`): the held side, 0 (not chosen yet);
    shaped like x0's position (one per run)."""
    return jnp.zeros_like(x0[0], jnp.int32)


def step(ctrl: ZMPLimitController, side: Array, x: tuple[Array, Array], ref) -> tuple:
    """Force [N] of eq. 2.18 putting the ZMP on the held RoT limit, for x = (x [m], ẋ [m/s]).

    ref: this sample's :class:`zmpjax.sim.cart.CartReference` (states (3,), lower,
    upper [m]). The side (+1: upper, −1: lower) is chosen at the first sample by the
    sign of e + ė/ω and held. Returns (force, side, {"zmp": the limit, "limit": True}).
    """
    pos, vel = x
    r = ref.states
    ahead = (pos - r[0]) + (vel - r[1]) / omega(ctrl.com_height, ctrl.gravity) > 0
    side = jnp.where(side == 0, jnp.where(ahead, 1, -1), side)
    xi_lim = jnp.where(side > 0, ref.upper, ref.lower)
    force = zmp_limit_force(pos, xi_lim, ctrl.com_height, ctrl.mass, ctrl.gravity)
    return force, side, dict(zmp=xi_lim, limit=jnp.ones_like(pos, bool))


def omega(com_height: Array, gravity: Array) -> Array:
    """Natural frequency √(g/z_c) [1/s] of the linear inverted pendulum: com_height z_c [m],
    gravity g [m/s²] (broadcast)."""
    return jnp.sqrt(gravity / com_height)


def zmp_limit_force(
    x: Array, xi_lim: Array, com_height: Array, mass: Array, gravity: Array
) -> Array:
    """Force [N] that puts the ZMP exactly on xi_lim (eq. 2.18)."""
    return mass * gravity * (x - xi_lim) / com_height


def capture_point(x: Array, x_dot: Array, com_height: Array, gravity: Array) -> Array:
    """Instantaneous capture point x + ẋ/ω [m] of the state x [m], ẋ [m/s], com_height z_c
    [m], gravity g [m/s²] (broadcast; concrete arguments checked: finite, z_c, g > 0)."""
    _check_state("capture_point", x, x_dot, com_height, gravity)
    return _finite("capture_point", x + x_dot / omega(com_height, gravity))


def in_zmp_limit_basin(
    x: Array, x_dot: Array, com_height: Array, xi_neg: Array, xi_pos: Array, gravity: Array
) -> Array:
    """True inside the ZMP-limit basin of eq. 2.25 for the RoT [xi_neg, xi_pos] [m]
    (broadcasts; concrete arguments checked: finite, z_c, g > 0, xi_neg <= xi_pos)."""
    _check_state("in_zmp_limit_basin", x, x_dot, com_height, gravity)
    _check_rot("in_zmp_limit_basin", xi_neg, xi_pos)
    w = omega(com_height, gravity)
    return (x_dot > w * (xi_neg - x)) & (x_dot < w * (xi_pos - x))


def max_single_support_impulse(
    com_height: Array,
    xi_neg: Array,
    xi_pos: Array,
    mass: Array,
    gravity: Array,
    x0: Array = 0.0,
) -> Array:
    """Largest impulse [kg m/s] admissible in either direction from rest at x0 [m]
    (Fig. 2.5): m ω min(ξ_pos − x0, x0 − ξ_neg), ω = √(g/z_c), for the RoT
    [xi_neg, xi_pos] [m], mass m [kg], gravity g [m/s²] (broadcasts).

    Concrete arguments are checked (finite; z_c, m, g > 0; xi_neg <= x0 <= xi_pos: from
    outside the RoT no impulse is admissible): one ValueError or TypeError naming the
    argument otherwise."""
    where = "max_single_support_impulse"
    check_arg(where, "com_height", com_height, unit="m", **_POS)
    check_arg(where, "mass", mass, unit="kg", **_POS)
    check_arg(where, "gravity", gravity, unit="m/s²", **_POS)
    lo, hi = _check_rot(where, xi_neg, xi_pos)
    x = check_arg(where, "x0", x0, unit="m")
    if x is not None and lo is not None and hi is not None:
        outside = (x < lo) | (x > hi)
        if np.any(outside):
            i = np.unravel_index(np.argmax(outside), outside.shape)
            xb, lb, hb = (np.broadcast_to(a, outside.shape)[i] for a in (x, lo, hi))
            raise ValueError(
                f"{where}: x0 = {xb:g} m is outside the RoT [xi_neg, xi_pos] = "
                f"[{lb:g}, {hb:g}] m; allowed: xi_neg <= x0 <= xi_pos"
            )
    p_max = mass * omega(com_height, gravity) * jnp.minimum(xi_pos - x0, x0 - xi_neg)
    return _finite(where, p_max)


def _finite(where: str, out: Array) -> Array:
    """out, after a ValueError where it is concrete and not finite (an overflow)."""
    if not isinstance(out, jax.core.Tracer) and not bool(jnp.all(jnp.isfinite(out))):
        raise ValueError(f"{where}: the result overflows float; its arguments are too far apart")
    return out


def _check_state(where: str, x, x_dot, com_height, gravity) -> None:
    check_arg(where, "x", x, unit="m")
    check_arg(where, "x_dot", x_dot, unit="m/s")
    check_arg(where, "com_height", com_height, unit="m", **_POS)
    check_arg(where, "gravity", gravity, unit="m/s²", **_POS)


def _check_rot(where: str, xi_neg, xi_pos) -> tuple[np.ndarray | None, np.ndarray | None]:
    lo = check_arg(where, "xi_neg", xi_neg, unit="m")
    hi = check_arg(where, "xi_pos", xi_pos, unit="m")
    if lo is not None and hi is not None:
        try:
            bad = np.asarray(lo > hi)
        except ValueError:
            raise ValueError(
                f"{where}: xi_neg {lo.shape} and xi_pos {hi.shape} do not broadcast"
            ) from None
        if np.any(bad):
            i = np.unravel_index(np.argmax(bad), bad.shape)
            lb, hb = (np.broadcast_to(a, bad.shape)[i] for a in (lo, hi))
            raise ValueError(
                f"{where}: xi_neg = {lb:g} m is above xi_pos = {hb:g} m; allowed: "
                "xi_neg <= xi_pos (the RoT's lower and upper limits)"
            )
    return lo, hi


def make(i: StabiliserInput) -> ZMPLimitController:
    """The ZMP-limit force controller of a configuration (eq. 2.18: model constants only)."""
    return ZMPLimitController(i.model.mass, i.model.com_height, i.model.gravity)


SPEC = StabiliserSpec(
    "zmp_limit", init, step, make, doc="ZMP-limit force alone (thesis eq. 2.18-2.25)"
)
"""ZMP-limit force control as a stabiliser (:data:`zmpjax.control.registry.STABILISERS`)."""
