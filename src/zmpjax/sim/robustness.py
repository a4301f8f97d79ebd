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
  binary test's own loop over the reference from there on; the groups run one
  after the other in one loop over them, so the program holds one rollout, not one
  per group (compile ~2× shorter, issue 26). (A first version ran each slot from
  its own push sample: the per-lane reference gathers made every sample ~3×
  dearer than the shared reference of the binary loop);
* the search (:func:`first_failure`, issue 27) looks for the first failure from
  below: a scan from 0 in steps of ``robustness_scan_step`` (the binary test's
  impulse_scale one of its points), then bisection of the first failing interval to
  :func:`resolution` (0.5 % of the value or 0.002 P, whichever is finer). It does
  not depend on impulse_scale (a first version started its bisection there and gave
  0.9998 / 0.6398 / 0.9976 on one gait for impulse_scale 0.5 / 0.9 / 0.99). The
  scan's top is the capture-point bound below;
* the sweep metric searches the minimum over all slots and signs directly (one
  scalar per configuration, :func:`robustness_metrics`); the record mode searches
  every slot and sign on its own (:func:`robustness_profile`).

Capture-point bound: with the ZMP p(s) ≤ U(s) (the RoT's upper bound) the CoM
stays bounded only if its capture point ξ = x + ẋ/ω satisfies ξ(t) ≤ ω ∫_t^∞
e^{−ω(s−t)} U(s) ds (and likewise below), so a push Δẋ at t survives only if
Δẋ ≤ ω (ξ_max(t) − ξ(t)); for a standing robot at the foot centre this is
m ω r, eq. 2.25. It holds for the continuous ZMP; the sampled test can be a
little more lenient (measured: up to 1.0 % above it at 5 ms, the zero-order-hold
factor of tests/test_robustness.py), so the scan's top is BOUND_SAFETY × the bound
(+0.02 P); a slot that survives even that is reported there, ``capped``.

Survival is not monotone in the push size: under the thesis's symmetric LQR basin
narrow failing bands (about 1 % of P wide, the same at 5, 1 and 0.25 ms) lie below
pushes that survive. A band narrower than the scan step between two scan points is
not seen; how often, against dense scans at 0.25 ms: benchmarks/converge_robustness.py
and docs/robustness.md. The ``pockets`` metric counts the lanes where an evaluated
push survived above an evaluated failing one.

With step adjustment (``p.stepping.max_steps`` > 0, issue 32) the pushed runs are
:func:`zmpjax.sim.stepping.stepping_rollout`'s under its survival rule, and the
bracket adds what N capture steps can buy, (d_N − r)/r (Koolen et al. 2012).
"""

from __future__ import annotations

import dataclasses
from enum import IntEnum
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.stepping import trigger
from zmpjax.control.zmp_limit import omega
from zmpjax.gait.sagittal import first_sample
from zmpjax.params import category_names
from zmpjax.sim.cart import Pushes
from zmpjax.sim.push_test import ZMP_TOLERANCE, PushPlan, push_plan
from zmpjax.sim.recovery import Recovery, recovery, settled
from zmpjax.sim.robustness_search import pockets, search
from zmpjax.sim.stepping import (
    capture_interval,
    step_reach,
    step_timeline,
    stepping_failed,
    stepping_of,
    stepping_rollout,
)


class Phase(IntEnum):
    """The walk phase of an impulse slot (``weakest_phase``)."""

    SINGLE_SUPPORT = 0
    DOUBLE_SUPPORT = 1
    ACCELERATION = 2
    STOPPING = 3
    SETTLE = 4


PHASES = category_names(Phase)
BOUND_SAFETY = 1.05  # the bracket's upper end: this × the capture-point bound (+0.02 P)
N_GROUPS = 8  # slot groups sharing a start sample (lane_failures)


class Nominal(NamedTuple):
    """The unpushed run on the simulation grid (all (n_sim,) but ``failed``)."""

    x: Array  # CoM [m] at each sample, before the controller acts
    v: Array  # CoM velocity [m/s]
    pre_margin: Array  # least ZMP margin [m] of the samples before this one
    failed: Array  # () the unpushed run fails
    margin: Array  # () its least ZMP margin [m] (the binary test's worst_zmp_margin)
    margin_at: Array  # its ZMP margin [m] at each sample (+inf past the end)
    x_end: Array  # () its CoM [m] at the end sample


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
    return Nominal(x, v, pre, failed, out.min_margin[0], m, out.x_end[0])


def _failed(margin, x_end, v_end, final_rot):
    bad = jnp.isnan(margin) | ~jnp.isfinite(x_end) | ~jnp.isfinite(v_end)
    return (margin < -ZMP_TOLERANCE) | (x_end < final_rot[0]) | (x_end > final_rot[1]) | bad


def groups(n_impulses: int, n_groups: int = N_GROUPS) -> list[range]:
    """The static slot groups of :func:`lane_failures` (consecutive slots)."""
    cuts = [g * n_impulses // n_groups for g in range(n_groups + 1)]
    return [range(cuts[g], cuts[g + 1]) for g in range(n_groups) if cuts[g + 1] > cuts[g]]


class Windows(NamedTuple):
    """The slot groups of :func:`lane_failures`, stacked (leading axis G, the groups)."""

    w0: Array  # (G,) the group's first push sample
    x0: tuple[Array, Array]  # (G,) the unpushed state there (x [m], ẋ [m/s])
    pre: Array  # (G,) the unpushed run's least ZMP margin before w0 [m]
    slots: Array  # (G, S) the group's slots, padded by repeating its last one (static)
    real: Array  # (G, S) bool: a slot of the group, not padding (static)
    length: int  # samples of every group's window (the longest group's, ``max(p.windows)``)


def windows(p, plan: PushPlan, nom: Nominal) -> Windows:
    """The slot groups (:func:`groups`) stacked; each group's window of the reference,
    the ``length`` samples from its w0, is gathered in :func:`lane_failures`' loop."""
    gs = groups(plan.kick_index.shape[0])
    size = max(len(g) for g in gs)
    slots = np.array([[g[min(i, len(g) - 1)] for i in range(size)] for g in gs])
    real = np.array([[i < len(g) for i in range(size)] for g in gs])
    w0 = plan.kick_index[np.array([g.start for g in gs])]
    return Windows(w0, (nom.x[w0], nom.v[w0]), nom.pre_margin[w0], slots, real, max(p.windows))


def _window(tree, w0: Array, length: int, n: int):
    """Every (n, ...) array of ``tree`` on the ``length`` samples from ``w0``."""
    idx = jnp.clip(w0 + jnp.arange(length), 0, n - 1)
    return jax.tree_util.tree_map(lambda a: a[idx], tree)


def lane_failures(
    p,
    plan: PushPlan,
    wins: Windows,
    final_rot: tuple[Array, Array],
    dv: Array,
    r: Array | None = None,
    timeline=None,
    rec: Recovery | None = None,
    watch: bool = False,
    live: Array | None = None,
) -> Array:
    """(2, n_impulses) bool: the run pushed by ``dv`` [m/s] (2, n_impulses), signed,
    row 0 the positive pushes, at each slot fails; slots after the walk never fail.

    The slots come in consecutive groups (:func:`groups`); a group's runs start
    together at its first push sample w0 from the unpushed state there, each kicked
    at its own sample, in the binary test's own loop (:func:`zmpjax.sim.cart.rollout`)
    over the reference window from w0 (:func:`windows`); the margin of the samples
    before w0 is the unpushed run's. One ``lax.map`` over the groups (each its own
    trip count). With step adjustment (:func:`stepping_of`) the runs are
    :func:`zmpjax.sim.stepping.stepping_rollout`'s over the step ``timeline``, judged
    by its rule (r: the RoT half-width [m] of a foot placed by a step). With ``rec``
    (:func:`zmpjax.sim.recovery.recovery`) a group's loop ends once each of its runs
    of each configuration is failed or provably recovered (the same verdicts).

    ``watch`` (static; with step adjustment): the stepping search's first phase, the
    fixed footholds' runs (cheaper), a run also "failing" (and ending) where the step
    law would begin to capture (:func:`zmpjax.control.stepping.trigger`); one that
    passes never captures: it is its stepping run, and survives with stepping too.

    ``live``: () or (2, n_impulses) bool, the lanes whose verdict is needed (the
    search's, :func:`~zmpjax.sim.robustness_search.first_failure`); with ``rec`` the
    others are decided at once (their verdicts are then meaningless).
    """
    steps = None if watch else stepping_of(p)
    n = plan.reference.states.shape[0]

    def group(args):
        w0, x0, x0_dot, pre, slots = args
        at = plan.kick_index[slots] - w0
        kicks = Pushes(
            jnp.concatenate([dv[0, slots], dv[1, slots]]),
            jnp.concatenate([at, at]),
            plan.end_index - w0,
        )
        window = _window(plan.reference, w0, wins.length, n)
        early = None if rec is None else settled(rec, w0, kicks.end_index, -ZMP_TOLERANCE)
        if watch:
            early = _watching(early, timeline, w0, kicks.end_index, plan.law.inv_omega)
        if live is not None and early is not None:
            lanes = jnp.broadcast_to(live, dv.shape)
            early = _unless(early, jnp.concatenate([lanes[0, slots], lanes[1, slots]]))
        if steps is None:
            out = plan.run(p.model, kicks, x0=(x0, x0_dot), reference=window, settled=early)
            margin = jnp.minimum(out.min_margin, pre)
            failed = _failed(margin, out.x_end, out.x_dot_end, final_rot)
            judged = _judged(out.recovered, margin, failed)
            return judged if out.watched is None else judged | out.watched
        tl = _window(timeline, w0, wins.length, n)
        out = stepping_rollout(
            plan.law, steps, p.model, plan.h, (x0, x0_dot), window, tl, r, kicks, settled=early
        )
        out = dataclasses.replace(out, min_margin=jnp.minimum(out.min_margin, pre))
        failed = stepping_failed(out, steps, final_rot, plan.law.inv_omega)
        judged = _judged(out.recovered, out.min_margin, failed)
        return judged if out.lost is None else judged | out.lost

    xs = (wins.w0, *wins.x0, wins.pre, jnp.asarray(wins.slots))
    failed = jax.lax.map(group, xs)  # (G, 2 S)
    g_n, size = wins.slots.shape
    failed = failed.reshape(g_n, 2, size).transpose(1, 0, 2)[:, wins.real]  # (2, n_impulses)
    return failed & plan.kick_valid[None, :]


def _watching(early, timeline, w0: Array, end: Array, inv_omega: Array):
    """``rollout``'s ``settled`` of :func:`lane_failures`' first phase: ``early``'s (step
    adjustment runs the combined law only, which always has the proof) with a third
    flag, the step law's trigger (the capture point ξ = x + ẋ/ω outside the timeline's
    capture interval at a checked sample), which also decides the run."""
    n = timeline.xi_max.shape[0]

    def check(k, x, v, margin, kicked):
        ok, decided = early(k, x, v, margin, kicked)
        j = jnp.minimum(w0 + k, n - 1)
        at = timeline._replace(xi_min=timeline.xi_min[j], xi_max=timeline.xi_max[j])
        fired = trigger(x + v * inv_omega, at) & (k <= end)
        return ok, decided | fired, fired

    return check


def _unless(early, needed: Array):
    """``early`` (a ``settled``) deciding at once the runs not ``needed``."""

    def check(k, *args):
        ok, decided, *more = early(k, *args)
        return (ok, decided | ~needed, *more)

    return check


def _judged(recovered: Array | None, margin: Array, failed: Array) -> Array:
    """The verdicts of runs some of which ended early: a recovered run's end state is
    not simulated (the proof stands for it), so it fails only on its margin so far
    (``recovered`` None: every run ran to its end)."""
    if recovered is None:
        return failed
    return jnp.where(recovered, (margin < -ZMP_TOLERANCE) | jnp.isnan(margin), failed)


def capture_bound(p, plan: PushPlan, nom: Nominal) -> Array:
    """(2, n_impulses) the capture-point bound of each slot's push (module docstring),
    in units of P = m ω r; row 0 forward (+), row 1 backward (−)."""
    w = omega(p.model.com_height, p.model.gravity)
    ref = plan.reference
    xi_min, xi_max = capture_interval(ref.lower, ref.upper, jnp.exp(-w * plan.h))
    k = plan.kick_index
    xi = nom.x[k] + nom.v[k] / w
    r = plan.ss_impulse / (p.model.mass * w)
    return jnp.stack([(xi_max[k] - xi) / r, (xi - xi_min[k]) / r])


def slot_phases(p, plan: PushPlan) -> Array:
    """(n_impulses,) int: the phase of each slot, a code into :data:`PHASES` (by sample
    index: a slot on a boundary is in the phase that starts there)."""
    k, h, walk_end = plan.kick_index, plan.h, plan.pattern.walk_end
    ds = plan.sim_pattern.double_support[jnp.clip(k, 0, plan.ref.shape[0] - 1)]
    phase = jnp.where(ds, Phase.DOUBLE_SUPPORT, Phase.SINGLE_SUPPORT)
    phase = jnp.where(k < first_sample(p.gait.accel_step_time, h), Phase.ACCELERATION, phase)
    phase = jnp.where(k >= first_sample(walk_end - p.gait.stop_step_time, h), Phase.STOPPING, phase)
    return jnp.where(k >= first_sample(walk_end, h), Phase.SETTLE, phase).astype(jnp.int32)


def _prepare(p, plane):
    pattern_on, r, final_rot = plane
    plan = push_plan(p, pattern_on, r)
    nom = nominal_run(p, plan, final_rot)
    signs = jnp.array([[1.0], [-1.0]])
    unit = plan.ss_impulse / p.model.mass  # Δẋ of one P
    steps = stepping_of(p)
    timeline = None
    if steps is not None:
        w = omega(p.model.com_height, p.model.gravity)
        timeline = step_timeline(plan.sim_pattern, jnp.exp(-w * plan.h))
    wins = windows(p, plan, nom)
    rec = recovery(plan, nom.x, nom.v, nom.margin_at, nom.x_end, final_rot, timeline)

    def fails(a, live=None, watch=False):  # a: scalar or (2, n_imp) in units of P
        dv = jnp.broadcast_to(signs * a * unit, (2, plan.t_kick.shape[0]))
        return lane_failures(p, plan, wins, final_rot, dv, r, timeline, rec, watch, live)

    bound = capture_bound(p, plan, nom)
    if steps is not None:
        bound = bound + step_reach(p, steps, r)
    hi0 = BOUND_SAFETY * bound + 0.02
    valid = jnp.broadcast_to(plan.kick_valid, hi0.shape)
    return plan, nom, fails, jnp.where(valid, hi0, jnp.inf), valid


def robustness_metrics(p, plane) -> dict[str, Array]:
    """The robustness metrics of one configuration (``plane``: ``(pattern_on, r, final
    RoT)``, :func:`zmpjax.sim.planes.sagittal_plane`): the first failure from below of
    the least push over all slots and signs (:func:`first_failure`, to
    :func:`resolution` of ``p.robust``).

    robustness: the largest a such that every push up to a·P survives at every slot
    and sign (0 if the unpushed run fails); weakest_time [s], weakest_sign (±1),
    weakest_phase (code into :data:`PHASES`): the earliest slot failing at the first
    failure (the positive push first); robustness_push [kg m/s] = robustness × P;
    robust_stable: robustness ≥ impulse_scale, i.e. every push up to the binary
    test's survives (``impulse_scale`` is a point of the scan, so this implies the
    binary test's verdict; the converse fails only in a non-monotone pocket);
    robustness_capped: no push up to the bracket's upper end failed (robustness is
    then a lower bound); ss_impulse P [kg m/s]; worst_zmp_margin [m]: the unpushed
    walk's least ZMP margin, as in :func:`~zmpjax.sim.push_test.push_metrics` (the
    tie-breaker of Table 2.2 boxes); pockets: slot/sign lanes where an evaluated push
    survived above an evaluated failing one (non-monotone survival, as data);
    evaluations: push-test evaluations of all lanes.
    """
    plan, nom, fails, hi_lane, valid = _prepare(p, plane)
    s = search(p, fails, hi_lane, False, stepping_of(p) is not None)
    # the weakest slot: the earliest failing at the first failure; never failed: the least bound
    n_imp = plan.t_kick.shape[0]
    order = jnp.where(s.last, 2 * jnp.arange(n_imp)[None, :] + jnp.arange(2)[:, None], 2 * n_imp)
    first = jnp.argmin(order.ravel())
    by_bound = jnp.argmin(hi_lane.ravel())
    flat = jnp.where(s.seen, first, by_bound)
    slot, sign_row = flat % n_imp, flat // n_imp
    robustness = jnp.where(nom.failed, 0.0, s.lo)
    return dict(
        robustness=robustness,
        robustness_push=robustness * plan.ss_impulse,
        weakest_time=plan.t_kick[slot],
        weakest_sign=(1 - 2 * sign_row).astype(jnp.int32),
        weakest_phase=slot_phases(p, plan)[slot],
        robust_stable=~nom.failed & (s.lo >= p.push.impulse_scale),
        robustness_capped=~s.seen & ~nom.failed,
        ss_impulse=plan.ss_impulse,
        worst_zmp_margin=nom.margin,
        pockets=pockets(s, valid),
        evaluations=s.evaluations,
    )


def robustness_profile(p, plane) -> dict[str, Array]:
    """The record mode: every slot and sign searched on its own (:func:`first_failure`).

    Returns t (n_impulses,) [s], valid (n_impulses,), phase (n_impulses,) codes,
    robustness (2, n_impulses) in units of P (row 0 forward pushes, row 1
    backward; +inf outside the walk; 0 everywhere if the unpushed run fails),
    push (2, n_impulses) [kg m/s], capped (2, n_impulses), pocket (2, n_impulses)
    (a larger evaluated push survived after a smaller one failed), ss_impulse
    [kg m/s], nominal_failed, binary_failed (2, n_impulses): the binary test's
    runs (pushed by impulse_scale), bound: the capture-point bracket.
    """
    plan, nom, fails, hi_lane, valid = _prepare(p, plane)
    scale = p.push.impulse_scale
    s = search(p, fails, hi_lane, True, stepping_of(p) is not None)
    rob = jnp.where(valid, jnp.where(nom.failed, 0.0, s.lo), jnp.inf)
    return dict(
        t=plan.t_kick,
        valid=plan.kick_valid,
        phase=slot_phases(p, plan),
        robustness=rob,
        push=rob * plan.ss_impulse,
        capped=~s.seen & valid,
        pocket=valid & (s.s_max > s.f_min),
        ss_impulse=plan.ss_impulse,
        nominal_failed=nom.failed,
        binary_failed=fails(jnp.full(hi_lane.shape, scale)),
        bound=hi_lane,
    )
