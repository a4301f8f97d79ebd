"""The verdict of a push test's runs (rule 3 of :mod:`zmpjax.sim.push_test`): which runs
fail, how (:class:`FailureMode`), and a configuration's summary metrics (:data:`METRICS`)
from its runs' outcomes (:class:`PushSetup`). Written for one configuration."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.zmp_limit import capture_point
from zmpjax.gait import WalkingPattern
from zmpjax.params import category_names
from zmpjax.sim.cart import PushOutcome

ZMP_TOLERANCE = 1e-6  # m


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
