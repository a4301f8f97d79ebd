"""Sagittal and frontal walking push tests together (thesis §1.3, §4.2; SPEC §4).

The cart-table dynamics of the two planes are decoupled (thesis §1.3), so a
walk in 3-D is two independent push tests with the same gait timing and the
same model and controller: ``cart_walking`` on the sagittal pattern (step
size d_S) and ``cart_frontal`` on the lateral one (step width w). Pushes are
applied in one plane at a time (forward/backward in the sagittal test, from
the side in the frontal one), each with its plane's worst single-support
impulse. A configuration is **stable only if both planes are**.

Parameters: every ``cart_walking`` parameter plus the frontal ones
(``step_width``, ``foot_width``, ``first_support``). Metrics: every metric of
both planes prefixed ``sagittal_`` / ``frontal_``, plus ``stable`` (both
stable) and ``failing_plane`` (none | sagittal | frontal | both).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.generators import devices_for_generator
from zmpjax.gait.timing import LateralGait, SagittalGait
from zmpjax.models.cart_table import Foot
from zmpjax.params import group
from zmpjax.scenarios.base import Scenario, register
from zmpjax.sim.planes import (
    FRONTAL_METRICS,
    check_frontal,
    check_sagittal,
    frontal_metrics,
    sagittal_metrics,
)
from zmpjax.sim.push_test import FAILURE_MODES, PushTestParams, push_static_sizes
from zmpjax.sim.push_test import METRICS as PUSH_METRICS

PLANES = ("none", "sagittal", "frontal", "both")


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class Walking3DParams(PushTestParams):
    """The parameters of both planes of one configuration: every shared group once and
    each plane's step geometry; the whole params is passed to both planes' push tests
    (:mod:`zmpjax.sim.planes`), which read the groups they need."""

    foot: Foot = group(Foot)
    sagittal: SagittalGait = group(SagittalGait)
    lateral: LateralGait = group(LateralGait)


def check(c: Mapping[str, np.ndarray]) -> None:
    """Both planes' checks (ValueError naming the parameter)."""
    check_sagittal(c)
    check_frontal(c)


def cart_walking_3d_params(**overrides) -> Walking3DParams:
    """One validated configuration: defaults of both planes with keyword overrides."""
    cols = SCENARIO.columns(overrides, n=1)
    return SCENARIO.make_params({k: v[0] for k, v in cols.items()}, push_static_sizes(cols))


def cart_walking_3d(params: Walking3DParams) -> dict[str, Array]:
    """Both planes' push tests of one configuration; stable iff both are (module docstring)."""
    sag = sagittal_metrics(params)
    fro = frontal_metrics(params)
    s_fail, f_fail = ~sag["stable"], ~fro["stable"]
    return dict(
        stable=sag["stable"] & fro["stable"],
        failing_plane=(s_fail.astype(jnp.int32) + 2 * f_fail.astype(jnp.int32)),
        **{f"sagittal_{k}": v for k, v in sag.items()},
        **{f"frontal_{k}": v for k, v in fro.items()},
    )


METRICS = {
    "stable": "bool",
    "failing_plane": "category",
    **{f"sagittal_{k}": v for k, v in PUSH_METRICS.items()},
    **{f"frontal_{k}": v for k, v in FRONTAL_METRICS.items()},
}

SCENARIO = register(
    Scenario.from_params(
        Walking3DParams,
        push_static_sizes,
        name="cart_walking_3d",
        doc=__doc__.splitlines()[0],
        metrics=METRICS,
        run=cart_walking_3d,
        check=check,
        metric_choices={
            "failing_plane": PLANES,
            "sagittal_failure_mode": FAILURE_MODES,
            "frontal_failure_mode": FAILURE_MODES,
        },
        max_devices=devices_for_generator,
    )
)
PARAMS = SCENARIO.params
make_params = SCENARIO.make_params
static_sizes = push_static_sizes
