"""The floor of one MPC QP's dense factorisation on this CPU, without JAX (issue 14).

Every MPC sample re-linearises, so its QP (60 variables, 30 inequality rows) needs a
fresh factorisation: the 60 × 60 Cholesky L of H, M = L⁻¹Gᵀ and D = MᵀM (what
``zmpjax.control.qp.factor`` computes). This times the same three LAPACK/BLAS calls
straight from OpenBLAS (SciPy's ``dpotrf``, ``dtrsm``, ``dsyrk`` in a Python loop, the
per-call overhead measured apart on 1 × 1 problems) and NumPy's batched Cholesky (a C
loop over the batch), on 1,024 random SPD problems; best of 5 repeats, per problem.

Then, in JAX as the MPC runs it (vmapped, tiles of 32 lanes, one device), the structured
alternative: the Riccati recursion of the uncondensed problem (N = 15 stages of
R + BᵀPB, its 4 × 4 solve and the 8 × 8 update; the factorisation alone, no constraint
rows), beside ``qp.linalg.cholesky`` of the dense 60 × 60 Hessian, same process; the
recursion is checked against a NumPy loop on one lane.

    python benchmarks/bench_qp_floor.py
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as zmpjax sets it

import time

import numpy as np
from scipy.linalg import blas, lapack

B, N, M = 1024, 60, 30


def best_us(f, repeats: int = 5) -> float:
    """Fastest of ``repeats`` calls of f, in µs per problem."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best / B * 1e6


def main() -> None:
    rng = np.random.default_rng(0)
    A = rng.normal(size=(B, N, N))
    H = A @ A.transpose(0, 2, 1) / N + np.eye(N)
    G = rng.normal(size=(B, M, N))
    one, g1 = np.eye(1), np.ones((1, 1))

    def factor(h, g):
        L, info = lapack.dpotrf(h, lower=1)
        assert info == 0
        return blas.dsyrk(1.0, blas.dtrsm(1.0, L, g.T, side=0, lower=1), trans=1)

    D = factor(H[0], G[0])
    ref = G[0] @ np.linalg.solve(H[0], G[0].T)
    assert np.allclose(np.triu(D), np.triu(ref), rtol=1e-10, atol=1e-10)
    chol = best_us(lambda: np.linalg.cholesky(H))
    full = best_us(lambda: [factor(H[i], G[i]) for i in range(B)])
    calls = best_us(lambda: [factor(one, g1) for _ in range(B)])
    print(f"NumPy batched Cholesky {N}x{N}: {chol:.1f} us per matrix")
    print(f"potrf + trsm + syrk per QP (Python loop): {full:.1f} us")
    print(f"the same three calls on 1x1 (loop overhead): {calls:.1f} us")
    print(f"factorisation floor per QP: {full - calls:.1f} us")
    riccati_rows()


def riccati_rows(batch: int = 1024, tile: int = 32, horizon: int = 15) -> None:
    """µs per lane of the Riccati recursion vs the dense Cholesky, vmapped in JAX."""
    import jax
    import jax.numpy as jnp

    import zmpjax  # noqa: F401  (float64, OpenBLAS threads)
    from zmpjax.batching import tiled_vmap
    from zmpjax.control import qp

    nx, nu = 8, 4
    rng = np.random.default_rng(1)
    A = jnp.asarray(np.eye(nx) + 0.02 * rng.standard_normal((batch, nx, nx)))
    Bm = jnp.asarray(0.02 * rng.standard_normal((batch, nx, nu)))
    Q, R = jnp.diag(jnp.asarray([1e3] * 4 + [1e2] * 4)), 1e-3 * jnp.eye(nu)

    def riccati(ab, solve):
        a, b = ab

        def stage(P, _):
            PB = P @ b
            BPA = PB.T @ a
            K = solve(R + b.T @ PB, BPA)
            P = Q + a.T @ P @ a - BPA.T @ K
            return 0.5 * (P + P.T), K

        return jax.lax.scan(stage, Q, None, length=horizon)

    def lapack_solve(S, rhs):
        return qp.linalg.cho_solve(qp.linalg.cholesky(S)[0], rhs)

    def per_lane(f, args, repeats=7):
        c = jax.jit(tiled_vmap(f, tile)).lower(args).compile()
        jax.block_until_ready(c(args))
        best = np.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            jax.block_until_ready(c(args))
            best = min(best, time.perf_counter() - t0)
        return best / batch * 1e6

    P_end = np.asarray(jax.jit(lambda a, b: riccati((a, b), lapack_solve)[0])(A[0], Bm[0]))
    a, b, Pn = np.asarray(A[0]), np.asarray(Bm[0]), np.asarray(Q)
    for _ in range(horizon):
        K = np.linalg.solve(np.asarray(R) + b.T @ Pn @ b, b.T @ Pn @ a)
        Pn = np.asarray(Q) + a.T @ Pn @ a - (b.T @ Pn @ a).T @ K
    assert np.allclose(P_end, Pn, rtol=1e-9), np.max(np.abs(P_end - Pn))
    H = rng.normal(size=(batch, 60, 60))
    H = jnp.asarray(H @ H.transpose(0, 2, 1) / 60 + np.eye(60))
    t_lapack = per_lane(lambda ab: riccati(ab, lapack_solve), (A, Bm))
    t_small = per_lane(lambda ab: riccati(ab, qp.linalg.small_solve), (A, Bm))
    t_dense = per_lane(lambda h: qp.linalg.cholesky(h[0])[0], (H,))
    Ks = jax.jit(jax.vmap(lambda a, b: riccati((a, b), qp.linalg.small_solve)[1]))(A, Bm)

    def sweeps(args):  # one solve with the factorisation: backward costate, forward rollout
        a, b, K = args
        x0 = jnp.ones(nx)

        def back(v, k):
            return a.T @ v - k.T @ (b.T @ v) + x0, None

        v, _ = jax.lax.scan(back, x0, K, reverse=True)

        def fwd(x, k):
            u = -k @ x + 0.1 * (b.T @ v)
            return a @ x + b @ u, u

        return jax.lax.scan(fwd, x0, K)

    t_sweep = per_lane(sweeps, (A, Bm, Ks))
    print(f"JAX, batch {batch}, tiles of {tile}, 1 device, us per lane:")
    print(f"  Riccati recursion, N = {horizon}, 4 x 4 LAPACK Cholesky per stage: {t_lapack:.1f}")
    print(f"  Riccati recursion, unrolled 4 x 4 solve (small_solve): {t_small:.1f}")
    print(f"  one solve with it (backward and forward sweep, N = {horizon}): {t_sweep:.1f}")
    print(f"  dense 60 x 60 Cholesky (qp.linalg.cholesky): {t_dense:.1f}")


if __name__ == "__main__":
    main()
