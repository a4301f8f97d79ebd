"""Event-exact rollout of the combined stabiliser on the cart (issue 27 point 1, prototype).

The plain rollout (:func:`zmpjax.sim.cart.rollout`) holds the controller's force over
each simulation step. Here the continuous-time closed loop is integrated in closed form
between events, one loop iteration per *generator* sample (thesis §2.2, eq. 2.5, 2.18):

* reference: inside generator interval k the jerk j_k is held, so
  x_ref(τ) = x_k + ẋ_k τ + ẍ_k τ²/2 + j_k τ³/6 (the generator's own model, eq. 1.14),
  and p_plan(τ) = x_ref − (z_c/g) ẍ_ref is a cubic;
* LQR mode (eq. 2.5 with the reference's exact acceleration): ë = −(K_p e + K_d ė)/m,
  homogeneous, e(τ) = e^{−στ}(e₀ cos ω_d τ + (ė₀ + σe₀)/ω_d sin ω_d τ) (eq. 2.12);
* ZMP-limit mode toward bound p_b (eq. 2.18): ẍ = ω²(x − p_b), cosh/sinh;
* sliding mode: where the side rule sign(e + ė/ω) would flip the bound back and forth
  (the error's divergent component ζ = e + ė/ω obeys ζ̇ = ω(ζ − (p_b − p_plan)), so
  with lower < p_plan < upper both bounds drive ζ toward 0), the Filippov solution
  holds ζ: e(τ) = ζ₀ + (e₀ − ζ₀) e^{−ωτ}; it counts as ZMP-limit time, ZMP on a bound.

Mode rule (:func:`zmpjax.control.combined.limit_mode`): ZMP limit iff (e, ė) is outside
the LQR basin of the allowed band; the band is constant for the symmetric basin and
moves with p_plan(τ) for the region basin. Inside an interval each mode has a *leave
function* L(τ) (LQR: the basin excess; limit: max(−excess, −s ζ); sliding: max(−excess,
p_plan − upper, lower − p_plan)); an event is its first zero. It is found by evaluating
L at ``n_probe`` points of the rest of the interval (the first sign change brackets
it: two crossings between neighbouring probes are missed) and ``n_iter`` Illinois
steps on the bracket; the state switches at the bracket's far end (where L ≥ 0) and
integration goes on. At most ``max_events`` events per interval; a lane that has more
finishes the interval in its mode and is counted (``ExactStats.overflow``). Kicks and
RoT changes fall on generator samples, where the mode is chosen afresh as in the
plain rollout (sliding persists there while it is attractive and no kick came).

ZMP check: in ZMP-limit (and sliding) mode the ZMP is the bound, margin 0, as in the
plain rollout. In LQR mode ZMP = p_plan + ξ_e (eq. 2.2, 2.8), not bounded by the basin
for the symmetric basin (the plan need not sit at the foot centre), so its extremes
are taken continuously: over the probes, the segment's ends and two Newton steps on
dZMP/dτ = 0 from the best probes. With the region basin the basin itself keeps the
ZMP ``lqr_shrink`` inside the RoT, so the check is a formality there.

What is exact: the arcs (closed form, round-off only), kicks and RoT changes (at
samples). What is not: event times (Illinois, ``n_iter`` steps: ~1e-9 m in x_end
against the plain rollout's extrapolate, 1e-14 against solve_ivp on test runs); two
crossings between neighbouring probes (missed); the LQR leave threshold
:data:`LEAVE_TOL`; the margin's interior extremum (two Newton steps); and one motion
it does not model: with the region basin the band can shrink onto a state faster than
LQR moves it inside, and the continuous loop then slides along the basin's boundary
(the plain rollout chatters LQR / limit every sample there): such an interval exhausts
``max_events`` and is counted in ``ExactStats.overflow``.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.batching import batch_max
from zmpjax.control.combined import CombinedLaw, allowed_band
from zmpjax.control.lqr import extremes_from
from zmpjax.sim.cart import Pushes, PushOutcome
from zmpjax.sim.push_test import PushPlan, push_metrics, push_plan, setup_of

LQR, UPPER, LOWER, SLIDE = 0, 1, 2, 3  # mode codes
# basin excess [m] an LQR lane must pass to leave: on the basin's boundary (where a lane
# re-enters) the excess is the future extremum's, constant along the LQR arc, and its
# round-off would otherwise chatter across 0
LEAVE_TOL = 1e-12


class ExactReference(NamedTuple):
    """The reference as polynomials: states (n, 3) [x, ẋ, ẍ] at the generator samples,
    jerk (n,) [m/s³] held over [t_k, t_k + T), RoT lower/upper (n,) [m], T () [s]."""

    states: Array
    jerk: Array
    lower: Array
    upper: Array
    T: Array


class ExactStats(NamedTuple):
    """Per-run event counts (n_runs,) int: events handled, and intervals whose events
    outnumbered ``max_events`` (the rest of such an interval ran without switching)."""

    events: Array
    overflow: Array


def exact_reference(plan: PushPlan, sim_substeps: int) -> ExactReference:
    """The generator-grid polynomials of a :class:`~zmpjax.sim.push_test.PushPlan` built
    with ``sim_substeps`` (static): its states every ``sim_substeps`` rows, the jerk from
    consecutive accelerations (ẍ_{k+1} = ẍ_k + T j_k, the generator's model), the
    generator-grid RoT."""
    g = plan.ref[::sim_substeps]
    T = plan.h * sim_substeps
    jerk = jnp.diff(g[:, 2], append=g[-1:, 2]) / T
    return ExactReference(g, jerk, plan.pattern.lower, plan.pattern.upper, T)


def _ref_at(r: Array, j: Array, tau: Array) -> tuple[Array, Array, Array]:
    return (
        r[0] + tau * (r[1] + tau * (0.5 * r[2] + tau * j / 6.0)),
        r[1] + tau * (r[2] + 0.5 * tau * j),
        r[2] + tau * j,
    )


class _Loop(NamedTuple):
    """Constants of the closed loop: σ, ω_d, ω_n², ω."""

    sigma: Array
    wd: Array
    wn2: Array
    w: Array


def _loop(law: CombinedLaw) -> _Loop:
    wn2 = law.Kp / law.mass
    sigma = 0.5 * law.Kd / law.mass
    return _Loop(sigma, jnp.sqrt(wn2 - sigma**2), wn2, 1.0 / law.inv_omega)


def _advance(lp: _Loop, mode, x0, v0, t0, t, r, j, lower, upper):
    """State (x, ẋ) at τ = t of the closed loop in ``mode`` from (x0, v0) at τ = t0."""
    d = t - t0
    xr0, vr0, _ = _ref_at(r, j, t0)
    xr, vr, _ = _ref_at(r, j, t)
    e0, ed0 = x0 - xr0, v0 - vr0
    # LQR (eq. 2.12): underdamped homogeneous error
    ex, c, s = jnp.exp(-lp.sigma * d), jnp.cos(lp.wd * d), jnp.sin(lp.wd * d)
    e_l = ex * (e0 * c + (ed0 + lp.sigma * e0) / lp.wd * s)
    ed_l = ex * (ed0 * c - (lp.wn2 * e0 + lp.sigma * ed0) / lp.wd * s)
    # ZMP limit (eq. 2.18): x − p_b = y₀ cosh ωd + (ẋ₀/ω) sinh ωd
    eh = jnp.exp(lp.w * d)
    ch, sh = 0.5 * (eh + 1.0 / eh), 0.5 * (eh - 1.0 / eh)
    pb = jnp.where(mode == LOWER, lower, upper)
    y0 = x0 - pb
    x_b = pb + y0 * ch + v0 / lp.w * sh
    v_b = y0 * lp.w * sh + v0 * ch
    # sliding: ζ = e + ė/ω held, e relaxes to it at rate ω
    z0 = e0 + ed0 / lp.w
    e_s = z0 + (e0 - z0) / eh
    ed_s = -lp.w * (e0 - z0) / eh
    lim = (mode == UPPER) | (mode == LOWER)
    x = jnp.where(mode == LQR, xr + e_l, jnp.where(lim, x_b, xr + e_s))
    v = jnp.where(mode == LQR, vr + ed_l, jnp.where(lim, v_b, vr + ed_s))
    return x, v


def _features(law: CombinedLaw, lp: _Loop, x, v, t, r, j, lower, upper):
    """(basin excess (> 0: outside), ζ, p_plan) at τ = t for state (x, ẋ)."""
    xr, vr, ar = _ref_at(r, j, t)
    e, ed = x - xr, v - vr
    lo, hi = extremes_from(law.extremes, e, ed)
    b_lo, b_hi = allowed_band(law, xr, ar, lower, upper)
    excess = jnp.maximum(hi - b_hi, b_lo - lo)
    return excess, e + ed / lp.w, xr - law.c * ar


def _leave(mode, excess, zeta, pp, lower, upper):
    """The leave function of ``mode`` (module docstring): an event where it turns >= 0."""
    sgn = jnp.where(mode == LOWER, -1.0, 1.0)
    lim = jnp.maximum(-excess, -sgn * zeta)
    slide = jnp.maximum(-excess, jnp.maximum(pp - upper, lower - pp))
    return jnp.where(mode == LQR, excess - LEAVE_TOL, jnp.where(mode == SLIDE, slide, lim))


def _after_event(mode, excess, zeta, pp, lower, upper):
    """The mode after an event of ``mode`` at a state with these features. Which term of
    the leave function reached 0 decides (not the sign of the excess, which at the
    located root is round-off): re-entry into the basin -> LQR; ζ crossing 0 -> the other
    bound, or sliding where both bounds drive ζ back (lower < p_plan < upper); p_plan
    leaving the RoT ends sliding on the bound it crossed."""
    sgn = jnp.where(mode == LOWER, -1.0, 1.0)
    attractive = (lower < pp) & (pp < upper)
    side = jnp.where(zeta > 0, UPPER, LOWER)
    flip = jnp.where(attractive, SLIDE, jnp.where(mode == UPPER, LOWER, UPPER))
    from_limit = jnp.where(-excess >= -sgn * zeta, LQR, flip)
    from_slide = jnp.where(
        -excess >= jnp.maximum(pp - upper, lower - pp), LQR, jnp.where(pp >= upper, UPPER, LOWER)
    )
    return jnp.where(mode == LQR, side, jnp.where(mode == SLIDE, from_slide, from_limit))


def _zmp_lqr(law: CombinedLaw, x, v, t, r, j):
    """ZMP x − c F/m in LQR mode and its first two τ-derivatives (eq. 2.2)."""
    xr, vr, ar = _ref_at(r, j, t)
    e, ed = x - xr, v - vr
    m = law.mass
    e2 = -(law.Kp * e + law.Kd * ed) / m
    e3 = -(law.Kp * ed + law.Kd * e2) / m
    e4 = -(law.Kp * e2 + law.Kd * e3) / m
    return x - law.c * (e2 + ar), vr - law.c * j + ed - law.c * e3, ar + e2 - law.c * e4


def _interval(law, lp, carry, k, ref: ExactReference, kicks, n_probe, n_iter, max_events):
    """One generator interval [t_k, t_k + T) for every run (carry: per-run arrays)."""
    x, v, mode, margin, limit_t, events, overflow, x_end, v_end, valid_end = carry
    r, j, lower, upper, T = ref.states[k], ref.jerk[k], ref.lower[k], ref.upper[k], ref.T
    kicked = kicks.index == k
    v = v + jnp.where(kicked, kicks.kick, 0.0)
    at_end = k == valid_end
    x_end, v_end = jnp.where(at_end, x, x_end), jnp.where(at_end, v, v_end)
    zero = jnp.zeros_like(x)
    excess, zeta, pp = _features(law, lp, x, v, zero, r, j, lower, upper)
    outside = excess > jnp.where(mode == LQR, LEAVE_TOL, 0.0)
    keep_slide = (mode == SLIDE) & ~kicked & (lower < pp) & (pp < upper)
    side = jnp.where(keep_slide, SLIDE, jnp.where(zeta > 0, UPPER, LOWER))
    mode = jnp.where(outside, side, LQR).astype(jnp.int32)
    z0 = _zmp_lqr(law, x, v, zero, r, j)[0]
    m0 = jnp.where(mode == LQR, jnp.minimum(z0 - lower, upper - z0), 0.0)
    margin = jnp.where(k <= valid_end, jnp.minimum(margin, m0), margin)
    live = k < valid_end  # the intervals before the end sample count

    def features_at(md, x0, v0, t0, t):
        xs, vs = _advance(lp, md, x0, v0, t0, t, r, j, lower, upper)
        ex, ze, p = _features(law, lp, xs, vs, t, r, j, lower, upper)
        return xs, vs, ex, ze, p

    def segment(c):
        x0, v0, t0, md, done, mg, lt, ev, n = c
        fracs = jnp.arange(1, n_probe + 1) / n_probe
        ts = t0[None] + (T - t0)[None] * fracs[:, None]  # (n_probe, n_runs)
        _, _, ex, ze, p = features_at(md, x0, v0, t0, ts)
        L = _leave(md, ex, ze, p, lower, upper)
        hit = L >= 0
        has = jnp.any(hit, axis=0) & ~done
        f = jnp.argmax(hit, axis=0)
        take = lambda a, i: jnp.take_along_axis(a, i[None], axis=0)[0]  # noqa: E731
        b, fb = take(ts, f), take(L, f)
        a = jnp.where(f == 0, t0, take(ts, jnp.maximum(f - 1, 0)))
        _, _, ex0, ze0, p0 = features_at(md, x0, v0, t0, t0)
        fa = jnp.where(
            f == 0, _leave(md, ex0, ze0, p0, lower, upper), take(L, jnp.maximum(f - 1, 0))
        )
        at_start = has & (fa >= 0)  # the new mode's leave condition already holds

        def illinois(_, c):  # on [a, b], L(a) < 0 <= L(b)
            a, fa, b, fb, side_b = c
            den = fb - fa
            tc = jnp.where(den > 0, b - fb * (b - a) / jnp.where(den > 0, den, 1.0), 0.5 * (a + b))
            tc = jnp.clip(tc, a, b)
            _, _, exc, zec, pc = features_at(md, x0, v0, t0, tc)
            fc = _leave(md, exc, zec, pc, lower, upper)
            right = fc >= 0
            fa = jnp.where(right & side_b, 0.5 * fa, fa)
            fb = jnp.where(~right & ~side_b, 0.5 * fb, fb)
            b, fb = jnp.where(right, tc, b), jnp.where(right, fc, fb)
            a, fa = jnp.where(right, a, tc), jnp.where(right, fa, fc)
            return a, fa, b, fb, right

        side0 = jnp.zeros_like(x0, bool)
        a, fa, b, fb, _ = jax.lax.fori_loop(0, n_iter, illinois, (a, fa, b, fb, side0))
        t1 = jnp.where(has, jnp.where(at_start, t0, b), T)
        t1 = jnp.where(done, t0, t1)
        x1, v1, ex1, ze1, p1 = features_at(md, x0, v0, t0, t1)
        x1, v1 = jnp.where(done, x0, x1), jnp.where(done, v0, v1)
        # ZMP extremes over [t0, t1] in LQR mode: probes inside, the ends, Newton steps
        pts = jnp.concatenate([t0[None], jnp.minimum(ts, t1[None]), t1[None]])
        xp, vp = _advance(lp, md, x0, v0, t0, pts, r, j, lower, upper)
        zp = _zmp_lqr(law, xp, vp, pts, r, j)[0]
        z_lo, z_hi = jnp.min(zp, axis=0), jnp.max(zp, axis=0)

        def newton(_, c):  # on dZMP/dτ = 0 from the lowest and the highest probe
            tn, z_lo, z_hi = c
            xn, vn = _advance(lp, md, x0, v0, t0, tn, r, j, lower, upper)
            z0, z1, z2 = _zmp_lqr(law, xn, vn, tn, r, j)
            z_lo, z_hi = jnp.minimum(z_lo, z0[0]), jnp.maximum(z_hi, z0[1])
            return jnp.clip(tn - z1 / jnp.where(z2 == 0, 1.0, z2), t0, t1), z_lo, z_hi

        tn = jnp.stack([take(pts, jnp.argmin(zp, axis=0)), take(pts, jnp.argmax(zp, axis=0))])
        _, z_lo, z_hi = jax.lax.fori_loop(0, 3, newton, (tn, z_lo, z_hi))
        seg_m = jnp.where(md == LQR, jnp.minimum(z_lo - lower, upper - z_hi), 0.0)
        mg = jnp.where(done, mg, jnp.minimum(mg, seg_m))
        lt = lt + jnp.where(done | (md == LQR), 0.0, t1 - t0)
        new = _after_event(md, ex1, ze1, p1, lower, upper)
        md = jnp.where(has, new, md).astype(jnp.int32)
        return x1, v1, t1, md, done | ~has, mg, lt, ev + has, n + 1

    done0 = jnp.broadcast_to(~live, x.shape)
    init = (x, v, zero, mode, done0, jnp.full_like(x, jnp.inf), zero, zero, 0)
    x1, v1, t1, md, done, mg, lt, ev, _ = jax.lax.while_loop(
        lambda c: jnp.any(~c[4]) & (c[8] < max_events + 1), segment, init
    )
    # lanes with more events than handled finish the interval without switching
    x2, v2 = _advance(lp, md, x1, v1, t1, jnp.full_like(t1, T), r, j, lower, upper)
    x = jnp.where(live, jnp.where(done, x1, x2), x)
    v = jnp.where(live, jnp.where(done, v1, v2), v)
    lt = lt + jnp.where(done | (md == LQR), 0.0, T - t1)
    mg = jnp.where(done | (md == LQR), mg, jnp.minimum(mg, 0.0))
    margin = jnp.where(live, jnp.minimum(margin, mg), margin)
    limit_t = limit_t + jnp.where(live, lt, 0.0)
    events = events + jnp.where(live, ev, 0).astype(events.dtype)
    overflow = overflow + (live & ~done).astype(overflow.dtype)
    mode = jnp.where(live, md, mode).astype(jnp.int32)
    return x, v, mode, margin, limit_t, events, overflow, x_end, v_end, valid_end


def rollout_exact(
    law: CombinedLaw,
    x0: tuple[Array, Array],
    reference: ExactReference,
    pushes: Pushes,
    n_probe: int = 4,
    n_iter: int = 12,
    max_events: int = 3,
) -> tuple[PushOutcome, ExactStats]:
    """The pushed runs of :func:`zmpjax.sim.cart.rollout` for the combined stabiliser, exact.

    law: :func:`zmpjax.control.combined.combined_law`; x0: () initial (x [m], ẋ [m/s]);
    reference: :class:`ExactReference` (n generator samples); pushes: kicks [m/s] at
    generator samples ``index`` (n_runs,), ``end_index`` the last generator sample checked.
    n_probe, n_iter, max_events: static, the event search (module docstring).
    Returns the :class:`~zmpjax.sim.cart.PushOutcome` (min margin over [0, t_end]
    continuously, limit time ∫ over [0, t_end], state at t_end) and :class:`ExactStats`.
    """
    n_runs = pushes.kick.shape[0]
    lp = _loop(law)
    f = jnp.zeros(n_runs)
    i = jnp.zeros(n_runs, jnp.int32)
    x, v = f + x0[0], f + x0[1]
    end = pushes.end_index
    init = (x, v, i, jnp.full(n_runs, jnp.inf), f, i, i, x, v, end)
    n = reference.states.shape[0]
    last = batch_max(jnp.minimum(end, n - 1))

    def body(c):
        k, carry = c
        return k + 1, _interval(law, lp, carry, k, reference, pushes, n_probe, n_iter, max_events)

    _, out = jax.lax.while_loop(lambda c: c[0] <= last, body, (jnp.zeros((), int), init))
    _, _, _, margin, limit_t, events, overflow, x_end, v_end, _ = out
    return PushOutcome(margin, limit_t, x_end, v_end), ExactStats(events, overflow)


def exact_setup(p, pattern_on, r: Array, final_rot: tuple[Array, Array], **search) -> tuple:
    """:func:`zmpjax.sim.push_test.pushed_runs` with :func:`rollout_exact`: the
    :class:`~zmpjax.sim.push_test.PushSetup` and :class:`ExactStats` (same runs: +, −
    impulse at every slot, one unpushed). Arguments as ``pushed_runs``'s
    (:func:`zmpjax.sim.planes.sagittal_plane` gives them); ``p.push.sim_substeps`` only
    sets the grid of the reference's construction (1: none)."""
    plan = push_plan(p, pattern_on, r)
    ref = exact_reference(plan, p.push.sim_substeps)
    n_imp = p.n_impulses
    dv = plan.impulse / p.model.mass
    kick = jnp.concatenate([jnp.full(n_imp, dv), jnp.full(n_imp, -dv), jnp.zeros(1)])
    at = jnp.round(plan.t_kick / ref.T).astype(jnp.int32)
    at = jnp.concatenate([at, at, jnp.full(1, -1, jnp.int32)])
    end = jnp.round(plan.pattern.end / ref.T).astype(jnp.int32)
    out, stats = rollout_exact(
        plan.law, (ref.states[0, 0], ref.states[0, 1]), ref, Pushes(kick, at, end), **search
    )
    setup = setup_of(plan, out, r, final_rot, sim_pattern=plan.pattern, reference=ref.states)
    return setup, stats


def exact_metrics(p, plane=None, **search) -> tuple[dict, ExactStats]:
    """The binary push test's metrics (:func:`zmpjax.sim.push_test.push_metrics`) of one
    configuration with the event-exact rollout, and its :class:`ExactStats`; ``plane``:
    ``p`` -> (pattern_on, r, final RoT), default :func:`zmpjax.sim.planes.sagittal_plane`."""
    if plane is None:
        from zmpjax.sim.planes import sagittal_plane as plane
    setup, stats = exact_setup(p, *plane(p), **search)
    return push_metrics(setup, p.n_impulses, p.model), stats
