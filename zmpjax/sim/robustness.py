"""Largest survivable push of a walking push test, per impulse slot and sign (issue 15).

The thesis's walking test (§2.3.2, Table 2.2; :mod:`zmpjax.sim.push_test`) is
binary: impulse_scale × the worst single-support impulse P = m ω r (eq. 2.25)
at every slot t_i = i·impulse_every and both signs survives or not. This
module finds, with the same survival rule (ZMP inside the current RoT within
1e-6 m, CoM ending inside the final RoT, finite state), the largest push a
slot survives, in units of P (``robustness``; the thesis's test is
``robustness >= 0.99``).

How (each lever measured in benchmarks/RESULTS.md):

* a pushed run equals the unpushed run until its push, so the runs start later
  than t = 0: the slots come in N_GROUPS consecutive groups, and a group's runs
  start together at its first push sample from the unpushed state there (one
  recorded unpushed run; the margin of the earlier samples carries over), in the
  binary test's own loop over the reference from there on. (A first version ran
  each slot from its own push sample, two slots per lane: fewer samples, but the
  per-lane reference gathers made every sample ~3× dearer on the CPU than the
  shared reference of the binary loop; measured in benchmarks/RESULTS.md);
* the first evaluation is the binary test itself (a = impulse_scale), so the
  binary verdict follows from the result exactly: stable ⇔ robustness ≥
  impulse_scale; the bracket then is [impulse_scale, H] (survived) or
  [0, impulse_scale] (failed), H from the capture-point bound below;
* the sweep metric bisects the minimum over all slots and signs directly
  (one scalar per configuration, :func:`robustness_metrics`); the record mode
  bisects every slot and sign on its own (:func:`robustness_profile`).

Capture-point bound: with the ZMP p(s) ≤ U(s) (the RoT's upper bound) the CoM
stays bounded only if its capture point ξ = x + ẋ/ω satisfies ξ(t) ≤ ω ∫_t^∞
e^{−ω(s−t)} U(s) ds (and likewise below), so a push Δẋ at t survives only if
Δẋ ≤ ω (ξ_max(t) − ξ(t)); for a standing robot at the foot centre this is
m ω r, eq. 2.25. It holds for the continuous ZMP; the sampled test can be a
little more lenient (measured: up to 1.0 % above it, the zero-order-hold factor
of tests/test_robustness.py), so the bracket's upper end is BOUND_SAFETY × the
bound (+0.02 P); a slot that survives even that is reported there, ``capped``.

Bisection assumes survival is monotone in the push size; tests/test_robustness_scan.py
scans the push size densely on seeded slots and gaits of both tunings and planes.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.zmp_limit import omega
from zmpjax.sim.cart import CartReference, Pushes
from zmpjax.sim.push_test import ZMP_TOLERANCE, PushPlan, push_plan

PHASES = ("single_support", "double_support", "acceleration", "stopping", "settle")
BOUND_SAFETY = 1.05  # the bracket's upper end: this × the capture-point bound (+0.02 P)
MAX_BISECTIONS = 40
N_GROUPS = 8  # slot groups sharing a start sample (lane_failures)


class Nominal(NamedTuple):
    """The unpushed run on the simulation grid (all (n_sim,) but ``failed``)."""

    x: Array  # CoM [m] at each sample, before the controller acts
    v: Array  # CoM velocity [m/s]
    pre_margin: Array  # least ZMP margin [m] of the samples before this one
    failed: Array  # () the unpushed run fails
    margin: Array  # () its least ZMP margin [m] (the binary test's worst_zmp_margin)


def nominal_run(p, plan: PushPlan, final_rot: tuple[Array, Array]) -> Nominal:
    """The unpushed run of :func:`~zmpjax.sim.push_test.pushed_runs`, recorded."""
    out = plan.run(
        p.model, Pushes(jnp.zeros(1), jnp.full(1, -1, jnp.int32), plan.end_index), record=True
    )
    tr = out.trajectory
    x, v, zmp = tr["x"][:, 0], tr["x_dot"][:, 0], tr["zmp"][:, 0]
    n = x.shape[0]
    lo, hi = plan.reference.lower, plan.reference.upper
    m = jnp.where(jnp.arange(n) <= plan.end_index, jnp.minimum(zmp - lo, hi - zmp), jnp.inf)
    pre = jnp.concatenate([jnp.full(1, jnp.inf), jax.lax.cummin(m)[:-1]])
    failed = _failed(out.min_margin[0], out.x_end[0], out.x_dot_end[0], final_rot)
    return Nominal(x, v, pre, failed, out.min_margin[0])


def _failed(margin, x_end, v_end, final_rot):
    bad = jnp.isnan(margin) | ~jnp.isfinite(x_end) | ~jnp.isfinite(v_end)
    return (margin < -ZMP_TOLERANCE) | (x_end < final_rot[0]) | (x_end > final_rot[1]) | bad


def groups(n_impulses: int, n_groups: int = N_GROUPS) -> list[range]:
    """The static slot groups of :func:`lane_failures` (consecutive slots)."""
    cuts = [g * n_impulses // n_groups for g in range(n_groups + 1)]
    return [range(cuts[g], cuts[g + 1]) for g in range(n_groups) if cuts[g + 1] > cuts[g]]


def windows(p, plan: PushPlan, nom: Nominal) -> list[tuple]:
    """Per slot group: (first push sample w0, the reference from w0 on (``p.windows``
    samples, the last one repeated past the end), the nominal state and margin at w0)."""
    ref = plan.reference
    n = ref.states.shape[0]
    out = []
    for g, length in zip(groups(plan.kick_index.shape[0]), p.windows):
        w0 = plan.kick_index[g.start]
        idx = jnp.clip(w0 + jnp.arange(length), 0, n - 1)
        window = CartReference(
            ref.states[idx], ref.lower[idx], ref.upper[idx], (ref.band[0][idx], ref.band[1][idx])
        )
        out.append((w0, window, (nom.x[w0], nom.v[w0]), nom.pre_margin[w0]))
    return out


def lane_failures(
    p, plan: PushPlan, wins: list, final_rot: tuple[Array, Array], dv: Array
) -> Array:
    """(2, n_impulses) bool: the run pushed by ``dv`` [m/s] (2, n_impulses), signed,
    row 0 the positive pushes, at each slot fails; slots after the walk never fail.

    The slots come in consecutive groups (:func:`groups`); a group's runs start
    together at its first push sample w0 from the unpushed state there, each kicked
    at its own sample, in the binary test's own loop (:func:`zmpjax.sim.cart.rollout`)
    over the reference window from w0 (:func:`windows`); the margin of the samples
    before w0 is the unpushed run's.
    """
    fails = []
    for g, (w0, window, x0, pre) in zip(groups(plan.kick_index.shape[0]), wins):
        slots = jnp.arange(g.start, g.stop)
        at = plan.kick_index[slots] - w0
        kicks = Pushes(
            jnp.concatenate([dv[0, slots], dv[1, slots]]),
            jnp.concatenate([at, at]),
            plan.end_index - w0,
        )
        out = plan.run(p.model, kicks, x0=x0, reference=window)
        margin = jnp.minimum(out.min_margin, pre)
        fails.append(_failed(margin, out.x_end, out.x_dot_end, final_rot).reshape(2, -1))
    return jnp.concatenate(fails, axis=1) & plan.kick_valid[None, :]


def capture_bound(p, plan: PushPlan, nom: Nominal) -> Array:
    """(2, n_impulses) the capture-point bound of each slot's push (module docstring),
    in units of P = m ω r; row 0 forward (+), row 1 backward (−)."""
    w = omega(p.model.com_height, p.model.gravity)
    decay = jnp.exp(-w * plan.h)

    def back(upper_lower, bounds):
        u, lo = bounds
        nxt = (decay * upper_lower[0] + (1 - decay) * u, decay * upper_lower[1] + (1 - decay) * lo)
        return nxt, nxt

    lo, hi = plan.reference.lower, plan.reference.upper
    _, (xi_max, xi_min) = jax.lax.scan(back, (hi[-1], lo[-1]), (hi, lo), reverse=True)
    k = plan.kick_index
    xi = nom.x[k] + nom.v[k] / w
    r = plan.ss_impulse / (p.model.mass * w)
    return jnp.stack([(xi_max[k] - xi) / r, (xi - xi_min[k]) / r])


def slot_phases(p, plan: PushPlan) -> Array:
    """(n_impulses,) int: the phase of each slot, a code into :data:`PHASES`."""
    t, walk_end = plan.t_kick, plan.pattern.walk_end
    ds = plan.sim_pattern.double_support[jnp.clip(plan.kick_index, 0, plan.ref.shape[0] - 1)]
    phase = jnp.where(ds, 1, 0)
    phase = jnp.where(t < p.gait.accel_step_time - 1e-9, 2, phase)
    phase = jnp.where(t >= walk_end - p.gait.stop_step_time - 1e-9, 3, phase)
    return jnp.where(t >= walk_end - 1e-9, 4, phase).astype(jnp.int32)


def _prepare(p, plane):
    pattern_on, r, final_rot = plane
    plan = push_plan(p, pattern_on, r)
    nom = nominal_run(p, plan, final_rot)
    signs = jnp.array([[1.0], [-1.0]])
    unit = plan.ss_impulse / p.model.mass  # Δẋ of one P
    wins = windows(p, plan, nom)

    def fails(a):  # a: scalar or (2, n_imp) in units of P
        dv = jnp.broadcast_to(signs * a * unit, (2, plan.t_kick.shape[0]))
        return lane_failures(p, plan, wins, final_rot, dv)

    hi0 = BOUND_SAFETY * capture_bound(p, plan, nom) + 0.02
    valid = jnp.broadcast_to(plan.kick_valid, hi0.shape)
    return plan, nom, fails, jnp.where(valid, hi0, jnp.inf), valid


def robustness_metrics(p, plane) -> dict[str, Array]:
    """The robustness metrics of one configuration (``plane``: ``(pattern_on, r, final
    RoT)``, :func:`zmpjax.sim.planes.sagittal_plane`), bisecting the least push over
    all slots and signs to within ``p.robust.tol`` × P.

    robustness: the largest a such that every slot and sign survives a·P (0 if the
    unpushed run fails); weakest_time [s], weakest_sign (±1), weakest_phase (code
    into :data:`PHASES`): the earliest slot failing just above it (the positive push
    first); robustness_push [kg m/s] = robustness × P; robust_stable: robustness
    ≥ impulse_scale (the binary verdict); robustness_capped: no push up to the
    bracket's upper end failed (robustness is then a lower bound); ss_impulse P
    [kg m/s]; worst_zmp_margin [m]: the unpushed walk's least ZMP margin, as in
    :func:`~zmpjax.sim.push_test.push_metrics` (the tie-breaker of Table 2.2 boxes);
    bisections: evaluations after the first (the binary test's).
    """
    plan, nom, fails, hi_lane, _ = _prepare(p, plane)
    scale = p.push.impulse_scale
    tol = p.robust.tol
    f0 = fails(scale)
    ok0 = ~jnp.any(f0)
    hi0 = jnp.min(hi_lane)
    lo = jnp.where(ok0, scale, 0.0)
    hi = jnp.where(ok0, jnp.maximum(hi0, scale + tol), scale)

    def cond(c):
        lo, hi, _, _, it = c
        return (hi - lo > tol) & (it < MAX_BISECTIONS)

    def body(c):
        lo, hi, last, seen, it = c
        mid = 0.5 * (lo + hi)
        f = fails(mid)
        bad = jnp.any(f)
        return (
            jnp.where(bad, lo, mid),
            jnp.where(bad, mid, hi),
            jnp.where(bad, f, last),
            seen | bad,
            it + 1,
        )

    lo, hi, last, seen, n_bisect = jax.lax.while_loop(cond, body, (lo, hi, f0, ~ok0, 0))
    # the weakest slot: the earliest failing just above lo; never failed: the least bound
    n_imp = plan.t_kick.shape[0]
    order = jnp.where(last, 2 * jnp.arange(n_imp)[None, :] + jnp.arange(2)[:, None], 2 * n_imp)
    first = jnp.argmin(order.ravel())
    by_bound = jnp.argmin(hi_lane.ravel())
    flat = jnp.where(seen, first, by_bound)
    slot, sign_row = flat % n_imp, flat // n_imp
    robustness = jnp.where(nom.failed, 0.0, lo)
    return dict(
        robustness=robustness,
        robustness_push=robustness * plan.ss_impulse,
        weakest_time=plan.t_kick[slot],
        weakest_sign=(1 - 2 * sign_row).astype(jnp.int32),
        weakest_phase=slot_phases(p, plan)[slot],
        robust_stable=~nom.failed & ok0,
        robustness_capped=~seen & ~nom.failed,
        ss_impulse=plan.ss_impulse,
        worst_zmp_margin=nom.margin,
        bisections=jnp.asarray(n_bisect, jnp.int32),
    )


def robustness_profile(p, plane) -> dict[str, Array]:
    """The record mode: every slot and sign bisected on its own to within ``p.robust.tol``.

    Returns t (n_impulses,) [s], valid (n_impulses,), phase (n_impulses,) codes,
    robustness (2, n_impulses) in units of P (row 0 forward pushes, row 1
    backward; +inf outside the walk; 0 everywhere if the unpushed run fails),
    push (2, n_impulses) [kg m/s], capped (2, n_impulses), ss_impulse [kg m/s],
    nominal_failed, binary_failed (2, n_impulses): the binary test's runs.
    """
    plan, nom, fails, hi_lane, valid = _prepare(p, plane)
    scale = p.push.impulse_scale
    tol = p.robust.tol
    f0 = fails(jnp.full(hi_lane.shape, scale))
    lo = jnp.where(f0, 0.0, scale)
    hi = jnp.where(f0, scale, jnp.where(valid, jnp.maximum(hi_lane, scale + tol), scale))
    seen0 = f0 | ~valid

    def cond(c):
        lo, hi, _, it = c
        return (jnp.max(hi - lo) > tol) & (it < MAX_BISECTIONS)

    def body(c):
        lo, hi, seen, it = c
        mid = 0.5 * (lo + hi)
        f = fails(mid) & (hi - lo > tol)
        keep = hi - lo > tol
        return (
            jnp.where(keep & ~f, mid, lo),
            jnp.where(f, mid, hi),
            seen | f,
            it + 1,
        )

    lo, hi, seen, _ = jax.lax.while_loop(cond, body, (lo, hi, seen0, 0))
    rob = jnp.where(valid, jnp.where(nom.failed, 0.0, lo), jnp.inf)
    return dict(
        t=plan.t_kick,
        valid=plan.kick_valid,
        phase=slot_phases(p, plan),
        robustness=rob,
        push=rob * plan.ss_impulse,
        capped=~seen & valid,
        ss_impulse=plan.ss_impulse,
        nominal_failed=nom.failed,
        binary_failed=f0,
        bound=hi_lane,
    )
