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
   stopping step and both signs, one closed-loop run of the combined
   LQR / ZMP-limit controller (thesis §2.2) with one impulse of
   impulse_scale × the worst admissible single-support impulse m √(g/z_c) r
   (eq. 2.25), plus one unpushed run;
3. a run fails if its ZMP leaves the current RoT (tolerance 1e-6 m) or its
   CoM does not end (after the settle phase) inside the final RoT; the
   configuration is stable iff no run fails.

``params`` is any pytree with the fields of the cart scenarios
(:func:`zmpjax.sim.cart.cart_model_params`, the generator
choice and tuning, the impulse settings and the static sizes ``n_samples``,
``n_preview``, ``n_impulses``, ``sim_substeps``). Written for one
configuration; ``cart_walking.walking_setup`` is this with the sagittal
pattern (tests/test_cart_frontal.py checks that they agree).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.generators import generate_reference
from zmpjax.control.zmp_limit import capture_point, max_single_support_impulse
from zmpjax.gait import WalkingPattern
from zmpjax.models.cart_table import cart_table_matrices
from zmpjax.sim.cart import PushOutcome, cart_controller, simulate_pushes

ZMP_TOLERANCE = 1e-6  # m
FAILURE_MODES = ("none", "zmp_exit", "com_not_recovered")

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
    T = p.preview_T
    sub = p.sim_substeps
    h = T / sub
    r = rot_half_width
    pattern = pattern_on(T, p.n_samples)
    generated = generate_reference(p, pattern.zmp, pattern.lower, pattern.upper)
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
        A_s, B_s, _ = jax.vmap(lambda tau: cart_table_matrices(p.com_height, tau, p.gravity))(s)
        ref = (jnp.einsum("sij,kj->ksi", A_s, states) + jnp.einsum("si,k->ksi", B_s, jerk)).reshape(
            -1, 3
        )
        sim_pattern = pattern_on(h, p.n_samples * sub)

    ctrl = cart_controller(p, r)
    impulse = p.impulse_scale * max_single_support_impulse(p.com_height, -r, r, p.mass)
    t_kick = jnp.arange(p.n_impulses) * p.impulse_every
    kick_valid = t_kick <= pattern.walk_end + 1e-9
    kick_index = jnp.round(t_kick / h).astype(jnp.int32)
    end_index = jnp.round(pattern.end / h).astype(jnp.int32)
    dv = impulse / p.mass
    kick = jnp.concatenate([jnp.full(p.n_impulses, dv), jnp.full(p.n_impulses, -dv), jnp.zeros(1)])
    kick_at = jnp.concatenate([kick_index, kick_index, jnp.full(1, -1, jnp.int32)])
    out = simulate_pushes(
        ctrl, h, ref, sim_pattern.lower, sim_pattern.upper, kick, kick_at, end_index, record
    )
    return PushSetup(
        pattern=pattern,
        sim_pattern=sim_pattern,
        reference=ref,
        planned_zmp=planned,
        planned_error=planned_error,
        planned_margin=planned_margin,
        generator_failures=generator_failures,
        t_kick=t_kick,
        kick_valid=kick_valid,
        impulse=impulse,
        rot_half_width=r,
        final_lower=final_rot[0],
        final_upper=final_rot[1],
        outcome=out,
    )


def run_failures(setup: PushSetup) -> tuple[Array, Array]:
    """Per-run (zmp_exit, not_recovered), each (n_runs,) bool (rule 3 of the module docstring)."""
    out = setup.outcome
    zmp_exit = out.min_margin < -ZMP_TOLERANCE
    not_recovered = (out.x_end < setup.final_lower) | (out.x_end > setup.final_upper)
    return zmp_exit, not_recovered


def push_metrics(setup: PushSetup, n_impulses: int, com_height: Array, gravity: Array) -> dict:
    """The verdict and summary metrics (:data:`METRICS`) of one configuration's runs.

    stable, n_impulses, n_failed, worst_zmp_margin [m], first_failure_time
    [s] (NaN if none), first_failure_sign (±1, 0 if none), failure_mode
    (code into FAILURE_MODES), zmp_limit_time [s] (longest in one run),
    final_capture_point [m] (largest deviation from the final foothold at the
    end, signed), nominal_stable, planned_zmp_error (max |planned − desired
    ZMP| / r), planned_zmp_margin [m] (negative: the plan leaves the RoT),
    generator_failures (non-converged generator QPs), impulse [kg m/s].
    """
    out, pattern = setup.outcome, setup.pattern
    zmp_exit, not_recovered = run_failures(setup)
    failed = zmp_exit | not_recovered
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
    mode = jnp.where(zmp_exit[:-1][first], 1, 2)
    cp = capture_point(out.x_end, out.x_dot_end, com_height, gravity) - pattern.final_foothold
    cp_worst = cp[jnp.argmax(jnp.where(valid, jnp.abs(cp), -1.0))]
    return dict(
        stable=~(any_pushed_failure | nominal_failed),
        n_impulses=jnp.sum(pushed_valid).astype(jnp.int32),
        n_failed=jnp.sum(pushed_failed).astype(jnp.int32),
        worst_zmp_margin=jnp.min(jnp.where(valid, out.min_margin, jnp.inf)),
        first_failure_time=jnp.where(any_pushed_failure, t_runs[first], jnp.nan),
        first_failure_sign=jnp.where(any_pushed_failure, sign[first], 0.0).astype(jnp.int32),
        failure_mode=jnp.where(
            any_pushed_failure, mode, jnp.where(nominal_failed, jnp.where(zmp_exit[-1], 1, 2), 0)
        ).astype(jnp.int32),
        zmp_limit_time=jnp.max(jnp.where(valid, out.limit_time, 0.0)),
        final_capture_point=cp_worst,
        nominal_stable=~nominal_failed,
        planned_zmp_error=setup.planned_error,
        planned_zmp_margin=setup.planned_margin,
        generator_failures=setup.generator_failures,
        impulse=setup.impulse,
    )
