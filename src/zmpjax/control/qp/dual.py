"""Dense convex QP by its dual: warm-started primal-dual active set, interior-point fallback.

    min_x ½ xᵀ P x + qᵀ x   s.t.   G x ≤ h          (P (n, n) SPD, G (p, n))

With P = L Lᵀ, x(λ) = x_u − P⁻¹Gᵀλ (x_u = −P⁻¹q the unconstrained minimiser), and the
dual is the non-negatively constrained QP in p variables

    min_λ ½ λᵀ D λ + dᵀ λ,  λ ≥ 0,   D = MᵀM,  M = L⁻¹Gᵀ,  d = h − G x_u = h + Mᵀ L⁻¹q,

whose gradient s = Dλ + d = h − G x(λ) is the primal slack. KKT: λ ≥ 0, s ≥ 0,
λᵢ sᵢ = 0. Three phases (linear algebra: :mod:`zmpjax.control.qp.linalg`):

1. **Active set** (primal-dual active set, Hintermüller–Ito–Kunisch 2002): from a
   guessed set 𝒜 solve D_𝒜𝒜 λ_𝒜 = −d_𝒜 (λ = 0 off 𝒜), then 𝒜 ← {λᵢ − sᵢ > 0}; at most
   ``pdas_iter`` steps. The first guess is the previous sample's active set (warm
   start: a receding-horizon QP changes little between samples) or, cold, the rows
   the unconstrained minimiser violates. Most receding-horizon QPs end here after one
   p × p factorisation.
2. **Interior point** (Mehrotra predictor–corrector on the dual, one p × p Cholesky of
   D + diag(s/λ) per iteration) for the problems phase 1 did not settle, up to
   ``max_iter`` iterations; then
3. **polish**: one active-set step on 𝒜 = {λᵢ > sᵢ} makes the IP point exact.

Every answer is accepted only after checking the KKT conditions above on the
computed λ (never from the iteration's own bookkeeping): ``status`` says converged,
iteration cap, infeasible (the interior point's λ, normalised to v with max v = 1,
is a Farkas certificate: Gᵀv ≈ 0 and hᵀv < 0) or not convex (P not positive definite).

Scaling: P and q by 1/max|P| and each row of G, h by 1/‖Gᵢ‖, so that the
tolerance means the same for every problem; λ is returned in the caller's units.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.qp import linalg as la

CONVERGED, ITERATION_CAP, INFEASIBLE, NOT_CONVEX = 0, 1, 2, 3
STATUS_NAMES = ("converged", "iteration cap", "infeasible", "not convex")


class _IP(IntEnum):
    """The interior point's loop flag: still iterating, converged, a Farkas certificate of
    infeasibility, non-finite iterates."""

    RUNNING = 0
    DONE = 1
    INFEASIBLE = 2
    BROKEN = 3


TOL = 1e-9  # KKT tolerance on the scaled problem (slack and multipliers)
MAX_ITER = 50  # interior-point iterations
PDAS_ITER = 20  # active-set steps before the interior point (no sampled QP needed more)
FARKAS_TOL = 1e-8  # |Gᵀv| below and hᵀv under minus this (scaled rows, max v = 1): infeasible


class DualResult(NamedTuple):
    x: Array
    lam: Array
    status: Array
    iterations: Array


class _Dual(NamedTuple):
    D: Array  # (p, p)
    d: Array  # (p,)
    M: Array  # (n, p) L⁻¹Gᵀ (scaled rows)
    L: Array  # (n, n)
    w: Array  # (n,) L⁻¹q, so that x(λ) = −L⁻ᵀ(w + Mλ)
    lam_scale: Array  # (p,) λ_caller = λ_scaled / lam_scale
    convex: Array  # () bool


class Factor(NamedTuple):
    """The part of the dual that depends on P and G only (:func:`factor`): reused by
    every QP with the same P and G (the ZMP-limited generator's, one per sample)."""

    L: Array  # (n, n) Cholesky factor of P / max|P|
    M: Array  # (n, p) L⁻¹Gᵀ, rows of G scaled to unit norm
    D: Array  # (p, p) MᵀM
    G: Array  # (p, n) G, scaled rows
    row_norm: Array  # (p,)
    p_scale: Array  # () 1/max|P|
    convex: Array  # () bool: P positive definite


def factor(P: Array, G: Array) -> Factor:
    """:class:`Factor` of P (n, n) and G (p, n): one n × n Cholesky and one triangular solve."""
    sP = 1.0 / jnp.max(jnp.abs(P))
    rn = jnp.sqrt(jnp.sum(G * G, axis=1))
    rn = jnp.where(rn > 0, rn, 1.0)
    Gs = G / rn[:, None]
    L, min_pivot = la.cholesky(P * sP)
    M = la.solve_lower(L, Gs.T)
    convex = (min_pivot > 1e-14) & jnp.all(jnp.isfinite(L))
    return Factor(L, M, M.T @ M, Gs, rn, sP, convex)


def _dual(f: Factor, q: Array, h: Array) -> _Dual:
    w = la.solve_lower(f.L, q * f.p_scale)
    d = h / f.row_norm + f.M.T @ w
    return _Dual(f.D, d, f.M, f.L, w, f.row_norm * f.p_scale, f.convex)


def _kkt_ok(lam, s, active, tol):
    """λ ≥ 0, s ≥ 0 and λᵢ sᵢ = 0 to ``tol`` (scaled), everything finite."""
    lam_tol = tol * jnp.maximum(1.0, jnp.max(jnp.abs(lam)))
    ok = jnp.all(lam >= -lam_tol) & jnp.all(s >= -tol)
    ok &= jnp.all(jnp.where(active, jnp.abs(s) <= tol, jnp.abs(lam) <= lam_tol))
    return ok & jnp.all(jnp.isfinite(lam)) & jnp.all(jnp.isfinite(s))


def _active_set_step(dual: _Dual, active: Array, tol: float):
    """λ of the equality problem on ``active`` and whether it satisfies the KKT conditions."""
    D, d = dual.D, dual.d
    both = active[:, None] & active[None, :]
    K = jnp.where(both, D, 0.0) + jnp.diag(jnp.where(active, 0.0, 1.0))
    Lk, min_pivot = la.cholesky(K)
    lam = la.cho_solve(Lk, jnp.where(active, -d, 0.0))
    lam = jnp.where(active, lam, 0.0)
    s = D @ lam + d
    ok = _kkt_ok(lam, s, active, tol) & (min_pivot > 1e-13 * jnp.maximum(1.0, jnp.max(D)))
    return lam, s, ok


def _pdas(dual: _Dual, active0: Array, tol: float, pdas_iter: int, lam0: Array, ok0: Array):
    """Active-set steps from ``active0`` until the KKT check passes (problems with ``ok0``
    already solved keep ``lam0`` and, batched, cost nothing once all are solved)."""

    def cond(c):
        return (~c[2]) & (c[3] < pdas_iter)

    def body(c):
        active, _lam, _ok, k = c
        lam, s, ok = _active_set_step(dual, active, tol)
        return (lam - s > 0), lam, ok, k + 1

    init = (active0, lam0, ok0, jnp.array(0, jnp.int32))
    _, lam, ok, k = jax.lax.while_loop(cond, body, init)
    return jnp.maximum(lam, 0.0), ok, k


def _interior_point(dual: _Dual, tol: float, max_iter: int, skip: Array):
    D, d = dual.D, dual.d
    p = d.shape[0]

    def direction(Lk, lam, s, r, rhs_extra):
        dl = la.cho_solve(Lk, -r - s + rhs_extra / lam)
        return dl, D @ dl + r

    def step_to_boundary(v, dv):
        return jnp.min(jnp.where(dv < 0, -v / jnp.where(dv < 0, dv, -1.0), jnp.inf))

    def cond(c):
        return (c[3] == _IP.RUNNING) & (c[2] < max_iter)

    def farkas(lam):
        """v = λ/max λ ≥ 0 with Gᵀv ≈ 0 and hᵀv < 0: no x has G x ≤ h (scaled rows)."""
        v = lam / jnp.max(lam)
        Mv = dual.M @ v
        Gtv = dual.L @ Mv  # = Gᵀv (M = L⁻¹Gᵀ)
        htv = d @ v - dual.w @ Mv  # hᵀv = dᵀv − (Mᵀw)ᵀv
        return (jnp.max(jnp.abs(Gtv)) <= FARKAS_TOL) & (htv < -FARKAS_TOL)

    def body(c):
        lam, s, k, _flag = c
        old = lam
        r = D @ lam + d - s
        mu = lam @ s / p
        Lk, _ = la.cholesky(D + jnp.diag(s / lam))
        dl_a, ds_a = direction(Lk, lam, s, r, 0.0)
        a_aff = jnp.minimum(
            1.0, jnp.minimum(step_to_boundary(lam, dl_a), step_to_boundary(s, ds_a))
        )
        mu_aff = (lam + a_aff * dl_a) @ (s + a_aff * ds_a) / p
        sigma = (mu_aff / mu) ** 3
        dl, ds = direction(Lk, lam, s, r, sigma * mu - dl_a * ds_a)
        alpha = jnp.minimum(
            1.0, 0.99 * jnp.minimum(step_to_boundary(lam, dl), step_to_boundary(s, ds))
        )
        lam, s = lam + alpha * dl, s + alpha * ds
        r = D @ lam + d - s
        done = (jnp.max(jnp.abs(r)) <= tol * (1.0 + jnp.max(jnp.abs(d)))) & (
            lam @ s / p <= 1e-3 * tol
        )
        bad = ~(jnp.all(jnp.isfinite(lam)) & jnp.all(jnp.isfinite(s)))
        infeasible = farkas(lam) | (bad & farkas(old))
        flag = jnp.where(
            done,
            _IP.DONE,
            jnp.where(infeasible, _IP.INFEASIBLE, jnp.where(bad, _IP.BROKEN, _IP.RUNNING)),
        )
        return lam, s, k + 1, flag

    flag0 = jnp.where(skip, _IP.DONE, _IP.RUNNING)
    init = (jnp.ones(p), jnp.maximum(d + D @ jnp.ones(p), 1.0), jnp.array(0, jnp.int32), flag0)
    lam, s, k, flag = jax.lax.while_loop(cond, body, init)
    return lam, s, k, flag


def solve(
    P: Array,
    q: Array,
    G: Array,
    h: Array,
    lam0: Array | None = None,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    pdas_iter: int = PDAS_ITER,
) -> DualResult:
    """Solve the QP; ``lam0`` (p,) the previous solution's multipliers (caller's units) to
    warm-start the active set (None: cold). Unbatched; see :func:`zmpjax.control.qp.solve`."""
    return solve_factored(factor(P, G), q, h, lam0, tol, max_iter, pdas_iter)


def solve_factored(
    f: Factor,
    q: Array,
    h: Array,
    lam0: Array | None = None,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
    pdas_iter: int = PDAS_ITER,
) -> DualResult:
    """:func:`solve` with P and G given by their :func:`factor`."""
    dual = _dual(f, q, h)
    p = dual.d.shape[0]
    cold = dual.d < 0
    active0 = cold if lam0 is None else jnp.where(jnp.any(lam0 > 0), lam0 > 0, cold)
    skip = ~dual.convex
    lam1, ok1, k1 = _pdas(dual, active0, tol, pdas_iter, jnp.zeros(p), skip)
    ok1 &= dual.convex
    # the interior point and its polish run only for the problems phase 1 left unsolved
    lam_ip, s_ip, k2, flag = _interior_point(dual, tol, max_iter, ok1 | skip)
    pre = ok1 | skip | (flag != _IP.DONE)
    lam3, ok3, k3 = _pdas(dual, lam_ip > s_ip, tol, 1, lam1, pre)
    polished = ok3 & ~pre
    ip_done = (flag == _IP.DONE) & ~ok1
    lam = jnp.where(ok1 | polished, lam3, jnp.where(ip_done, jnp.maximum(lam_ip, 0.0), lam1))
    status = jnp.where(
        ok1 | polished | ip_done,
        CONVERGED,
        jnp.where(flag == _IP.INFEASIBLE, INFEASIBLE, ITERATION_CAP),
    )
    status = jnp.where(dual.convex, status, NOT_CONVEX).astype(jnp.int32)
    x = -la.solve_upper_t(dual.L, dual.w + dual.M @ lam)
    x = jnp.where(status == CONVERGED, x, jnp.nan)
    return DualResult(x=x, lam=lam / dual.lam_scale, status=status, iterations=k1 + k2 + k3)
