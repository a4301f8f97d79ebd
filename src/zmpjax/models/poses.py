"""Reference and limit poses and the CoM → joint-angle mapping (thesis §3.2, Fig. 3.2–3.3; SPEC §3.3).

Leg inverse kinematics in closed form. With ``u(φ) = (−sin φ, cos φ)`` the CoM
is ``m_tot c = Σ_j b_j u(φ_j)`` (see :mod:`zmpjax.models.four_link`), so for
given upper-body angles (φ3, φ4) the legs solve a two-link problem with
"lengths" b1, b2 towards ``w = m_tot c − b3 u(φ3) − b4 u(φ4)``:

    cos θ2 = (|w|² − b1² − b2²) / (2 b1 b2),  θ2 > 0 (knee in front),
    φ1 = arg w − atan2(b2 sin θ2, b1 + b2 cos θ2).

Reference pose ("energy optimised"): minimum ``Σ τ_static²`` (τ_static =
H(q, 0)) with the CoM at (x_c, y_c) = (RoT centre 0.07 m, com_height); the
legs follow from the IK, leaving (φ3, φ4) free: Gauss-Newton on the torque
residual in JAX with a fixed iteration count (cheaper to compile than Newton;
gradient of the cost < 1e-6 over 0.55–0.85 m), started from the best point of
a coarse grid over φ3 ∈ [−1.5, 1] rad and hanging arms φ4 ∈ [π/2, 3π/2]
(raised arms are excluded: the unconstrained minimum at low heights points
them up). Gradients w.r.t. y_c flow through the iterations.

Limit poses: CoM at the RoT limits −0.04 m and 0.18 m, same height, with the
upper body (torso and arms rigidly together, θ4 fixed) rotated by

    β = −κ (φ1 − φ1,ref)      (φ3 = φ3,ref + β, φ4 = φ4,ref + β),

i.e. opposite to the shank's absolute rotation, found by a scalar Newton
solve on β. The two variants of the thesis:

(a) **constant upper body**: κ = 0 (torso and arm absolute angles fixed, legs move);
(b) **counter-rotating upper body**: κ = κ*, the unique value for which the
    first-order CoM motion of this pose family at the reference pose carries
    **zero angular momentum about the CoM** — the upper body's angular
    momentum exactly opposes the legs' (to first order), so the ankle
    angular momentum is the point-mass value ``−m_tot y_c ẋ`` and the ZMP
    follows the cart-on-table ZMP. κ* is a closed-form ratio (below).

Mapping (eq. 3.5–3.6): per joint the parabola through the three poses,
``q_ref(x) = q0 + c1 (x − x0) + c2 (x − x0)²``, ``q̇_ref = q'(x) ẋ``,
``q̈_ref = q''(x) ẋ² + q'(x) ẍ``. Everything is traced (vmappable over
com_height and the pose inputs) and differentiable.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT, ROT_CENTRE, FourLinkParams
from zmpjax.params import check_arg, traced

GN_ITERS = 100  # Gauss-Newton (linear convergence: large residuals)
MAX_STEP = 0.1  # rad, step clipping
BETA_ITERS = 12
KNEE_COS_MAX = 0.99  # a start pose keeps |cos θ2| below this (the knee not at its stops)
POSE_TOLERANCE = 1e-6  # m: a concrete call whose pose misses the CoM by more raises


def _b(params: FourLinkParams):
    _, b, mt = fl._coefficients(params)
    return b, mt


def _knee_cosine(x, y, phi3, phi4, params):
    b, mt = _b(params)
    wx = mt * x + b[2] * jnp.sin(phi3) + b[3] * jnp.sin(phi4)
    wy = mt * y - b[2] * jnp.cos(phi3) - b[3] * jnp.cos(phi4)
    return (wx**2 + wy**2 - b[0] ** 2 - b[1] ** 2) / (2 * b[0] * b[1])


def leg_ik(x: Array, y: Array, phi3: Array, phi4: Array, params: FourLinkParams) -> Array:
    """Relative angles q (4,) [rad] with CoM (x, y) [m] and upper-body absolute angles φ3, φ4."""
    b, mt = _b(params)
    wx = mt * x + b[2] * jnp.sin(phi3) + b[3] * jnp.sin(phi4)
    wy = mt * y - b[2] * jnp.cos(phi3) - b[3] * jnp.cos(phi4)
    psi = jnp.arctan2(-wx, wy)
    c2 = _knee_cosine(x, y, phi3, phi4, params)
    th2 = jnp.arccos(jnp.clip(c2, -1.0 + 1e-12, 1.0 - 1e-12))
    phi1 = psi - jnp.arctan2(b[1] * jnp.sin(th2), b[0] + b[1] * jnp.cos(th2))
    phi2 = phi1 + th2
    return jnp.stack([phi1, phi2 - phi1, phi3 - phi2, phi4 - phi3])


def reference_pose(com_height: Array, params: FourLinkParams, com_x: Array = ROT_CENTRE) -> Array:
    """Energy-optimised pose q (4,) [rad]: min Σ H(q,0)² s.t. CoM = (com_x, com_height) [m].

    Called with concrete values (not under jit/vmap) it checks its arguments (params a
    :class:`FourLinkParams`; com_height > 0 and com_x finite numbers; the height within
    the reach of the model's legs and upper body, :func:`reachable_height`) and its
    result (the pose's CoM within 1e-6 m of the target): a ValueError naming the
    reachable range, or that the optimisation missed the target, otherwise.
    """
    where = "reference_pose"
    if not isinstance(params, FourLinkParams):
        raise TypeError(
            f"{where}: params must be a FourLinkParams (zj.four_link.DEFAULT), "
            f"got {type(params).__name__}"
        )
    concrete = not traced(com_height, params, com_x)
    if concrete:
        check_arg(where, "com_height", com_height, unit="m", low=0.0, low_open=True, scalar=True)
        check_arg(where, "com_x", com_x, unit="m", scalar=True)
        top = reachable_height(params, float(com_x))
        if not _has_start(float(com_x), float(com_height), params):
            raise ValueError(
                f"{where}: com_height = {float(com_height):g} m is not reachable at com_x = "
                f"{float(com_x):g} m; reachable: 0 < com_height <= {top:.4g} m (the model's "
                "legs and upper body, arms hanging)"
            )
    q = _reference_pose(com_height, params, com_x)
    if concrete and not traced(q):
        miss = float(np.max(np.abs(np.asarray(fl.com(q, params)) - [com_x, com_height])))
        if not miss <= POSE_TOLERANCE:
            raise ValueError(
                f"{where}: no energy-optimised pose found for com_height = "
                f"{float(com_height):g} m at com_x = {float(com_x):g} m (its CoM ends "
                f"{miss:.3g} m off the target, allowed {POSE_TOLERANCE:g} m; the "
                f"geometric reach is 0 < com_height <= {top:.4g} m)"
            )
    return q


def _grid_upper_body() -> tuple[np.ndarray, np.ndarray]:
    """The coarse start grid of (φ3, φ4) [rad], flat (arms hanging: φ4 in [π/2, 3π/2])."""
    g3, g4 = np.meshgrid(np.linspace(-1.5, 1.0, 26), np.linspace(0.5, 1.5, 21) * np.pi)
    return g3.ravel(), g4.ravel()


def _reach(params: FourLinkParams, com_x: float):
    """NumPy: for every start (φ3, φ4) of the grid, the part of m_tot·y the upper body
    supplies (k), the legs' horizontal share wx², and the legs' reach radii² (lo, hi)."""
    _, b, mt = fl._coefficients(params)
    b = [float(v) for v in b]
    mt = float(mt)
    g3, g4 = _grid_upper_body()
    wx = mt * com_x + b[2] * np.sin(g3) + b[3] * np.sin(g4)
    k = b[2] * np.cos(g3) + b[3] * np.cos(g4)
    mid, half = b[0] ** 2 + b[1] ** 2, 2 * b[0] * b[1] * KNEE_COS_MAX
    return mt, k, wx**2, mid - half, mid + half


def _has_start(com_x: float, com_height: float, params: FourLinkParams) -> bool:
    """Whether a grid start keeps |cos θ2| < KNEE_COS_MAX at CoM (com_x, com_height)."""
    mt, k, wx2, lo, hi = _reach(params, com_x)
    r2 = wx2 + (mt * com_height - k) ** 2
    return bool(np.any((r2 > lo) & (r2 < hi)))


def reachable_height(params: FourLinkParams, com_x: float = ROT_CENTRE) -> float:
    """Highest CoM height [m] at com_x [m] with a start pose of :func:`reference_pose`'s
    grid (the legs' reach with |cos θ2| < 0.99 and the upper body on the grid), NumPy."""
    mt, k, wx2, _, hi = _reach(params, com_x)
    ok = hi > wx2
    return float(np.max((k[ok] + np.sqrt(hi - wx2[ok])) / mt)) if np.any(ok) else 0.0


def _reference_pose(com_height: Array, params: FourLinkParams, com_x: Array) -> Array:
    """:func:`reference_pose` without the checks (traceable)."""

    def residual(u):
        return fl.gravity_torque(leg_ik(com_x, com_height, u[0], u[1], params), params)

    def cost(u):
        return jnp.sum(residual(u) ** 2)

    # coarse grid for the start (arms hanging: φ4 in [π/2, 3π/2]), then Newton
    g3, g4 = jnp.meshgrid(jnp.linspace(-1.5, 1.0, 26), jnp.linspace(0.5, 1.5, 21) * jnp.pi)
    g3, g4 = g3.ravel(), g4.ravel()
    costs = jax.vmap(lambda a, b: cost(jnp.stack([a, b])))(g3, g4)
    feasible = jax.vmap(lambda a, b: _knee_cosine(com_x, com_height, a, b, params))(g3, g4)
    costs = jnp.where(jnp.abs(feasible) < 0.99, costs, jnp.inf)
    i = jnp.argmin(costs)
    u0 = jax.lax.stop_gradient(jnp.stack([g3[i], g4[i]]))

    def gauss_newton(_, u):
        r, J = residual(u), jax.jacfwd(residual)(u)
        A = J.T @ J
        step = jnp.linalg.solve(A + 1e-9 * jnp.trace(A) * jnp.eye(2), J.T @ r)
        norm = jnp.sqrt(jnp.sum(step**2))
        return u - step * jnp.minimum(1.0, MAX_STEP / jnp.maximum(norm, 1e-300))

    u = jax.lax.fori_loop(0, GN_ITERS, gauss_newton, u0)
    return leg_ik(com_x, com_height, u[0], u[1], params)


def limit_pose(x: Array, q_ref: Array, kappa: Array, params: FourLinkParams) -> Array:
    """Pose q (4,) with CoM at (x, y_CoM(q_ref)) and the upper body rotated by
    β = −κ (φ1 − φ1,ref) (κ = 0: constant upper body)."""
    phi_ref = fl.absolute_angles(q_ref)
    y = fl.com(q_ref, params)[1]

    def pose(beta):
        return leg_ik(x, y, phi_ref[2] + beta, phi_ref[3] + beta, params)

    def resid(beta):
        return beta + kappa * (jnp.cumsum(pose(beta))[0] - phi_ref[0])

    def newton(_, beta):
        return beta - resid(beta) / jax.grad(resid)(beta)

    beta = jax.lax.fori_loop(0, BETA_ITERS, newton, jnp.zeros_like(x))
    return pose(beta)


def counter_rotation_gain(q_ref: Array, params: FourLinkParams) -> Array:
    """κ* () of variant (b): zero CoM-centred angular momentum of the pose family at q_ref.

    In absolute angles, with J_j = ∂CoM/∂φ_j (2,), a_j = ∂k_G/∂φ̇_j (k_G the
    angular momentum about the CoM), d = dφ/dx: d3 = d4 = −κ d1, constant CoM
    height J_y·d = 0 and k_G = a·d = 0 give the linear condition
    (J1y − J2y a1/a2) = κ ((J3y + J4y) − J2y (a3 + a4)/a2).
    """
    phi = fl.absolute_angles(q_ref)

    def to_q(p):
        return jnp.concatenate([p[:1], jnp.diff(p)])

    J = jax.jacfwd(lambda p: fl.com(to_q(p), params))(phi)  # (2, 4)
    a = jax.grad(lambda w: fl.centroidal_angular_momentum(q_ref, to_q(w), params))(jnp.zeros(4))
    Jy = J[1]
    num = Jy[0] - Jy[1] * a[0] / a[1]
    den = (Jy[2] + Jy[3]) - Jy[1] * (a[2] + a[3]) / a[1]
    return num / den


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class Mapping:
    """Quadratic CoM → angle mapping q(x) = q0 + c1 (x − x0) + c2 (x − x0)².

    x0: () centre [m].  q0, c1, c2: (4,) [rad], [rad/m], [rad/m²].
    poses: (3, 4) the poses at the RoT lower limit, centre and upper limit.
    """

    x0: Array
    q0: Array
    c1: Array
    c2: Array
    poses: Array


def fit_mapping(poses: Array, xs: Array) -> Mapping:
    """Parabola per joint through poses (3, 4) at CoM positions xs (3,) (xs[1] the centre)."""
    x0 = xs[1]
    hm, hp = xs[0] - x0, xs[2] - x0
    dm, dp = poses[0] - poses[1], poses[2] - poses[1]
    # dm = c1 hm + c2 hm², dp = c1 hp + c2 hp²
    det = hm * hp**2 - hp * hm**2
    c1 = (dm * hp**2 - dp * hm**2) / det
    c2 = (hm * dp - hp * dm) / det
    return Mapping(x0=x0, q0=poses[1], c1=c1, c2=c2, poses=poses)


def make_mapping(
    com_height: Array,
    counter_rotation: Array,
    params: FourLinkParams,
    pose_offset: Array | None = None,
    rot: tuple[float, float] = ROT,
) -> Mapping:
    """Mapping of variant (a) (``counter_rotation`` False) or (b) (True) at height y_c [m].

    pose_offset: optional (4,) [rad] added to the reference pose before the
    limit poses are built (for pose optimisation; the CoM then moves with it).
    """
    q_ref = reference_pose(com_height, params)
    if pose_offset is not None:
        q_ref = q_ref + pose_offset
    kappa = jnp.where(counter_rotation, counter_rotation_gain(q_ref, params), 0.0)
    x_c = fl.com(q_ref, params)[0]
    lo = limit_pose(jnp.asarray(rot[0]) + 0.0 * x_c, q_ref, kappa, params)
    hi = limit_pose(jnp.asarray(rot[1]) + 0.0 * x_c, q_ref, kappa, params)
    xs = jnp.stack([jnp.asarray(rot[0]) + 0.0 * x_c, x_c, jnp.asarray(rot[1]) + 0.0 * x_c])
    return fit_mapping(jnp.stack([lo, q_ref, hi]), xs)


def map_com(mapping: Mapping, x: Array, x_dot: Array = 0.0, x_ddot: Array = 0.0):
    """(q_ref, q̇_ref, q̈_ref) (each (4,)) for CoM x [m], ẋ [m/s], ẍ [m/s²] (eq. 3.5–3.6)."""
    h = x - mapping.x0
    q = mapping.q0 + mapping.c1 * h + mapping.c2 * h**2
    dq = mapping.c1 + 2 * mapping.c2 * h
    ddq = 2 * mapping.c2
    return q, dq * x_dot, ddq * x_dot**2 + dq * x_ddot
