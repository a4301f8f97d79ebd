"""Small dense linear algebra that is safe to batch and shard on the CPU.

On the CPU, ``jnp.linalg.cholesky`` / ``solve`` and ``lax.linalg.triangular_solve``
lower to jaxlib's LAPACK custom calls. Batched under ``vmap`` and sharded over more
than one CPU device they hung at 0 % CPU (``../shared/repro/
batched_cholesky_two_cpu_devices.py``; NOTES "XLA:CPU hang"). The cause, in
jaxlib 0.10.2's ``jaxlib/cpu/lapack_kernels.cc``: a batched call whose work exceeds
2·10⁵ flop (``GetLapackBatchChunkSize``) is split into chunks scheduled on the
intra-op thread pool and waited for (``ParallelBatchMap`` → ``BlockingCounter::Wait``)
from inside a pool thread; with every pool thread running a device's execution,
nobody runs the chunks. A call on **one** matrix never schedules
(``chunk_size >= batch_count``: it runs inline), and upstream removed the fan-out
from open-source builds after 0.10.2 (commit 859992407d).

So every routine here is wrapped by :func:`inline_batched`: under ``vmap`` the lanes
are handed to LAPACK in chunks small enough to run inline — as one batched call when
the batch's estimated work (jaxlib's own ``cost_per_matrix``) stays under 2·10⁵ flop,
else as a ``lax.map`` over chunks that do (one matrix per call at worst), at every
``vmap`` level, so that nested ``vmap`` calls cannot multiply a chunk past the bound. That
keeps LAPACK's speed (a 60 × 60 Cholesky ~25 µs here against ~570 µs for the
``fori_loop`` rank-one version this replaced, benchmarks/RESULTS.md) and cannot reach
the thread pool, batched or sharded. The engine shards with ``shard_map``
(zmpjax.batching), so the ``lax.map`` runs over each device's own lanes. Not
differentiable in reverse mode (``custom_vmap``); the callers (the QP, the DARE of
the MPC) are not differentiated.

All take unbatched arguments; ``vmap`` them. ``expm`` is matmuls only.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import jax
import jax.numpy as jnp
from jax import Array
from jax.custom_batching import custom_vmap

from zmpjax.batching import tiled_vmap

INLINE_FLOP = 200_000  # jaxlib 0.10.x kMinWorkPerTask: a call under it never schedules


def batched_args(axis_size: int, in_batched, args) -> list:
    """The arguments of a ``custom_vmap`` rule, each with the batch axis in front (an
    unbatched one broadcast to ``axis_size``)."""
    return [
        a if b else jnp.broadcast_to(a, (axis_size, *jnp.shape(a)))
        for a, b in zip(args, in_batched)
    ]


def inline_batched(fn: Callable, cost: Callable[..., int]) -> Callable:
    """``fn`` (one LAPACK call per LAPACK routine it uses, on unbatched arguments) whose
    ``vmap`` keeps every LAPACK call's batch × ``cost(*args)`` (its flop estimate per
    matrix, as jaxlib computes it) under :data:`INLINE_FLOP` (module docstring)."""

    def wrap(f: Callable, per_call: int) -> Callable:
        g = custom_vmap(f)

        @g.def_vmap
        def rule(axis_size, in_batched, *args):
            args = batched_args(axis_size, in_batched, args)
            chunk = max(1, (INLINE_FLOP - 1) // per_call)
            if axis_size <= chunk:  # one call over the whole batch, still inline
                out = wrap(jax.vmap(f), per_call * axis_size)(*args)
            else:  # a lax.map over chunks of lanes, each chunk one call (the line above)
                out = tiled_vmap(lambda xs: g(*xs), chunk)(tuple(args))
            return out, jax.tree.map(lambda _: True, out)

        return g

    def call(*args):
        return wrap(fn, max(1, int(cost(*args))))(*args)

    return call


def _cholesky(A: Array) -> tuple[Array, Array]:
    L = jax.lax.linalg.cholesky(A, symmetrize_input=False)
    piv = jnp.diagonal(L) ** 2
    min_pivot = jnp.where(jnp.all(jnp.isfinite(L)), jnp.min(piv), -jnp.inf)
    return L, min_pivot


def _n(A: Array) -> int:
    return A.shape[-1]


def _trsm_cost(L: Array, B: Array) -> int:  # jaxlib: y_rows · y_cols · y_rows (left side)
    return _n(L) * (1 if B.ndim == 1 else B.shape[-1]) * _n(L)


_cholesky_batched = inline_batched(_cholesky, lambda A: _n(A) ** 3 // 3)


def cholesky(A: Array) -> tuple[Array, Array]:
    """Lower Cholesky factor L (n, n) of the SPD matrix A (n, n) (LAPACK ``potrf``) and
    its smallest pivot min Lₖₖ² (−inf when A is not positive definite: L is NaN)."""
    return _cholesky_batched(A)


def _tri(L: Array, B: Array, transpose: bool) -> Array:
    vec = B.ndim == 1
    R = B[:, None] if vec else B
    X = jax.lax.linalg.triangular_solve(L, R, left_side=True, lower=True, transpose_a=transpose)
    return X[:, 0] if vec else X


_lower = inline_batched(lambda L, B: _tri(L, B, False), _trsm_cost)
_upper_t = inline_batched(lambda L, B: _tri(L, B, True), _trsm_cost)
_cho = inline_batched(lambda L, B: _tri(L, _tri(L, B, False), True), _trsm_cost)
_lu_solve = inline_batched(
    jnp.linalg.solve,
    lambda A, B: max(_n(A) ** 3, _trsm_cost(A, B)),  # getrf: n³, then trsm
)


def solve_lower(L: Array, B: Array) -> Array:
    """X with L X = B; L (n, n) lower triangular, B (n,) or (n, k) (LAPACK ``trsm``)."""
    return _lower(L, B)


def solve_upper_t(L: Array, B: Array) -> Array:
    """X with Lᵀ X = B; L (n, n) lower triangular, B (n,) or (n, k)."""
    return _upper_t(L, B)


def cho_solve(L: Array, B: Array) -> Array:
    """X with L Lᵀ X = B."""
    return _cho(L, B)


def solve(A: Array, B: Array) -> Array:
    """X with A X = B for a general square A (n, n), B (n,) or (n, k): LU with partial
    pivoting (LAPACK ``getrf``)."""
    return _lu_solve(A, B)


def gauss_solve(A: Array, B: Array) -> Array:
    """X with A X = B for a small general A (n, n) (n ≲ 10), B (n,) or (n, k): Gaussian
    elimination with partial pivoting, Python-unrolled (row swaps as selects), so that
    under ``vmap`` every step is one vectorised operation over the lanes (the DARE's
    8 × 8 solves: cheaper there than one LAPACK call per lane)."""
    n = A.shape[-1]
    vec = B.ndim == 1
    M = jnp.concatenate([A, B[:, None] if vec else B], axis=1)
    idx = jnp.arange(n)
    for k in range(n):
        p = jnp.argmax(jnp.where(idx >= k, jnp.abs(M[:, k]), -1.0))
        rk, rp = M[k], M[p]
        M = jnp.where((idx == k)[:, None], rp, jnp.where((idx == p)[:, None], rk, M))
        piv = M[k, k]
        piv = jnp.where(piv == 0.0, 1e-300, piv)
        row = M[k] / piv
        factor = jnp.where(idx == k, 0.0, M[:, k])
        M = M - jnp.outer(factor, row)
        M = M.at[k].set(row)
    X = M[:, n:]
    return X[:, 0] if vec else X


def _small_solve(A: Array, B: Array) -> Array:
    return solve(A, B)


_small_solve = custom_vmap(_small_solve)


@_small_solve.def_vmap
def _small_solve_vmap(axis_size, in_batched, A, B):
    A, B = batched_args(axis_size, in_batched, (A, B))
    return jax.vmap(gauss_solve)(A, B), True


def small_solve(A: Array, B: Array) -> Array:
    """X with A X = B for a small general A (n, n) (n ≲ 10), B (n,) or (n, k), partial
    pivoting either way: one LAPACK call (:func:`solve`) on a single problem, where one
    call costs less than the 2n kernels of :func:`gauss_solve`; :func:`gauss_solve`
    under ``vmap``, where its kernels run over all lanes at once (the DARE of the MPC)."""
    return _small_solve(A, B)


def expm(A: Array, order: int = 16, block: int = 4) -> Array:
    """Matrix exponential by scaling and squaring of a Taylor polynomial (matmuls only).

    The scaling 2^-s brings ‖A‖₁ under 1/2 (s traced, ≤ 30 squarings in a loop); the
    degree-16 Taylor remainder at norm 1/2 is ~2e-18 relative, below float64 rounding.
    The polynomial is evaluated by Paterson–Stockmeyer: X², …, X^block, then Horner in
    X^block over coefficient blocks that are linear combinations of I, X, …, X^(block−1)
    (elementwise, fused): (block − 1) + order/block = 7 products against the 18 of the
    plain degree-18 Horner this replaced. On the CPU each small product is a kernel launch, which is what counts.
    """
    n = A.shape[-1]
    norm = jnp.max(jnp.sum(jnp.abs(A), axis=0))
    s = jnp.clip(jnp.ceil(jnp.log2(jnp.maximum(norm, 1e-300) / 0.5)), 0, 30)
    X = A / 2.0**s
    pows = [jnp.eye(n, dtype=A.dtype), X]
    for _ in range(2, block + 1):
        pows.append(pows[-1] @ X)
    coef = [1.0 / math.factorial(k) for k in range(order + 1)]

    def chunk(j):  # Σ_{i<block} coef[j·block + i] X^i, the j-th Horner coefficient
        return sum(coef[j * block + i] * pows[i] for i in range(block) if j * block + i <= order)

    n_chunks = order // block + 1
    E = chunk(n_chunks - 1)
    for j in range(n_chunks - 2, -1, -1):
        E = chunk(j) + pows[block] @ E
    return jax.lax.fori_loop(0, s.astype(jnp.int32), lambda _, E: E @ E, E)
