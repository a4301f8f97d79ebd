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

from dataclasses import dataclass

import jax
from jax import Array

from zmpjax.control.generators import devices_for_generator
from zmpjax.gait.timing import LateralGait
from zmpjax.params import group
from zmpjax.scenarios.base import Scenario, register
from zmpjax.sim.planes import (  # noqa: F401  (frontal_setup: part of this module's API)
    FRONTAL_METRICS,
    check_frontal,
    frontal_metrics,
    frontal_record,
    frontal_setup,
)
from zmpjax.sim.push_test import (
    FAILURE_MODES,
    PushTestParams,
    push_static_sizes,
)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CartFrontalParams(PushTestParams):
    """One configuration of the frontal push test: the groups of ``cart_walking``
    (model, LQR, gait timing, push test, preview, generator) without the sagittal
    foot and step, plus :class:`LateralGait`; static sizes as ``cart_walking``'s."""

    lateral: LateralGait = group(LateralGait)


def cart_frontal_params(**overrides) -> CartFrontalParams:
    """One validated configuration: the cart defaults and the frontal defaults with overrides."""
    cols = SCENARIO.columns(overrides, n=1)
    return SCENARIO.make_params({k: v[0] for k, v in cols.items()}, push_static_sizes(cols))


def cart_frontal(params: CartFrontalParams) -> dict[str, Array]:
    """Frontal push test of one configuration; metrics of :data:`push_test.METRICS` plus
    ``sway`` [m], the largest lateral excursion of the reference CoM."""
    return frontal_metrics(params)


def record(params: CartFrontalParams) -> dict:
    """Time series of one configuration for figures (``cart_walking.record``'s layout;
    ``metrics`` with ``sway``)."""
    return frontal_record(params)


SCENARIO = register(
    Scenario.from_params(
        CartFrontalParams,
        push_static_sizes,
        name="cart_frontal",
        doc=__doc__.splitlines()[0],
        metrics=FRONTAL_METRICS,
        run=cart_frontal,
        record=record,
        check=check_frontal,
        metric_choices={"failure_mode": FAILURE_MODES},
        max_devices=devices_for_generator,
    )
)
PARAMS = SCENARIO.params
make_params = SCENARIO.make_params
static_sizes = push_static_sizes
check = check_frontal
