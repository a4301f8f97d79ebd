"""Small dense linear algebra from plain XLA operations (no LAPACK custom calls).

On the CPU, ``jnp.linalg.cholesky`` / ``solve`` / ``inv`` and ``jax.scipy.linalg.expm``
lower to jaxlib's LAPACK custom calls; batched under ``vmap`` and sharded over more
than one CPU device they hung at 0 % CPU (``../shared/repro/
batched_cholesky_two_cpu_devices.py``, jax 0.10.2; NOTES "XLA:CPU hang"). The
routines here are ``fori_loop`` loops over the (small) matrix size of fixed-shape masked
steps — a column, an outer product and a subtraction that XLA fuses — so they compile
in a fixed time whatever the size (Python-unrolled, a 60-variable solver took 150 s to
compile), run batched or not, and never leave XLA.

All take unbatched arguments; ``vmap`` them.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from jax import Array

PIVOT_FLOOR = 1e-300  # a pivot ≤ this is replaced (the result is then checked by the caller)
UNROLL = (
    1  # fori_loop unroll: 4 was 2.5x and 60 was 8x slower per QP on the CPU (and slow to compile)
)


def cholesky(A: Array) -> tuple[Array, Array]:
    """Lower Cholesky factor L (n, n) of the SPD matrix A (n, n), right-looking, and the
    smallest pivot () before its square root (≤ 0: A was not positive definite)."""
    n = A.shape[-1]
    idx = jnp.arange(n)

    def body(k, c):  # rows, not columns: S stays symmetric, row k of Lᵀ = column k of L
        S, U, min_pivot = c
        row = S[k]
        piv = row[k]
        d = jnp.sqrt(jnp.maximum(piv, PIVOT_FLOOR))
        u = jnp.where(idx >= k, row / d, 0.0)
        U = jax.lax.dynamic_update_slice(U, u[None], (k, 0))
        return S - jnp.outer(u, u), U, jnp.minimum(min_pivot, piv)

    _, U, min_pivot = jax.lax.fori_loop(0, n, body, (A, jnp.zeros_like(A), jnp.inf), unroll=UNROLL)
    L = U.T
    return L, min_pivot


def solve_lower(L: Array, B: Array) -> Array:
    """X with L X = B; L (n, n) lower triangular, B (n,) or (n, k)."""
    vec = B.ndim == 1
    R = B[:, None] if vec else B
    n = L.shape[-1]
    idx = jnp.arange(n)

    def body(k, c):
        R, X = c
        xk = R[k] / L[k, k]
        X = jax.lax.dynamic_update_slice(X, xk[None], (k, 0))
        col = jnp.where(idx > k, L[:, k], 0.0)
        return R - jnp.outer(col, xk), X

    _, X = jax.lax.fori_loop(0, n, body, (R, jnp.zeros_like(R)), unroll=UNROLL)
    return X[:, 0] if vec else X


def solve_upper_t(L: Array, B: Array) -> Array:
    """X with Lᵀ X = B; L (n, n) lower triangular, B (n,) or (n, k)."""
    vec = B.ndim == 1
    R = B[:, None] if vec else B
    n = L.shape[-1]
    idx = jnp.arange(n)

    def body(i, c):
        R, X = c
        k = n - 1 - i
        xk = R[k] / L[k, k]
        X = jax.lax.dynamic_update_slice(X, xk[None], (k, 0))
        row = jnp.where(idx < k, L[k, :], 0.0)
        return R - jnp.outer(row, xk), X

    _, X = jax.lax.fori_loop(0, n, body, (R, jnp.zeros_like(R)), unroll=UNROLL)
    return X[:, 0] if vec else X


def cho_solve(L: Array, B: Array) -> Array:
    """X with L Lᵀ X = B."""
    return solve_upper_t(L, solve_lower(L, B))


def solve(A: Array, B: Array) -> Array:
    """X with A X = B for a general square A (n, n): Gaussian elimination with partial
    pivoting (row swaps as selects), B (n,) or (n, k)."""
    n = A.shape[-1]
    vec = B.ndim == 1
    M = jnp.concatenate([A, B[:, None] if vec else B], axis=1)
    idx = jnp.arange(n)
    for k in range(n):
        p = jnp.argmax(jnp.where(idx >= k, jnp.abs(M[:, k]), -1.0))
        rk, rp = M[k], M[p]
        M = jnp.where((idx == k)[:, None], rp, jnp.where((idx == p)[:, None], rk, M))
        piv = M[k, k]
        piv = jnp.where(piv == 0.0, PIVOT_FLOOR, piv)
        row = M[k] / piv
        factor = jnp.where(idx == k, 0.0, M[:, k])
        M = M - jnp.outer(factor, row)
        M = M.at[k].set(row)
    X = M[:, n:]
    return X[:, 0] if vec else X


def expm(A: Array, order: int = 18) -> Array:
    """Matrix exponential by scaling and squaring of a Taylor polynomial (matmuls only).

    The scaling 2^-s brings ‖A‖₁ under 1/2 (s traced, ≤ 30 squarings in a loop); the degree-18 Taylor remainder at norm 1/2 is ~3e-23 relative, far
    below float64 rounding.
    """
    n = A.shape[-1]
    norm = jnp.max(jnp.sum(jnp.abs(A), axis=0))
    s = jnp.clip(jnp.ceil(jnp.log2(jnp.maximum(norm, 1e-300) / 0.5)), 0, 30)
    X = A / 2.0**s
    eye = jnp.eye(n, dtype=A.dtype)
    E = eye
    for k in range(order, 0, -1):  # Horner: I + X/1 (I + X/2 (I + …))
        E = eye + (X @ E) / k
    return jax.lax.fori_loop(0, s.astype(jnp.int32), lambda _, E: E @ E, E)
