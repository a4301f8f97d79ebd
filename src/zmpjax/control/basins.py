"""Explicit polar construction of the LQR basin of attraction (thesis Appendix A).

SPEC §2.3. The LQR-controlled tracking error of the cart (eq. 2.7) is

    e(t) = B cos(ω_d t + η) e^{−σt},   σ = ζω_n                     (A.30)
    ė(t) = B (−ω_d sin(ω_d t + η) − σ cos(ω_d t + η)) e^{−σt}       (A.31)

with ω_n = √(K_p/m), ζ = K_d/(2√(K_p m)), ω_d = ω_n√(1 − ζ²) (eq. 2.11).
The basin is the set of error states whose ZMP error ξ_e = e − (z_c/g) ë
never leaves ±ξ_lim for t ≥ 0.

Change of variables (A.32–A.33, **sign corrected**)

    x̃ = −(ė + σ e)/ω_d = B sin(ω_d t + η) e^{−σt}.

The thesis prints x̃ = (−ė + σe)/ω_d, which is the variable of its
time-reversed (growing) spiral A.6–A.7, not of the decaying one A.30–A.31
it is applied to. In the polar coordinates

    R = √(e² + x̃²) = B e^{−σt},   θ = atan2(x̃, e) = ω_d t + η      (A.34–A.35)

every trajectory is the logarithmic spiral R(θ) = R₀ e^{−k(θ − θ₀)},
k = σ/ω_d, turning counter-clockwise (θ grows with time). The ZMP error is
linear in (e, x̃):

    ξ_e = K₁ e − K₂ x̃ = R (K₁ cos θ − K₂ sin θ),
    K₁ = 1 + (z_c/g)(ω_d² − σ²),  K₂ = 2 (z_c/g) σ ω_d              (2.12, A.9)

(the minus sign in front of K₂ follows from the corrected x̃; the thesis's
A.38 has +K₂ for its x̃).

* **Linear limit** (A.38–A.42): the peak at t = 0, |ξ_e(0)| ≤ ξ_lim, i.e.
  the two lines x̃ = a e + b, a = K₁/K₂, b = ∓ξ_lim/K₂. In polar form
  (A.42 with its "a²" typo corrected to "a", then simplified)

      R_linear(θ) = √(b²(1+a²)/(tan θ − a)² + 2ab²/(tan θ − a) + b²)
                  = ξ_lim / |K₁ cos θ − K₂ sin θ|.

* **Spiral limit** (A.1–A.5, A.11–A.14, A.36): ξ_e has its extrema where
  d/dθ[e^{−kθ}(K₁ cos θ − K₂ sin θ)] = 0, at θ = η + nπ with

      η = −arctan(k) − arctan2(K₂, K₁)        (mod π; A.12 with our signs)

  and the limit trajectory reaching |ξ_e| = ξ_lim exactly at such an
  extremum passes it at radius B = ξ_lim / |K₁ cos η − K₂ sin η| (A.14).
  A state at angle θ ∈ (η − π, η] reaches its first later extremum at θ = η,
  so the spiral limit is (A.36)

      R_spiral(θ) = B e^{k δ},   δ = (η − θ) mod π ∈ [0, π).

* **Membership** (A.48–A.50, sector rule re-derived): both limit
  functions are π-periodic in θ (the basin is point-symmetric), and the
  basin is

      R ≤ min(R_linear(θ), R_spiral(θ))        at every angle θ.

  Later extrema shrink by e^{−kπ} each, so the t = 0 value and the first
  extremum are the only candidates for the peak. On the sector
  (η − π, η] the spiral is the smaller limit on (θ₂, η] and the linear one
  on (η − π, θ₂); the two touch tangentially at θ₁ = η (A.45), and θ₂ is
  the crossing the thesis finds numerically (:func:`lqr_basin_switch_angles`;
  θ₁ ≈ −1.533, θ₂ ≈ −2.571 rad for Table 2.1).

  Sector rule: with θ₁ taken in (0, π) (θ₁ = η + π ≈ 1.609 rad) and θ
  reduced mod π to [−π, 0], the correct split is A.46–A.47 with the two
  sectors **swapped**: min(linear, spiral) on −π ≤ θ ≤ θ₁ − π, linear only
  on θ₁ − π < θ ≤ 0 (A.49 also has "π" for "−π"). Read literally in these
  (corrected) coordinates, A.46–A.47 never lets the spiral bind and
  misclassifies 4–9 % of a grid covering the basin; the swapped rule and
  the plain minimum agree exactly with brute-force simulation
  (``tests/test_basins.py``), so the code takes the minimum everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.lqr import _check_loop, _check_state
from zmpjax.params import check_arg


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class SpiralParams:
    """Constants of the polar construction (all traced scalars).

    sigma = ζω_n [1/s], omega_d [rad/s], k = σ/ω_d, K1, K2 (dimensionless,
    eq. 2.12), eta: switching angle θ₁ [rad] in (−π, 0], B: radius [m] of
    the limit spiral at θ = η (for the given ξ_lim).
    """

    sigma: Array
    omega_d: Array
    k: Array
    K1: Array
    K2: Array
    eta: Array
    B: Array


def spiral_params(
    com_height: Array, xi_lim: Array, mass: Array, gravity: Array, Kp: Array, Kd: Array
) -> SpiralParams:
    """Constants of Appendix A for an under-damped LQR: CoM height z_c [m], RoT half-width
    ξ_lim [m], mass m [kg], gravity g [m/s²], gains K_p [N/m], K_d [N s/m] (eq. 2.9,
    :func:`zmpjax.control.lqr.lqr_gains`)."""
    wn = jnp.sqrt(Kp / mass)
    zeta = Kd / (2.0 * jnp.sqrt(Kp * mass))
    sigma = zeta * wn
    wd = wn * jnp.sqrt(1.0 - zeta**2)
    c = com_height / gravity
    K1 = 1.0 + c * (wd**2 - sigma**2)
    K2 = 2.0 * c * sigma * wd
    k = sigma / wd
    eta = -jnp.arctan(k) - jnp.arctan2(K2, K1)
    eta = eta - jnp.pi * jnp.ceil(eta / jnp.pi)  # representative in (−π, 0]
    B = xi_lim / jnp.abs(K1 * jnp.cos(eta) - K2 * jnp.sin(eta))
    return SpiralParams(sigma=sigma, omega_d=wd, k=k, K1=K1, K2=K2, eta=eta, B=B)


def to_polar(e: Array, e_dot: Array, p: SpiralParams) -> tuple[Array, Array]:
    """(R [m], θ [rad]) of error states (e [m], ė [m/s]) after the change of variables A.33."""
    x_tilde = -(e_dot + p.sigma * e) / p.omega_d
    return jnp.hypot(e, x_tilde), jnp.arctan2(x_tilde, e)


def r_linear(theta: Array, xi_lim: Array, p: SpiralParams) -> Array:
    """Linear limit function R_linear(θ) [m] (A.42, corrected); +inf on the lines' direction."""
    return xi_lim / jnp.abs(p.K1 * jnp.cos(theta) - p.K2 * jnp.sin(theta))


def r_spiral(theta: Array, p: SpiralParams) -> Array:
    """Spiral limit function R_spiral(θ) [m] (A.36), π-periodic, on the sector (η − π, η]."""
    delta = jnp.mod(p.eta - theta, jnp.pi)
    return p.B * jnp.exp(p.k * delta)


def lqr_basin_radius(theta: Array, xi_lim: Array, p: SpiralParams) -> Array:
    """Basin radius min(R_linear, R_spiral) [m] at polar angle θ (A.49–A.50, re-derived)."""
    return jnp.minimum(r_linear(theta, xi_lim, p), r_spiral(theta, p))


def in_lqr_basin_explicit(
    e: Array,
    e_dot: Array,
    com_height: Array,
    xi_lim: Array,
    mass: Array,
    gravity: Array,
    Kp: Array,
    Kd: Array,
) -> Array:
    """True where the LQR keeps |ξ_e| ≤ xi_lim for all t ≥ 0 (polar construction, A.48–A.50).

    e [m], ė [m/s]: error states (broadcast together); the model and gains as
    :func:`spiral_params`. Jittable. Concrete arguments are checked as those of
    :func:`zmpjax.control.lqr.in_lqr_basin` (finite; z_c, m, K_p, K_d, g > 0, ξ_lim >= 0;
    an under-damped loop, ζ < 1, which the construction assumes): one ValueError or
    TypeError naming the argument otherwise.
    """
    where = "in_lqr_basin_explicit"
    _check_state(where, e, e_dot)
    _check_loop(where, com_height, mass, Kp, Kd, gravity)
    check_arg(where, "xi_lim", xi_lim, unit="m", low=0.0)
    p = spiral_params(com_height, xi_lim, mass, gravity, Kp, Kd)
    R, theta = to_polar(jnp.asarray(e), jnp.asarray(e_dot), p)
    return R <= lqr_basin_radius(theta, xi_lim, p)


def lqr_basin_switch_angles(
    com_height: Array,
    xi_lim: Array,
    mass: Array,
    gravity: Array,
    Kp: Array,
    Kd: Array,
    iterations: int = 60,
) -> tuple[Array, Array]:
    """(θ₁, θ₂) [rad]: the spiral limit binds on (θ₂, θ₁], the linear one on (θ₁ − π, θ₂).

    θ₁ = η (A.45) in (−π, 0]; θ₂ ∈ (η − π, η) is the crossing R_linear = R_spiral on
    the sector, found by bisection (the thesis: "determined numerically").
    """
    p = spiral_params(com_height, xi_lim, mass, gravity, Kp, Kd)
    # On (η − π, θ_inf) with θ_inf the direction of the line, log(R_lin/R_sp) goes from
    # −kπ to +∞; it is increasing there, so bisection on its sign finds θ₂.
    phi = jnp.arctan2(p.K2, p.K1)
    theta_inf = -jnp.pi / 2 - phi
    theta_inf = theta_inf + jnp.pi * jnp.floor((p.eta - theta_inf) / jnp.pi)

    def body(_, bounds):
        lo, hi = bounds
        mid = 0.5 * (lo + hi)
        spiral_smaller = r_spiral(mid, p) < r_linear(mid, xi_lim, p)
        return jnp.where(spiral_smaller, lo, mid), jnp.where(spiral_smaller, mid, hi)

    lo, hi = jax.lax.fori_loop(0, iterations, body, (p.eta - jnp.pi + 1e-12, theta_inf))
    return p.eta, 0.5 * (lo + hi)


def lqr_basin_boundary(
    n: int,
    com_height: Array,
    xi_lim: Array,
    mass: Array,
    gravity: Array,
    Kp: Array,
    Kd: Array,
) -> tuple[Array, Array]:
    """Closed boundary curve (e [m], ė [m/s]), each (n,), of the LQR basin, for plotting
    (the model and gains as :func:`spiral_params`)."""
    p = spiral_params(com_height, xi_lim, mass, gravity, Kp, Kd)
    theta = jnp.linspace(-jnp.pi, jnp.pi, n)
    R = lqr_basin_radius(theta, xi_lim, p)
    e = R * jnp.cos(theta)
    x_tilde = R * jnp.sin(theta)
    return e, -p.omega_d * x_tilde - p.sigma * e
