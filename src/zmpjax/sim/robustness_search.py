"""The robustness search (issue 27): the first failure from below of a push test's
survival, by a scan from 0 then bisection (used by :mod:`zmpjax.sim.robustness`)."""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

MAX_EVALUATIONS = 200  # a safety cap; the scan and bisection end far earlier


def resolution(lo: Array, rel: Array, tol: Array) -> Array:
    """The search's resolution [x P] at a lower end ``lo``: ``rel`` x the value or
    ``tol``, whichever is finer, never below ``tol``/20 (for a first failure near 0)."""
    return jnp.maximum(jnp.minimum(rel * lo, tol), tol / 20)


class Search(NamedTuple):
    """The result of :func:`first_failure` (``lo``, ``hi`` of the lanes' shape; the
    rest (2, n_impulses))."""

    lo: Array  # largest size with every evaluated push up to it surviving [x P]
    hi: Array  # least failing size found (the bracket's top where none failed)
    seen: Array  # a failure was found
    last: Array  # the lanes failing at ``hi`` (the scalar search's weakest slots)
    f_min: Array  # per lane: the least evaluated size that failed (inf: none)
    s_max: Array  # per lane: the largest evaluated size that survived (0: none)
    evaluations: Array  # () evaluations of ``fails``


def first_failure(
    fails, scale, top, step, rel, tol, per_lane: bool, start=None, bisect: bool = True
) -> Search:
    """The first failure from below (issue 27): a scan from 0, then bisection.

    ``fails(a, live)`` -> (2, n_impulses) bool: the run of each slot and sign pushed by
    ``a`` [x P] (a scalar, or per lane (2, n_impulses)) fails. ``top``: (2,
    n_impulses) the bracket's upper end per lane (inf: no slot). ``per_lane``
    (static): every lane searched on its own (the record mode), else the least
    over all lanes (one scalar; a size fails if any lane fails). ``live``: where the
    search still needs the answer (() or per lane, the shape of ``lo``); elsewhere
    ``fails`` may answer anything (its runs may end at once: a vmapped rollout then
    runs as long as the searches still going need, not the slowest finished one's).

    The scan visits ``step``, 2 ``step``, … up to ``scale`` (the binary test's
    size, always one of its points), then ``scale`` + ``step``, … up to the top; the
    first failing interval is then bisected to :func:`resolution`. So the answer
    depends on ``scale`` only within the resolution and never trusts survival
    above a failure: ``lo`` is a size that
    every evaluated push up to it survived. A pocket narrower than ``step``
    between two scanned sizes is not seen (measured against dense scans:
    tests/test_robustness_scan.py). One evaluation of every lane per iteration.

    ``start``: the scan goes on from there (a point of an earlier scan with the same
    ``step`` and ``scale``, every evaluated size up to it surviving: the stepping
    search's cheap first phase, :func:`zmpjax.sim.robustness.robustness_metrics`), so
    it visits the same sizes as a scan from 0. ``bisect`` (static) False: the scan only,
    ending at the first failure (``lo`` its last surviving point).
    """
    n = top.shape
    if per_lane:
        valid = jnp.isfinite(top)
        top = jnp.where(valid, jnp.maximum(top, scale), 0.0)
        lo0, scanning0 = jnp.zeros(n), valid
        any_lane = lambda f: f  # noqa: E731
    else:
        top = jnp.maximum(jnp.min(top), scale)
        lo0, scanning0 = jnp.zeros(()), jnp.ones((), bool)
        any_lane = jnp.any
    if start is not None:
        lo0 = jnp.broadcast_to(start, lo0.shape) + 0.0

    def nxt(lo):
        a = jnp.where(lo < scale, jnp.minimum(lo + step, scale), lo + step)
        return jnp.minimum(a, top)

    def done(lo, hi, scanning):
        if not bisect:
            return ~scanning | (lo >= top)
        return jnp.where(scanning, lo >= top, hi - lo <= resolution(lo, rel, tol))

    def cond(c):
        return jnp.any(~done(*c[:3])) & (c[-1] < MAX_EVALUATIONS)

    def body(c):
        lo, hi, scanning, last, f_min, s_max, it = c
        live = ~done(lo, hi, scanning)
        a = jnp.where(scanning, nxt(lo), 0.5 * (lo + hi))
        f = fails(a, live)
        bad = any_lane(f) & live
        a_lane = jnp.broadcast_to(a, n)
        live_lane = jnp.broadcast_to(live, n)
        return (
            jnp.where(live & ~bad, a, lo),
            jnp.where(bad, a, hi),
            scanning & ~bad,
            jnp.where(jnp.broadcast_to(bad, n), f, last),
            jnp.where(live_lane & f, jnp.minimum(f_min, a_lane), f_min),
            jnp.where(live_lane & ~f, jnp.maximum(s_max, a_lane), s_max),
            it + 1,
        )

    init = (lo0, top + 0.0, scanning0, jnp.zeros(n, bool), jnp.full(n, jnp.inf), jnp.zeros(n), 0)
    lo, hi, scanning, last, f_min, s_max, it = jax.lax.while_loop(cond, body, init)
    seen = ~scanning & (hi > lo) if per_lane else ~scanning
    return Search(lo, hi, seen, last, f_min, s_max, jnp.asarray(it, jnp.int32))


def pockets(s: Search, valid: Array) -> Array:
    """() int: lanes where an evaluated push survived above an evaluated failing one."""
    return jnp.sum(valid & (s.s_max > s.f_min)).astype(jnp.int32)


def search(p, fails, top: Array, per_lane: bool, stepping: bool) -> Search:
    """:func:`first_failure` of ``fails`` (``fails(a, live, watch=False)``,
    :func:`zmpjax.sim.robustness.lane_failures`' lanes) to ``p.robust``'s resolution.
    With step adjustment (``stepping``, static) in two phases, the same sizes and the
    same answer: the scan first runs the fixed footholds' walk watching the step law's
    trigger (``watch``; a push that passes it survives with stepping, the run being the
    same), up to the first size where some run fails or would capture; from there the
    stepping runs scan and bisect. ``evaluations`` counts the sizes evaluated, as one
    phase (the size where the first phase stopped once; per lane it counts rounds)."""
    r, scale = p.robust, p.push.impulse_scale
    args = (scale, top, r.scan_step, r.rel_tol, r.tol, per_lane)
    if not stepping:
        return first_failure(fails, *args)
    s1 = first_failure(functools.partial(fails, watch=True), *args, bisect=False)
    s = first_failure(fails, *args, start=s1.lo)
    repeated = jnp.any(s1.seen)  # the size the first phase stopped at, evaluated again
    return s._replace(
        s_max=jnp.maximum(s.s_max, s1.s_max),
        evaluations=s1.evaluations - repeated.astype(jnp.int32) + s.evaluations,
    )
