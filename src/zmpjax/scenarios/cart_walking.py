"""Walking push test of the cart-on-table model (thesis §2.3.2, SPEC §2.4).

For one gait configuration:

1. desired ZMP and RoT timeline from :func:`zmpjax.gait.walking_pattern`
   (:func:`zmpjax.sim.planes.sagittal_setup`);
2. reference CoM by the pattern generator ``generator``
   (:mod:`zmpjax.control.generators`): Kajita's preview control
   (:mod:`zmpjax.control.preview`, the default) or the second paper's
   predictive generator, analytic (its eq. 10) or ZMP-limited (its eq. 12);
3. for every impulse time t_i = i·impulse_every from the start to the end of
   the stopping step and both signs, one closed-loop run of the stabiliser
   ``controller`` (default the combined LQR / ZMP-limit controller, thesis §2.2;
   ``lqr``, ``zmp_limit`` or a plug-in's, :data:`zmpjax.control.registry.STABILISERS`)
   with one impulse of magnitude
   impulse_scale × the worst admissible single-support impulse
   m √(g/z_c) r (r the RoT half-width), plus one unpushed run;
4. a run fails if its ZMP leaves the current RoT (tolerance 1e-6 m) or its
   CoM does not end (after the settle phase) within the final foothold's RoT;
   the configuration is stable iff no run fails.

The simulation step is preview_T / sim_substeps; between generator samples
the reference is the exact jerk-input trajectory. Written for one
configuration; the sweep engine vmaps it.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import numpy as np
from jax import Array

from zmpjax.control.generators import devices_for_generator
from zmpjax.gait.timing import SagittalGait
from zmpjax.models.cart_table import Foot
from zmpjax.params import columns_of, group, traced
from zmpjax.scenarios.base import Scenario, register
from zmpjax.sim.planes import check_sagittal, sagittal_metrics, sagittal_record, sagittal_setup
from zmpjax.sim.push_test import (
    FAILURE_MODES,
    METRICS,
    ZMP_TOLERANCE,  # noqa: F401  (part of this module's API)
    PushTestParams,
    push_static_sizes,
)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CartWalkingParams(PushTestParams):
    """One configuration of the walking push test: the groups both planes share
    (traced scalars, SI units), the sagittal step and foot, and the static sizes
    shared by every configuration of a batch (:func:`~zmpjax.sim.push_test.push_static_sizes`)."""

    foot: Foot = group(Foot)
    sagittal: SagittalGait = group(SagittalGait)


def cart_walking_params(**overrides) -> CartWalkingParams:
    """One validated configuration: Table 2.1 defaults with keyword overrides.

    Each override is one value (a number, or a name for a category parameter) in its
    declared range; a list, an array of several values or a traced value is a
    ValueError or TypeError naming the parameter (several configurations: a sweep, or
    ``SCENARIO.columns(..., n)`` and ``make_params``); an unknown name a KeyError."""
    for name, value in overrides.items():
        spec = SCENARIO.param(name)  # KeyError naming an unknown parameter
        if traced(value):
            raise TypeError(
                f"cart_walking_params: {name} must be a concrete value (it sets static "
                "sizes), not a traced one; build the params outside jit/vmap"
            )
        try:
            shape = np.shape(value)
        except ValueError:
            shape = None
        if shape != ():
            got = f"shape {shape}" if shape is not None else "a ragged sequence"
            if isinstance(value, list | tuple):
                got = f"a {type(value).__name__} of {len(value)}"
            raise ValueError(
                f"cart_walking_params: {name} must be one value ({spec.allowed()}), got "
                f"{got}; for several configurations use a sweep, or SCENARIO.columns(..., n) "
                "and make_params"
            )
    cols = SCENARIO.columns(overrides, n=1)
    return SCENARIO.make_params({k: v[0] for k, v in cols.items()}, push_static_sizes(cols))


# static sizes a configuration may exceed (a batch is sized by its largest member)
_AT_LEAST = ("n_samples", "n_preview", "n_impulses", "step_slots")


def check_params(params: CartWalkingParams, where: str = "cart_walking") -> None:
    """A concrete :class:`CartWalkingParams` as :func:`cart_walking_params` would accept it:
    every field in its declared range, the columns consistent, the static sizes covering
    the configuration (a field replaced after construction would otherwise be run with
    another pattern length, silently). Traced params (jit, vmap) are not checked."""
    if traced(params):  # inside jit/vmap: any params with its fields (the 3-D ones too)
        return
    if not isinstance(params, CartWalkingParams):
        raise TypeError(
            f"{where}: params must be a CartWalkingParams (zj.cart_walking_params(...)), "
            f"got {type(params).__name__}"
        )
    cols = {k: np.atleast_1d(v) for k, v in columns_of(params).items()}
    if any(v.size != 1 for v in cols.values()):
        big = next(k for k, v in cols.items() if v.size != 1)
        raise ValueError(
            f"{where}: {big} holds {cols[big].size} values; cart_walking runs one "
            "configuration (vmap it for a batch)"
        )
    for spec in SCENARIO.params:
        spec.check_values(cols[spec.name], f"{where}: params.{spec.name}")
    try:
        SCENARIO.check(cols)
    except ValueError as err:
        raise ValueError(f"{where}: params: {err}") from None
    for key, need in push_static_sizes(cols).items():
        have = getattr(params, key, need)
        short = have < need if key in _AT_LEAST else have != need
        if short:
            raise ValueError(
                f"{where}: params.{key} = {have!r} does not fit the configuration (needs "
                f"{'>= ' if key in _AT_LEAST else ''}{need!r}); rebuild the params with "
                "cart_walking_params(...) after changing a field"
            )


def cart_walking(params: CartWalkingParams) -> dict[str, Array]:
    """Walking push test of one configuration (SPEC §2.4); returns scalar metrics.

    Metrics (:func:`zmpjax.sim.push_test.push_metrics`): stable,
    n_impulses, n_failed, worst_zmp_margin [m], first_failure_time [s] (NaN if
    none; the earliest failing impulse, the positive push first at equal
    times), first_failure_sign (±1, 0 if none), failure_mode (code into
    FAILURE_MODES), zmp_limit_time [s] (longest in one run),
    final_capture_point [m] (largest deviation from the final foothold at the
    end, signed), nominal_stable, planned_zmp_error (max |planned − desired
    ZMP| / RoT half-width), planned_zmp_margin [m] (least distance of the
    planned ZMP inside the RoT at the generator samples up to the end,
    negative outside), generator_failures (non-converged QPs of
    ``predictive_constrained``; their samples fell back to the analytic
    input), impulse [kg m/s].

    Concrete params are checked first (:func:`check_params`): a TypeError for anything
    but a :class:`CartWalkingParams`, a ValueError naming the field out of range.
    """
    check_params(params)
    return sagittal_metrics(params)


def record(params: CartWalkingParams) -> dict:
    """Time series of one configuration for figures (:func:`zmpjax.sweep.engine.run_one`):
    ``setup`` (:class:`~zmpjax.sim.push_test.PushSetup` with the (n_sim, n_runs)
    trajectories "x", "x_dot", "zmp", "limit"), ``metrics`` (:func:`cart_walking`'s),
    ``failed`` (n_runs,) bool."""
    return sagittal_record(params)


SCENARIO = register(
    Scenario.from_params(
        CartWalkingParams,
        push_static_sizes,
        name="cart_walking",
        doc=__doc__.splitlines()[0],
        metrics=METRICS,
        run=cart_walking,
        record=record,
        check=check_sagittal,
        metric_choices={"failure_mode": FAILURE_MODES},
        tile=64,  # 64 configurations x 363 runs per core stay in cache (benchmarks/RESULTS.md)
        max_devices=devices_for_generator,
    )
)
PARAMS = SCENARIO.params
make_params = SCENARIO.make_params
static_sizes = push_static_sizes
walking_setup = sagittal_setup
check = check_sagittal
