"""One entry point for the inequality-constrained QPs of the MPC (thesis eq. 3.20–3.23).

    min_x ½ xᵀ P x + qᵀ x   s.t.   G x ≤ h

solved by qpax's primal-dual interior point method (``backend="i"``, float64:
NOTES "QP solvers usable under jit + vmap"), jittable and vmappable. The
objective is scaled by 1/max|P| before the solve (the minimiser is unchanged)
so that the solver's absolute KKT tolerance means the same for every problem.
Callers must check ``converged``: a QP that did not converge (infeasible,
ill-conditioned, out of iterations) is reported, never used silently.
Swapping the solver means changing :func:`solve` only.
"""

from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp
import qpax
from jax import Array

TOL = 1e-8
MAX_ITER = 50


class QPResult(NamedTuple):
    """x (n,): minimiser; converged () bool; iterations () int; max_violation () of G x ≤ h."""

    x: Array
    converged: Array
    iterations: Array
    max_violation: Array


def solve(P: Array, q: Array, G: Array, h: Array, tol: float = TOL, max_iter: int = MAX_ITER):
    """Solve the QP above. P: (n, n) SPD, q: (n,), G: (p, n), h: (p,). Returns :class:`QPResult`."""
    n = q.shape[-1]
    scale = 1.0 / jnp.max(jnp.abs(P))
    A = jnp.zeros((0, n))
    b = jnp.zeros((0,))
    x, _s, _z, _y, converged, iters = qpax.solve_qp(
        P * scale, q * scale, A, b, G, h, backend="i", solver_tol=tol, max_iter=max_iter
    )
    viol = jnp.max(G @ x - h)
    ok = (converged > 0) & jnp.all(jnp.isfinite(x))
    return QPResult(x=x, converged=ok, iterations=iters, max_violation=viol)
