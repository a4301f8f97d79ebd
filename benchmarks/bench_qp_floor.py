"""The floor of one MPC QP's dense factorisation on this CPU, without JAX (issue 14).

Every MPC sample re-linearises, so its QP (60 variables, 30 inequality rows) needs a
fresh factorisation: the 60 × 60 Cholesky L of H, M = L⁻¹Gᵀ and D = MᵀM (what
``zmpjax.control.qp.factor`` computes). This times the same three LAPACK/BLAS calls
straight from OpenBLAS (SciPy's ``dpotrf``, ``dtrsm``, ``dsyrk`` in a Python loop, the
per-call overhead measured apart on 1 × 1 problems) and NumPy's batched Cholesky (a C
loop over the batch), on 1,024 random SPD problems; best of 5 repeats, per problem.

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


if __name__ == "__main__":
    main()
