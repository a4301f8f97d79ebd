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
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.config import cart_defaults
from zmpjax.control.combined import LQRTuning
from zmpjax.control.generators import GeneratorTuning, generate_reference
from zmpjax.control.preview import PreviewTuning
from zmpjax.control.zmp_limit import max_single_support_impulse
from zmpjax.gait import WalkingPattern
from zmpjax.gait.timing import GaitTiming
from zmpjax.models.cart_table import CartModel, cart_table_matrices
from zmpjax.params import group, param, static_field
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
from zmpjax.sim.push_verdict import (  # noqa: F401  (part of this module's API)
    FAILURE_MODES,
    METRICS,
    ZMP_TOLERANCE,
    FailureMode,
    PushSetup,
    non_finite_runs,
    push_metrics,
    push_record,
    run_failures,
)

STABILISER = DEFAULT_STABILISER  # the push test's default stabiliser (thesis §2.3.2)
# simulation steps per generator sample of the binary push test: 5 ms at preview_T 5 ms
# (the thesis tables). Measured against 0.25 ms (issue 27, benchmarks/RESULTS.md): the
# verdicts of the quick Table 2.2 grid agree on 419/420 gaits (standard tuning) and
# 411/420 (thesis-matching; 418/420 at 1 ms), not yet the 99.9 % the issue asks; the
# robustness scenarios run at 1 ms (cart_robustness.ROBUSTNESS_SUBSTEPS).
BINARY_SUBSTEPS = 1
_D = cart_defaults()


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
