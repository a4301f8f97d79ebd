"""Frontal-plane walking push test of the cart-on-table model (thesis §1.3, §4.2; SPEC §4).

The thesis treats the sagittal plane only and notes that the frontal plane,
decoupled from it (§1.3), "can be treated the same way" (its outlook). This
scenario does so: the lateral cart y (same mass, CoM height, controller) under
Kajita's preview-control reference for the lateral desired ZMP of
:func:`zmpjax.gait.frontal.frontal_pattern` (the ZMP alternating between the
left and right feet at ±step_width/2, double-support transfers, start and
stop in the middle), pushed from the side — every ``impulse_every`` from the
start to the end of the stopping step, both signs, with impulse_scale × the
worst admissible *lateral* single-support impulse m √(g/z_c) r_y,
r_y = foot_width/2 − safety_margin (eq. 2.25 with the foot's lateral RoT) —
and judged by the rules of the sagittal test (:mod:`zmpjax.sim.push_test`):
a run fails if its ZMP leaves the current lateral RoT or its CoM does not end
inside the final support (both feet, [−w/2 − r_y, w/2 + r_y]).

Gait timing, model, controller and pattern-generator parameters are those of
``cart_walking`` (same names, same defaults; ``generator`` picks preview
control or the second paper's predictive generators); the frontal ones are
``step_width`` w (lateral distance of the foot centres), ``foot_width`` and
``first_support`` (the first support foot, left: y > 0).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.generators import DEFAULTS as GENERATOR_DEFAULTS
from zmpjax.control.generators import (
    check_generator,
    devices_for_generator,
    generator_params,
)
from zmpjax.gait.frontal import FEET, frontal_pattern
from zmpjax.scenarios import cart_walking
from zmpjax.scenarios.base import Param, Scenario, register, traced_params
from zmpjax.sim.push_test import FAILURE_MODES, METRICS, PushSetup, push_metrics, pushed_runs

MIN_DS_SAMPLES = cart_walking.MIN_DS_SAMPLES
DEFAULT_STEP_WIDTH = 0.2  # m, lateral foot-centre distance (ATLAS-like; not in the thesis)
DEFAULT_FOOT_WIDTH = 0.14  # m, lateral RoT ±0.05 m with the 0.02 m safety margin

# cart_walking parameters the frontal plane shares (same names, ranges and defaults; the
# generator choice and tuning come from zmpjax.control.generators); the sagittal step
# size and foot length stay sagittal
SHARED = (
    "com_height",
    "mass",
    "gravity",
    "safety_margin",
    "lqr_margin",
    "lqr_Q_pos",
    "lqr_Q_vel",
    "lqr_R",
    "lqr_basin",
    "step_time",
    "double_support",
    "n_steps",
    "impulse_scale",
    "impulse_every",
    "accel_step_time",
    "accel_double_support",
    "stop_step_time",
    "stop_double_support",
    "settle_time",
    "preview_T",
    "preview_horizon",
    "preview_Qe",
    "preview_Qx",
    "preview_R",
    "zmp_limit_region",
    "sim_substeps",
)


def _static(default=None):
    return field(default=default, metadata={"static": True})


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CartFrontalParams:
    """One configuration of the frontal push test (traced scalars, SI units) plus static sizes."""

    com_height: Array
    step_width: Array
    foot_width: Array
    first_support: Array  # code into gait_frontal.FEET
    step_time: Array
    double_support: Array
    n_steps: Array
    mass: Array
    gravity: Array
    safety_margin: Array
    lqr_margin: Array
    lqr_Q_pos: Array
    lqr_Q_vel: Array
    lqr_R: Array
    lqr_basin: Array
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
    n_samples: int = _static()
    n_preview: int = _static()
    n_impulses: int = _static()
    max_steps: int = _static()
    sim_substeps: int = _static(1)
    generator: str = _static("preview")  # one of generators.GENERATORS
    n_horizon: int = _static(0)  # predictive horizon slots
    predictive_horizon: Array = GENERATOR_DEFAULTS["predictive_horizon"]
    predictive_Q: Array = GENERATOR_DEFAULTS["predictive_Q"]
    predictive_R: Array = GENERATOR_DEFAULTS["predictive_R"]
    zmp_bound_margin: Array = GENERATOR_DEFAULTS["zmp_bound_margin"]


def frontal_only_params() -> tuple[Param, ...]:
    """The parameters the frontal plane adds to cart_walking's."""
    return (
        Param(
            "step_width",
            "float",
            DEFAULT_STEP_WIDTH,
            "m",
            "lateral distance of the foot centres w (>= foot_width)",
            low=0.0,
            high=1.0,
            low_open=True,
        ),
        Param(
            "foot_width",
            "float",
            DEFAULT_FOOT_WIDTH,
            "m",
            "lateral foot size (RoT half-width foot_width/2 - safety_margin)",
            low=0.0,
            high=0.5,
            low_open=True,
        ),
        Param(
            "first_support",
            "category",
            FEET[0],
            "",
            "first support foot (left: y > 0)",
            choices=FEET,
        ),
    )


def _params() -> tuple[Param, ...]:
    by_name = {p.name: p for p in cart_walking.PARAMS}
    return (*(by_name[n] for n in SHARED), *generator_params(), *frontal_only_params())


PARAMS = _params()


def check_frontal(c: Mapping[str, np.ndarray]) -> None:
    """Frontal consistency beyond per-parameter ranges (raises ValueError naming the parameter)."""
    width = np.ravel(np.asarray(c["foot_width"], float))
    margin = np.ravel(np.asarray(c["safety_margin"], float))
    step_width = np.ravel(np.asarray(c["step_width"], float))
    width, margin, step_width = np.broadcast_arrays(width, margin, step_width)
    empty = width / 2 - margin <= 0
    if np.any(empty):
        i = int(np.argmax(empty))
        raise ValueError(
            f"safety_margin = {margin[i]:g} m is out of range; allowed: smaller than "
            f"foot_width/2 = {width[i] / 2:g} m (the lateral RoT would be empty)"
        )
    overlap = step_width < width - 1e-12
    if np.any(overlap):
        i = int(np.argmax(overlap))
        raise ValueError(
            f"step_width = {step_width[i]:g} m is out of range; allowed: step_width >= "
            f"foot_width = {width[i]:g} m (the feet would overlap)"
        )


def check_timing(c: Mapping[str, np.ndarray]) -> None:
    """Double support of at least MIN_DS_SAMPLES generator samples; impulses on the simulation grid."""
    T = np.asarray(c["preview_T"], float)
    for time_key, frac_key in (
        ("step_time", "double_support"),
        ("accel_step_time", "accel_double_support"),
        ("stop_step_time", "stop_double_support"),
    ):
        ds = np.asarray(c[time_key]) * np.asarray(c[frac_key])
        short = (np.asarray(c[time_key]) > 0) & (ds < MIN_DS_SAMPLES * T - 1e-12)
        if np.any(short):
            i = int(np.argmax(short))
            raise ValueError(
                f"{frac_key} x {time_key} = {np.ravel(ds)[i]:g} s is too short: double support "
                f"must last >= {MIN_DS_SAMPLES} samples of preview_T "
                f"({MIN_DS_SAMPLES * np.ravel(np.broadcast_to(T, short.shape))[i]:g} s)"
            )
    h = T / np.asarray(c["sim_substeps"])
    ratio = np.asarray(c["impulse_every"]) / h
    if np.any(np.abs(ratio - np.round(ratio)) > 1e-6):
        raise ValueError(
            "impulse_every must be a multiple of the simulation step preview_T/sim_substeps"
        )


def check(c: Mapping[str, np.ndarray]) -> None:
    check_frontal(c)
    check_timing(c)
    check_generator(c, np.asarray(c["foot_width"]) / 2 - np.asarray(c["safety_margin"]))


def static_sizes(c: Mapping[str, np.ndarray]) -> dict[str, int]:
    """Static sizes covering every configuration (the gait timing is cart_walking's)."""
    return cart_walking.static_sizes(c)


def make_params(
    c: Mapping[str, np.ndarray], static: Mapping[str, int] | None = None
) -> CartFrontalParams:
    """Columns (scalars or (n,) arrays) -> CartFrontalParams (batched if arrays)."""
    full = {p.name: np.asarray(c.get(p.name, p.default)) for p in PARAMS}
    return traced_params(CartFrontalParams, PARAMS, full, dict(static or static_sizes(full)))


def cart_frontal_params(**overrides) -> CartFrontalParams:
    """One validated configuration: the cart defaults and the frontal defaults with overrides."""
    cols = SCENARIO.columns(overrides, n=1)
    return make_params({k: v[0] for k, v in cols.items()}, static_sizes(cols))


def lateral_rot_half_width(p) -> Array:
    """r_y = foot_width/2 − safety_margin [m]."""
    return p.foot_width / 2 - p.safety_margin


def frontal_setup(params: CartFrontalParams, record: bool = False) -> PushSetup:
    """Lateral pattern, preview reference and the pushed closed-loop runs of one configuration."""
    p = params
    r = lateral_rot_half_width(p)

    def pattern_on(dt, n):
        return frontal_pattern(
            dt,
            n,
            step_width=p.step_width,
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
            first_support=p.first_support,
            region=p.zmp_limit_region,
        )

    both_feet = p.step_width / 2 + r  # the final support: both feet, in the middle
    return pushed_runs(p, pattern_on, r, (-both_feet, both_feet), record)


def cart_frontal(params: CartFrontalParams) -> dict[str, Array]:
    """Frontal push test of one configuration; metrics of :data:`push_test.METRICS` plus
    ``sway`` [m], the largest lateral excursion of the reference CoM."""
    setup = frontal_setup(params)
    metrics = push_metrics(setup, params.n_impulses, params.com_height, params.gravity)
    n_gen = setup.pattern.t.shape[0]
    valid = jnp.arange(n_gen) <= jnp.round(setup.pattern.end / params.preview_T)
    ref_gen = setup.reference[:: params.sim_substeps, 0][:n_gen]
    metrics["sway"] = jnp.max(jnp.where(valid, jnp.abs(ref_gen), 0.0))
    return metrics


FRONTAL_METRICS = {**METRICS, "sway": "float"}

SCENARIO = register(
    Scenario(
        name="cart_frontal",
        doc=__doc__.splitlines()[0],
        params=PARAMS,
        metrics=FRONTAL_METRICS,
        run=cart_frontal,
        make_params=make_params,
        static_sizes=static_sizes,
        check=check,
        metric_choices={"failure_mode": FAILURE_MODES},
        max_devices=devices_for_generator,
    )
)
