"""MFC tracking of a Kajita reference through the CoM mapping (thesis §3.3.1, Fig. 3.5a–3.6; SPEC §3.5).

1. Desired ZMP: a step inside the support polygon, zmp_start → zmp_end at
   t = step_at (both inside the RoT [−0.04, 0.18] m about the ankle).
2. Reference CoM x(t) by Kajita's preview control at z_c = y_c
   (:mod:`zmpjax.control.preview`, sampling preview_T); between generator
   samples the exact jerk-input trajectory at the simulation step
   sim_dt = preview_T / sim_substeps. Planned ZMP p = x − (y_c/g) ẍ.
3. q_ref(t), q̇_ref, q̈_ref through the quadratic mapping
   (:mod:`zmpjax.models.poses`, variant ``mapping``: constant or counter-rotating
   upper body; optional ``pose_offset_1..4`` added to the reference pose).
4. MFC (eq. 3.8) from the mapped initial pose at rest, RK4 at sim_dt.

Metrics: CoM x RMS error and the max CoM height deviation vs the reference,
max |ξ − p| (actual vs planned ZMP) and max |ξ − p_desired|, ZMP overshoot
beyond the desired step, peak |L| of the ankle angular momentum, the counter
angular momentum (the CoM-centred angular momentum at the time of the
ankle-momentum peak, signed positive when it opposes L), smallest ZMP margin,
and the SPEC §3.4 verdict.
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
from zmpjax.control.preview import preview_gains, preview_reference
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT
from zmpjax.models.poses import make_mapping, map_com
from zmpjax.scenarios.base import Param, Scenario, register
from zmpjax.sim.four_link import (
    POSE_OFFSET_PARAMS,
    Trace,
    pose_offset,
    simulate_mfc,
    verdict,
)

MAPPINGS = ("constant", "counter")


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class FourLinkTrackingParams:
    com_height: Array
    zmp_start: Array
    zmp_end: Array
    step_at: Array
    mapping: Array  # code into MAPPINGS
    kp: Array
    kd: Array
    preview_T: Array
    preview_R: Array
    joint_tolerance: Array
    pose_offset: Array  # (4,) [rad]
    n_samples: int = field(default=600, metadata={"static": True})  # generator samples
    sim_substeps: int = field(default=5, metadata={"static": True})
    n_preview: int = field(default=320, metadata={"static": True})


PARAMS = (
    Param("com_height", "float", 0.7, "m", "CoM height y_c", low=0.55, high=0.85),
    Param("zmp_start", "float", 0.04, "m", "desired ZMP before the step", low=ROT[0], high=ROT[1]),
    Param("zmp_end", "float", 0.10, "m", "desired ZMP after the step", low=ROT[0], high=ROT[1]),
    Param("step_at", "float", 2.0, "s", "time of the ZMP step", low=0.0),
    Param("mapping", "category", "counter", "", "upper-body mapping variant", choices=MAPPINGS),
    Param("kp", "float", KP, "1/s^2", "MFC position gain", low=0.0, low_open=True),
    Param("kd", "float", KD, "1/s", "MFC velocity gain", low=0.0),
    Param("preview_T", "float", 0.005, "s", "generator sampling time", low=1e-3, high=0.02),
    Param("preview_R", "float", 1e-6, "", "preview control input weight", low=0.0, low_open=True),
    Param("preview_horizon", "float", 1.6, "s", "preview horizon", low=0.1, high=5.0),
    Param(
        "sim_substeps", "int", 5, "", "RK4 steps per generator sample", low=1, high=100, static=True
    ),
    Param("sim_time", "float", 4.0, "s", "simulated time", low=0.5, high=30.0),
    Param(
        "joint_tolerance", "float", 0.5, "rad", "final |q - q_ref| bound", low=0.0, low_open=True
    ),
    *POSE_OFFSET_PARAMS,
)
_BY_NAME = {p.name: p for p in PARAMS}
TRACED = tuple(
    f.name
    for f in fields(FourLinkTrackingParams)
    if not f.metadata.get("static") and f.name != "pose_offset"
)


def check(c: Mapping[str, np.ndarray]) -> None:
    if np.any(np.asarray(c["step_at"]) >= np.asarray(c["sim_time"])):
        raise ValueError("step_at must be smaller than sim_time")


def static_sizes(c: Mapping[str, np.ndarray]) -> dict[str, int]:
    T = np.asarray(c["preview_T"], float)
    subs = np.unique(np.asarray(c.get("sim_substeps", 5)))
    if subs.size != 1:
        raise ValueError("sim_substeps is static: one value per sweep group")
    return dict(
        n_samples=math.ceil(float(np.max(np.asarray(c["sim_time"], float) / T)) - 1e-9),
        sim_substeps=int(subs[0]),
        n_preview=int(np.max(np.round(np.asarray(c["preview_horizon"], float) / T))),
    )


def make_params(
    c: Mapping[str, np.ndarray], static: Mapping[str, int] | None = None
) -> FourLinkTrackingParams:
    full = {p.name: np.asarray(c.get(p.name, p.default)) for p in PARAMS}
    static = dict(static or static_sizes(full))
    traced = {
        k: jnp.asarray(_BY_NAME[k].to_array(np.atleast_1d(full[k])).reshape(np.shape(full[k])))
        for k in TRACED
    }
    offset = pose_offset(full)
    return FourLinkTrackingParams(**traced, pose_offset=offset, **static)


def reference(p: FourLinkTrackingParams):
    """Fine-grid reference: (x, ẋ, ẍ) each (n,), planned ZMP p (n,), desired ZMP (n,), dt ()."""
    T = p.preview_T
    t = jnp.arange(p.n_samples) * T
    p_des = jnp.where(t < p.step_at, p.zmp_start, p.zmp_end)
    gains = preview_gains(p.com_height, T, 1.0, 0.0, p.preview_R, p.n_preview, fl.GRAVITY)
    states, jerk = preview_reference(gains, p_des, p.com_height, T, fl.GRAVITY)
    dt = T / p.sim_substeps
    s = jnp.arange(p.sim_substeps) * dt  # offsets inside a generator sample
    x, v, a = states[:, 0:1], states[:, 1:2], states[:, 2:3]
    u = jerk[:, None]
    xs = (x + v * s + a * s**2 / 2 + u * s**3 / 6).ravel()
    vs = (v + a * s + u * s**2 / 2).ravel()
    as_ = (a + u * s).ravel()
    planned = xs - p.com_height / fl.GRAVITY * as_
    desired = jnp.repeat(p_des, p.sim_substeps)
    return xs, vs, as_, planned, desired, dt


def simulate(p: FourLinkTrackingParams, model: fl.FourLinkParams = fl.DEFAULT):
    """(trace, reference tuple, mapping, q_end) of one configuration."""
    mapping = make_mapping(p.com_height, p.mapping == 1, model, p.pose_offset)
    xs, vs, as_, planned, desired, dt = reference(p)
    refs = jax.vmap(lambda x, v, a: map_com(mapping, x, v, a))(xs, vs, as_)
    trace, q_end, _ = simulate_mfc(refs[0][0], refs[1][0], refs, p.kp, p.kd, dt, model)
    return trace, (xs, vs, as_, planned, desired), mapping, q_end


def metrics(
    p: FourLinkTrackingParams, trace: Trace, ref, q_end: Array, q_target: Array
) -> dict[str, Array]:
    xs, _, _, planned, desired = ref
    com_end_x = fl.com(q_end)[0]
    stable, margin, _ = verdict(trace, q_end, q_target, com_end_x, p.joint_tolerance)
    L, k = trace.ankle_momentum, trace.centroidal_momentum
    i = jnp.argmax(jnp.abs(L))
    lo, hi = jnp.minimum(p.zmp_start, p.zmp_end), jnp.maximum(p.zmp_start, p.zmp_end)
    return dict(
        stable=stable,
        com_rms_error=jnp.sqrt(jnp.mean((trace.com[:, 0] - xs) ** 2)),
        com_height_dev=jnp.max(jnp.abs(trace.com[:, 1] - p.com_height)),
        zmp_max_dev=jnp.max(jnp.abs(trace.zmp - planned)),
        zmp_max_dev_desired=jnp.max(jnp.abs(trace.zmp - desired)),
        zmp_overshoot=jnp.maximum(jnp.max(trace.zmp) - hi, lo - jnp.min(trace.zmp)),
        planned_overshoot=jnp.maximum(jnp.max(planned) - hi, lo - jnp.min(planned)),
        peak_ankle_momentum=jnp.abs(L[i]),
        counter_momentum=-jnp.sign(L[i]) * k[i],
        zmp_margin=margin,
    )


def four_link_tracking(params: FourLinkTrackingParams) -> dict[str, Array]:
    """Tracking metrics of one configuration (see module docstring)."""
    trace, ref, mapping, q_end = simulate(params)
    q_target = map_com(mapping, ref[0][-1])[0]
    return metrics(params, trace, ref, q_end, q_target)


SCENARIO = register(
    Scenario(
        name="four_link_tracking",
        doc=__doc__.splitlines()[0],
        params=PARAMS,
        metrics={
            "stable": "bool",
            "com_rms_error": "float",
            "com_height_dev": "float",
            "zmp_max_dev": "float",
            "zmp_max_dev_desired": "float",
            "zmp_overshoot": "float",
            "planned_overshoot": "float",
            "peak_ankle_momentum": "float",
            "counter_momentum": "float",
            "zmp_margin": "float",
        },
        run=four_link_tracking,
        make_params=make_params,
        static_sizes=static_sizes,
        check=check,
        max_devices=1,  # not checked sharded over CPU devices (the MPC scenarios hung)
    )
)
