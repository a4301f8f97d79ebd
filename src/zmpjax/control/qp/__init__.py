"""One entry point for the small dense QPs of the MPC (thesis eq. 3.20–3.23) and of the
ZMP-limited generator (second paper, eq. 12):

    min_x ½ xᵀ P x + qᵀ x   s.t.   G x ≤ h          (P SPD (n, n), G (p, n))

Two backends, the same result type:

* ``"dual"`` (default, :mod:`zmpjax.control.qp.dual`): the dual QP solved by a
  warm-started primal-dual active set with an interior-point fallback and an exact
  active-set polish, every answer checked against the KKT conditions; its LAPACK
  calls (:mod:`zmpjax.control.qp.linalg`) stay small enough for jaxlib to run them
  inline, so batched and sharded over several CPU devices it cannot reach the
  thread-pool wait that hung there (NOTES "XLA:CPU hang"). Warm start: ``lam0`` = the
  previous QP's ``lam``.
* ``"native"`` (:mod:`zmpjax.control.qp.native`): the same algorithm, step for step, as
  one compiled XLA FFI kernel with 8 problems per SIMD vector (compiled at first use;
  needs a C++ compiler, else :class:`~zmpjax.control.qp.native.NativeUnavailable`).
  Equal to ``"dual"`` to rounding; 3–4× faster batched, slower on a single problem
  (benchmarks/RESULTS.md).
* ``"qpax"`` (:mod:`zmpjax.control.qp.qpax_backend`): qpax's interior point, no
  warm start (``lam0`` ignored); the benchmark's baseline.

Jittable and vmappable; written for one problem. Callers must check ``converged``
(``status`` says why not): a QP that did not converge is reported, never used. The
``"native"`` and ``"qpax"`` backends' modules (and qpax) are imported when first chosen,
not with this package (issue 26).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.qp import dual
from zmpjax.control.qp import linalg as linalg
from zmpjax.control.qp.dual import (
    CONVERGED,
    INFEASIBLE,
    ITERATION_CAP,
    NOT_CONVEX,
    STATUS_NAMES,
)

BACKENDS = ("dual", "native", "qpax")
TOL = dual.TOL
__all__ = [
    "BACKENDS",
    "CONVERGED",
    "INFEASIBLE",
    "ITERATION_CAP",
    "NOT_CONVEX",
    "STATUS_NAMES",
    "QPResult",
    "factor",
    "linalg",
    "solve",
    "solve_factored",
]


class QPResult(NamedTuple):
    """x (n,): minimiser (NaN unless converged); lam (p,): multipliers of G x ≤ h;
    converged () bool; status () int32 into :data:`STATUS_NAMES` (0 converged, 1
    iteration cap, 2 infeasible, 3 not convex); iterations () int32 (factorisations
    of the dual system for ``"dual"``, interior-point iterations for ``"qpax"``);
    max_violation () of G x ≤ h in the caller's units."""

    x: Array
    converged: Array
    iterations: Array
    max_violation: Array
    status: Array
    lam: Array


def factor(P: Array, G: Array) -> dual.Factor:
    """The ``"dual"`` backend's factorisation of P and G, for :func:`solve_factored`: QPs
    that share P and G (the ZMP-limited generator's, one per sample) factorise once."""
    return dual.factor(P, G)


def solve_factored(
    f: dual.Factor,
    q: Array,
    h: Array,
    lam0: Array | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
) -> QPResult:
    """:func:`solve` (``"dual"`` backend) of the QP whose P and G :func:`factor` gave ``f``."""
    r = dual.solve_factored(
        f,
        q,
        h,
        lam0,
        dual.TOL if tol is None else tol,
        dual.MAX_ITER if max_iter is None else max_iter,
    )
    ok = r.status == CONVERGED
    viol = jnp.max(f.G @ r.x * f.row_norm - h)
    return QPResult(r.x, ok, r.iterations, viol, r.status, r.lam)


def solve(
    P: Array,
    q: Array,
    G: Array,
    h: Array,
    lam0: Array | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    backend: str = "dual",
    unconstrained_first: bool = False,
) -> QPResult:
    """Solve the QP above; returns :class:`QPResult`.

    lam0: (p,) warm start (``"dual"``: the previous solution's ``lam``; its positive
    entries are the first active-set guess). tol / max_iter: the backend's KKT
    tolerance and iteration cap (None: its defaults). backend (static): one of
    :data:`BACKENDS` (``"native"`` shares ``"dual"``'s tolerances and warm start).
    unconstrained_first (static, ``"qpax"`` only): return −P⁻¹q when
    it satisfies G x ≤ h (for a convex QP it is then the minimiser) — the ``"dual"``
    backend does this by itself (a cold start's first active set is the set of rows
    −P⁻¹q violates, empty here).
    """
    if backend in ("dual", "native"):
        tol = dual.TOL if tol is None else tol
        max_iter = dual.MAX_ITER if max_iter is None else max_iter
        if backend == "dual":
            r = dual.solve(P, q, G, h, lam0, tol, max_iter)
            x, lam, status, iters = r.x, r.lam, r.status, r.iterations
        else:
            from zmpjax.control.qp import native

            x, lam, status, iters = native.solve(P, q, G, h, lam0, tol, max_iter, dual.PDAS_ITER)
        ok = status == CONVERGED
    elif backend == "qpax":
        from zmpjax.control.qp import qpax_backend

        tol = qpax_backend.TOL if tol is None else tol
        max_iter = qpax_backend.MAX_ITER if max_iter is None else max_iter
        if unconstrained_first:
            x_u = -linalg.cho_solve(linalg.cholesky(P)[0], q)
            inside = (jnp.max(G @ x_u - h) <= 0.0) & jnp.all(jnp.isfinite(x_u))
            x, lam, ok, iters = jax.lax.cond(
                inside,
                lambda: (x_u, jnp.zeros_like(h), jnp.array(True), jnp.array(0, jnp.int32)),
                lambda: qpax_backend.solve(P, q, G, h, tol, max_iter),
            )
        else:
            x, lam, ok, iters = qpax_backend.solve(P, q, G, h, tol, max_iter)
        status = jnp.where(ok, CONVERGED, ITERATION_CAP).astype(jnp.int32)
    else:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    viol = jnp.max(G @ x - h)
    return QPResult(x, ok, iters, viol, status, lam)
