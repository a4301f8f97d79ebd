"""Impulse on the centre of body of the four-link robot under MFC (thesis §3.3.2, Fig. 3.8; SPEC §3.2, §3.4).

The robot stands in the energy-optimised reference pose at CoM height y_c
(:func:`zmpjax.models.poses.reference_pose`, optionally offset by
``pose_offset_1..4``), at rest. At t = 0 a horizontal impulse p hits the
torso CoM: q̇ ← Δq̇ = M⁻¹ J_c3ᵀ [p, 0] (appendix C). MFC (eq. 3.8) then holds
the pose for ``sim_time``. Metrics: the SPEC §3.4 verdict (ZMP inside the
RoT at every step, CoM back inside the RoT, joints within joint_tolerance of
the pose at the end), the smallest ZMP margin, and the time the ZMP first
leaves the RoT (inf if never).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.mfc import KD, KP
from zmpjax.models import four_link as fl
from zmpjax.models.poses import reference_pose
from zmpjax.scenarios.base import Param, Scenario, register
from zmpjax.sim.four_link import POSE_OFFSET_PARAMS, pose_offset, simulate_mfc, verdict


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class FourLinkImpulseParams:
    com_height: Array
    impulse: Array
    kp: Array
    kd: Array
    sim_dt: Array
    joint_tolerance: Array
    pose_offset: Array  # (4,) [rad]
    n_steps: int = field(default=2000, metadata={"static": True})


PARAMS = (
    Param("com_height", "float", 0.7, "m", "CoM height y_c of the pose", low=0.55, high=0.85),
    Param(
        "impulse", "float", 5.0, "kg m/s", "horizontal impulse on the torso CoM", low=-500, high=500
    ),
    Param("kp", "float", KP, "1/s^2", "MFC position gain", low=0.0, low_open=True),
    Param("kd", "float", KD, "1/s", "MFC velocity gain", low=0.0),
    Param("sim_dt", "float", 0.001, "s", "RK4 step", low=1e-4, high=0.005),
    Param("sim_time", "float", 2.0, "s", "simulated time after the impulse", low=0.1, high=20.0),
    Param(
        "joint_tolerance", "float", 0.5, "rad", "final |q - q_pose| bound", low=0.0, low_open=True
    ),
    *POSE_OFFSET_PARAMS,
)
_BY_NAME = {p.name: p for p in PARAMS}
TRACED = tuple(
    f.name
    for f in fields(FourLinkImpulseParams)
    if not f.metadata.get("static") and f.name != "pose_offset"
)


def static_sizes(c: Mapping[str, np.ndarray]) -> dict[str, int]:
    n = np.asarray(c["sim_time"], float) / np.asarray(c["sim_dt"], float)
    return dict(n_steps=math.ceil(float(np.max(n)) - 1e-9))


def make_params(
    c: Mapping[str, np.ndarray], static: Mapping[str, int] | None = None
) -> FourLinkImpulseParams:
    full = {p.name: np.asarray(c.get(p.name, p.default)) for p in PARAMS}
    static = dict(static or static_sizes(full))
    traced = {k: jnp.asarray(_BY_NAME[k].to_array(full[k])) for k in TRACED}
    offset = pose_offset(full)
    return FourLinkImpulseParams(**traced, pose_offset=offset, **static)


def four_link_impulse(params: FourLinkImpulseParams) -> dict[str, Array]:
    """Verdict, ZMP margin [m] and failure time [s] of one impulse configuration."""
    p = params
    model = fl.DEFAULT
    q_pose = reference_pose(p.com_height, model) + p.pose_offset
    v0 = fl.impulse_velocity(q_pose, p.impulse, model)
    zero = jnp.zeros((p.n_steps, 4))
    refs = (jnp.broadcast_to(q_pose, (p.n_steps, 4)), zero, zero)
    trace, q_end, _ = simulate_mfc(q_pose, v0, refs, p.kp, p.kd, p.sim_dt, model)
    com_end = fl.com(q_end, model)
    stable, margin, first = verdict(trace, q_end, q_pose, com_end[0], p.joint_tolerance)
    return dict(
        stable=stable,
        zmp_margin=margin,
        failure_time=jnp.where(first >= 0, first * p.sim_dt, jnp.inf),
        zmp_min=jnp.min(trace.zmp),
        zmp_max=jnp.max(trace.zmp),
        com_end_x=com_end[0],
        peak_ankle_momentum=jnp.max(jnp.abs(trace.ankle_momentum)),
        max_joint_error=jnp.max(jnp.abs(trace.q - q_pose)),
    )


SCENARIO = register(
    Scenario(
        name="four_link_impulse",
        doc=__doc__.splitlines()[0],
        params=PARAMS,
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
        make_params=make_params,
        static_sizes=static_sizes,
        max_devices=1,  # not checked sharded over CPU devices (the MPC scenarios hung)
    )
)
