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
from zmpjax.scenarios import cart_frontal, cart_walking
from zmpjax.scenarios.base import Scenario, register

PLANES = ("none", "sagittal", "frontal", "both")


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class Walking3DParams:
    """The parameters of both planes of one configuration (built from the same columns)."""

    sagittal: cart_walking.CartWalkingParams
    frontal: cart_frontal.CartFrontalParams


PARAMS = (*cart_walking.PARAMS, *cart_frontal.frontal_only_params())


def check(c: Mapping[str, np.ndarray]) -> None:
    cart_walking.check(c)
    cart_frontal.check(c)


def static_sizes(c: Mapping[str, np.ndarray]) -> dict[str, dict[str, int]]:
    return dict(sagittal=cart_walking.static_sizes(c), frontal=cart_frontal.static_sizes(c))


def make_params(c: Mapping[str, np.ndarray], static: Mapping | None = None) -> Walking3DParams:
    static = static or static_sizes({p.name: np.asarray(c.get(p.name, p.default)) for p in PARAMS})
    return Walking3DParams(
        sagittal=cart_walking.make_params(c, static["sagittal"]),
        frontal=cart_frontal.make_params(c, static["frontal"]),
    )


def cart_walking_3d_params(**overrides) -> Walking3DParams:
    """One validated configuration: defaults of both planes with keyword overrides."""
    cols = SCENARIO.columns(overrides, n=1)
    return make_params({k: v[0] for k, v in cols.items()}, static_sizes(cols))


def cart_walking_3d(params: Walking3DParams) -> dict[str, Array]:
    """Both planes' push tests of one configuration; stable iff both are (module docstring)."""
    sag = cart_walking.cart_walking(params.sagittal)
    fro = cart_frontal.cart_frontal(params.frontal)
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
    **{f"sagittal_{k}": v for k, v in cart_walking.METRICS.items()},
    **{f"frontal_{k}": v for k, v in cart_frontal.FRONTAL_METRICS.items()},
}

SCENARIO = register(
    Scenario(
        name="cart_walking_3d",
        doc=__doc__.splitlines()[0],
        params=PARAMS,
        metrics=METRICS,
        run=cart_walking_3d,
        make_params=make_params,
        static_sizes=static_sizes,
        check=check,
        metric_choices={
            "failing_plane": PLANES,
            **{f"sagittal_{k}": v for k, v in cart_walking.SCENARIO.metric_choices.items()},
            **{f"frontal_{k}": v for k, v in cart_frontal.SCENARIO.metric_choices.items()},
        },
        max_devices=devices_for_generator,
    )
)
