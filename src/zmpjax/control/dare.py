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
from jax import Array

N_DOUBLINGS = 40  # quadratic convergence: ~12 doublings suffice for the preview DARE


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
    """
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


def dare_residual(P: Array, A: Array, B: Array, Q: Array, R: Array) -> Array:
    """Largest absolute entry of the DARE residual, relative to max |P|."""
    R = jnp.atleast_2d(jnp.asarray(R, dtype=A.dtype))
    S = R + B.T @ P @ B
    res = A.T @ P @ A - A.T @ P @ B @ jnp.linalg.solve(S, B.T @ P @ A) + Q - P
    return jnp.max(jnp.abs(res)) / jnp.max(jnp.abs(P))
