"""LQR tracking of the cart and its basin of attraction in closed form.

Thesis §2.2.1, eq. 2.5–2.17; SPEC §2.3.

Plant ẍ = F/m. Continuous LQR on A = [[0, 1], [0, 0]], B = [0, 1/m] with
Q = diag(q_x, q_v), R = r (eq. 2.9) has the closed-form Riccati solution

    p12 = m √(q_x r),   p22 = m √(r (q_v + 2 p12)),
    K_p = √(q_x / r),   K_d = √((q_v + 2 m √(q_x r)) / r),

so K_p = 1000, K_d ≈ 419.6 for Table 2.1 (ζ ≈ 0.707, ω_n ≈ 3.37 rad/s).
Law (eq. 2.5): F = K_p (x_ref − x) + K_d (ẋ_ref − ẋ) + m ẍ_ref.

The closed-loop ZMP error of an error state (e, ė) (eq. 2.8, 2.12–2.13)

    ξ_e(t) = e(t) − (z_c/g) ë(t) = e^{−σt} (a cos ω_d t + b sin ω_d t),
    σ = ζω_n,  a = ξ_e(0) = (1 + z_c K_p/(m g)) e + (z_c K_d/(m g)) ė,
    b = (ξ̇_e(0) + σ a)/ω_d

is a damped sinusoid, so max_{t≥0} |ξ_e| is attained at t = 0 or at its first
positive extremum t* (later extrema shrink by e^{−σπ/ω_d} each). The LQR
basin (Appendix A) is {(e, ė): max_t |ξ_e(t)| ≤ ξ_lim}. The thesis's explicit
polar construction is in :mod:`zmpjax.control.basins`.

As a stabiliser of the cart scenarios (``controller`` ``lqr``) it is :data:`SPEC`, its
gains made by :func:`make` from the ``lqr_*`` weights.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.registry import StabiliserInput, StabiliserSpec
from zmpjax.models.cart_table import cart_zmp
from zmpjax.params import check_arg, traced

_POS = dict(low=0.0, low_open=True)

# Cephes atan: rational approximation on [0, 0.66] after range reduction, |error| < 2e-16
_ATAN_P = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
_ATAN_Q = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)
_MOREBITS = 6.123233995736765886130e-17
_T3P8 = 2.41421356237309504880


def _atan_abs(ay: Array, ax: Array) -> Array:
    """atan(ay/ax) ∈ [0, π/2] for ay, ax ≥ 0 (ax = 0 allowed), Cephes ``atan.c``.

    The range reduction (ratio > tan 3π/8: π/2 − atan(ax/ay); ratio > 0.66:
    π/4 + atan((ay − ax)/(ay + ax))) is applied to the numerator and denominator
    before the one division, so the whole costs two divisions and no libm call.
    """
    big = ay > _T3P8 * ax
    mid = (ay > 0.66 * ax) & ~big
    num = jnp.where(big, -ax, jnp.where(mid, ay - ax, ay))
    den = jnp.where(big, ay, jnp.where(mid, ay + ax, ax))
    xr = num / jnp.where(den == 0, 1.0, den)
    y0 = jnp.where(big, jnp.pi / 2, jnp.where(mid, jnp.pi / 4, 0.0))
    z = xr * xr
    p = (((_ATAN_P[0] * z + _ATAN_P[1]) * z + _ATAN_P[2]) * z + _ATAN_P[3]) * z + _ATAN_P[4]
    q = ((((z + _ATAN_Q[0]) * z + _ATAN_Q[1]) * z + _ATAN_Q[2]) * z + _ATAN_Q[3]) * z + _ATAN_Q[4]
    r = xr * (z * p / q) + xr
    r = r + jnp.where(big, _MOREBITS, jnp.where(mid, 0.5 * _MOREBITS, 0.0))
    return y0 + r


def atan2(y: Array, x: Array) -> Array:
    """Four-quadrant arctangent in (−π, π], same convention as ``jnp.arctan2``, libm-free."""
    t = _atan_abs(jnp.abs(y), jnp.abs(x))
    t = jnp.where(x < 0, jnp.pi - t, t)
    return jnp.where(y < 0, -t, t)


def atan_ratio(y: Array, x: Array) -> Array:
    """atan(y/x) ∈ [−π/2, π/2] without forming y/x (x = 0 gives ±π/2), libm-free."""
    t = _atan_abs(jnp.abs(y), jnp.abs(x))
    return jnp.where((y < 0) != (x < 0), -t, t)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class LQRController:
    """LQR tracking of eq. 2.5 (traced scalars): mass [kg], com_height [m], Kp [N/m],
    Kd [N s/m], gravity [m/s²] (the last two for the ZMP it reports)."""

    mass: Array
    com_height: Array
    Kp: Array
    Kd: Array
    gravity: Array


def init(ctrl: LQRController, x0: tuple[Array, Array]) -> tuple:
    """Controller protocol (:mod:`zmpjax.sim.protocol`): LQR tracking is stateless, ``()``."""
    return ()


def step(ctrl: LQRController, cstate: tuple, x: tuple[Array, Array], ref) -> tuple:
    """Force F = K_p (x_ref − x) + K_d (ẋ_ref − ẋ) + m ẍ_ref [N] (eq. 2.5) for x = (x, ẋ).

    ref: this sample's reference with ``states`` (3,) [x, ẋ, ẍ]
    (:class:`zmpjax.sim.cart.CartReference`). Broadcasts over runs. Returns
    (force, cstate, {"zmp": x − z_c F/(m g) [m], "limit": False}).
    """
    pos, vel = x
    r = ref.states
    force = -ctrl.Kp * (pos - r[0]) - ctrl.Kd * (vel - r[1]) + ctrl.mass * r[2]
    zmp = cart_zmp(pos, force, ctrl.com_height, ctrl.mass, ctrl.gravity)
    return force, cstate, dict(zmp=zmp, limit=jnp.zeros_like(pos, bool))


def lqr_gains(mass: Array, Q: tuple, R: Array) -> tuple[Array, Array]:
    """(K_p [N/m], K_d [N s/m]) of the continuous LQR of eq. 2.9, closed form: mass m [kg],
    Q = (q_x, q_v) the position and velocity weights, R the force weight (broadcast).

    Concrete arguments are checked (mass, q_x, R > 0 and q_v >= 0, finite; Q a pair; the
    gains finite): one ValueError or TypeError naming the argument otherwise."""
    where = "lqr_gains"
    if not traced(Q):
        if isinstance(Q, str | bytes) or not hasattr(Q, "__len__") or len(Q) != 2:
            raise TypeError(
                f"{where}: Q must be a pair (q_x, q_v) of weights, got {type(Q).__name__}"
            )
    qx, qv = Q
    check_arg(where, "mass", mass, unit="kg", **_POS)
    check_arg(where, "Q[0] (q_x)", qx, **_POS)
    check_arg(where, "Q[1] (q_v)", qv, low=0.0)
    check_arg(where, "R", R, **_POS)
    Kp = jnp.sqrt(qx / R)
    Kd = jnp.sqrt((qv + 2.0 * mass * jnp.sqrt(qx * R)) / R)
    if not traced(Kp, Kd) and not bool(jnp.all(jnp.isfinite(Kp)) & jnp.all(jnp.isfinite(Kd))):
        raise ValueError(f"{where}: the gains overflow float for Q = {Q!r}, R = {R!r}")
    return Kp, Kd


def _check_loop(where: str, com_height, mass, Kp, Kd, gravity) -> None:
    """Concrete closed-loop arguments of the basin functions: positive and finite, and an
    under-damped loop (ζ < 1, which the closed form assumes)."""
    check_arg(where, "com_height", com_height, unit="m", **_POS)
    m = check_arg(where, "mass", mass, unit="kg", **_POS)
    kp = check_arg(where, "Kp", Kp, unit="N/m", **_POS)
    kd = check_arg(where, "Kd", Kd, unit="N s/m", **_POS)
    check_arg(where, "gravity", gravity, unit="m/s²", **_POS)
    if m is not None and kp is not None and kd is not None:
        zeta = np.max(kd / (2.0 * np.sqrt(kp * m)))
        if not zeta < 1.0:
            raise ValueError(
                f"{where}: Kd over-damps the loop with Kp and mass (ζ = Kd/(2√(Kp mass)) = "
                f"{zeta:.3g}); the closed form needs an under-damped loop, ζ < 1 (eq. 2.9's "
                "gains have 0.707)"
            )


def _check_state(where: str, e, e_dot) -> None:
    check_arg(where, "e", e, unit="m")
    check_arg(where, "e_dot", e_dot, unit="m/s")


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class ExtremesCoeffs:
    """Constants of :func:`lqr_zmp_extremes` for one closed loop, computed once.

    ξ_e(0) = a, and b and the phase components c1 = ξ̇_e(0), c2 = −(σ b + ω_d a)
    are linear in (e, ė): x = x_e e + x_ed ė. amp = √(1 − ζ²), decay = e^{−σπ/ω_d}
    (the ratio of consecutive extrema), rate = σ/ω_d.
    """

    a_e: Array
    a_ed: Array
    b_e: Array
    b_ed: Array
    c1_e: Array
    c1_ed: Array
    c2_e: Array
    c2_ed: Array
    amp: Array
    decay: Array
    rate: Array


def extremes_coeffs(
    com_height: Array, mass: Array, Kp: Array, Kd: Array, gravity: Array
) -> ExtremesCoeffs:
    """:class:`ExtremesCoeffs` of the closed loop ë = −(K_p e + K_d ė)/m."""
    wn = jnp.sqrt(Kp / mass)
    zeta = Kd / (2.0 * jnp.sqrt(Kp * mass))
    sigma = zeta * wn
    wd = wn * jnp.sqrt(1.0 - zeta**2)
    c = com_height / gravity
    # ë = −(Kp e + Kd ė)/m,  d⃛e = −(Kp ė + Kd ë)/m;  a = e − c ë,  ȧ = ė − c d⃛e
    a_e, a_ed = 1.0 + c * Kp / mass, c * Kd / mass
    ad_e = -c * Kd * Kp / mass**2
    ad_ed = 1.0 - c * (Kd**2 / mass**2 - Kp / mass)
    b_e, b_ed = (ad_e + sigma * a_e) / wd, (ad_ed + sigma * a_ed) / wd
    return ExtremesCoeffs(
        a_e=a_e,
        a_ed=a_ed,
        b_e=b_e,
        b_ed=b_ed,
        c1_e=ad_e,
        c1_ed=ad_ed,
        c2_e=-(sigma * b_e + wd * a_e),
        c2_ed=-(sigma * b_ed + wd * a_ed),
        amp=jnp.sqrt(1.0 - zeta**2),
        decay=jnp.exp(-sigma * jnp.pi / wd),
        rate=sigma / wd,
    )


def extremes_from(co: ExtremesCoeffs, e: Array, e_dot: Array) -> tuple[Array, Array]:
    """(min, max) over t ≥ 0 of ξ_e(t) from (e, ė) with precomputed :class:`ExtremesCoeffs`.

    ξ_e = ρ e^{−σt} cos(ω_d t − φ) has its extrema where cos(·) = ±√(1 − ζ²), the
    first at t* = phase/ω_d with phase ∈ (0, π] the angle of dξ/dt ∝ cos(ω_d t − ψ),
    ψ = atan2(c2, c1), crossing zero: phase = (ψ + π/2) mod π = π/2 + atan(c2/c1).
    No mod, one exp, one sqrt, two divisions: XLA on the CPU calls scalar libm
    for cos/sin/atan2/fmod (~20 ns each).
    """
    a = co.a_e * e + co.a_ed * e_dot
    b = co.b_e * e + co.b_ed * e_dot
    c1 = co.c1_e * e + co.c1_ed * e_dot
    c2 = co.c2_e * e + co.c2_ed * e_dot
    phase = jnp.pi / 2 + atan_ratio(c2, c1)
    phase = jnp.where(phase <= 0.0, jnp.pi, phase)
    rho = jnp.sqrt(a * a + b * b)
    first = jnp.where(c1 >= 0, co.amp, -co.amp) * rho * jnp.exp(-co.rate * phase)
    second = -co.decay * first
    lo = jnp.minimum(a, jnp.minimum(first, second))
    hi = jnp.maximum(a, jnp.maximum(first, second))
    return lo, hi


def lqr_zmp_extremes(
    e: Array,
    e_dot: Array,
    com_height: Array,
    mass: Array,
    Kp: Array,
    Kd: Array,
    gravity: Array,
) -> tuple[Array, Array]:
    """(min, max) over t ≥ 0 of the LQR-controlled ZMP error ξ_e(t) [m] from (e [m], ė [m/s]).

    com_height z_c [m], mass m [kg], gains K_p [N/m], K_d [N s/m] (:func:`lqr_gains`),
    gravity g [m/s²]. The extremes lie among ξ_e(0) and the first two extrema t*,
    t* + π/ω_d (which have opposite signs; later ones shrink by e^{−σπ/ω_d} each).
    Broadcasts over array inputs. Assumes an under-damped closed loop (ζ < 1), true
    for eq. 2.9. Concrete arguments are checked (finite; z_c, m, K_p, K_d, g > 0; ζ < 1).
    """
    return _extremes("lqr_zmp_extremes", e, e_dot, com_height, mass, Kp, Kd, gravity)


def _extremes(where: str, e, e_dot, com_height, mass, Kp, Kd, gravity) -> tuple[Array, Array]:
    _check_state(where, e, e_dot)
    _check_loop(where, com_height, mass, Kp, Kd, gravity)
    lo, hi = extremes_from(extremes_coeffs(com_height, mass, Kp, Kd, gravity), e, e_dot)
    if not traced(lo, hi) and not bool(jnp.all(jnp.isfinite(lo)) & jnp.all(jnp.isfinite(hi))):
        raise ValueError(
            f"{where}: the ZMP error overflows float: e, e_dot, com_height, mass, Kp, Kd "
            "and gravity are too far apart in magnitude"
        )
    return lo, hi


def lqr_zmp_peak(
    e: Array,
    e_dot: Array,
    com_height: Array,
    mass: Array,
    Kp: Array,
    Kd: Array,
    gravity: Array,
) -> Array:
    """max_{t ≥ 0} |ξ_e(t)| [m] of the LQR-controlled error from (e [m], ė [m/s]) (broadcasts;
    arguments, and their checks, as :func:`lqr_zmp_extremes`)."""
    return _peak("lqr_zmp_peak", e, e_dot, com_height, mass, Kp, Kd, gravity)


def _peak(where: str, *args) -> Array:
    lo, hi = _extremes(where, *args)
    return jnp.maximum(-lo, hi)


def in_lqr_basin(
    e: Array,
    e_dot: Array,
    com_height: Array,
    xi_lim: Array,
    mass: Array,
    Kp: Array,
    Kd: Array,
    gravity: Array,
) -> Array:
    """True where the LQR keeps the ZMP error within ±xi_lim [m] for all t ≥ 0 (closed form;
    arguments, and their checks, as :func:`lqr_zmp_extremes`; xi_lim >= 0, finite)."""
    check_arg("in_lqr_basin", "xi_lim", xi_lim, unit="m", low=0.0)
    return _peak("in_lqr_basin", e, e_dot, com_height, mass, Kp, Kd, gravity) <= xi_lim


def make(i: StabiliserInput) -> LQRController:
    """The LQR tracker of a configuration: gains of eq. 2.9 from ``i.lqr``'s weights."""
    Kp, Kd = lqr_gains(i.model.mass, (i.lqr.Q_pos, i.lqr.Q_vel), i.lqr.R)
    return LQRController(i.model.mass, i.model.com_height, Kp, Kd, i.model.gravity)


SPEC = StabiliserSpec("lqr", init, step, make, doc="LQR tracking alone (thesis eq. 2.5, 2.9)")
"""LQR tracking as a stabiliser (:data:`zmpjax.control.registry.STABILISERS`)."""
