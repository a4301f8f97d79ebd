"""Largest admissible impulse on the centre of body per controller (thesis §3.3.2, Fig. 3.8a; SPEC §3.5).

The robot stands at rest in the energy-optimised reference pose of CoM height
y_c (:func:`zmpjax.models.poses.reference_pose`, recomputed per height). A
horizontal impulse ``direction · p`` hits the torso CoM
(q̇ ← M⁻¹ J_c3ᵀ [p, 0], appendix C; ``impulse_point`` ``com``: the whole-body
CoM instead, a study variant) and the ``controller`` holds the pose for
``sim_time`` (RK4 at ``sim_dt``):

* ``mfc``: model-based feedforward control (eq. 3.8, :mod:`zmpjax.control.mfc`);
* ``atr``: ankle torque reduction (eq. 3.10–3.11, :mod:`zmpjax.control.atr`);
* ``mpc``: model predictive control (eq. 3.12–3.25, :mod:`zmpjax.control.mpc`).

Stable means :func:`zmpjax.sim.four_link_push.survives`: the SPEC §3.4
verdict (ZMP inside the RoT at every step, or within ``zmp_tolerance`` of it;
CoM back inside the RoT and every joint within ``joint_tolerance`` of the pose
at the end; all finite), and for
MPC additionally every QP converged. ``max_impulse`` is found by bisection on
[0, impulse_max] to ``resolution`` (``n_bisect`` = ⌈log2(impulse_max /
resolution)⌉ rollouts, static), assuming stability is monotone in p (the tests
compare it with a dense scan): the reported value is the largest impulse
found stable (a lower bound within ``resolution`` of the boundary); if it is
within one resolution of impulse_max, ``saturated`` is set.

``cart_max_impulse``: the cart-on-table value at the same height,
m_tot √(g/y_c) · (distance from the pose's CoM to the RoT edge)
(:func:`zmpjax.control.zmp_limit.max_single_support_impulse`; the pose's CoM
is at the RoT centre, so both directions give the same value).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.zmp_limit import max_single_support_impulse
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT
from zmpjax.models.poses import reference_pose
from zmpjax.params import group, param, static_field
from zmpjax.scenarios.base import Scenario, register
from zmpjax.sim import four_link_push as push
from zmpjax.sim.four_link import (
    ControlTuning,
    choices,
    control_static,
    make_controller,
    own_steps,
)

POS = dict(low=0.0, low_open=True)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class MaxImpulseParams:
    """Parameters of one configuration (module docstring); columns as the field names,
    the controller gains as :class:`~zmpjax.sim.four_link.ControlTuning`."""

    controller: str = param(
        "atr", "", "four-link controller", choices=choices(builtin=True), static=True
    )
    com_height: Array = param(0.7, "m", "CoM height y_c of the pose", low=0.55, high=0.85)
    direction: Array = param(1, "", "+1 forward (+x) or -1 backward push", low=-1, high=1)
    impulse_point: Array = param("torso", "", "where the impulse hits", choices=fl.IMPULSE_POINTS)
    impulse_max: Array = param(150.0, "kg m/s", "upper end of the bisection", **POS)
    resolution: Array = param(0.1, "kg m/s", "bisection resolution", low=1e-3, high=10.0)
    control: ControlTuning = group(ControlTuning)
    sim_dt: Array = param(0.001, "s", "RK4 step", low=1e-4, high=0.005)
    sim_time: Array = param(2.0, "s", "simulated time after the impulse", low=0.1, high=20.0)
    joint_tolerance: Array = param(0.5, "rad", "final |q - q_pose| bound", **POS)
    zmp_tolerance: Array = param(
        0.0, "m", "how far the ZMP may leave the RoT (0: strict)", low=0.0, high=0.05
    )
    n_steps: int = static_field(2000)
    n_bisect: int = static_field(11)
    mpc_substeps: int = static_field(20)  # T_s / sim_dt


def check(c: Mapping[str, np.ndarray]) -> None:
    """Reject a zero direction (ValueError naming it)."""
    if np.any(np.asarray(c["direction"]) == 0):
        raise ValueError("four_link_max_impulse.direction must be +1 or -1, got 0")


def static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    """Static fields fitting every configuration of columns c: the controller's
    (:func:`~zmpjax.sim.four_link.control_static`), RK4 steps and bisection rounds."""
    n = np.asarray(c["sim_time"], float) / np.asarray(c["sim_dt"], float)
    ratio = np.asarray(c["impulse_max"], float) / np.asarray(c["resolution"], float)
    return dict(
        control_static(c, choices(), c["sim_dt"]),
        n_steps=math.ceil(float(np.max(n)) - 1e-9),
        n_bisect=max(1, math.ceil(math.log2(float(np.max(ratio))) - 1e-9)),
    )


def survives(p: MaxImpulseParams, impulse: Array, q_pose: Array | None = None) -> Array:
    """Stable () after a signed impulse [kg m/s] (:func:`zmpjax.sim.four_link_push.survives`).

    q_pose: (4,) standing pose [rad]; default the energy-optimised pose of ``p.com_height``.
    """
    if q_pose is None:
        q_pose = reference_pose(p.com_height, fl.DEFAULT)
    ctrl, n_hold = make_controller(p.controller, p.control, p.sim_dt, p.mpc_substeps, fl.DEFAULT)
    return push.survives(
        p.controller,
        ctrl,
        q_pose,
        impulse,
        p.n_steps,
        n_hold,
        p.sim_dt,
        p.joint_tolerance,
        fl.DEFAULT,
        point=p.impulse_point,
        zmp_tolerance=p.zmp_tolerance,
        n_active=own_steps(p.sim_time, p.sim_dt) // n_hold,  # ⌊⌋ as p.n_steps // n_hold
    )


def four_link_max_impulse(
    params: MaxImpulseParams, q_pose: Array | None = None
) -> dict[str, Array]:
    """Largest admissible impulse [kg m/s] (bisection) and the cart-on-table value.

    q_pose: optional (4,) standing pose [rad] (default: energy-optimised at ``com_height``).
    """
    p = params
    if q_pose is None:
        q_pose = reference_pose(p.com_height, fl.DEFAULT)
    # n_bisect fits the batch's finest search: this one stops at its own resolution
    n_own = jnp.maximum(jnp.ceil(jnp.log2(p.impulse_max / p.resolution) - 1e-9), 1)
    lo, hi = push.largest_admissible(
        lambda mid: survives(p, p.direction * mid, q_pose), p.impulse_max, p.n_bisect, n_own
    )
    x0 = fl.com(q_pose, fl.DEFAULT)[0]
    cart = max_single_support_impulse(
        p.com_height, ROT[0], ROT[1], fl.total_mass(fl.DEFAULT), fl.DEFAULT.gravity, x0
    )
    return dict(
        max_impulse=lo,
        cart_max_impulse=cart,
        saturated=lo >= p.impulse_max - (hi - lo) * 1.5,
        bracket_width=hi - lo,
    )


SCENARIO = register(
    Scenario.from_params(
        MaxImpulseParams,
        static_sizes,
        name="four_link_max_impulse",
        doc=__doc__.splitlines()[0],
        metrics={
            "max_impulse": "float",
            "cart_max_impulse": "float",
            "saturated": "bool",
            "bracket_width": "float",
        },
        run=four_link_max_impulse,
        check=check,
        tile=32,  # vmapped MPC rollouts over >= 1024 lanes hung (XLA:CPU); tiles of 32 run
    )
)
make_params = SCENARIO.make_params
