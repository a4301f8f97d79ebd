"""Finite-horizon predictive ZMP pattern generator (second paper, eq. 9–12).

Same cart-table model as Kajita's preview control (:mod:`zmpjax.control.preview`,
paper eq. 5–6), state x_k = [x, ẋ, ẍ], jerk input u_k, ZMP y_k = C x_k with
C = [1, 0, −z_c/g]. Over a horizon of N samples the outputs stack as (eq. 9)

    Y_{k+1} = [y_{k+1}, …, y_{k+N}]ᵀ = F x_k + Φ U_k,
    F_i = C Aⁱ,   Φ_ij = C A^{i−j} B  (j ≤ i, else 0),   U_k = [u_k, …, u_{k+N−1}]ᵀ.

**Analytic generator** (eq. 7, 10–11): minimise Q |Y_{k+1} − Y_ref|² + R |U_k|²:

    U_k = −(ΦᵀΦ + (R/Q) I)⁻¹ Φᵀ (F x_k − Y_ref),

receding horizon: only u_k is applied. Its gain row k = e₁ᵀ(ΦᵀΦ + (R/Q) I)⁻¹Φᵀ
does not depend on k, so u_k = Σ_j k_j Y_ref,k+j − (k F) x_k is a state feedback
plus an FIR preview of the reference (computed for every k at once by
:func:`zmpjax.control.preview.preview_feedforward`), run as one ``lax.scan``.
The paper penalises the jerk itself (eq. 7), Kajita its increment and the
integrated error (thesis eq. 1.19): the two are different laws that agree
closely for a long horizon and small R/Q (tests/test_predictive.py).

**ZMP-limited generator** (eq. 12): the same objective subject to

    Y_min ≤ F x_k + Φ U_k ≤ Y_max,

with [Y_min, Y_max] the region of trust over the horizon shrunk by a margin on
each side; one QP per sample through :mod:`zmpjax.control.qp` (its dual active-set
backend: the Hessian and the constraint matrix are the same at every sample, so
they are factorised once per configuration, and each QP is warm-started from the
previous sample's multipliers shifted by one sample, the receding horizon's
shift). A QP that does not converge is reported per sample; its step falls back
to the analytic input so that the pattern stays finite (never used silently:
callers count it).

**Trajectory-free linear MPC** (Wieber 2006, "Trajectory free linear model predictive
control for stable walking in the presence of strong perturbations", Humanoids; its
scheme without a ZMP reference, as isri-aist/CentroidalControlCollection's
``LinearMpcZmp`` implements it): the same constraints, the jerk alone as the cost,

    min ½ |U_k|²   s.t.   Y_min ≤ F x_k + Φ U_k ≤ Y_max,

(``objective="jerk"``): no desired ZMP enters; the support polygon alone shapes the
plan. It is the limit R/Q → ∞ of eq. 12, which no finite ``predictive_Q`` reaches: the
plan rides the bounds whenever the CoM must move (a ``margin`` keeps it off them).
Jerk alone never brings the CoM to rest: a drift ẋ ≠ 0, ẍ = 0 costs no jerk and keeps
the ZMP inside over the horizon until the bound is seen, so the CoM bounces between the
final foot's bounds (up to 0.085 m/s at the end of the quick Table 2.2 walks). Two
terms of the field fix it, neither a trajectory (velocity_weight α > 0):

    min ½ |U_k|² + ½ α |Ẋ_{k+1}|²,   Ẋ_{k+1} = F_v x_k + Φ_v U_k  (the CoM velocities),

the velocity term of Herdt, Diedam, Wieber et al. 2010 ("Online walking motion
generation with automatic footstep placement", Advanced Robotics) with a zero reference
speed, which makes the plan stop where the supports let it; and the terminal capture
point ξ = x + ẋ/ω at t_{k+N} inside that sample's bounds (the capturability constraint
of Sherikov, Dimitrov, Wieber 2014), without which a slowed CoM can fall behind the
last foot while its ZMP stays on the bound (α = 3: the CoM diverged on a quick gait
with every QP converged). The same factorisation and warm start as eq. 12; a failed QP
falls back to zero jerk.

The horizon is a traced number of samples ``horizon`` ≤ the static size
``n_horizon``: rows beyond it get zero weight and no constraint, which makes
the inputs beyond it exactly zero and the first input that of the N = horizon
problem. The reference and bounds are held at their last value past the end.
Written for one configuration; jittable and vmappable.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control import qp
from zmpjax.control.preview import preview_feedforward
from zmpjax.models.cart_table import cart_table_matrices

UNCONSTRAINED = 1.0  # m, right-hand side of the inactive constraint rows (0 ≤ 1)


def prediction_matrices(
    com_height: Array, T: Array, n_horizon: int, gravity: Array
) -> tuple[Array, Array]:
    """F (N, 3) and Φ (N, N) of eq. 9 for N = ``n_horizon`` samples of T [s]."""
    A, B, C = cart_table_matrices(com_height, T, gravity)
    return output_prediction(A, B, C, n_horizon)


def output_prediction(A: Array, B: Array, c: Array, n_horizon: int) -> tuple[Array, Array]:
    """F (N, 3) and Φ (N, N) of eq. 9 for the output c x (c (3,)) of the cart A, B."""

    def power(M, _):
        M = M @ A
        return M, M

    _, powers = jax.lax.scan(power, jnp.eye(3), None, length=n_horizon)  # A¹ … A^N
    F = jnp.einsum("j,nji->ni", c, powers)
    # impulse response h_m = c A^m B, m = 0 … N−1 (A⁰ = I)
    h = jnp.concatenate([jnp.atleast_1d(c @ B), (F @ B)[:-1]])
    i, j = jnp.meshgrid(jnp.arange(n_horizon), jnp.arange(n_horizon), indexing="ij")
    Phi = jnp.where(i >= j, h[jnp.clip(i - j, 0)], 0.0)
    return F, Phi


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PredictiveProblem:
    """The stacked problem of one configuration.

    A: (3, 3), B: (3,) the sampled cart (eq. 6); F: (N, 3), Phi: (N, N) of eq. 9;
    weight: (N,) 1 inside the horizon, 0 beyond; H: (N, N) Hessian ΦᵀWΦ + (R/Q) I;
    gain: (N,) the analytic gain row k.
    """

    A: Array
    B: Array

    F: Array
    Phi: Array
    weight: Array
    H: Array
    gain: Array


def predictive_problem(
    com_height: Array,
    T: Array,
    Q: Array,
    R: Array,
    n_horizon: int,
    horizon: Array | None,
    gravity: Array,
) -> PredictiveProblem:
    """Stacked matrices and the analytic gain row of eq. 10.

    Args:
      com_height: z_c [m].  T: sampling time [s].  Q, R: weights of eq. 7
        (ZMP error [1/m²], jerk [s⁶/m²]; only R/Q matters).
      n_horizon: static size N.  horizon: traced number of samples ≤ N
        (None: N).  gravity: g [m/s²].
    """
    A, B, _ = cart_table_matrices(com_height, T, gravity)
    F, Phi = prediction_matrices(com_height, T, n_horizon, gravity)
    horizon = n_horizon if horizon is None else horizon
    weight = (jnp.arange(n_horizon) < horizon).astype(float)
    WPhi = weight[:, None] * Phi
    eye = jnp.eye(n_horizon)
    H = Phi.T @ WPhi + (R / Q) * eye
    # k = e₁ᵀ H⁻¹ ΦᵀW from the QR factors of the stacked least-squares matrix
    # M = [WΦ; √(R/Q) I] (H = MᵀM): cond(M) = √cond(H), which keeps small R/Q accurate
    # (Householder in plain XLA: the batched LAPACK QR hung sharded over 2 CPU devices)
    M = jnp.concatenate([WPhi, jnp.sqrt(R / Q) * eye])
    gain = _first_row_of_pinv(M)[:n_horizon]
    return PredictiveProblem(A=A, B=B, F=F, Phi=Phi, weight=weight, H=H, gain=gain)


def _first_row_of_pinv(M: Array) -> Array:
    """e₁ᵀ M⁺ (m,) of a full-column-rank M (m, n): with M = Q R (Householder, plain XLA
    ops), e₁ᵀ R⁻¹ Q₁ᵀ = (Q [y; 0])ᵀ where Rᵀ y = e₁."""
    m, n = M.shape
    idx = jnp.arange(m)

    def reflect(k, c):
        A, V = c
        x = jnp.where(idx >= k, A[:, k], 0.0)
        xk = x[k]
        alpha = -jnp.where(xk >= 0, 1.0, -1.0) * jnp.sqrt(x @ x)
        v = x - alpha * (idx == k)
        v = v / jnp.sqrt(jnp.maximum(v @ v, 1e-300))
        A = A - 2.0 * jnp.outer(v, v @ A)
        return A, jax.lax.dynamic_update_slice(V, v[None], (k, 0))

    A, V = jax.lax.fori_loop(0, n, reflect, (M, jnp.zeros((n, m))))
    Rt = jnp.tril(A[:n].T)
    y = qp.linalg.solve_lower(Rt, jnp.zeros(n).at[0].set(1.0))
    z = jnp.concatenate([y, jnp.zeros(m - n)])

    def apply(i, z):  # z ← H_k z for k = n−1 … 0: Q [y; 0] = H_0 ⋯ H_{n−1} [y; 0]
        v = V[n - 1 - i]
        return z - 2.0 * v * (v @ z)

    return jax.lax.fori_loop(0, n, apply, z)


def closed_loop_radius(problem: PredictiveProblem) -> Array:
    """Spectral radius of the analytic generator's loop x_{k+1} = (A − B k F) x_k.

    The receding-horizon law of eq. 10 has no terminal cost: with too short a
    horizon or too small an R/Q it leaves the CoM's divergent mode e^{ωT}
    uncontrolled (radius > 1) and the generated pattern diverges.
    """
    A_cl = problem.A - jnp.outer(problem.B, problem.gain @ problem.F)
    return jnp.max(jnp.abs(jnp.linalg.eigvals(A_cl)))


def predictive_reference(
    problem: PredictiveProblem, p_ref: Array, x0: Array | None = None
) -> tuple[Array, Array]:
    """Run the analytic receding-horizon generator (eq. 10–11) over a desired ZMP.

    Args:
      problem: from :func:`predictive_problem` (its com_height and T).
      p_ref: (n,) desired ZMP [m] at t_k = kT.  x0: (3,) initial CoM state
        (default at rest at p_ref[0]).

    Returns:
      states (n, 3) CoM [x, ẋ, ẍ] at t_k and jerk (n,) applied on [t_k, t_{k+1}).
    """
    A, B = problem.A, problem.B
    ff = preview_feedforward(problem.gain, p_ref)  # Σ_j k_j p_ref[k+j]
    Kx = problem.gain @ problem.F
    x0 = jnp.array([p_ref[0], 0.0, 0.0]) if x0 is None else x0

    def step(x, f):
        u = f - Kx @ x
        return A @ x + B * u, (x, u)

    _, (states, jerk) = jax.lax.scan(step, x0, ff)
    return states, jerk


def horizon_window(values: Array, n_horizon: int) -> Array:
    """(n, N) windows values[k+1 … k+N] for every k, held at the last value past the end."""
    n = values.shape[0]
    padded = jnp.concatenate([values[1:], jnp.full(n_horizon, values[-1])])
    idx = jnp.arange(n)[:, None] + jnp.arange(n_horizon)[None, :]
    return padded[idx]


def constrained_reference(
    problem: PredictiveProblem,
    p_ref: Array,
    lower: Array,
    upper: Array,
    margin: Array,
    x0: Array | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    backend: str = "dual",
    objective: str = "tracking",
    velocity_weight: Array = 0.0,
    omega: Array | None = None,
) -> tuple[Array, Array, Array, Array]:
    """Run the ZMP-limited receding-horizon generator (eq. 12), one QP per sample.

    Args:
      problem: from :func:`predictive_problem`.
      p_ref, lower, upper: (n,) desired ZMP and region-of-trust bounds [m] at t_k.
      margin: () inset [m] of the bounds on each side: the QP enforces
        lower + margin ≤ y_{k+j} ≤ upper − margin for j = 1 … horizon.
      x0: (3,) initial CoM state (default at rest at p_ref[0]).
      tol, max_iter: the QP backend's (None: its defaults). backend (static): one of
        :data:`zmpjax.control.qp.BACKENDS` (``"qpax"``: the benchmark's baseline).
      objective (static): ``"tracking"`` (eq. 12, ``p_ref`` tracked with the problem's
        Q, R) or ``"jerk"`` (Wieber 2006, module docstring: Hessian I, no linear term,
        ``p_ref`` only sets x0; a failed QP falls back to zero jerk).
      velocity_weight: () α [1/s⁴] of the jerk objective's CoM-velocity term; omega: ()
        √(g/z_c) [1/s] of its terminal capture-point rows (None: no terminal rows).

    Returns:
      states (n, 3), jerk (n,), converged (n,) bool per QP, violation (n,) the
      QP's max constraint violation [m] (≤ 0 when strictly feasible).
    """
    A, B = problem.A, problem.B
    N = problem.gain.shape[0]
    active = problem.weight > 0
    Y_ref = horizon_window(p_ref, N)
    Y_max = jnp.where(active, horizon_window(upper, N) - margin, UNCONSTRAINED)
    Y_min = jnp.where(active, horizon_window(lower, N) + margin, -UNCONSTRAINED)
    WPhi = problem.weight[:, None] * problem.Phi
    G = jnp.concatenate([WPhi, -WPhi])
    x0 = jnp.array([p_ref[0], 0.0, 0.0]) if x0 is None else x0

    if objective not in ("tracking", "jerk"):
        raise ValueError(f"objective must be 'tracking' or 'jerk', got {objective!r}")
    track = objective == "tracking"
    terminal = not track and omega is not None
    if track:
        H = problem.H
    else:  # module docstring: ½|U|² + ½α|Ẋ|², capture point at t_{k+horizon} inside
        F_v, Phi_v = output_prediction(problem.A, problem.B, jnp.array([0.0, 1.0, 0.0]), N)
        WPhi_v = problem.weight[:, None] * Phi_v
        H = jnp.eye(N) + velocity_weight * Phi_v.T @ WPhi_v
        Qx = velocity_weight * WPhi_v.T @ F_v  # q = Qx x
        if terminal:
            last = (jnp.arange(N) == jnp.sum(problem.weight) - 1).astype(float)
            F_x, Phi_x = output_prediction(problem.A, problem.B, jnp.array([1.0, 0, 0]), N)
            F_xi = last @ (F_x + F_v / omega)
            Phi_xi = last @ (Phi_x + Phi_v / omega)
            G = jnp.concatenate([G, Phi_xi[None], -Phi_xi[None]])
    factor = qp.factor(H, G) if backend == "dual" else None

    def shift(lam):  # row j predicts y_{k+1+j}: at the next sample it is row j − 1
        hi, lo = lam[:N], lam[N : 2 * N]
        return jnp.concatenate([hi[1:], hi[-1:], lo[1:], lo[-1:], lam[2 * N :]])

    def step(carry, inputs):
        x, lam = carry
        y_ref, y_max, y_min = inputs
        free = problem.F @ x
        q = WPhi.T @ (free - y_ref) if track else Qx @ x
        h = [jnp.where(active, y_max - free, y_max), jnp.where(active, free - y_min, -y_min)]
        if terminal:
            xi = F_xi @ x
            h += [jnp.atleast_1d(last @ y_max - xi), jnp.atleast_1d(xi - last @ y_min)]
        h = jnp.concatenate(h)
        if backend == "dual":
            res = qp.solve_factored(factor, q, h, shift(lam), tol=tol, max_iter=max_iter)
        else:
            res = qp.solve(  # qpax ignores the warm start
                H, q, G, h, shift(lam), tol=tol, max_iter=max_iter, backend=backend
            )
        u_free = -problem.gain @ (free - y_ref) if track else 0.0
        u = jnp.where(res.converged, res.x[0], u_free)
        lam = jnp.where(res.converged, res.lam, lam)
        return (A @ x + B * u, lam), (x, u, res.converged, res.max_violation)

    init = (x0, jnp.zeros(G.shape[0]))
    _, (states, jerk, converged, violation) = jax.lax.scan(step, init, (Y_ref, Y_max, Y_min))
    return states, jerk, converged, violation
