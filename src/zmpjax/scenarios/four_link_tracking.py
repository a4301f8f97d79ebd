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
4. ``controller`` MFC (eq. 3.8) or MPC (eq. 3.12–3.25, the reference windows of
   :func:`zmpjax.sim.four_link.mpc_window`) from the mapped initial pose at
   rest, RK4 at sim_dt (:func:`zmpjax.sim.four_link.rollout`).

Metrics: CoM x RMS error and the max CoM height deviation vs the reference;
the CoM x RMS error vs the CoM of q_ref (``com_rms_error_mapped``: what the
controller is asked to track) and the mapping's own CoM x RMS error
(``mapping_rms_error``: CoM of q_ref vs the reference); max |ξ − p| (actual
vs planned ZMP) and max |ξ − p_desired|, ZMP overshoot beyond the desired step, peak |L| of the ankle angular momentum, the counter
angular momentum (the CoM-centred angular momentum at the time of the
ankle-momentum peak, signed positive when it opposes L), smallest ZMP margin,
and the SPEC §3.4 verdict (for MPC also every QP converged). ``record``: the
time series of one configuration with its metrics (Fig. 3.5, 3.6).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.preview import preview_gains, preview_reference
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT
from zmpjax.models.poses import make_mapping, map_com
from zmpjax.params import group, param, static_field
from zmpjax.scenarios.base import Scenario, register
from zmpjax.sim.four_link import (
    CONTROLLERS,
    ControlTuning,
    PoseOffset,
    Rollout,
    choices,
    control_static,
    make_controller,
    moving_reference,
    own_steps,
    rollout,
    verdict,
)
from zmpjax.sim.four_link_reference import MAPPINGS, MappingVariant, mapped


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class FourLinkTrackingParams:
    """Parameters of one tracking run (module docstring); columns as the field names,
    the controller gains as :class:`~zmpjax.sim.four_link.ControlTuning`, the pose
    offsets as :class:`~zmpjax.sim.four_link.PoseOffset`."""

    controller: str = param(
        "mfc", "", "four-link controller", choices=choices(moving=True, builtin=True), static=True
    )
    com_height: Array = param(0.7, "m", "CoM height y_c", low=0.55, high=0.85)
    zmp_start: Array = param(0.04, "m", "desired ZMP before the step", low=ROT[0], high=ROT[1])
    zmp_end: Array = param(0.10, "m", "desired ZMP after the step", low=ROT[0], high=ROT[1])
    step_at: Array = param(2.0, "s", "time of the ZMP step", low=0.0)
    mapping: Array = param("counter", "", "upper-body mapping variant", choices=MAPPINGS)
    control: ControlTuning = group(ControlTuning)
    preview_T: Array = param(0.005, "s", "generator sampling time", low=1e-3, high=0.02)
    preview_R: Array = param(1e-6, "", "preview control input weight", low=0.0, low_open=True)
    preview_horizon: Array = param(1.6, "s", "preview horizon", low=0.1, high=5.0)
    sim_substeps: int = param(5, "", "RK4 steps per generator sample", low=1, high=100, static=True)
    sim_time: Array = param(4.0, "s", "simulated time", low=0.5, high=30.0)
    joint_tolerance: Array = param(0.5, "rad", "final |q - q_ref| bound", low=0.0, low_open=True)
    pose: PoseOffset = group(PoseOffset)
    n_samples: int = static_field(600)  # generator samples
    n_preview: int = static_field(320)
    mpc_substeps: int = static_field(20)


def check(c: Mapping[str, np.ndarray]) -> None:
    """Reject a ZMP step at or after the end of the run (ValueError naming it)."""
    if np.any(np.asarray(c["step_at"]) >= np.asarray(c["sim_time"])):
        raise ValueError("step_at must be smaller than sim_time")


def static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    """Static fields fitting every configuration of columns c: generator samples, RK4
    steps per sample, preview length, the controller's."""
    T = np.asarray(c["preview_T"], float)
    subs = np.unique(np.asarray(c.get("sim_substeps", 5)))
    if subs.size != 1:
        raise ValueError("sim_substeps is static: one value per sweep group")
    n_samples = math.ceil(float(np.max(np.asarray(c["sim_time"], float) / T)) - 1e-9)
    control = control_static(c, choices(moving=True), T / subs[0])
    if (n_samples * int(subs[0])) % control["mpc_substeps"]:  # a controller holding its torque
        raise ValueError(
            f"controller {control['controller']!r} needs sim_time a multiple of T_s = "
            f"{control['mpc_ts']:g} s"
        )
    return dict(
        control,
        n_samples=n_samples,
        sim_substeps=int(subs[0]),
        n_preview=int(np.max(np.round(np.asarray(c["preview_horizon"], float) / T))),
    )


def reference(p: FourLinkTrackingParams, gravity: Array):
    """Fine-grid reference: (x, ẋ, ẍ) each (n,), planned ZMP p (n,), desired ZMP (n,), dt ();
    gravity g [m/s²] (the model's). Preview weights Qe = 1, Qx = 0 (SPEC §2.1)."""
    T = p.preview_T
    t = jnp.arange(p.n_samples) * T
    p_des = jnp.where(t < p.step_at, p.zmp_start, p.zmp_end)
    gains = preview_gains(p.com_height, T, 1.0, 0.0, p.preview_R, p.n_preview, gravity)
    # n_preview fits the batch's longest horizon: this run's own ends at preview_horizon
    own = jnp.arange(p.n_preview) < jnp.round(p.preview_horizon / T)
    gains = type(gains)(Gi=gains.Gi, Gx=gains.Gx, Gp=jnp.where(own, gains.Gp, 0.0))
    states, jerk = preview_reference(gains, p_des, p.com_height, T, gravity)
    dt = T / p.sim_substeps
    s = jnp.arange(p.sim_substeps) * dt  # offsets inside a generator sample
    x, v, a = states[:, 0:1], states[:, 1:2], states[:, 2:3]
    u = jerk[:, None]
    xs = (x + v * s + a * s**2 / 2 + u * s**3 / 6).ravel()
    vs = (v + a * s + u * s**2 / 2).ravel()
    as_ = (a + u * s).ravel()
    planned = xs - p.com_height / gravity * as_
    desired = jnp.repeat(p_des, p.sim_substeps)
    return xs, vs, as_, planned, desired, dt


def simulate(p: FourLinkTrackingParams, model: fl.FourLinkParams):
    """(rollout with its trace, reference (x, ẋ, ẍ, planned, desired, x of the CoM of
    q_ref), mapping, dt) of the robot ``model``; the grid fits the batch's longest run, a
    shorter one ends at its own sim_time (``Rollout.active``)."""
    mapping = make_mapping(
        p.com_height, p.mapping == MappingVariant.COUNTER, model, p.pose.vector()
    )
    xs, vs, as_, planned, desired, dt = reference(p, model.gravity)
    refs = mapped(mapping, xs, vs, as_)
    ctrl, n_hold = make_controller(p.controller, p.control, dt, p.mpc_substeps, model)
    ref_at, n = moving_reference(p.controller, ctrl, refs, n_hold, model)
    x0 = (refs[0][0], refs[1][0])
    own = own_steps(p.sim_time, p.preview_T) * p.sim_substeps // n_hold  # ⌊⌋ as n
    run = rollout(
        CONTROLLERS[p.controller], ctrl, x0, ref_at, n, n_hold, dt, model, True, n_active=own
    )
    com_mapped = jax.vmap(lambda q: fl.com(q, model)[0])(refs[0])
    return run, (xs, vs, as_, planned, desired, com_mapped), mapping, dt


def _end(run: Rollout) -> Array:
    """() int: the index of the run's last RK4 step (the batch's grid fits its longest)."""
    return jnp.sum(run.active) - 1


def metrics(
    p: FourLinkTrackingParams, run: Rollout, ref, q_target: Array, model: fl.FourLinkParams
) -> dict[str, Array]:
    """Tracking metrics (module docstring) of a recorded rollout of ``model`` against ref
    (x, ẋ, ẍ, planned, desired, CoM x of q_ref), q_target (4,) the final joint
    reference [rad], over the run's own steps (``run.active``)."""
    trace, q_end, on = run.trace, run.q_end, run.active
    xs, _, _, planned, desired, com_mapped = ref
    com_end_x = fl.com(q_end, model)[0]
    stable, margin, _ = verdict(trace.zmp, q_end, q_target, com_end_x, p.joint_tolerance, mask=on)
    L, k = trace.ankle_momentum, trace.centroidal_momentum
    i = jnp.argmax(jnp.where(on, jnp.abs(L), -1.0))
    lo, hi = jnp.minimum(p.zmp_start, p.zmp_end), jnp.maximum(p.zmp_start, p.zmp_end)

    def rms(d):
        # the plain mean where the run fills the grid (as before the masking, to the bit:
        # a reduction over the masked array may sum in another order)
        own = jnp.sum(jnp.where(on, d**2, 0.0)) / jnp.sum(on)
        return jnp.sqrt(jnp.where(jnp.all(on), jnp.mean(d**2), own))

    def peak(d):
        return jnp.max(jnp.where(on, d, -jnp.inf))

    return dict(
        stable=stable & run.converged,
        com_rms_error=rms(trace.com[:, 0] - xs),
        com_rms_error_mapped=rms(trace.com[:, 0] - com_mapped),
        mapping_rms_error=rms(com_mapped - xs),
        com_height_dev=peak(jnp.abs(trace.com[:, 1] - p.com_height)),
        zmp_max_dev=peak(jnp.abs(trace.zmp - planned)),
        zmp_max_dev_desired=peak(jnp.abs(trace.zmp - desired)),
        zmp_overshoot=jnp.maximum(peak(trace.zmp) - hi, lo + peak(-trace.zmp)),
        planned_overshoot=jnp.maximum(peak(planned) - hi, lo + peak(-planned)),
        peak_ankle_momentum=jnp.abs(L[i]),
        counter_momentum=-jnp.sign(L[i]) * k[i],
        zmp_margin=margin,
    )


def four_link_tracking(params: FourLinkTrackingParams) -> dict[str, Array]:
    """Tracking metrics of one configuration (see module docstring)."""
    run, ref, mapping, _ = simulate(params, fl.DEFAULT)
    q_target = map_com(mapping, ref[0][_end(run)])[0]
    return metrics(params, run, ref, q_target, fl.DEFAULT)


def record(params: FourLinkTrackingParams) -> dict[str, Array]:
    """Time series of one configuration and its metrics: t (n,) [s]; reference com_ref,
    planned, desired (n,) [m]; com (n, 2) [m], zmp (n,) [m], ankle_momentum,
    centroidal_momentum (n,) [kg m²/s]; and every metric of :func:`four_link_tracking`."""
    run, ref, mapping, dt = simulate(params, fl.DEFAULT)
    q_target = map_com(mapping, ref[0][_end(run)])[0]
    xs, _, _, planned, desired, _ = ref
    return dict(
        metrics(params, run, ref, q_target, fl.DEFAULT),
        t=jnp.arange(xs.shape[0]) * dt,
        com_ref=xs,
        planned=planned,
        desired=desired,
        com=run.trace.com,
        zmp=run.zmp,
        ankle_momentum=run.trace.ankle_momentum,
        centroidal_momentum=run.trace.centroidal_momentum,
    )


SCENARIO = register(
    Scenario.from_params(
        FourLinkTrackingParams,
        static_sizes,
        name="four_link_tracking",
        doc=__doc__.splitlines()[0],
        metrics={
            "stable": "bool",
            "com_rms_error": "float",
            "com_rms_error_mapped": "float",
            "mapping_rms_error": "float",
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
        record=record,
        accepts=lambda spec: spec.moving,  # a moving joint reference: not ATR
        check=check,
    )
)
make_params = SCENARIO.make_params
