"""One entry point for the inequality-constrained QPs of the MPC (thesis eq. 3.20–3.23).

    min_x ½ xᵀ P x + qᵀ x   s.t.   G x ≤ h

solved by qpax's primal-dual interior point method (``backend="i"``, float64:
NOTES "QP solvers usable under jit + vmap"), jittable and vmappable. The
objective is scaled by 1/max|P| before the solve (the minimiser is unchanged)
so that the solver's absolute KKT tolerance means the same for every problem.
Callers must check ``converged``: a QP that did not converge (infeasible,
ill-conditioned, out of iterations) is reported, never used silently.
Swapping the solver means changing :func:`_interior_point` only.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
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


def solve(
    P: Array,
    q: Array,
    G: Array,
    h: Array,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    unconstrained_first: bool = False,
) -> QPResult:
    """Solve the QP above. P: (n, n) SPD, q: (n,), G: (p, n), h: (p,). Returns :class:`QPResult`.

    ``unconstrained_first`` (static): the unconstrained minimiser −P⁻¹q (one
    Cholesky solve) is returned when it satisfies G x ≤ h exactly — for a
    convex QP it is then the constrained minimiser as well — and the interior
    point runs only otherwise (``iterations`` 0 marks the shortcut). For
    unbatched calls only: under ``vmap`` the ``lax.cond`` becomes a select
    that evaluates both branches, so batches gain nothing, and inside the
    MPC rollout vmapped over 64 lanes it hung (0 % CPU, XLA:CPU, jax 0.10.2;
    40 lanes ran), so it is off by default.
    """
    if not unconstrained_first:
        return _interior_point(P, q, G, h, tol, max_iter)
    x_u = jax.scipy.linalg.cho_solve(jax.scipy.linalg.cho_factor(P), -q)
    viol_u = jnp.max(G @ x_u - h)
    inside = (viol_u <= 0.0) & jnp.all(jnp.isfinite(x_u))
    return jax.lax.cond(
        inside,
        lambda: QPResult(x_u, jnp.array(True), jnp.array(0, jnp.int32), viol_u),
        lambda: _interior_point(P, q, G, h, tol, max_iter),
    )


def _interior_point(P: Array, q: Array, G: Array, h: Array, tol: float, max_iter: int) -> QPResult:
    n = q.shape[-1]
    scale = 1.0 / jnp.max(jnp.abs(P))
    A = jnp.zeros((0, n))
    b = jnp.zeros((0,))
    x, _s, _z, _y, converged, iters = qpax.solve_qp(
        P * scale, q * scale, A, b, G, h, backend="i", solver_tol=tol, max_iter=max_iter
    )
    viol = jnp.max(G @ x - h)
    ok = (converged > 0) & jnp.all(jnp.isfinite(x))
    return QPResult(x=x, converged=ok, iterations=jnp.asarray(iters, jnp.int32), max_violation=viol)
