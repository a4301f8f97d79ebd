"""The walking push test of a given desired-ZMP pattern, for any plane (SPEC §2.4).

The steps of :mod:`zmpjax.scenarios.cart_walking` after its pattern, written
for a pattern given as input so that the frontal plane
(:mod:`zmpjax.scenarios.cart_frontal`) runs exactly the same test:

1. reference CoM by the pattern generator ``generator``
   (:func:`zmpjax.control.generators.generate_reference`: Kajita's preview
   control, thesis eq. 1.14–1.20, or the second paper's predictive
   generators) on the generator grid, the exact jerk-input trajectory
   between generator samples on the simulation grid;
2. for every impulse time t_i = i·impulse_every up to the end of the
   stopping step and both signs, one closed-loop run of the stabiliser
   ``controller`` (static; default :data:`STABILISER`, the combined LQR / ZMP-limit
   controller of thesis §2.2; any spec of :data:`zmpjax.control.registry.STABILISERS`,
   plug-ins included) with one impulse of
   impulse_scale × the worst admissible single-support impulse m √(g/z_c) r
   (eq. 2.25), plus one unpushed run;
3. a run fails if its ZMP leaves the current RoT (tolerance 1e-6 m) or its
   CoM does not end (after the settle phase) inside the final RoT; the
   configuration is stable iff no run fails.

``p`` is a :class:`PushTestParams` (groups model, lqr, gait, push, preview, gen,
stabiliser and the static sizes of :func:`push_static_sizes`); each plane adds its step
geometry. Written for one configuration.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.config import cart_defaults
from zmpjax.control.combined import LQRTuning
from zmpjax.control.generators import GeneratorTuning, generate_reference
from zmpjax.control.preview import PreviewTuning
from zmpjax.control.zmp_limit import capture_point, max_single_support_impulse
from zmpjax.gait import WalkingPattern
from zmpjax.gait.timing import GaitTiming
from zmpjax.models.cart_table import CartModel, cart_table_matrices
from zmpjax.params import category_names, group, param, static_field
from zmpjax.sim.cart import (
    DEFAULT_STABILISER,
    Pushes,
    PushOutcome,
    StabiliserChoice,
    controller_reference,
    rollout,
    stabiliser,
)
from zmpjax.sim.push_sizes import (  # noqa: F401  (part of this module's API)
    MIN_DS_SAMPLES,
    check_push,
    push_static_sizes,
)

ZMP_TOLERANCE = 1e-6  # m
STABILISER = DEFAULT_STABILISER  # the push test's default stabiliser (thesis §2.3.2)
# simulation steps per generator sample of the binary push test: 5 ms at preview_T 5 ms
# (the thesis tables). Measured against 0.25 ms (issue 27, benchmarks/RESULTS.md): the
# verdicts of the quick Table 2.2 grid agree on 419/420 gaits (standard tuning) and
# 411/420 (thesis-matching; 418/420 at 1 ms), not yet the 99.9 % the issue asks; the
# robustness scenarios run at 1 ms (cart_robustness.ROBUSTNESS_SUBSTEPS).
BINARY_SUBSTEPS = 1
_D = cart_defaults()


class FailureMode(IntEnum):
    """The ``failure_mode`` metric's codes (the first failing run's, else the unpushed
    run's)."""

    NONE = 0
    ZMP_EXIT = 1
    COM_NOT_RECOVERED = 2
    NON_FINITE = 3


FAILURE_MODES = category_names(FailureMode)

METRICS = {
    "stable": "bool",
    "n_impulses": "int",
    "n_failed": "int",
    "worst_zmp_margin": "float",
    "first_failure_time": "float",
    "first_failure_sign": "int",
    "failure_mode": "category",
    "zmp_limit_time": "float",
    "final_capture_point": "float",
    "nominal_stable": "bool",
    "planned_zmp_error": "float",
    "planned_zmp_margin": "float",
    "generator_failures": "int",
    "impulse": "float",
}


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PushTest:
    """Impulse settings and the simulation step of the push test (SPEC §2.4); sweep
    columns are the field names (``group(PushTest)``)."""

    impulse_scale: Array = param(
        _D["impulse_scale"], "", "x worst single-support impulse", low=0.0, high=5.0
    )
    impulse_every: Array = param(
        _D["impulse_every"], "s", "impulse time spacing", low=0.0, low_open=True
    )
    sim_substeps: int = param(
        BINARY_SUBSTEPS,
        "",
        "simulation steps per generator sample",
        low=1,
        high=64,
        static=True,
    )


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PushTestParams:
    """The groups every plane's push test reads (module docstring), shared whole by
    ``cart_walking``, ``cart_frontal`` and ``cart_walking_3d`` (which subclass it with
    their step geometry), plus the static sizes of :func:`push_static_sizes`."""

    model: CartModel = group(CartModel)
    lqr: LQRTuning = group(LQRTuning, prefix="lqr_")
    gait: GaitTiming = group(GaitTiming)
    push: PushTest = group(PushTest)
    preview: PreviewTuning = group(PreviewTuning, prefix="preview_")
    gen: GeneratorTuning = group(GeneratorTuning)
    stabiliser: StabiliserChoice = group(StabiliserChoice)  # column ``controller``
    n_samples: int = static_field()  # generator samples
    n_preview: int = static_field()  # preview gain slots (≥ horizon / T)
    n_impulses: int = static_field()  # impulse time slots
    step_slots: int = static_field()  # regular-step slots


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PushSetup:
    """One configuration's push test before the runs are judged."""

    pattern: WalkingPattern  # on the generator grid
    sim_pattern: WalkingPattern  # on the simulation grid
    reference: Array  # (n_sim, 3) reference CoM [y, ẏ, ÿ]
    planned_zmp: Array  # (n_gen,) the reference's own ZMP C x
    planned_error: Array  # () max |planned − desired ZMP| / r
    planned_margin: Array  # () least distance [m] of the planned ZMP inside the RoT
    generator_failures: Array  # () non-converged generator QPs up to the pattern's end
    t_kick: Array  # (n_impulses,) impulse times [s]
    kick_valid: Array  # (n_impulses,) inside the walking part
    impulse: Array  # () magnitude [kg m/s]
    rot_half_width: Array
    final_lower: Array  # () final RoT [m]: the CoM must end inside it
    final_upper: Array
    outcome: PushOutcome


class PushPlan(NamedTuple):
    """One configuration's push test before any run (:func:`push_plan`)."""

    pattern: WalkingPattern  # on the generator grid
    sim_pattern: WalkingPattern  # on the simulation grid
    ref: Array  # (n_sim, 3) reference CoM [y, ẏ, ÿ]
    planned: Array  # (n_gen,) the reference's own ZMP
    planned_error: Array
    planned_margin: Array
    generator_failures: Array
    law: object  # the stabiliser's parameters (combined: zmpjax.control.combined.CombinedLaw)
    reference: object  # zmpjax.sim.cart.CartReference on the simulation grid
    h: Array  # simulation step [s]
    impulse: Array  # () the binary test's impulse [kg m/s]
    ss_impulse: Array  # () the worst single-support impulse m ω r [kg m/s] (eq. 2.25)
    t_kick: Array  # (n_impulses,) [s]
    kick_valid: Array  # (n_impulses,) bool
    kick_index: Array  # (n_impulses,) simulation samples
    end_index: Array  # () the last sample checked
    controller: object = None  # the stabiliser's init/step (zmpjax.sim.protocol.Controller)

    def run(self, model, pushes: Pushes, x0=None, reference=None, record=False, settled=None):
        """The stabiliser's closed loop (:func:`zmpjax.sim.cart.rollout`) from ``x0``
        (default: the reference's first state) over ``reference`` (default: all of it)."""
        x0 = (self.ref[0, 0], self.ref[0, 1]) if x0 is None else x0
        reference = self.reference if reference is None else reference
        return rollout(
            self.controller, self.law, model, self.h, x0, reference, pushes, record, settled
        )


def push_plan(p, pattern_on: Callable[[Array, int], WalkingPattern], r: Array) -> PushPlan:
    """Steps 1 and the set-up of step 2 of the module docstring (no run yet); arguments
    as :func:`pushed_runs`. Shared by the binary test and :mod:`zmpjax.sim.robustness`."""
    model = p.model
    T = p.preview.T
    sub = p.push.sim_substeps
    h = T / sub
    pattern = pattern_on(T, p.n_samples)
    generated = generate_reference(
        model, p.preview, p.gen, p.n_preview, pattern.zmp, pattern.lower, pattern.upper
    )
    states, jerk, planned = generated.states, generated.jerk, generated.planned_zmp
    valid_gen = jnp.arange(p.n_samples) <= jnp.round(pattern.end / T).astype(jnp.int32)
    planned_error = jnp.max(jnp.where(valid_gen, jnp.abs(planned - pattern.zmp), 0.0)) / r
    inside = jnp.minimum(planned - pattern.lower, pattern.upper - planned)
    planned_margin = jnp.min(jnp.where(valid_gen, inside, jnp.inf))
    generator_failures = jnp.sum(valid_gen & generated.qp_failed).astype(jnp.int32)

    if sub == 1:
        ref, sim_pattern = states, pattern
    else:  # exact jerk-input reference between generator samples
        s = jnp.arange(sub) * h
        A_s, B_s, _ = jax.vmap(
            lambda tau: cart_table_matrices(model.com_height, tau, model.gravity)
        )(s)
        ref = (jnp.einsum("sij,kj->ksi", A_s, states) + jnp.einsum("si,k->ksi", B_s, jerk)).reshape(
            -1, 3
        )
        sim_pattern = pattern_on(h, p.n_samples * sub)

    controller, law = stabiliser(p.stabiliser, model, p.lqr, r)
    kind = p.stabiliser.controller
    ss_impulse = max_single_support_impulse(model.com_height, -r, r, model.mass, model.gravity)
    t_kick = jnp.arange(p.n_impulses) * p.push.impulse_every
    return PushPlan(
        pattern=pattern,
        sim_pattern=sim_pattern,
        ref=ref,
        planned=planned,
        planned_error=planned_error,
        planned_margin=planned_margin,
        generator_failures=generator_failures,
        law=law,
        reference=controller_reference(kind, law, ref, sim_pattern.lower, sim_pattern.upper),
        h=h,
        impulse=p.push.impulse_scale * ss_impulse,
        ss_impulse=ss_impulse,
        t_kick=t_kick,
        kick_valid=t_kick <= pattern.walk_end + 1e-9,
        kick_index=jnp.round(t_kick / h).astype(jnp.int32),
        end_index=jnp.round(pattern.end / h).astype(jnp.int32),
        controller=controller,
    )


def pushed_runs(
    p,
    pattern_on: Callable[[Array, int], WalkingPattern],
    rot_half_width: Array,
    final_rot: tuple[Array, Array],
    record: bool = False,
) -> PushSetup:
    """Preview reference of a pattern and its pushed closed-loop runs.

    Args:
      p: cart-scenario parameters (module docstring).
      pattern_on: ``pattern_on(dt, n_samples)`` -> the desired ZMP and RoT on
        that grid (called for the generator grid and, with substeps, the
        simulation grid).
      rot_half_width: r [m] of one foot, which sizes the impulse (eq. 2.25).
      final_rot: (lower, upper) [m] the CoM must end inside.
      record: static; keep the (n, n_runs) trajectories.
    Runs: +impulse at every time, −impulse at every time, one unpushed run.
    """
    plan = push_plan(p, pattern_on, rot_half_width)
    n_imp = p.n_impulses
    dv = plan.impulse / p.model.mass
    kick = jnp.concatenate([jnp.full(n_imp, dv), jnp.full(n_imp, -dv), jnp.zeros(1)])
    kick_at = jnp.concatenate([plan.kick_index, plan.kick_index, jnp.full(1, -1, jnp.int32)])
    out = plan.run(p.model, Pushes(kick, kick_at, plan.end_index), record=record)
    return setup_of(plan, out, rot_half_width, final_rot)


def setup_of(
    plan: PushPlan,
    outcome: PushOutcome,
    rot_half_width,
    final_rot,
    sim_pattern=None,
    reference=None,
) -> PushSetup:
    """The :class:`PushSetup` of a plan's runs ``outcome``: the plan's simulation grid and
    reference unless given (``sim_pattern``, ``reference`` (n, 3): another rollout's grid,
    :mod:`zmpjax.sim.cart_exact`'s generator grid)."""
    return PushSetup(
        pattern=plan.pattern,
        sim_pattern=plan.sim_pattern if sim_pattern is None else sim_pattern,
        reference=plan.ref if reference is None else reference,
        planned_zmp=plan.planned,
        planned_error=plan.planned_error,
        planned_margin=plan.planned_margin,
        generator_failures=plan.generator_failures,
        t_kick=plan.t_kick,
        kick_valid=plan.kick_valid,
        impulse=plan.impulse,
        rot_half_width=rot_half_width,
        final_lower=final_rot[0],
        final_upper=final_rot[1],
        outcome=outcome,
    )


def run_failures(setup: PushSetup) -> tuple[Array, Array]:
    """Per-run (zmp_exit, not_recovered), each (n_runs,) bool (rule 3 of the module docstring)."""
    out = setup.outcome
    zmp_exit = out.min_margin < -ZMP_TOLERANCE
    not_recovered = (out.x_end < setup.final_lower) | (out.x_end > setup.final_upper)
    return zmp_exit, not_recovered


def non_finite_runs(setup: PushSetup) -> Array:
    """(n_runs,) bool: the run's state became NaN or infinite (e.g. a near-zero mass or
    gravity inside the allowed ranges); a failure of its own, never stable."""
    out = setup.outcome
    return jnp.isnan(out.min_margin) | ~jnp.isfinite(out.x_end) | ~jnp.isfinite(out.x_dot_end)


def push_metrics(setup: PushSetup, n_impulses: int, model) -> dict:
    """The verdict and summary metrics (:data:`METRICS`) of one configuration's runs.

    stable, n_impulses, n_failed, worst_zmp_margin [m]: the least distance of the
    ZMP inside the RoT in the *unpushed* walk (its closed-loop clearance, which the
    gait and preview tuning set; 0 where even the unpushed walk needs the
    ZMP-limit force, negative where it leaves the RoT; pushed runs are left out,
    their ZMP sits on the bound by construction whenever that force acts, issue
    13), first_failure_time [s] (NaN if none), first_failure_sign (±1, 0 if none),
    failure_mode (code into FAILURE_MODES; a non-finite state is ``non_finite``),
    zmp_limit_time [s] (longest in one run), final_capture_point [m] (largest
    deviation from the final foothold at the end, signed), nominal_stable,
    planned_zmp_error (max |planned − desired ZMP| / r), planned_zmp_margin [m]
    (negative: the plan leaves the RoT), generator_failures (non-converged
    generator QPs), impulse [kg m/s].
    model: the :class:`~zmpjax.models.cart_table.CartModel` (for the capture point).
    """
    out, pattern = setup.outcome, setup.pattern
    zmp_exit, not_recovered = run_failures(setup)
    bad = non_finite_runs(setup)
    failed = zmp_exit | not_recovered | bad
    pushed_valid = jnp.concatenate([setup.kick_valid, setup.kick_valid])
    pushed_failed = failed[:-1] & pushed_valid
    nominal_failed = failed[-1]
    valid = jnp.concatenate([pushed_valid, jnp.ones(1, bool)])
    sign = jnp.concatenate([jnp.ones(n_impulses), -jnp.ones(n_impulses)])
    t_runs = jnp.concatenate([setup.t_kick, setup.t_kick])
    # earliest failing impulse (by impulse slot), the positive push first at equal times
    slot = jnp.concatenate([jnp.arange(n_impulses), jnp.arange(n_impulses)])
    order_key = jnp.where(pushed_failed, 2 * slot + (sign < 0), 2 * n_impulses)
    first = jnp.argmin(order_key)
    any_pushed_failure = jnp.any(pushed_failed)
    F = FailureMode

    def mode_of(bad_run, zmp_exit_run):
        return jnp.where(
            bad_run, F.NON_FINITE, jnp.where(zmp_exit_run, F.ZMP_EXIT, F.COM_NOT_RECOVERED)
        )

    mode = mode_of(bad[:-1][first], zmp_exit[:-1][first])
    cp = (
        capture_point(out.x_end, out.x_dot_end, model.com_height, model.gravity)
        - pattern.final_foothold
    )
    cp_worst = cp[jnp.argmax(jnp.where(valid, jnp.abs(cp), -1.0))]
    return dict(
        stable=~(any_pushed_failure | nominal_failed),
        n_impulses=jnp.sum(pushed_valid).astype(jnp.int32),
        n_failed=jnp.sum(pushed_failed).astype(jnp.int32),
        worst_zmp_margin=out.min_margin[-1],  # the unpushed run's
        first_failure_time=jnp.where(any_pushed_failure, t_runs[first], jnp.nan),
        first_failure_sign=jnp.where(any_pushed_failure, sign[first], 0.0).astype(jnp.int32),
        failure_mode=jnp.where(
            any_pushed_failure,
            mode,
            jnp.where(nominal_failed, mode_of(bad[-1], zmp_exit[-1]), F.NONE),
        ).astype(jnp.int32),
        zmp_limit_time=jnp.max(jnp.where(valid, out.limit_time, 0.0)),
        final_capture_point=cp_worst,
        nominal_stable=~nominal_failed,
        planned_zmp_error=setup.planned_error,
        planned_zmp_margin=setup.planned_margin,
        generator_failures=setup.generator_failures,
        impulse=setup.impulse,
    )


def push_record(setup: PushSetup, p) -> dict:
    """The record of one configuration's push test (a scenario's ``record``):
    ``setup`` (with the trajectories, ``pushed_runs(..., record=True)``), ``metrics``
    (:func:`push_metrics`) and ``failed`` (n_runs,) bool, each run's verdict."""
    zmp_exit, not_recovered = run_failures(setup)
    return dict(
        setup=setup,
        metrics=push_metrics(setup, p.n_impulses, p.model),
        failed=zmp_exit | not_recovered | non_finite_runs(setup),
    )
