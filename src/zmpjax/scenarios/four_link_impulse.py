"""Impulse on the centre of body of the four-link robot (thesis §3.3.2, Fig. 3.8; SPEC §3.2, §3.4).

The robot stands in the energy-optimised reference pose at CoM height y_c
(:func:`zmpjax.models.poses.reference_pose`, optionally offset by
``pose_offset_1..4``), at rest. At t = 0 a horizontal impulse p hits the
torso CoM: q̇ ← Δq̇ = M⁻¹ J_c3ᵀ [p, 0] (appendix C; ``impulse_point`` ``com``: on
the whole-body CoM instead, a study variant). The ``controller`` (MFC,
eq. 3.8, by default; ATR or MPC) then holds the pose for ``sim_time``
(:func:`zmpjax.sim.four_link.rollout`). Metrics: the SPEC §3.4 verdict (ZMP
inside the RoT at every step, CoM back inside the RoT, joints within
joint_tolerance of the pose at the end; for MPC every QP converged), the
smallest ZMP margin, and the time the ZMP first leaves the RoT (inf if never).
``record``: the time series of one push (Fig. 3.8b).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.models import four_link as fl
from zmpjax.models.poses import reference_pose
from zmpjax.params import group, param, static_field
from zmpjax.scenarios.base import Scenario, register
from zmpjax.sim.four_link import (
    CONTROLLERS,
    ControlTuning,
    PoseOffset,
    choices,
    control_static,
    make_controller,
    own_steps,
    rollout,
    standing,
    verdict,
)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class FourLinkImpulseParams:
    """Parameters of one push (module docstring); columns as the field names, the
    controller gains as :class:`~zmpjax.sim.four_link.ControlTuning`, the pose offsets
    as :class:`~zmpjax.sim.four_link.PoseOffset`."""

    controller: str = param(
        "mfc", "", "four-link controller", choices=choices(builtin=True), static=True
    )
    com_height: Array = param(0.7, "m", "CoM height y_c of the pose", low=0.55, high=0.85)
    impulse: Array = param(5.0, "kg m/s", "horizontal impulse on the torso CoM", low=-500, high=500)
    impulse_point: Array = param("torso", "", "where the impulse hits", choices=fl.IMPULSE_POINTS)
    control: ControlTuning = group(ControlTuning)
    sim_dt: Array = param(0.001, "s", "RK4 step", low=1e-4, high=0.005)
    sim_time: Array = param(2.0, "s", "simulated time after the impulse", low=0.1, high=20.0)
    joint_tolerance: Array = param(0.5, "rad", "final |q - q_pose| bound", low=0.0, low_open=True)
    pose: PoseOffset = group(PoseOffset)
    n_steps: int = static_field(2000)
    mpc_substeps: int = static_field(20)


def static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    """Static fields fitting every configuration of columns c: RK4 steps (a multiple of
    the steps per control sample) and the controller's."""
    out = control_static(c, choices(), c["sim_dt"])
    n = math.ceil(
        float(np.max(np.asarray(c["sim_time"], float) / np.asarray(c["sim_dt"], float))) - 1e-9
    )
    sub = out["mpc_substeps"]  # the RK4 steps per control sample (1 but for MPC)
    return dict(out, n_steps=sub * math.ceil(n / sub))


def simulate(p: FourLinkImpulseParams):
    """(rollout with its trace, pose q_pose (4,) [rad]) of one push."""
    model = fl.DEFAULT
    q_pose = reference_pose(p.com_height, model) + p.pose.vector()
    v0 = fl.impulse_velocity(q_pose, p.impulse, model, p.impulse_point)
    ctrl, n_hold = make_controller(p.controller, p.control, p.sim_dt, p.mpc_substeps, model)
    run = rollout(
        CONTROLLERS[p.controller],
        ctrl,
        (q_pose, v0),
        standing(p.controller, ctrl, q_pose),
        p.n_steps // n_hold,
        n_hold,
        p.sim_dt,
        model,
        record=True,
        n_active=-(-own_steps(p.sim_time, p.sim_dt) // n_hold),  # ⌈⌉ as static_sizes
    )
    return run, q_pose


def four_link_impulse(params: FourLinkImpulseParams) -> dict[str, Array]:
    """Verdict, ZMP margin [m] and failure time [s] of one impulse configuration."""
    return metrics(params, *simulate(params))


def metrics(p: FourLinkImpulseParams, run, q_pose: Array) -> dict[str, Array]:
    """The metrics (module docstring) of a recorded push rollout from pose q_pose (4,)."""
    trace, q_end, on = run.trace, run.q_end, run.active
    com_end = fl.com(q_end, fl.DEFAULT)
    stable, margin, first = verdict(
        trace.zmp, q_end, q_pose, com_end[0], p.joint_tolerance, mask=on
    )
    return dict(
        stable=stable & run.converged,
        zmp_margin=margin,
        failure_time=jnp.where(first >= 0, first * p.sim_dt, jnp.inf),
        zmp_min=jnp.min(jnp.where(on, trace.zmp, jnp.inf)),
        zmp_max=jnp.max(jnp.where(on, trace.zmp, -jnp.inf)),
        com_end_x=com_end[0],
        peak_ankle_momentum=jnp.max(jnp.where(on, jnp.abs(trace.ankle_momentum), 0.0)),
        max_joint_error=jnp.max(jnp.where(on[:, None], jnp.abs(trace.q - q_pose), 0.0)),
    )


def record(params: FourLinkImpulseParams) -> dict[str, Array]:
    """Time series of one push and its metrics: t (n,) [s], q (n, 4) [rad], zmp (n,) [m],
    com (n, 2) [m] per RK4 step (state before the step), and every metric of
    :func:`four_link_impulse`."""
    p = params
    run, q_pose = simulate(p)
    return dict(
        metrics(p, run, q_pose),
        t=jnp.arange(p.n_steps) * p.sim_dt,
        q=run.trace.q,
        zmp=run.zmp,
        com=run.trace.com,
    )


SCENARIO = register(
    Scenario.from_params(
        FourLinkImpulseParams,
        static_sizes,
        name="four_link_impulse",
        doc=__doc__.splitlines()[0],
        metrics={
            "stable": "bool",
            "zmp_margin": "float",
            "failure_time": "float",
            "zmp_min": "float",
            "zmp_max": "float",
            "com_end_x": "float",
            "peak_ankle_momentum": "float",
            "max_joint_error": "float",
        },
        run=four_link_impulse,
        record=record,
    )
)
make_params = SCENARIO.make_params
