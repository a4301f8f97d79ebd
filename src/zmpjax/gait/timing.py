"""Gait parameters: the timing both planes share and each plane's step geometry
(thesis §2.3.2, SPEC §2.2, §4).

A walk is an acceleration step, ``n_steps`` regular steps of ``step_time``
with the double-support fraction ``double_support``, a stopping step and a
settle phase; :class:`GaitTiming` declares these sweepable parameters once
(defaults from ``zmpjax/data/configs/atlas_cart.yaml``) and with them the RoT
definition ``zmp_limit_region``. The sagittal pattern
(:func:`zmpjax.gait.walking_pattern`) adds :class:`SagittalGait` (step size), the frontal one (:func:`zmpjax.gait.frontal.frontal_pattern`)
:class:`LateralGait` (step width, foot width, first support foot).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import jax
from jax import Array

from zmpjax.config import cart_defaults
from zmpjax.gait.frontal import FEET
from zmpjax.gait.sagittal import REGIONS
from zmpjax.params import param

_D = cart_defaults()
_FRAC = dict(low=0.0, high=1.0, low_open=True, high_open=True)
DEFAULT_STEP_WIDTH = 0.2  # m, lateral foot-centre distance (ATLAS-like; not in the thesis)
DEFAULT_FOOT_WIDTH = 0.14  # m, lateral RoT ±0.05 m with the 0.02 m safety margin


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class GaitTiming:
    """Step timing [s], double-support fractions and the RoT definition (traced scalars)."""

    step_time: Array = param(_D["step_time"], "s", "step time T_S", low=0.1, high=10.0, length=True)
    double_support: Array = param(_D["double_support"], "", "double-support fraction f_DS", **_FRAC)
    n_steps: Array = param(_D["n_steps"], "", "regular steps", low=0, high=50, length=True)
    accel_step_time: Array = param(
        _D["accel_step_time"], "s", "acceleration step (0: none)", low=0.0, high=20.0, length=True
    )
    accel_double_support: Array = param(_D["accel_double_support"], "", "its f_DS", **_FRAC)
    stop_step_time: Array = param(
        _D["stop_step_time"], "s", "stopping step (0: none)", low=0.0, high=20.0, length=True
    )
    stop_double_support: Array = param(_D["stop_double_support"], "", "its f_DS", **_FRAC)
    settle_time: Array = param(
        _D["settle_time"], "s", "settle phase", low=0.0, high=30.0, length=True
    )
    zmp_limit_region: Array = param(_D["zmp_limit_region"], "", "RoT definition", choices=REGIONS)

    def pattern_kwargs(self, max_steps: int) -> dict[str, Any]:
        """Keyword arguments of the pattern functions (``max_steps``: static step slots)."""
        return dict(
            step_time=self.step_time,
            double_support=self.double_support,
            n_steps=self.n_steps,
            max_steps=max_steps,
            accel_step_time=self.accel_step_time,
            accel_double_support=self.accel_double_support,
            stop_step_time=self.stop_step_time,
            stop_double_support=self.stop_double_support,
            settle_time=self.settle_time,
            region=self.zmp_limit_region,
        )


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class SagittalGait:
    """The sagittal step (traced): step size d_S [m] (the foot is
    :class:`zmpjax.models.cart_table.Foot`)."""

    step_size: Array = param(
        _D["step_size"], "m", "step size d_S (negative: backwards)", low=-1.0, high=1.0
    )


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class LateralGait:
    """The frontal step and foot (traced; SI units): step width w, foot width, first foot."""

    step_width: Array = param(
        DEFAULT_STEP_WIDTH,
        "m",
        "lateral distance of the foot centres w (>= foot_width)",
        low=0.0,
        high=1.0,
        low_open=True,
    )
    foot_width: Array = param(
        DEFAULT_FOOT_WIDTH,
        "m",
        "lateral foot size (RoT half-width foot_width/2 - safety_margin)",
        low=0.0,
        high=0.5,
        low_open=True,
    )
    first_support: Array = param(FEET[0], "", "first support foot (left: y > 0)", choices=FEET)

    def rot_half_width(self, safety_margin: Array) -> Array:
        """r_y = foot_width/2 − safety_margin [m]."""
        return self.foot_width / 2 - safety_margin
