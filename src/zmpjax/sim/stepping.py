"""The pushed cart-table walker with step adjustment (issue 32).

The rollout of :func:`zmpjax.sim.cart.rollout` with the step law of
:mod:`zmpjax.control.stepping` in the loop: at every sample, before the
combined LQR / ZMP-limit controller acts, each run's capture point
ξ = x + ẋ/ω decides whether the planned walk is given up and where and when
the next foot lands; a run that captures tracks rest on its current foothold
(its own reference and RoT), the others the shared planned reference. The ZMP
margin is measured against each run's own support, and a run survives iff its
ZMP stays inside that support (1e-6 m), its state stays finite, its steps keep
their limits, and it ends inside its final support's RoT — for a run that
stepped or gave up the walk, with its capture point there too (at rest, able
to stand).

:func:`step_timeline` derives the planned support timeline the law reads from
a pattern and the fixed-foothold capture interval. Written for one
configuration; runs vectorised as in :mod:`zmpjax.sim.cart`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.batching import batch_max
from zmpjax.control import combined
from zmpjax.control.capturability import capture_distance
from zmpjax.control.stepping import Stepping, StepSample, StepState, init_state, update
from zmpjax.control.stepping import within_limits as steps_within_limits
from zmpjax.control.zmp_limit import omega
from zmpjax.gait import WalkingPattern
from zmpjax.models import cart_table
from zmpjax.sim.cart import CartReference, Pushes, until_decided
from zmpjax.sim.recovery import EPS

ZMP_TOLERANCE = 1e-6  # m, the push test's


def capture_interval(lower: Array, upper: Array, decay: Array) -> tuple[Array, Array]:
    """(ξ_min, ξ_max) (n,) [m]: ω ∫_t^∞ e^{−ω(s−t)} L(s) ds and the same of U, the RoT
    bounds held over each sample of the grid (``decay`` = e^{−ω h}), the last held
    beyond the end (the capture-point bound of :mod:`zmpjax.sim.robustness`)."""

    def back(carry, bounds):
        u, lo = bounds
        nxt = (decay * carry[0] + (1 - decay) * u, decay * carry[1] + (1 - decay) * lo)
        return nxt, nxt

    _, (xi_max, xi_min) = jax.lax.scan(back, (upper[-1], lower[-1]), (upper, lower), reverse=True)
    return xi_min, xi_max


def step_timeline(pattern: WalkingPattern, decay: Array) -> StepSample:
    """The planned support timeline of a pattern on its grid ((n,) fields of
    :class:`~zmpjax.control.stepping.StepSample`): single support where no transfer
    is under way; lift: the start of the current single support; touchdown: the start
    of the next transfer (inf: none)."""
    t = pattern.t
    single = ~pattern.double_support
    prev = jnp.concatenate([jnp.zeros(1, bool), single[:-1]])
    nxt_ds = jnp.concatenate([~single[1:], jnp.zeros(1, bool)])
    lift = jax.lax.cummax(jnp.where(single & ~prev, t, -jnp.inf))
    # the first sample of the next transfer after k (inf: none)
    td_at = jnp.where(single & nxt_ds, jnp.concatenate([t[1:], t[-1:]]), jnp.inf)
    touchdown = jax.lax.cummin(td_at, reverse=True)
    xi_min, xi_max = capture_interval(pattern.lower, pattern.upper, decay)
    return StepSample(
        t=t,
        xi_min=xi_min,
        xi_max=xi_max,
        single=single,
        centre=0.5 * (pattern.lower + pattern.upper),
        edge=0.5 * (pattern.upper - pattern.lower),
        lift=lift,
        touchdown=touchdown,
    )


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class SteppingOutcome:
    """Per-run summary (all (n_runs,)): min_margin [m] of the ZMP inside the run's own
    support, limit_time [s], x_end / x_dot_end at the end sample, steps: the
    :class:`~zmpjax.control.stepping.StepState` at the end sample (foot, edge: the
    final support; taken; capturing), trajectory with record=True: (n, n_runs) "x",
    "x_dot", "zmp", "limit", "foot", "edge", "capturing", "landed"."""

    min_margin: Array
    limit_time: Array
    x_end: Array
    x_dot_end: Array
    steps: StepState
    trajectory: dict | None = None
    recovered: Array | None = None  # with ``settled``: proven to survive (its end not run)
    lost: Array | None = None  # with ``settled``: proven to fail (:func:`lost`)


def discrete_capture_gain(omega_: Array, h: Array) -> Array:
    """γ [s] of the sampled cart's divergent component ζ = x + γ ẋ (the left unstable
    eigenvector of its step under a ZMP p held over h: ẍ = ω²(x − p_k) constant over
    the step, as :func:`zmpjax.models.cart_table.step` holds the force). With λ = 1 + μ,
    μ = ω²h²/4 + √(ω⁴h⁴/16 + ω²h²), one step maps ζ − p_k to λ (ζ − p_k); γ = h/μ
    < 1/ω (μ > ωh), tending to 1/ω (the capture point) as h → 0."""
    wh = omega_ * h
    mu = 0.25 * wh * wh + jnp.sqrt(wh**4 / 16 + wh * wh)
    return h / mu


def lost(st: StepState, steps: Stepping, zeta: Array) -> Array:
    """(n_runs,) bool: runs proven to fail. A run that has taken its last capture step
    stands on a support [F − r_F, F + r_F] it cannot leave; its ζ (:func:
    `discrete_capture_gain`) evolves by ζ' − b = λ (ζ − b) − μ (p − b) for either bound
    b, so with ζ beyond a bound by more than the ZMP tolerance, every sampled ZMP
    within the tolerance of the support (else the run fails on its margin) drives ζ
    further out, and at the end either x or the capture point ξ = x + ẋ/ω (≥ ζ for
    ẋ > 0, as γ < 1/ω) lies beyond that bound: the survival rule's end check fails."""
    out = jnp.maximum(zeta - (st.foot + st.edge), (st.foot - st.edge) - zeta)
    return st.capturing & (st.taken >= steps.max_steps) & (out > ZMP_TOLERANCE + EPS)


def stepping_rollout(
    law: combined.CombinedLaw,
    steps: Stepping,
    model: cart_table.CartModel,
    dt: Array,
    x0: tuple[Array, Array],
    reference: CartReference,
    timeline: StepSample,
    foot_edge: Array,
    pushes: Pushes,
    record: bool = False,
    settled=None,
) -> SteppingOutcome:
    """Simulate n_runs pushed runs of the combined controller with step adjustment.

    Args as :func:`zmpjax.sim.cart.rollout` (the combined law ``law`` and its
    reference with its band), plus ``steps`` (:class:`Stepping`), the planned
    ``timeline`` on the same n samples (:func:`step_timeline`) and ``foot_edge``
    the RoT half-width [m] of a foot placed by a step. ``settled``: as in
    :func:`~zmpjax.sim.cart.rollout` (:func:`zmpjax.sim.recovery.settled`), a run
    proven while it walks the planned walk (its ``free``) or stands at rest on its
    foothold (its ``standing``); a run proven to fail (:func:`lost`) is decided too.
    ``recovered`` and ``lost`` come back; the end state of a run decided early is not
    set.
    """
    n_runs = pushes.kick.shape[0]
    x0 = (jnp.full(n_runs, x0[0]), jnp.full(n_runs, x0[1]))
    end_index = pushes.end_index
    zeros = jnp.zeros(n_runs)

    def step(carry, inputs):
        x, v, st, margin, limit_steps, x_end, v_end = carry
        k, ref, packed = inputs
        s = StepSample(*(packed[i] for i in range(8)))
        s = s._replace(single=s.single > 0.5)
        v = v + jnp.where(pushes.index == k, pushes.kick, 0.0)
        valid = k <= end_index  # past it the step state is held: the end state is the final one
        st, landed = update(steps, st, x + v * law.inv_omega, s, foot_edge, valid)
        cap = st.capturing
        lo = jnp.where(cap, st.foot - st.edge, ref.lower)
        hi = jnp.where(cap, st.foot + st.edge, ref.upper)
        band_cap = combined.allowed_band(law, st.foot, zeros, lo, hi)
        band = (jnp.where(cap, band_cap[0], ref.band[0]), jnp.where(cap, band_cap[1], ref.band[1]))
        states = (
            jnp.where(cap, st.foot, ref.states[0]),
            jnp.where(cap, 0.0, ref.states[1]),
            jnp.where(cap, 0.0, ref.states[2]),
        )
        force, _, info = combined.step(law, (), (x, v), CartReference(states, lo, hi, band))
        zmp, mode = info["zmp"], info["limit"]
        margin = jnp.where(valid, jnp.minimum(margin, jnp.minimum(zmp - lo, hi - zmp)), margin)
        limit_steps = limit_steps + (valid & mode)
        at_end = k == end_index
        x_end = jnp.where(at_end, x, x_end)
        v_end = jnp.where(at_end, v, v_end)
        trace = (
            dict(
                x=x,
                x_dot=v,
                zmp=zmp,
                limit=mode,
                foot=jnp.where(cap, st.foot, jnp.nan),
                edge=jnp.where(cap, st.edge, jnp.nan),
                capturing=cap,
                landed=landed,
            )
            if record
            else None
        )
        x, v = cart_table.step(model, (x, v), force, dt)
        return (x, v, st, margin, limit_steps, x_end, v_end), trace

    n = reference.states.shape[0]
    # one (n, 8) array: one gather per sample for the whole timeline, not one per field
    dtype = jnp.result_type(timeline.t)
    packed = jnp.stack([jnp.asarray(f).astype(dtype) for f in timeline], axis=1)
    st0 = init_state(n_runs)
    init = (*x0, st0, jnp.full(n_runs, jnp.inf), jnp.zeros(n_runs, jnp.int32), *x0)
    if record:
        carry, trace = jax.lax.scan(step, init, (jnp.arange(n), reference, packed))
    else:
        trace, judge = None, None
        if settled is not None:
            gamma = discrete_capture_gain(1.0 / law.inv_omega, dt)

            def judge(k, c):
                x, st = c[0], c[2]
                v = c[1] + jnp.where(pushes.index == k, pushes.kick, 0.0)
                kicked = pushes.index <= k
                lo, hi = st.foot - st.edge, st.foot + st.edge
                band = combined.allowed_band(law, st.foot, zeros, lo, hi)
                standing = (st.foot, st.edge, band, st.capturing & st.within)
                ok, decided = settled(k, x, v, c[3], kicked, ~st.capturing, standing)
                gone = lost(st, steps, x + gamma * v) & kicked & (k <= end_index)
                return ok, decided | gone, gone

        carry, flags = until_decided(
            step,
            init,
            lambda k: (k, *jax.tree_util.tree_map(lambda a: a[k], (reference, packed))),
            batch_max(jnp.minimum(end_index, n - 1)),
            n_runs,
            judge,
        )
    _, _, st_end, margin, limit_steps, x_end, v_end = carry
    out = SteppingOutcome(margin, limit_steps * dt, x_end, v_end, st_end, trace)
    if not record and settled is not None:
        out = dataclasses.replace(out, recovered=flags[0], lost=flags[2])
    return out


def stepping_failed(
    out: SteppingOutcome, steps: Stepping, final_rot: tuple[Array, Array], inv_omega: Array
) -> Array:
    """(n_runs,) bool: the run fails (module docstring). final_rot: the planned final
    RoT, which a run that kept to the planned walk must end inside."""
    st = out.steps
    bad = jnp.isnan(out.min_margin) | ~jnp.isfinite(out.x_end) | ~jnp.isfinite(out.x_dot_end)
    lo = jnp.where(st.capturing, st.foot - st.edge, final_rot[0])
    hi = jnp.where(st.capturing, st.foot + st.edge, final_rot[1])
    xi = out.x_end + out.x_dot_end * inv_omega
    at_rest = ~st.capturing | ((xi >= lo) & (xi <= hi))
    return (
        (out.min_margin < -ZMP_TOLERANCE)
        | (out.x_end < lo)
        | (out.x_end > hi)
        | ~at_rest
        | ~steps_within_limits(steps, st)
        | bad
    )


def stepping_of(p) -> Stepping | None:
    """The configuration's :class:`~zmpjax.control.stepping.Stepping` where step
    adjustment is on (its static ``max_steps`` > 0), else None (fixed footholds)."""
    steps = getattr(p, "stepping", None)
    return steps if steps is not None and steps.max_steps > 0 else None


def step_reach(p, steps: Stepping, r: Array) -> Array:
    """The most ``steps`` can add to a slot's capture-point bound, in units of the
    single-support push m ω r: (d_N − r)/r with every step landing at once (Koolen's
    recursion, :func:`zmpjax.control.capturability.capture_distance` with t_first 0),
    an upper bound on what N steps buy from any state (the robustness search's bracket).
    p: params with ``model`` (com_height [m], gravity [m/s²]); r: the foot's RoT
    half-width [m]."""
    w = omega(p.model.com_height, p.model.gravity)
    d = capture_distance(
        steps.max_steps, r, steps.max_step_length, steps.min_step_time, w, t_first=0.0
    )
    return (d - r) / r
