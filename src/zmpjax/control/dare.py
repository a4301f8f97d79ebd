"""Discrete algebraic Riccati equation solved inside JAX.

Solves  P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q  for the stabilising P by the
structure-preserving doubling algorithm (SDA; Chu, Fan, Lin 2005):

    A₀ = A,  G₀ = B R⁻¹ Bᵀ,  H₀ = Q
    W  = I + G_k H_k
    A_{k+1} = A_k W⁻¹ A_k
    G_{k+1} = G_k + A_k W⁻¹ G_k A_kᵀ
    H_{k+1} = H_k + A_kᵀ H_k W⁻¹ A_k          H_k → P  (quadratically)

A fixed number of doublings inside ``lax.scan`` keeps it jittable, vmappable
(over anything A, B, Q, R depend on, e.g. the CoM height and the sampling
time of the preview controller, SPEC §2.1) and differentiable through the
unrolled iterations. ``scipy.linalg.solve_discrete_are`` is the test
reference, not the implementation.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.params import check_arg, check_count, traced

N_DOUBLINGS = 40  # quadratic convergence: ~12 doublings suffice for the preview DARE
RESIDUAL = {np.float64: 1e-6, np.float32: 1e-3}  # a concrete solution's allowed residual


def dare(
    A: Array,
    B: Array,
    Q: Array,
    R: Array,
    n_doublings: int = N_DOUBLINGS,
    solve=jnp.linalg.solve,
    tol: float | None = None,
) -> Array:
    """Stabilising solution P of the DARE.

    Args:
      A: (n, n) state matrix.  B: (n, m) input matrix.
      Q: (n, n) state weight (symmetric PSD).  R: (m, m) input weight (SPD),
        or a scalar for m = 1.
      n_doublings: static number of SDA iterations.
      solve: the linear solver X = solve(A, B) (default ``jnp.linalg.solve``, LAPACK;
        the MPC passes :func:`zmpjax.control.qp.linalg.gauss_solve`, unrolled elimination
        that vectorises across vmap lanes).
      tol: None: exactly ``n_doublings`` doublings (``lax.scan``, differentiable). Else a
        ``lax.while_loop`` that stops after the first doubling whose update
        max|H_{k+1} − H_k| is at most ``tol`` · max|H_{k+1}|, at the latest after
        ``n_doublings``. The convergence is quadratic, so an update of ``tol`` = 1e-9 leaves
        an error of ~tol² (below rounding); under ``vmap`` the loop runs until every lane
        has stopped (not reverse-differentiable).

    Returns:
      P: (n, n) symmetric stabilising solution.

    Called with concrete values (not under jit/vmap) the arguments are checked first
    (real finite float arrays of the shapes above, n, m >= 1; Q symmetric positive
    semi-definite, R symmetric positive definite; ``n_doublings`` an integer >= 1,
    ``tol`` None or a number > 0, ``solve`` callable) and the solution after: finite,
    stabilising (spectral radius of A − BK below 1, K = (R + BᵀPB)⁻¹BᵀPA) and with a
    relative DARE residual <= 1e-6 (float64; 1e-3 float32), else one ValueError or
    TypeError naming the argument (or that no stabilising solution was found).
    """
    concrete = not traced(A, B, Q, R)
    if concrete:
        _check_arguments(A, B, Q, R, n_doublings, solve, tol)
    P = solve_dare(A, B, Q, R, n_doublings, solve, tol)
    if concrete and not traced(P):
        _check_solution(P, A, B, Q, R)
    return P


def solve_dare(A, B, Q, R, n_doublings=N_DOUBLINGS, solve=jnp.linalg.solve, tol=None) -> Array:
    """:func:`dare` without its concrete checks, for callers that check their own arguments
    and result and name them (:func:`zmpjax.control.preview.preview_gains`)."""
    A = jnp.asarray(A)
    B = jnp.asarray(B)
    Q = jnp.asarray(Q)
    R = jnp.atleast_2d(jnp.asarray(R, dtype=A.dtype))
    n = A.shape[0]
    eye = jnp.eye(n, dtype=A.dtype)
    G = B @ solve(R, B.T)

    def doubling(carry, _):
        Ak, Gk, Hk = carry
        W = eye + Gk @ Hk
        WinvAG = solve(W, jnp.concatenate([Ak, Gk], axis=1))  # one factorisation of W
        WinvA, WinvG = WinvAG[:, :n], WinvAG[:, n:]
        A_next = Ak @ WinvA
        G_next = Gk + Ak @ WinvG @ Ak.T
        H_next = Hk + Ak.T @ Hk @ WinvA
        G_next = 0.5 * (G_next + G_next.T)
        H_next = 0.5 * (H_next + H_next.T)
        return (A_next, G_next, H_next), None

    if tol is None:
        (_, _, P), _ = jax.lax.scan(doubling, (A, G, Q), None, length=n_doublings)
        return P

    def more(carry):
        k, _, _, _, change = carry
        return (k < n_doublings) & (change > tol)

    def body(carry):
        k, Ak, Gk, Hk, _ = carry
        (Ak, Gk, H_next), _ = doubling((Ak, Gk, Hk), None)
        change = jnp.max(jnp.abs(H_next - Hk)) / jnp.max(jnp.abs(H_next))
        return k + 1, Ak, Gk, H_next, change

    init = (jnp.asarray(0), A, G, Q, jnp.asarray(jnp.inf, A.dtype))
    return jax.lax.while_loop(more, body, init)[3]


def _matrix(name: str, value, rows: int | None, cols: int | None) -> np.ndarray:
    arr = check_arg("dare", name, value)
    if not np.issubdtype(arr.dtype, np.floating):
        raise TypeError(f"dare: {name} must be a float array, got {arr.dtype}")
    want = (rows or "n", cols or "m")
    if (
        arr.ndim != 2
        or (rows or arr.shape[0]) != arr.shape[0]
        or (cols or arr.shape[1]) != arr.shape[1]
    ):
        raise ValueError(f"dare: {name} must have shape ({want[0]}, {want[1]}), got {arr.shape}")
    if 0 in arr.shape:
        raise ValueError(f"dare: {name} must not be empty, got shape {arr.shape}")
    return arr


def _symmetric(name: str, M: np.ndarray, definite: bool) -> None:
    scale = max(float(np.max(np.abs(M))), np.finfo(M.dtype).tiny)
    eps = 100 * np.finfo(M.dtype).eps * scale
    if np.max(np.abs(M - M.T)) > eps:
        raise ValueError(f"dare: {name} must be symmetric (|{name} − {name}ᵀ| up to {eps:.2g})")
    low = float(np.min(np.linalg.eigvalsh(M)))
    if (low <= 0.0) if definite else (low < -eps):
        kind = "positive definite" if definite else "positive semi-definite"
        raise ValueError(f"dare: {name} must be {kind}, its least eigenvalue is {low:.3g}")


def _check_arguments(A, B, Q, R, n_doublings, solve, tol) -> None:
    """The concrete arguments of :func:`dare` (its docstring)."""
    a = _matrix("A", A, None, None)
    n = a.shape[0]
    if a.shape[1] != n:
        raise ValueError(f"dare: A must be square (n, n), got shape {a.shape}")
    m = _matrix("B", B, n, None).shape[1]
    _symmetric("Q", _matrix("Q", Q, n, n), definite=False)
    r = check_arg("dare", "R", R)
    if r.ndim == 0 and m == 1:
        r = r.reshape(1, 1)
    _symmetric("R", _matrix("R", r, m, m), definite=True)
    check_count("dare", "n_doublings", n_doublings)
    if not callable(solve):
        raise TypeError(
            f"dare: solve must be a function X = solve(A, B), got {type(solve).__name__}"
        )
    if tol is not None:
        check_arg("dare", "tol", tol, low=0.0, low_open=True, scalar=True)


def _check_solution(P, A, B, Q, R) -> None:
    """The concrete solution of :func:`dare`: finite, stabilising, small residual."""
    p = np.asarray(P)
    a, b, q = (np.asarray(M, p.dtype) for M in (A, B, Q))
    r = np.asarray(R, p.dtype).reshape(b.shape[1], b.shape[1])
    if np.all(np.isfinite(p)):
        S = r + b.T @ p @ b
        K = np.linalg.solve(S, b.T @ p @ a)
        res = a.T @ p @ a - a.T @ p @ b @ K + q - p
        scale = max(float(np.max(np.abs(p))), float(np.max(np.abs(q))), np.finfo(p.dtype).tiny)
        residual = float(np.max(np.abs(res))) / scale
        rho = float(np.max(np.abs(np.linalg.eigvals(a - b @ K))))
        if rho < 1.0 and residual <= RESIDUAL.get(p.dtype.type, 1e-3):
            return
        why = f"spectral radius of A − BK {rho:.6g}, relative residual {residual:.2g}"
    else:
        why = "the doublings overflowed"
    raise ValueError(
        f"dare: no stabilising solution found ({why}): (A, B) must be stabilisable and "
        "(A, Q) detectable, with no eigenvalue of A on the unit circle unobserved by Q, and "
        "n_doublings large enough (default 40)"
    )


def dare_residual(P: Array, A: Array, B: Array, Q: Array, R: Array) -> Array:
    """Largest absolute entry of the DARE residual, relative to max |P|."""
    R = jnp.atleast_2d(jnp.asarray(R, dtype=A.dtype))
    S = R + B.T @ P @ B
    res = A.T @ P @ A - A.T @ P @ B @ jnp.linalg.solve(S, B.T @ P @ A) + Q - P
    return jnp.max(jnp.abs(res)) / jnp.max(jnp.abs(P))
