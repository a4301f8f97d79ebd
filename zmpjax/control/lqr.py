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
"""

from __future__ import annotations

import jax.numpy as jnp
from jax import Array

GRAVITY = 9.81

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


def _atan_positive(x: Array) -> Array:
    """atan(x) for x ≥ 0, elementwise arithmetic only (Cephes ``atan.c``)."""
    big = x > _T3P8
    mid = (x > 0.66) & ~big
    xr = jnp.where(big, -1.0 / jnp.where(big, x, 1.0), jnp.where(mid, (x - 1.0) / (x + 1.0), x))
    y0 = jnp.where(big, jnp.pi / 2, jnp.where(mid, jnp.pi / 4, 0.0))
    z = xr * xr
    num = (((_ATAN_P[0] * z + _ATAN_P[1]) * z + _ATAN_P[2]) * z + _ATAN_P[3]) * z + _ATAN_P[4]
    den = ((((z + _ATAN_Q[0]) * z + _ATAN_Q[1]) * z + _ATAN_Q[2]) * z + _ATAN_Q[3]) * z + _ATAN_Q[4]
    r = xr * (z * num / den) + xr
    r = r + jnp.where(big, _MOREBITS, jnp.where(mid, 0.5 * _MOREBITS, 0.0))
    return y0 + r


def atan2(y: Array, x: Array) -> Array:
    """Four-quadrant arctangent in (−π, π], same convention as ``jnp.arctan2``, libm-free."""
    ax, ay = jnp.abs(x), jnp.abs(y)
    swap = ay > ax
    num = jnp.where(swap, ax, ay)
    den = jnp.where(swap, ay, ax)
    ratio = num / jnp.where(den == 0, 1.0, den)
    t = _atan_positive(ratio)
    t = jnp.where(swap, jnp.pi / 2 - t, t)
    t = jnp.where(x < 0, jnp.pi - t, t)
    return jnp.where(y < 0, -t, t) * jnp.where((x == 0) & (y == 0), 0.0, 1.0)


def lqr_gains(mass: Array = 88.02, Q: tuple = (1.0, 1e-5), R: Array = 1e-6) -> tuple[Array, Array]:
    """(K_p [N/m], K_d [N s/m]) of the continuous LQR of eq. 2.9, closed form."""
    qx, qv = Q
    Kp = jnp.sqrt(qx / R)
    Kd = jnp.sqrt((qv + 2.0 * mass * jnp.sqrt(qx * R)) / R)
    return Kp, Kd


def lqr_zmp_extremes(
    e: Array,
    e_dot: Array,
    com_height: Array = 0.8,
    mass: Array = 88.02,
    Kp: Array | None = None,
    Kd: Array | None = None,
    gravity: float = GRAVITY,
) -> tuple[Array, Array]:
    """(min, max) over t ≥ 0 of the LQR-controlled ZMP error ξ_e(t) [m] from (e [m], ė [m/s]).

    The extremes lie among ξ_e(0) and the first two extrema t*, t* + π/ω_d
    (which have opposite signs; later ones shrink by e^{−σπ/ω_d} each).
    Broadcasts over array inputs. Gains default to :func:`lqr_gains` (mass).
    Assumes an under-damped closed loop (ζ < 1), true for eq. 2.9.
    """
    if Kp is None or Kd is None:
        Kp, Kd = lqr_gains(mass)
    wn = jnp.sqrt(Kp / mass)
    zeta = Kd / (2.0 * jnp.sqrt(Kp * mass))
    sigma = zeta * wn
    wd = wn * jnp.sqrt(1.0 - zeta**2)
    c = com_height / gravity
    # ξ_e = e − c ë with ë = −(Kp e + Kd ė)/m ;  ξ̇_e = ė − c d⃛e, d⃛e = −(Kp ė + Kd ë)/m
    e_ddot = -(Kp * e + Kd * e_dot) / mass
    e_dddot = -(Kp * e_dot + Kd * e_ddot) / mass
    a = e - c * e_ddot
    a_dot = e_dot - c * e_dddot
    b = (a_dot + sigma * a) / wd
    # ξ = ρ e^{−σt} cos(ω_d t − φ); at its extrema cos(·) = ±ω_d/ω_n = ±√(1 − ζ²), so the
    # first extremum is ±ρ √(1 − ζ²) e^{−σ t*}, a maximum iff ξ rises at t = 0. No cos/sin
    # and a polynomial atan2: XLA on the CPU calls scalar libm for those (~20 ns each).
    c1 = wd * b - sigma * a  # ∝ ξ̇(0)
    c2 = -(sigma * b + wd * a)
    psi = atan2(c2, c1)  # dξ/dt ∝ cos(ω_d t − ψ)
    phase = jnp.mod(psi + jnp.pi / 2, jnp.pi)
    phase = jnp.where(phase <= 0.0, jnp.pi, phase)
    t_star = phase / wd
    rho = jnp.sqrt(a * a + b * b)
    first = jnp.where(c1 >= 0, 1.0, -1.0) * rho * jnp.sqrt(1.0 - zeta**2) * jnp.exp(-sigma * t_star)
    second = -jnp.exp(-sigma * jnp.pi / wd) * first
    lo = jnp.minimum(a, jnp.minimum(first, second))
    hi = jnp.maximum(a, jnp.maximum(first, second))
    return lo, hi


def lqr_zmp_peak(
    e: Array,
    e_dot: Array,
    com_height: Array = 0.8,
    mass: Array = 88.02,
    Kp: Array | None = None,
    Kd: Array | None = None,
    gravity: float = GRAVITY,
) -> Array:
    """max_{t ≥ 0} |ξ_e(t)| [m] of the LQR-controlled error from (e [m], ė [m/s]) (broadcasts)."""
    lo, hi = lqr_zmp_extremes(e, e_dot, com_height, mass, Kp, Kd, gravity)
    return jnp.maximum(-lo, hi)


def in_lqr_basin(
    e: Array,
    e_dot: Array,
    com_height: Array = 0.8,
    xi_lim: Array = 0.105,
    mass: Array = 88.02,
    Kp: Array | None = None,
    Kd: Array | None = None,
) -> Array:
    """True where the LQR keeps the ZMP error within ±xi_lim for all t ≥ 0 (closed form)."""
    return lqr_zmp_peak(e, e_dot, com_height, mass, Kp, Kd) <= xi_lim
