"""Four-link inverted pendulum of the thesis (ch. 3, Table 3.1, appendices B–C; SPEC §3.1–3.2).

Links from the ankle up: shanks, thighs, torso, arms (hinged at the top of the
torso). Generalised coordinates are the relative angles ``q = [θ1..θ4]``,
measured from the vertical / the previous link, positive counter-clockwise;
absolute angles ``φ_i = Σ_{k≤i} θ_k`` (eq. B.1), i.e. ``φ = S q`` with ``S``
the lower-triangular matrix of ones. The ankle is fixed at the origin.

Kinematics (eq. B.6–B.9 with the thesis's sin→cos typo in the y-components
fixed), ``u(φ) = (−sin φ, cos φ)``:

    r_i = Σ_{k<i} L_k u(φ_k) + lc_i u(φ_i)

Lagrangian (eq. B.2–B.5, B.15), written in the absolute angles:

    T = ½ Σ_jk a_jk cos(φ_j − φ_k) φ̇_j φ̇_k,   V = g Σ_j b_j cos φ_j
    a_jj = J_j + m_j lc_j² + L_j² Σ_{i>j} m_i,   a_jk = L_min(j,k) b_max(j,k)  (j ≠ k)
    b_j  = m_j lc_j + L_j Σ_{i>j} m_i

so that ``D(φ) φ̈ + C(φ, φ̇) + G(φ) = S⁻ᵀ τ`` with ``D_jk = a_jk cos(φ_j − φ_k)``,
``C_j = Σ_k a_jk sin(φ_j − φ_k) φ̇_k²``, ``G_j = −g b_j sin φ_j``; in the relative
coordinates (eq. 3.1 / B.16)

    M(q) = Sᵀ D S,   H(q, q̇) = Sᵀ (C + G),   M q̈ + H = τ.

The closed form is cross-checked in the tests against JAX autodiff of ``T − V``
(:func:`zmpjax.models.four_link_lagrangian.lagrangian`), a SymPy Lagrange derivation and MuJoCo.

Derived quantities:

* CoM ``x = −Σ b_j sin φ_j / m_tot``, ``y = Σ b_j cos φ_j / m_tot`` and its
  velocity and acceleration;
* angular momentum about the ankle ``L = 1ᵀ D φ̇ = (M q̇)_1`` (the momentum
  conjugate to θ1), with ``L̇ = τ1 − m_tot g x_CoM``;
* ground reaction ``F_GRF = m_tot (g + ÿ_CoM)`` and ZMP ``ξ = τ1 / F_GRF``
  (eq. 3.2–3.3, sign of ÿ as in SPEC §3.1), ÿ_CoM from ``q̈ = M⁻¹(τ − H)``;
* torso-CoM Jacobian ``J_c3`` (eq. C.13) and the impulse map
  ``Δq̇ = M⁻¹ J_c3ᵀ [p, 0]`` (eq. C.12 with an instantaneous impulse, SPEC §3.2).

Implementation note: everything is written on the four angles as separate
scalars (structure of arrays) with an unrolled 4×4 Cholesky solve, so that
under ``vmap`` XLA fuses it into elementwise kernels; batched 4×4 ``linalg``
on the CPU is much slower (NOTES "Batched physics peers"). No ``jit`` here:
callers jit at the boundary.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.constants import GRAVITY

N_LINKS = 4


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class FourLinkParams:
    """Link parameters (Table 3.1), index 0 = shanks … 3 = arms.

    mass: (4,) [kg].  inertia: (4,) about the link CoM [kg m²].
    length: (4,) joint-to-joint [m] (the arms' length only matters for drawing).
    com: (4,) joint-to-CoM distance lc [m].  gravity: () [m/s²].
    """

    mass: Array
    inertia: Array
    length: Array
    com: Array
    gravity: Array


# NumPy leaves: importing zmpjax must not start a JAX backend (the CLI sets the
# host device count first); jit/vmap treat them as constants like any array.
DEFAULT = FourLinkParams(
    mass=np.array([8.93, 17.09, 42.03, 19.96]),
    inertia=np.array([0.163, 0.311, 3.542, 0.5935]),
    length=np.array([0.422, 0.424, 0.752, 0.645]),
    com=np.array([0.2297, 0.1984, 0.2536, 0.3717]),
    gravity=np.asarray(GRAVITY),
)

# RoT about the ankle (thesis §3.1: foot with 1 cm heel / 2 cm toe margin)
ROT = (-0.04, 0.18)
ROT_CENTRE = 0.5 * (ROT[0] + ROT[1])


# ----------------------------------------------------------------------------- helpers


def total_mass(params: FourLinkParams) -> Array:
    """m_tot [kg]."""
    return jnp.sum(params.mass)


def _coefficients(params: FourLinkParams):
    """Python lists of scalar arrays: a (4×4 nested, symmetric), b (4,), m_tot."""
    m = [params.mass[i] for i in range(N_LINKS)]
    J = [params.inertia[i] for i in range(N_LINKS)]
    L = [params.length[i] for i in range(N_LINKS)]
    lc = [params.com[i] for i in range(N_LINKS)]
    above = [sum(m[i + 1 :], jnp.zeros(())) for i in range(N_LINKS)]
    b = [m[j] * lc[j] + L[j] * above[j] for j in range(N_LINKS)]
    a = [[None] * N_LINKS for _ in range(N_LINKS)]
    for j in range(N_LINKS):
        a[j][j] = J[j] + m[j] * lc[j] ** 2 + L[j] ** 2 * above[j]
        for k in range(j + 1, N_LINKS):
            a[j][k] = a[k][j] = L[j] * b[k]
    return a, b, sum(m[1:], m[0])


def _absolute(q: Array) -> list[Array]:
    """φ_i = Σ_{k≤i} θ_k as a list of scalars (eq. B.1)."""
    phi, acc = [], jnp.zeros_like(q[..., 0])
    for i in range(N_LINKS):
        acc = acc + q[..., i]
        phi.append(acc)
    return phi


def _relative(v: list[Array]) -> list[Array]:
    """S⁻¹ v: absolute → relative rates."""
    return [v[0]] + [v[i] - v[i - 1] for i in range(1, N_LINKS)]


def _transpose_sum(v: list[Array]) -> list[Array]:
    """Sᵀ v: reverse cumulative sum (absolute generalised forces → joint torques)."""
    out, acc = [None] * N_LINKS, jnp.zeros_like(v[0])
    for i in reversed(range(N_LINKS)):
        acc = acc + v[i]
        out[i] = acc
    return out


def _torques_to_absolute(tau: list[Array]) -> list[Array]:
    """S⁻ᵀ τ: joint torques → generalised forces on the absolute angles."""
    return [tau[i] - tau[i + 1] for i in range(N_LINKS - 1)] + [tau[N_LINKS - 1]]


def _chol_solve(A: list[list[Array]], rhs: list[Array]) -> list[Array]:
    """Solve A x = rhs for SPD A (nested lists of scalars), unrolled Cholesky."""
    n = len(rhs)
    Lm = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = A[i][j]
            for k in range(j):
                s = s - Lm[i][k] * Lm[j][k]
            Lm[i][j] = jnp.sqrt(s) if i == j else s / Lm[j][j]
    y = [None] * n
    for i in range(n):
        s = rhs[i]
        for k in range(i):
            s = s - Lm[i][k] * y[k]
        y[i] = s / Lm[i][i]
    x = [None] * n
    for i in reversed(range(n)):
        s = y[i]
        for k in range(i + 1, n):
            s = s - Lm[k][i] * x[k]
        x[i] = s / Lm[i][i]
    return x


def _abs_dynamics(phi, phid, params):
    """D (nested lists), C + G (list) in absolute coordinates."""
    a, b, _ = _coefficients(params)
    g = params.gravity
    D = [[a[j][k] * jnp.cos(phi[j] - phi[k]) for k in range(N_LINKS)] for j in range(N_LINKS)]
    CG = [
        sum(
            (a[j][k] * jnp.sin(phi[j] - phi[k]) * phid[k] ** 2 for k in range(N_LINKS) if k != j),
            jnp.zeros_like(phi[0]),
        )
        - g * b[j] * jnp.sin(phi[j])
        for j in range(N_LINKS)
    ]
    return D, CG


def _stack(v: list[Array]) -> Array:
    return jnp.stack(v, axis=-1)


# ----------------------------------------------------------------------------- kinematics


def absolute_angles(q: Array) -> Array:
    """φ (4,) [rad] from relative angles q (4,) [rad]."""
    return jnp.cumsum(q, axis=-1)


def link_coms(q: Array, params: FourLinkParams) -> Array:
    """Link CoM positions r_i (4, 2) [m] (eq. B.6–B.9, typo fixed)."""
    phi = absolute_angles(q)
    u = jnp.stack([-jnp.sin(phi), jnp.cos(phi)], axis=-1)  # (4, 2)
    joints = jnp.concatenate([jnp.zeros((1, 2)), jnp.cumsum(params.length[:, None] * u, 0)[:-1]])
    return joints + params.com[:, None] * u


def joint_positions(q: Array, params: FourLinkParams) -> Array:
    """Ankle, knee, hip, shoulder and arm tip (5, 2) [m] (for drawing)."""
    phi = absolute_angles(q)
    u = jnp.stack([-jnp.sin(phi), jnp.cos(phi)], axis=-1)
    return jnp.concatenate([jnp.zeros((1, 2)), jnp.cumsum(params.length[:, None] * u, 0)])


def com(q: Array, params: FourLinkParams) -> Array:
    """Whole-body CoM (x, y) (2,) [m]."""
    _, b, mt = _coefficients(params)
    phi = _absolute(q)
    x = -sum(b[j] * jnp.sin(phi[j]) for j in range(N_LINKS)) / mt
    y = sum(b[j] * jnp.cos(phi[j]) for j in range(N_LINKS)) / mt
    return jnp.stack([x, y], axis=-1)


def com_velocity(q: Array, q_dot: Array, params: FourLinkParams) -> Array:
    """CoM velocity (2,) [m/s]."""
    _, b, mt = _coefficients(params)
    phi, w = _absolute(q), _absolute(q_dot)
    xd = -sum(b[j] * jnp.cos(phi[j]) * w[j] for j in range(N_LINKS)) / mt
    yd = -sum(b[j] * jnp.sin(phi[j]) * w[j] for j in range(N_LINKS)) / mt
    return jnp.stack([xd, yd], axis=-1)


def com_acceleration(q: Array, q_dot: Array, q_ddot: Array, params: FourLinkParams) -> Array:
    """CoM acceleration (2,) [m/s²] for given joint accelerations q̈ (4,) [rad/s²]."""
    _, b, mt = _coefficients(params)
    phi, w, al = _absolute(q), _absolute(q_dot), _absolute(q_ddot)
    xdd = sum(
        b[j] * (jnp.sin(phi[j]) * w[j] ** 2 - jnp.cos(phi[j]) * al[j]) for j in range(N_LINKS)
    )
    ydd = -sum(
        b[j] * (jnp.cos(phi[j]) * w[j] ** 2 + jnp.sin(phi[j]) * al[j]) for j in range(N_LINKS)
    )
    return jnp.stack([xdd, ydd], axis=-1) / mt


def com_jacobian(q: Array, params: FourLinkParams) -> Array:
    """∂CoM/∂q (2, 4) [m/rad]."""
    return jax.jacfwd(com)(q, params)


def torso_jacobian(q: Array, params: FourLinkParams) -> Array:
    """Jacobian of the torso CoM (centre of body) w.r.t. q, J_c3 (2, 4) [m/rad] (eq. C.13)."""
    phi = _absolute(q)
    L, lc = params.length, params.com
    c = [L[0], L[1], lc[2]]
    cols = []
    for j in range(N_LINKS):
        ks = range(j, 3)
        dx = sum((-c[k] * jnp.cos(phi[k]) for k in ks), jnp.zeros_like(phi[0]))
        dy = sum((-c[k] * jnp.sin(phi[k]) for k in ks), jnp.zeros_like(phi[0]))
        cols.append(jnp.stack([dx, dy], axis=-1))
    return jnp.stack(cols, axis=-1)


# ----------------------------------------------------------------------------- dynamics


def mass_matrix(q: Array, params: FourLinkParams) -> Array:
    """M(q) (4, 4) [kg m²] of eq. 3.1 (relative coordinates), symmetric positive definite."""
    D, _ = _abs_dynamics(_absolute(q), [jnp.zeros_like(q[..., 0])] * N_LINKS, params)
    # M = Sᵀ D S: column sums from the right, then row sums from the bottom
    DS = [_transpose_sum(row) for row in D]  # DS[j][i] = Σ_{k≥i} D_jk
    cols = [_transpose_sum([DS[j][i] for j in range(N_LINKS)]) for i in range(N_LINKS)]
    return jnp.stack([_stack(c) for c in cols], axis=-1)


def bias(q: Array, q_dot: Array, params: FourLinkParams) -> Array:
    """H(q, q̇) (4,) [N m]: Coriolis, centrifugal and gravity terms of eq. 3.1."""
    _, CG = _abs_dynamics(_absolute(q), _absolute(q_dot), params)
    return _stack(_transpose_sum(CG))


def gravity_torque(q: Array, params: FourLinkParams) -> Array:
    """Static holding torque H(q, 0) (4,) [N m]."""
    return bias(q, jnp.zeros_like(q), params)


def mass_matrix_times(q: Array, v: Array, params: FourLinkParams) -> Array:
    """M(q) v (4,) without forming M (elementwise-friendly)."""
    D, _ = _abs_dynamics(_absolute(q), [jnp.zeros_like(q[..., 0])] * N_LINKS, params)
    w = _absolute(v)
    Dw = [sum(D[j][k] * w[k] for k in range(N_LINKS)) for j in range(N_LINKS)]
    return _stack(_transpose_sum(Dw))


def forward_dynamics(q: Array, q_dot: Array, tau: Array, params: FourLinkParams) -> Array:
    """q̈ = M(q)⁻¹ (τ − H(q, q̇)) (4,) [rad/s²]; τ (4,) joint torques [N m]."""
    phi, phid = _absolute(q), _absolute(q_dot)
    D, CG = _abs_dynamics(phi, phid, params)
    Q = _torques_to_absolute([tau[..., i] for i in range(N_LINKS)])
    phidd = _chol_solve(D, [Q[j] - CG[j] for j in range(N_LINKS)])
    return _stack(_relative(phidd))


def ankle_angular_momentum(q: Array, q_dot: Array, params: FourLinkParams) -> Array:
    """Total angular momentum about the ankle () [kg m²/s] = (M q̇)_1, counter-clockwise > 0."""
    return mass_matrix_times(q, q_dot, params)[..., 0]


def centroidal_angular_momentum(q: Array, q_dot: Array, params: FourLinkParams) -> Array:
    """Angular momentum about the CoM () [kg m²/s]: L_ankle − m_tot (x ẏ − y ẋ)."""
    c, v = com(q, params), com_velocity(q, q_dot, params)
    orbital = total_mass(params) * (c[..., 0] * v[..., 1] - c[..., 1] * v[..., 0])
    return ankle_angular_momentum(q, q_dot, params) - orbital


def ground_reaction(q: Array, q_dot: Array, tau: Array, params: FourLinkParams) -> Array:
    """Vertical ground reaction F_GRF = m_tot (g + ÿ_CoM) () [N] with q̈ from the dynamics."""
    qdd = forward_dynamics(q, q_dot, tau, params)
    ydd = com_acceleration(q, q_dot, qdd, params)[..., 1]
    return total_mass(params) * (params.gravity + ydd)


def zmp(q: Array, q_dot: Array, tau: Array, params: FourLinkParams) -> Array:
    """ZMP ξ = τ1 / F_GRF () [m] about the ankle (eq. 3.2–3.3)."""
    return tau[..., 0] / ground_reaction(q, q_dot, tau, params)


IMPULSE_POINTS = ("torso", "com")  # torso CoM (appendix C's centre of body), whole-body CoM


def impulse_velocity(
    q: Array, p: Array, params: FourLinkParams, point: str | Array = "torso"
) -> Array:
    """Joint-velocity jump Δq̇ (4,) [rad/s] from a horizontal impulse p () [kg m/s]
    at ``point``: on the torso CoM, Δq̇ = M⁻¹ J_c3ᵀ [p, 0] (appendix C, SPEC §3.2);
    ``"com"``: on the whole-body CoM, M⁻¹ J_comᵀ [p, 0] (a point-mass push: the ankle
    angular momentum becomes −p y_CoM, as the cart's). ``point``: a name of
    :data:`IMPULSE_POINTS`, or its index () as a traced array (a sweep's category
    column), which selects between both Jacobians element by element."""
    if isinstance(point, str):
        if point not in IMPULSE_POINTS:
            raise ValueError(f"impulse point {point!r}: one of {IMPULSE_POINTS}")
        J = torso_jacobian(q, params) if point == "torso" else com_jacobian(q, params)
    else:
        at_com = jnp.asarray(point) == IMPULSE_POINTS.index("com")
        J = jnp.where(at_com, com_jacobian(q, params), torso_jacobian(q, params))
    gen = J[..., 0, :] * jnp.asarray(p)[..., None]  # Jᵀ [p, 0]
    phi = _absolute(q)
    D, _ = _abs_dynamics(phi, [jnp.zeros_like(phi[0])] * N_LINKS, params)
    Q = _torques_to_absolute([gen[..., i] for i in range(N_LINKS)])
    return _stack(_relative(_chol_solve(D, Q)))


def energy(q: Array, q_dot: Array, params: FourLinkParams) -> tuple[Array, Array]:
    """Kinetic and potential energy (T, V) [J] (eq. B.3–B.5), V = 0 at the ankle height."""
    a, b, _ = _coefficients(params)
    phi, w = _absolute(q), _absolute(q_dot)
    T = 0.5 * sum(
        a[j][k] * jnp.cos(phi[j] - phi[k]) * w[j] * w[k]
        for j in range(N_LINKS)
        for k in range(N_LINKS)
    )
    V = params.gravity * sum(b[j] * jnp.cos(phi[j]) for j in range(N_LINKS))
    return T, V


# ----------------------------------------------------------------------------- integration


# RK4 stages 2-4: node c_i (input x + c_i dt k_{i-1}), weight of k_i in dt/6 (k1 + 2 k2 + …)
RK4_NODES, RK4_WEIGHTS = (0.5, 0.5, 1.0), (2.0, 2.0, 1.0)


def rk4_step(
    q: Array,
    q_dot: Array,
    tau: Array,
    dt: Array,
    params: FourLinkParams,
    q_ddot: Array | None = None,
) -> tuple[Array, Array]:
    """One classical RK4 step of M q̈ + H = τ with τ (4,) held over the step [s].

    q_ddot: (4,) the first stage's q̈ = :func:`forward_dynamics` (q, q̇, τ) when the caller
    has it already (the rollout's ZMP); None: computed here. Returns (q, q̇) after dt.

    Stages 2-4 are one rolled ``lax.scan`` over :data:`RK4_NODES`, :data:`RK4_WEIGHTS`: the
    program holds the dynamics once, not once per stage (issue 26); the sums keep the order
    ((k1 + 2 k2) + 2 k3) + k4 of the unrolled formula, the same result to the bit.
    """
    k1v = forward_dynamics(q, q_dot, tau, params) if q_ddot is None else q_ddot

    def stage(carry, cw):
        (kq, kv, sq, sv), (c, w) = carry, cw
        x, v = q + c * dt * kq, q_dot + c * dt * kv
        a = forward_dynamics(x, v, tau, params)
        return (v, a, sq + w * v, sv + w * a), None

    coeffs = (jnp.asarray(RK4_NODES), jnp.asarray(RK4_WEIGHTS))
    (_, _, sq, sv), _ = jax.lax.scan(stage, (q_dot, k1v, q_dot, k1v), coeffs)
    return q + dt / 6 * sq, q_dot + dt / 6 * sv
