"""The four-link MPC's condensed QP (thesis §3.2.3, eq. 3.12–3.23; SPEC §3.4): its
parameters (:class:`MPCTuning`, :class:`MPCController`) and the QP about a state.

About the current state x₀ = (q, q̇) and the static torque u₀ = H(q, 0):

* linearised dynamics ẋ = A x + B u + h (eq. 3.12–3.13) and CoM vertical
  acceleration ÿ = S x + T u + c (eq. 3.14; the offset c, absent in the
  thesis's notation, is needed because the linearisation point is not an
  equilibrium), both by ``jax.jacfwd`` of the nonlinear model;
* exact zero-order-hold discretisation x_{k+1} = A_d x_k + B_d u_k + h_d
  (matrix exponential of the augmented system);
* horizon N = 15, cost Σ_{k<N} (x_k − x_ref)ᵀQ(x_k − x_ref) + (u_k − u_ref)ᵀR(u_k − u_ref)
  + (x_N − x_ref)ᵀQ_N(x_N − x_ref) (eq. 3.17, 3.20: H = diag[Q, R, …, Q_N]; the
  thesis does not give Q_N), Q = diag(q_angle·1₄, q_rate·1₄), R = r·1₄;
* terminal weight Q_N (``terminal``, :class:`MPCTuning`): by default the stabilising solution
  of the discrete Riccati equation of (A_d, B_d, Q, R) at the current
  linearisation (:func:`zmpjax.control.dare.dare`), i.e. the infinite-horizon
  LQR cost-to-go, so that the unconstrained MPC *is* that LQR. With Q_N = Q
  (``terminal`` = ``"q"``, the earlier choice) the unconstrained closed loop
  about the standing pose is unstable for y_c ≥ 0.8 m: spectral radius of
  A_d − B_d K 0.975 / 0.993 / 1.008 / 1.015 at y_c = 0.55 / 0.7 / 0.8 /
  0.85 m (0.939 at every height with the DARE weight); the 0.3 s horizon is
  about one time constant √(y_c/g) of the pendulum. The slow drift then
  carried the CoM out of the RoT within the 2 s after a push (largest
  admissible impulse 10.8 kg m/s at 0.85 m, benchmarks/RESULTS.md issue 6);
* linearised ZMP inequalities for k = 0..N−1 (eq. 3.15–3.16 with the SPEC's
  F = m_tot (g + ÿ)): τ1,k ≤ ξ_pos m_tot (g + ÿ_k), −τ1,k ≤ −ξ_neg m_tot (g + ÿ_k),
  with the RoT shrunk by ``zmp_margin`` on each side (default 1 mm: the
  linearised constraint, when active, let the nonlinear ZMP exceed the RoT by
  ~1e-4 m at 20 kg m/s with no margin);
* condensed form: the dynamics equalities (3.21, 3.24) are eliminated,
  X = Φ x₀ + Γ U + w, leaving a 4N-variable QP with 2N inequalities
  (:mod:`zmpjax.control.qp`). No torque limits (the thesis has none).

:func:`linearisation` computes what depends on the linearisation only (P, G, Q_N, the
blocks Ψ_m = A_d^m B_d, the free response); :func:`qp_vectors` the state- and
reference-dependent q and h, so that a held linearisation (``relinearise_every``) is
reused from another state (:func:`free_response`). The matrix exponential is matmuls
only (Paterson–Stockmeyer); the terminal Riccati weight's SDA stops at convergence and
its 8 × 8 solves are one LAPACK call for a single run, Python-unrolled elimination under
``vmap`` (:func:`zmpjax.control.qp.linalg.small_solve`). The condensing uses the
block-Toeplitz structure of Γ (Ψ_m by doublings of the augmented A_d,
:func:`_toeplitz_gram`); Γ itself is never formed (under ``vmap`` writing it cost more
than the products). On the CPU each small operation in the sample loop is a kernel
launch (~0.2–0.4 µs), which is what these choices count (benchmarks/RESULTS.md, issue 14).
With the ``"native"`` QP backend everything after :func:`linearise` — ZOH, Q_N, condensing,
q and h — is one compiled kernel instead (``mpc_native.cc``, :func:`_native_qp`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from enum import IntEnum
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control import qp
from zmpjax.control.dare import dare
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT, FourLinkParams
from zmpjax.params import category_names, param

TS = 0.02  # s
HORIZON = 15
# SDA converges quadratically (error ~ ρ^(2^k), ρ the closed loop's squared spectral radius,
# ~0.88 here): 8 doublings were within 3e-13 of SciPy on 3,200 perturbed linearisations and
# 12 leave room for ρ up to 0.99 (30, the earlier count, cost 2.5x more; tests/test_mpc.py).
# The doublings stop once an update is under DARE_TOL (relative; the next error is ~its
# square): 9 about a standing or pushed robot, the same Q_N as 12 there (issue 14)
DARE_DOUBLINGS = 12
DARE_TOL = 1e-8


@functools.cache
def _toeplitz_spread(N: int) -> np.ndarray:
    """(N, N, N) 0/1, [k, j, m] = 1 iff m = k − 1 − j: row k of S Γ_k has S Ψ_{k−1−j} in
    input block j (static N)."""
    k, j, m = np.ogrid[:N, :N, :N]
    return (m == k - 1 - j).astype(float)


@functools.cache
def _diagonal_sum(N: int) -> np.ndarray:
    """(N, N, N) 0/1, [j, m, k] = 1 iff k = m + j: block j of Σ_k Γ_kᵀ w_k sums
    Ψ_mᵀ w_{m+j+1} (static N)."""
    j, m, k = np.ogrid[:N, :N, :N]
    return (k == m + j).astype(float)


Terminal = IntEnum("Terminal", "DARE Q", start=0)  # Q_N: DARE cost-to-go, or Q_N = Q
TERMINALS = category_names(Terminal)  # the ``terminal`` codes' names
_MPC = dict(acts_with={"controller": "mpc"})  # the MPC's tuning acts in MPC runs only


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class MPCTuning:
    """MPC weights and options, the sweepable group (columns ``mpc_`` + field name).

    q_angle [1/rad²], q_rate [s²/rad²], r [1/(N m)²]: cost weights; zmp_margin [m]:
    RoT inset per side; terminal: a :class:`Terminal` code (DARE: Q_N from the DARE, Q:
    Q_N = Q; a name given here is turned into its code); horizon (static) N and ts [s]
    T_s, read as :class:`MPCController`'s ``horizon`` and ``ts`` (the thesis does not
    state its N and T_s; columns ``mpc_horizon``, ``mpc_ts``); qp_backend
    (static, column ``mpc_qp_backend``): the solver of :mod:`zmpjax.control.qp`
    (``"dual"``; ``"native"``, the same algorithm compiled, and with it the condensing
    after the linearisation (:func:`build_qp_tracking`): the same QP to rounding, ~2×
    faster for one run and batched; ``"qpax"``, the benchmark's baseline); qp_shortcut
    (static, qpax only): try the unconstrained minimiser
    first, for single, unbatched rollouts only.
    """

    q_angle: Array = param(1e3, "", "MPC weight on angle errors", low=0.0, low_open=True, **_MPC)
    q_rate: Array = param(1e2, "", "MPC weight on rate errors", low=0.0, **_MPC)
    r: Array = param(1e-3, "", "MPC weight on torque deviations", low=0.0, low_open=True, **_MPC)
    zmp_margin: Array = param(1e-3, "m", "MPC RoT inset per side", low=0.0, high=0.05, **_MPC)
    terminal: Array = param(
        "dare", "", "MPC terminal weight: DARE cost-to-go or Q_N = Q", choices=TERMINALS, **_MPC
    )
    qp_shortcut: bool = param(
        False,
        "",
        "unconstrained QP minimiser first (qpax backend only)",
        static=True,
        acts_with={"controller": "mpc", "mpc_qp_backend": "qpax"},
    )
    horizon: int = param(
        HORIZON, "", "MPC horizon N [samples]", low=2, high=60, static=True, **_MPC
    )
    ts: float = param(TS, "s", "MPC sample time T_s", low=0.002, high=0.1, static=True, **_MPC)
    relinearise_every: int = param(
        1,
        "",
        "MPC samples per linearisation (1: every sample)",
        low=1,
        high=10,
        static=True,
        **_MPC,
    )
    qp_backend: str = param(
        "dual",
        "",
        "MPC QP solver (zmpjax.control.qp)",
        choices=qp.BACKENDS,
        static=True,
        **_MPC,
    )

    def __post_init__(self):
        if isinstance(self.terminal, str):  # the declared default is the category's name
            object.__setattr__(self, "terminal", TERMINALS.index(self.terminal))


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class MPCController:
    """MPC parameters: tuning (:class:`MPCTuning`, also its horizon N and sample time
    T_s), rot_lo/rot_hi [m], the model."""

    tuning: MPCTuning = field(default_factory=MPCTuning)
    rot_lo: Array = ROT[0]
    rot_hi: Array = ROT[1]
    params: FourLinkParams = field(kw_only=True)

    @property
    def horizon(self) -> int:
        """N (static), from the tuning."""
        return self.tuning.horizon

    @property
    def ts(self) -> float:
        """T_s [s], from the tuning."""
        return self.tuning.ts


def linearise(q: Array, q_dot: Array, params: FourLinkParams):
    """(A (8,8), B (8,4), h (8,), S (8,), T (4,), c ()) about (q, q̇) and u₀ = H(q, 0)."""
    x0 = jnp.concatenate([q, q_dot])
    u0 = fl.gravity_torque(q, params)

    def f_ydd(x, u):  # (ẋ (8,), ÿ_CoM (1,)): one forward-dynamics trace for both Jacobians
        qdd = fl.forward_dynamics(x[:4], x[4:], u, params)
        ydd = fl.com_acceleration(x[:4], x[4:], qdd, params)[1]
        return jnp.concatenate([x[4:], qdd, ydd[None]])

    Jx, Ju = jax.jacfwd(f_ydd, argnums=(0, 1))(x0, u0)
    f0 = f_ydd(x0, u0)
    A, B, S, T = Jx[:8], Ju[:8], Jx[8], Ju[8]
    h = f0[:8] - A @ x0 - B @ u0
    c = f0[8] - S @ x0 - T @ u0
    return A, B, h, S, T, c


def discretise(A: Array, B: Array, h: Array, ts: Array):
    """Zero-order hold: (A_d, B_d, h_d) from the matrix exponential of [[A, B, h], [0, 0, 0]]."""
    n, m = B.shape
    # the last column of the exponential is linear in h: scaled by a power of two (exact)
    # so that it does not set the number of squarings (‖h T_s‖₁ ~ 2 ‖A T_s‖₁ here)
    norm_a = jnp.maximum(jnp.max(jnp.sum(jnp.abs(A), axis=0)), 1.0 / ts)
    k = jnp.clip(jnp.ceil(jnp.log2(jnp.sum(jnp.abs(h)) / norm_a)), 0, 60)
    scale = 2.0**-k
    top = jnp.concatenate([A, B, (h * scale)[:, None]], axis=1) * ts
    Maug = jnp.concatenate([top, jnp.zeros((m + 1, n + m + 1))])
    E = qp.linalg.expm(Maug)
    return E[:n, :n], E[:n, n : n + m], E[:n, -1] / scale


def _state_weights(t: MPCTuning) -> Array:
    """diag(Q) (8,): q_angle on the four angles, q_rate on the four rates."""
    return jnp.concatenate([jnp.full(4, t.q_angle), jnp.full(4, t.q_rate)])


def terminal_weight(ctrl: MPCController, Ad: Array, Bd: Array) -> Array:
    """Q_N (8, 8): the DARE solution of (A_d, B_d, Q, R) if ``terminal`` is DARE, else Q."""
    t = ctrl.tuning
    Q = jnp.diag(_state_weights(t))
    PN = dare(
        Ad, Bd, Q, t.r * jnp.eye(Bd.shape[1]), DARE_DOUBLINGS, qp.linalg.small_solve, DARE_TOL
    )
    return jnp.where(t.terminal == Terminal.DARE, 0.5 * (PN + PN.T), Q)


class QPData(NamedTuple):
    """Condensed QP ½UᵀPU + qᵀU s.t. GU ≤ h_ineq, U = (u_0..u_{N−1}) (4N,)."""

    P: Array
    q: Array
    G: Array
    h: Array


def _toeplitz_gram(Psi: Array, Qd: Array, QN: Array) -> Array:
    """Σ_{k=1}^{N−1} Γ_kᵀ diag(Qd) Γ_k + Γ_Nᵀ Q_N Γ_N (nu N, nu N) from the blocks Ψ_m (N, nx, nu).

    Block (i, j) is U_ij + Ψ_{N−1−i}ᵀ Q_N Ψ_{N−1−j} with U_ij = Σ_{k>max(i,j)}^{N−1}
    Ψ_{k−1−i}ᵀ Q Ψ_{k−1−j}, which satisfies U_ij = U_{i+1,j+1} + T_{N−2−i,N−2−j}
    (T_ab = Ψ_aᵀ Q Ψ_b): a suffix sum along the diagonals of the flipped T, done in
    ⌈log₂ N⌉ shifted additions. ~30 k multiply-adds instead of the ~0.4 M of the
    dense Γᵀ Q Γ (issue 14)."""
    N, nx, nu = Psi.shape
    rows = jnp.transpose(Psi, (0, 2, 1)).reshape(N * nu, nx)  # block m: Ψ_mᵀ
    flip = rows.reshape(N, nu, nx)[::-1].reshape(N * nu, nx)  # block i: Ψ_{N−1−i}ᵀ
    Tf = (flip[nu:] * Qd) @ flip[nu:].T  # block (i, j): T_{N−2−i, N−2−j}, i, j ≤ N−2
    U = jnp.pad(Tf, ((0, nu), (0, nu)))  # U_{N−1,·} = U_{·,N−1} = 0
    shift = 1
    while shift < N:  # U_ij ← U_ij + U_{i+s,j+s}: after s = 1, 2, 4, … the whole suffix
        b = shift * nu
        U = U + jnp.pad(U[b:, b:], ((0, b), (0, b)))
        shift *= 2
    return U + flip @ QN @ flip.T


def build_qp_tracking(
    ctrl: MPCController, q: Array, q_dot: Array, x_refs: Array, u_refs: Array
) -> QPData:
    """Condensed MPC QP at state (q, q̇) (4,) for a moving reference.

    x_refs: (N, 8) reference states (q_ref, q̇_ref) for k = 1..N (one T_s apart);
    u_refs: (N, 4) reference torques for k = 0..N−1 (for a standing pose H(q, 0),
    for a moving one the inverse-dynamics torque M q̈_ref + H).
    """
    if ctrl.tuning.qp_backend == "native":
        return _native_qp(ctrl, q, q_dot, x_refs, u_refs)
    lin = linearisation(ctrl, q, q_dot)
    qv, hv = qp_vectors(ctrl, lin, lin.xbar, x_refs, u_refs)
    return QPData(P=lin.P, q=qv, G=lin.G, h=hv)


def _native_qp(ctrl: MPCController, q: Array, q_dot: Array, x_refs: Array, u_refs: Array) -> QPData:
    """:func:`build_qp_tracking` with everything after :func:`linearise` in one compiled
    kernel (``mpc_native.cc``, built with the ``"native"`` QP backend): the ZOH, Q_N, the
    condensing, q and h, ~400 small XLA operations per sample otherwise."""
    from zmpjax.control.qp import native

    params, N, t = ctrl.params, ctrl.horizon, ctrl.tuning
    native.load()
    A, B, h, S, T, c = linearise(q, q_dot, params)
    nu = B.shape[1]
    m_tot = fl.total_mass(params)
    hi, lo = _rot(ctrl)
    scalars = [ctrl.ts, t.r, t.terminal, hi * m_tot, lo * m_tot, params.gravity]
    w = jnp.concatenate(
        [jnp.stack([jnp.asarray(v, jnp.float64) for v in scalars]), _state_weights(t)]
    )
    x0 = jnp.concatenate([q, q_dot])
    f64 = jnp.float64
    out = (
        jax.ShapeDtypeStruct((N * nu, N * nu), f64),
        jax.ShapeDtypeStruct((N * nu,), f64),
        jax.ShapeDtypeStruct((2 * N, N * nu), f64),
        jax.ShapeDtypeStruct((2 * N,), f64),
    )
    call = jax.ffi.ffi_call(native.MPC_TARGET, out, vmap_method="broadcast_all")
    args = (A, B, h, S, T, c, x0, x_refs, u_refs, w)
    return QPData(*call(*(jnp.asarray(a, f64) for a in args)))


class Linearisation(NamedTuple):
    """The condensed QP's parts from one linearisation about x_lin = (q, q̇)
    (:func:`linearisation`): P, G depend on the linearisation only; the free response
    x̄ (N+1, nx) from x_lin; Ψ (N, nx, nu) = A_d^m B_d; Q_N; S (nx,), c () of ÿ = S x +
    T u + c; with ``powers`` also A_pow (N+1, nx, nx) = A_d^k, so that the free response
    from another state x₀ is x̄ + A_pow (x₀ − x_lin) (:func:`free_response`)."""

    P: Array
    G: Array
    xbar: Array
    Psi: Array
    QN: Array
    S: Array
    c: Array
    x_lin: Array
    A_pow: Array | None


def linearisation(ctrl: MPCController, q: Array, q_dot: Array, powers: bool = False):
    """:class:`Linearisation` of the MPC QP about (q, q̇) (4,); powers (static): keep A_d^k."""
    params, N = ctrl.params, ctrl.horizon
    m_tot = fl.total_mass(params)
    A, B, h, S, T, c = linearise(q, q_dot, params)
    Ad, Bd, hd = discretise(A, B, h, ctrl.ts)
    nx, nu = Bd.shape
    x0 = jnp.concatenate([q, q_dot])
    # x_k = x̄_k + Γ_k U with the free response x̄_{k+1} = A_d x̄_k + h_d and the block
    # Toeplitz Γ_k = [Ψ_{k−1} … Ψ_0 0 …], Ψ_m = A_d^m B_d. With Ā = [[A_d, h_d], [0, 1]] and
    # C_0 = [[B_d, x_0], [0, 1]], C_k = Ā^k C_0 = [[Ψ_k, x̄_k], [0, 1]]: all N + 1 blocks by
    # ⌈log₂(N + 1)⌉ doublings [C_0 … C_{2^j−1}] → [·, Ā^(2^j) ·] (2 products each, against
    # the N products and ~7 slicing kernels per step of the sequential recursion; issue 14);
    # with ``powers`` C_0 also holds [I; 0], whose blocks are A_d^k
    Abar = jnp.concatenate(
        [jnp.concatenate([Ad, hd[:, None]], axis=1), jnp.eye(1, nx + 1, nx, dtype=Ad.dtype)]
    )
    cols = [Bd, x0[:, None]] + ([jnp.eye(nx, dtype=Ad.dtype)] if powers else [])
    w = nu + 1 + (nx if powers else 0)  # columns per block
    Cs = jnp.concatenate(
        [jnp.concatenate(cols, axis=1), jnp.eye(1, w, nu, dtype=Ad.dtype)]
    )  # (nx + 1, w): block count 1
    blocks, Apow = 1, Abar
    while blocks < N + 1:
        Cs = jnp.concatenate([Cs, Apow @ Cs], axis=1)
        blocks *= 2
        if blocks < N + 1:
            Apow = Apow @ Apow
    Cs = Cs[:nx, : (N + 1) * w].reshape(nx, N + 1, w)
    Psi = jnp.transpose(Cs[:, :N, :nu], (1, 0, 2))  # (N, nx, nu)
    xbar = Cs[:, :, nu].T  # (N+1, nx)
    A_pow = jnp.transpose(Cs[:, :, nu + 1 :], (1, 0, 2)) if powers else None
    # Γ_k = [Ψ_{k−1} … Ψ_0 0 …] is never formed: under vmap its (N+1) nx × N nu entries per
    # problem cost more to write and transpose (~27 µs per lane at batch 1,024) than every
    # product here. What the QP needs from it is Toeplitz in the block index, so it is
    # computed on the N blocks Ψ_m and spread by constant 0/1 tensors (issue 14)
    Qd = _state_weights(ctrl.tuning)
    QN = terminal_weight(ctrl, Ad, Bd)
    P = 2 * (_toeplitz_gram(Psi, Qd, QN) + ctrl.tuning.r * jnp.eye(nu * N))

    # ZMP rows for k = 0..N−1: τ1,k − ξ m (g + S x_k + T u_k + c) ≤ 0 (ξ = hi), and
    # −τ1,k + ξ m (g + S x_k + T u_k + c) ≤ 0 (ξ = lo); S x_k = S x̄_k + Σ_{j<k} S Ψ_{k−1−j} u_j
    ydd_U = jnp.einsum("kjm,mb->kjb", _toeplitz_spread(N), S @ Psi)  # (N, N, nu)
    ydd_U = (ydd_U + jnp.eye(N)[:, :, None] * T).reshape(N, N * nu)
    tau1_U = jnp.asarray(np.eye(N * nu)[::nu])  # (N, nuN): τ1,k = U[k nu]
    hi, lo = _rot(ctrl)
    G = jnp.concatenate([tau1_U - hi * m_tot * ydd_U, -tau1_U + lo * m_tot * ydd_U])
    return Linearisation(0.5 * (P + P.T), G, xbar, Psi, QN, S, c, x0, A_pow)


def _rot(ctrl: MPCController) -> tuple[Array, Array]:
    """The RoT's ends inset by ``zmp_margin``: (hi, lo) [m]."""
    return ctrl.rot_hi - ctrl.tuning.zmp_margin, ctrl.rot_lo + ctrl.tuning.zmp_margin


def free_response(lin: Linearisation, x0: Array) -> Array:
    """x̄ (N+1, nx) of the model linearised about x_lin, started at x₀ (nx,) (needs A_pow)."""
    return lin.xbar + jnp.einsum("kij,j->ki", lin.A_pow, x0 - lin.x_lin)


def qp_vectors(
    ctrl: MPCController, lin: Linearisation, xbar: Array, x_refs: Array, u_refs: Array
) -> tuple[Array, Array]:
    """(q (nu N,), h (2N,)) of the QP with linearisation ``lin`` and free response x̄ (N+1, nx)
    (:func:`build_qp_tracking` for x_refs, u_refs)."""
    N = ctrl.horizon
    m_tot, g = fl.total_mass(ctrl.params), ctrl.params.gravity
    r = ctrl.tuning.r
    Qd = _state_weights(ctrl.tuning)
    # q: block j = Σ_{k>j} Ψ_{k−1−j}ᵀ w_k, w_k = Q (x̄_k − x_ref,k) (k < N), Q_N (x̄_N − x_ref,N)
    e = xbar[1:] - x_refs  # (N, nx), k = 1..N
    wk = jnp.concatenate([e[: N - 1] * Qd, (lin.QN @ e[N - 1])[None]])  # (N, nx)
    R = jnp.einsum("mib,ki->mbk", lin.Psi, wk)  # (N, nu, N): Ψ_mᵀ w_{k+1}
    qv = 2 * (jnp.einsum("mbk,jmk->jb", R, _diagonal_sum(N)).reshape(-1) - r * u_refs.reshape(-1))
    ydd_0 = xbar[:N] @ lin.S + lin.c  # (N,)
    hi, lo = _rot(ctrl)
    hv = jnp.concatenate([hi * m_tot * (g + ydd_0), -lo * m_tot * (g + ydd_0)])
    return qv, hv
