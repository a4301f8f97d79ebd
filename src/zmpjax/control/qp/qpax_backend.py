"""qpax's primal-dual interior point (``backend="i"``, float64; NOTES "QP solvers usable
under jit + vmap") as the second backend of :func:`zmpjax.control.qp.solve`, kept as the
benchmark's baseline. No warm start; under vmap every lane iterates until the slowest
converges. The objective is scaled by 1/max|P| (the minimiser is unchanged) so that the
absolute KKT tolerance means the same for every problem.
"""

from __future__ import annotations

import jax.numpy as jnp
import qpax
from jax import Array

TOL = 1e-8
MAX_ITER = 50


def solve(P: Array, q: Array, G: Array, h: Array, tol: float = TOL, max_iter: int = MAX_ITER):
    """(x (n,), z (p,) multipliers of G x ≤ h, converged () bool, iterations ())."""
    n = q.shape[-1]
    scale = 1.0 / jnp.max(jnp.abs(P))
    A = jnp.zeros((0, n))
    b = jnp.zeros((0,))
    x, _s, z, _y, converged, iters = qpax.solve_qp(
        P * scale, q * scale, A, b, G, h, backend="i", solver_tol=tol, max_iter=max_iter
    )
    ok = (converged > 0) & jnp.all(jnp.isfinite(x))
    return x, z / scale, ok, jnp.asarray(iters, jnp.int32)
