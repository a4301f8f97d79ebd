"""Walking push test of the cart-on-table model (thesis §2.3.2, SPEC §2.4).

For one gait configuration:

1. desired ZMP and RoT timeline from :func:`zmpjax.gait.walking_pattern`;
2. reference CoM by the pattern generator ``generator``
   (:mod:`zmpjax.control.generators`): Kajita's preview control
   (:mod:`zmpjax.control.preview`, the default) or the second paper's
   predictive generator, analytic (its eq. 10) or ZMP-limited (its eq. 12);
3. for every impulse time t_i = i·impulse_every from the start to the end of
   the stopping step and both signs, one closed-loop run of the combined
   LQR / ZMP-limit controller with one impulse of magnitude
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

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import jax
import numpy as np
from jax import Array

from zmpjax.config import cart_defaults
from zmpjax.control.generators import DEFAULTS as GENERATOR_DEFAULTS
from zmpjax.control.generators import (
    check_generator,
    devices_for_generator,
    generator_params,
    generator_static,
)
from zmpjax.gait import REGIONS, walking_pattern
from zmpjax.scenarios.base import Param, Scenario, register, traced_params
from zmpjax.sim.cart import cart_model_params
from zmpjax.sim.push_test import (  # noqa: F401  (ZMP_TOLERANCE: part of this module's API)
    FAILURE_MODES,
    METRICS,
    ZMP_TOLERANCE,
    PushSetup,
    push_metrics,
    pushed_runs,
)

MIN_DS_SAMPLES = 4  # double support must last at least this many generator samples


def _static(default=None):
    return field(default=default, metadata={"static": True})


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CartWalkingParams:
    """One configuration of the walking push test (traced scalars, SI units)
    plus the static sizes shared by every configuration of a batch."""

    com_height: Array
    step_size: Array
    step_time: Array
    double_support: Array
    n_steps: Array
    mass: Array
    gravity: Array
    support_polygon: Array
    safety_margin: Array
    lqr_margin: Array
    lqr_Q_pos: Array
    lqr_Q_vel: Array
    lqr_R: Array
    lqr_basin: Array  # code into combined.LQR_BASINS
    impulse_scale: Array
    impulse_every: Array
    accel_step_time: Array
    accel_double_support: Array
    stop_step_time: Array
    stop_double_support: Array
    settle_time: Array
    preview_T: Array
    preview_horizon: Array
    preview_Qe: Array
    preview_Qx: Array
    preview_R: Array
    zmp_limit_region: Array  # code into gait.REGIONS
    n_samples: int = _static()  # generator samples
    n_preview: int = _static()  # preview gain slots (≥ horizon / T)
    n_impulses: int = _static()  # impulse time slots
    max_steps: int = _static()  # regular-step slots
    sim_substeps: int = _static(1)
    generator: str = _static("preview")  # one of generators.GENERATORS
    n_horizon: int = _static(0)  # predictive horizon slots (≥ predictive_horizon / T)
    # the predictive generators' tuning (zmpjax.control.generators)
    predictive_horizon: Array = GENERATOR_DEFAULTS["predictive_horizon"]
    predictive_Q: Array = GENERATOR_DEFAULTS["predictive_Q"]
    predictive_R: Array = GENERATOR_DEFAULTS["predictive_R"]
    zmp_bound_margin: Array = GENERATOR_DEFAULTS["zmp_bound_margin"]


def _params() -> tuple[Param, ...]:
    d = cart_defaults()
    pos = dict(low=0.0, low_open=True)
    frac = dict(low=0.0, high=1.0, low_open=True, high_open=True)
    return (
        *cart_model_params(),
        Param(
            "step_size",
            "float",
            d["step_size"],
            "m",
            "step size d_S (negative: backwards)",
            low=-1.0,
            high=1.0,
        ),
        Param("step_time", "float", d["step_time"], "s", "step time T_S", low=0.1, high=10.0),
        Param(
            "double_support",
            "float",
            d["double_support"],
            "",
            "double-support fraction f_DS",
            **frac,
        ),
        Param("n_steps", "int", d["n_steps"], "", "regular steps", low=0, high=50),
        Param(
            "impulse_scale",
            "float",
            d["impulse_scale"],
            "",
            "x worst single-support impulse",
            low=0.0,
            high=5.0,
        ),
        Param("impulse_every", "float", d["impulse_every"], "s", "impulse time spacing", **pos),
        Param(
            "accel_step_time",
            "float",
            d["accel_step_time"],
            "s",
            "acceleration step (0: none)",
            low=0.0,
            high=20.0,
        ),
        Param("accel_double_support", "float", d["accel_double_support"], "", "its f_DS", **frac),
        Param(
            "stop_step_time",
            "float",
            d["stop_step_time"],
            "s",
            "stopping step (0: none)",
            low=0.0,
            high=20.0,
        ),
        Param("stop_double_support", "float", d["stop_double_support"], "", "its f_DS", **frac),
        Param("settle_time", "float", d["settle_time"], "s", "settle phase", low=0.0, high=30.0),
        Param(
            "preview_T",
            "float",
            d["preview_T"],
            "s",
            "generator sampling time T",
            low=0.0005,
            high=0.1,
        ),
        Param(
            "preview_horizon",
            "float",
            d["preview_horizon"],
            "s",
            "preview horizon",
            low=0.0,
            high=10.0,
            low_open=True,
        ),
        Param("preview_Qe", "float", d["preview_Qe"], "", "ZMP error weight", **pos),
        Param("preview_Qx", "float", d["preview_Qx"], "", "state increment weight", low=0.0),
        Param("preview_R", "float", d["preview_R"], "", "jerk increment weight", **pos),
        Param(
            "zmp_limit_region",
            "category",
            d["zmp_limit_region"],
            "",
            "RoT definition",
            choices=REGIONS,
        ),
        Param(
            "sim_substeps",
            "int",
            d["sim_substeps"],
            "",
            "simulation steps per generator sample",
            low=1,
            high=16,
            static=True,
        ),
        *generator_params(),
    )


PARAMS = _params()


def _durations(c: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    walk = c["accel_step_time"] + c["n_steps"] * c["step_time"] + c["stop_step_time"]
    return walk, walk + c["settle_time"]


def check(c: Mapping[str, np.ndarray]) -> None:
    """Physical consistency beyond per-parameter ranges (raises ValueError)."""
    T = np.asarray(c["preview_T"], float)
    rot = c["support_polygon"] / 2 - c["safety_margin"]
    if np.any(rot <= 0):
        raise ValueError(
            "safety_margin must be smaller than support_polygon/2 (the RoT would be empty)"
        )
    for time_key, frac_key in (
        ("step_time", "double_support"),
        ("accel_step_time", "accel_double_support"),
        ("stop_step_time", "stop_double_support"),
    ):
        ds = np.asarray(c[time_key]) * np.asarray(c[frac_key])
        used = np.asarray(c[time_key]) > 0
        short = used & (ds < MIN_DS_SAMPLES * T - 1e-12)
        if np.any(short):
            i = int(np.argmax(short))
            raise ValueError(
                f"{frac_key} x {time_key} = {ds[i]:g} s is too short: double support must last "
                f">= {MIN_DS_SAMPLES} samples of preview_T ({MIN_DS_SAMPLES * T[i]:g} s)"
            )
    check_generator(c, rot)
    h = T / np.asarray(c["sim_substeps"])
    ratio = np.asarray(c["impulse_every"]) / h
    if np.any(np.abs(ratio - np.round(ratio)) > 1e-6):
        raise ValueError(
            "impulse_every must be a multiple of the simulation step preview_T/sim_substeps"
        )


def static_sizes(c: Mapping[str, np.ndarray]) -> dict[str, int]:
    """Static sizes covering every configuration of the columns (one compile per sweep)."""
    walk, end = _durations(c)
    T = np.asarray(c["preview_T"], float)
    return dict(
        n_samples=math.ceil(np.max(end / T) - 1e-9) + 1,
        n_preview=int(np.max(np.round(np.asarray(c["preview_horizon"]) / T))),
        n_impulses=int(np.max(np.floor(walk / np.asarray(c["impulse_every"]) + 1e-9))) + 1,
        max_steps=max(int(np.max(c["n_steps"])), 1),
        sim_substeps=int(np.max(c["sim_substeps"])),
        **generator_static(c),
    )


def make_params(
    c: Mapping[str, np.ndarray], static: Mapping[str, int] | None = None
) -> CartWalkingParams:
    """Columns (scalars or (n,) arrays) -> CartWalkingParams (batched if arrays)."""
    c = {k: np.asarray(v) for k, v in c.items()}
    full = {p.name: np.asarray(c.get(p.name, p.default)) for p in PARAMS}
    return traced_params(CartWalkingParams, PARAMS, full, dict(static or static_sizes(full)))


def cart_walking_params(**overrides) -> CartWalkingParams:
    """One validated configuration: Table 2.1 defaults with keyword overrides."""
    cols = SCENARIO.columns(overrides, n=1)
    return make_params({k: v[0] for k, v in cols.items()}, static_sizes(cols))


def walking_setup(params: CartWalkingParams, record: bool = False) -> PushSetup:
    """Pattern, reference and the pushed closed-loop runs of one configuration.

    The sagittal pattern of :func:`zmpjax.gait.walking_pattern` through the
    push test of :mod:`zmpjax.sim.push_test` (which the frontal plane
    shares). Runs: +impulse at every impulse time, −impulse at every impulse
    time, then one unpushed run (n_runs = 2 n_impulses + 1).
    """
    p = params
    r = p.support_polygon / 2 - p.safety_margin
    gait = dict(
        step_size=p.step_size,
        step_time=p.step_time,
        double_support=p.double_support,
        n_steps=p.n_steps,
        max_steps=p.max_steps,
        accel_step_time=p.accel_step_time,
        accel_double_support=p.accel_double_support,
        stop_step_time=p.stop_step_time,
        stop_double_support=p.stop_double_support,
        settle_time=p.settle_time,
        rot_half_width=r,
        region=p.zmp_limit_region,
    )

    def pattern_on(dt, n):
        return walking_pattern(dt, n, **gait)

    foothold = pattern_on(p.preview_T, p.n_samples).final_foothold
    return pushed_runs(p, pattern_on, r, (foothold - r, foothold + r), record)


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
    """
    p = params
    return push_metrics(walking_setup(p), p.n_impulses, p.com_height, p.gravity)


SCENARIO = register(
    Scenario(
        name="cart_walking",
        doc=__doc__.splitlines()[0],
        params=PARAMS,
        metrics=METRICS,
        run=cart_walking,
        make_params=make_params,
        static_sizes=static_sizes,
        check=check,
        metric_choices={"failure_mode": FAILURE_MODES},
        tile=64,  # 64 configurations x 363 runs per core stay in cache (benchmarks/RESULTS.md)
        max_devices=devices_for_generator,
    )
)
