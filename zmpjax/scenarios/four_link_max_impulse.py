"""Largest admissible impulse on the centre of body per controller (thesis §3.3.2, Fig. 3.8a; SPEC §3.5).

The robot stands at rest in the energy-optimised reference pose of CoM height
y_c (:func:`zmpjax.models.poses.reference_pose`, recomputed per height). A
horizontal impulse ``direction · p`` hits the torso CoM
(q̇ ← M⁻¹ J_c3ᵀ [p, 0], appendix C) and the ``controller`` holds the pose for
``sim_time`` (RK4 at ``sim_dt``):

* ``mfc``: model-based feedforward control (eq. 3.8, :mod:`zmpjax.control.mfc`);
* ``atr``: ankle torque reduction (eq. 3.10–3.11, :mod:`zmpjax.control.atr`);
* ``mpc``: model predictive control (eq. 3.12–3.25, :mod:`zmpjax.control.mpc`).

Stable means the SPEC §3.4 verdict of :func:`zmpjax.sim.four_link.verdict`
(ZMP inside the RoT at every step, CoM back inside the RoT and every joint
within ``joint_tolerance`` of the pose at the end, all finite), and for MPC
additionally every QP converged. ``max_impulse`` is found by bisection on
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
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from types import SimpleNamespace

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control import atr
from zmpjax.control.mfc import KD, KP, mfc_torque
from zmpjax.control.zmp_limit import max_single_support_impulse
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT
from zmpjax.models.poses import reference_pose
from zmpjax.scenarios.base import Param, Scenario, register
from zmpjax.sim.four_link import verdict

CONTROLLERS = ("mfc", "atr", "mpc")
MPC_TERMINALS = ("dare", "q")  # MPC terminal weight Q_N (zmpjax.control.mpc)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class MaxImpulseParams:
    com_height: Array
    direction: Array
    impulse_max: Array
    kp: Array
    kd: Array
    kp1: Array
    kd1: Array
    t_crit: Array
    mpc_q_angle: Array
    mpc_q_rate: Array
    mpc_r: Array
    mpc_zmp_margin: Array
    mpc_terminal: Array  # code into MPC_TERMINALS
    sim_dt: Array
    joint_tolerance: Array
    controller: str = field(default="mfc", metadata={"static": True})
    n_steps: int = field(default=2000, metadata={"static": True})
    n_bisect: int = field(default=11, metadata={"static": True})
    mpc_substeps: int = field(default=20, metadata={"static": True})  # T_s / sim_dt


POS = dict(low=0.0, low_open=True)
PARAMS = (
    Param(
        "controller",
        "category",
        "atr",
        "",
        "four-link controller",
        choices=CONTROLLERS,
        static=True,
    ),
    Param("com_height", "float", 0.7, "m", "CoM height y_c of the pose", low=0.55, high=0.85),
    Param("direction", "int", 1, "", "+1 forward (+x) or -1 backward push", low=-1, high=1),
    Param("impulse_max", "float", 150.0, "kg m/s", "upper end of the bisection", **POS),
    Param("resolution", "float", 0.1, "kg m/s", "bisection resolution", low=1e-3, high=10.0),
    Param("kp", "float", KP, "1/s^2", "MFC position gain", **POS),
    Param("kd", "float", KD, "1/s", "MFC velocity gain", low=0.0),
    Param("kp1", "float", atr.KP1, "1/s^2", "ATR pendulum PD position gain", **POS),
    Param("kd1", "float", atr.KD1, "1/s", "ATR pendulum PD velocity gain", low=0.0),
    Param("t_crit", "float", atr.T_CRIT, "s", "ATR zero-ankle-torque time", low=0.0, high=0.5),
    Param("mpc_q_angle", "float", 1e3, "", "MPC weight on angle errors", **POS),
    Param("mpc_q_rate", "float", 1e2, "", "MPC weight on rate errors", low=0.0),
    Param("mpc_r", "float", 1e-3, "", "MPC weight on torque deviations", **POS),
    Param("mpc_zmp_margin", "float", 1e-3, "m", "MPC RoT inset per side", low=0.0, high=0.05),
    Param(
        "mpc_terminal",
        "category",
        "dare",
        "",
        "MPC terminal weight: DARE cost-to-go or Q_N = Q",
        choices=MPC_TERMINALS,
    ),
    Param("sim_dt", "float", 0.001, "s", "RK4 step", low=1e-4, high=0.005),
    Param("sim_time", "float", 2.0, "s", "simulated time after the impulse", low=0.1, high=20.0),
    Param(
        "joint_tolerance", "float", 0.5, "rad", "final |q - q_pose| bound", low=0.0, low_open=True
    ),
)
_BY_NAME = {p.name: p for p in PARAMS}
_STATIC = tuple(f.name for f in fields(MaxImpulseParams) if f.metadata.get("static"))
TRACED = tuple(f.name for f in fields(MaxImpulseParams) if f.name not in _STATIC)


def check(c: Mapping[str, np.ndarray]) -> None:
    if np.any(np.asarray(c["direction"]) == 0):
        raise ValueError("four_link_max_impulse.direction must be +1 or -1, got 0")


def static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    ctrl = np.unique(np.asarray(c["controller"]))
    if ctrl.size != 1:
        raise ValueError("controller is static: one value per sweep group")
    n = np.asarray(c["sim_time"], float) / np.asarray(c["sim_dt"], float)
    ratio = np.asarray(c["impulse_max"], float) / np.asarray(c["resolution"], float)
    subs = np.unique(np.round(0.02 / np.asarray(c["sim_dt"], float)).astype(int))
    if ctrl[0] == "mpc" and (subs.size != 1 or not np.allclose(subs[0] * c["sim_dt"], 0.02)):
        raise ValueError("controller 'mpc' needs one sim_dt per sweep group dividing T_s = 0.02 s")
    return dict(
        controller=str(ctrl[0]),
        mpc_substeps=int(subs[0]),
        n_steps=math.ceil(float(np.max(n)) - 1e-9),
        n_bisect=max(1, math.ceil(math.log2(float(np.max(ratio))) - 1e-9)),
    )


def make_params(c: Mapping[str, np.ndarray], static: Mapping | None = None) -> MaxImpulseParams:
    full = {p.name: np.asarray(c.get(p.name, p.default)) for p in PARAMS}
    static = dict(static or static_sizes(full))
    traced = {k: jnp.asarray(_BY_NAME[k].to_array(full[k])) for k in TRACED}
    traced["direction"] = traced["direction"].astype(float)
    return MaxImpulseParams(**traced, **static)


# ----------------------------------------------------------------------------- rollouts

# controller(cstate, q, q̇) -> (τ (4,), cstate, ok ()); τ is held for n_sub RK4 steps
Controller = Callable[[object, Array, Array], tuple[Array, object, Array]]


def rollout(control: Controller, cstate0, q0: Array, v0: Array, n_outer: int, n_sub: int, dt):
    """Closed loop with the torque held for n_sub RK4 steps per control call.

    Returns (ZMP (n_outer·n_sub,) [m] per fine step, q_end, q̇_end, all_ok ()),
    the ZMP from the held torque and the state at the start of each fine step.
    """
    model = fl.DEFAULT
    m, g = fl.total_mass(model), model.gravity

    def fine(state, _):
        q, v, tau = state
        qdd = fl.forward_dynamics(q, v, tau, model)
        xi = tau[0] / (m * (g + fl.com_acceleration(q, v, qdd, model)[1]))
        q1, v1 = fl.rk4_step(q, v, tau, dt, model)
        return (q1, v1, tau), xi

    def outer(carry, _):
        q, v, cs, ok = carry
        tau, cs, ok_k = control(cs, q, v)
        (q, v, _), xi = jax.lax.scan(fine, (q, v, tau), None, length=n_sub)
        return (q, v, cs, ok & ok_k), xi

    (q, v, _, ok), xi = jax.lax.scan(outer, (q0, v0, cstate0, jnp.asarray(True)), None, n_outer)
    return xi.reshape(-1), q, v, ok


def _controller(p: MaxImpulseParams, q_pose: Array) -> tuple[Controller, object, int]:
    """(control function, initial controller state, RK4 steps per control call)."""
    zero = jnp.zeros(4)
    ref = (q_pose, zero, zero)
    if p.controller == "mfc":

        def control(cs, q, v):
            return mfc_torque(q, v, *ref, kp=p.kp, kd=p.kd), cs, jnp.asarray(True)

        return control, (), 1
    if p.controller == "atr":
        ctrl = atr.ATRController(kp=p.kp, kd=p.kd, kp1=p.kp1, kd1=p.kd1, t_crit=p.t_crit)

        def control(cs, q, v):
            tau, cs, _ = atr.atr_step(ctrl, cs, q, v, ref, p.sim_dt)
            return tau, cs, jnp.asarray(True)

        return control, atr.init_state(), 1
    if p.controller == "mpc":
        from zmpjax.control import mpc

        ctrl = mpc_controller(p)
        n_sub = p.mpc_substeps

        def control(cs, q, v):
            tau, cs, info = mpc.mpc_step(ctrl, cs, q, v, q_pose)
            return tau, cs, info.converged

        return control, mpc.init_state(ctrl), n_sub
    raise ValueError(f"unknown controller {p.controller!r}; allowed: {CONTROLLERS}")


def mpc_controller(p):
    """MPC controller from a params pytree with the ``mpc_*`` fields of :data:`PARAMS`."""
    from zmpjax.control import mpc

    return mpc.MPCController(
        q_angle=p.mpc_q_angle,
        q_rate=p.mpc_q_rate,
        r=p.mpc_r,
        zmp_margin=p.mpc_zmp_margin,
        terminal_dare=p.mpc_terminal == 0,
    )


def survives(p: MaxImpulseParams, impulse: Array, q_pose: Array | None = None) -> Array:
    """Stable () after a signed impulse [kg m/s] on the torso CoM (SPEC §3.4 verdict).

    q_pose: (4,) standing pose [rad] held by the controller; default the
    energy-optimised pose of ``p.com_height`` (pose optimisation passes its own).
    """
    model = fl.DEFAULT
    if q_pose is None:
        q_pose = reference_pose(p.com_height, model)
    v0 = fl.impulse_velocity(q_pose, impulse, model)
    control, cs0, n_sub = _controller(p, q_pose)
    xi, q_end, _, ok = rollout(control, cs0, q_pose, v0, p.n_steps // n_sub, n_sub, p.sim_dt)
    com_end = fl.com(q_end, model)
    stable, _, _ = verdict(SimpleNamespace(zmp=xi), q_end, q_pose, com_end[0], p.joint_tolerance)
    return stable & ok


def four_link_max_impulse(
    params: MaxImpulseParams, q_pose: Array | None = None
) -> dict[str, Array]:
    """Largest admissible impulse [kg m/s] (bisection) and the cart-on-table value.

    q_pose: optional (4,) standing pose [rad] (default: energy-optimised at ``com_height``).
    """
    p = params
    if q_pose is None:
        q_pose = reference_pose(p.com_height, fl.DEFAULT)

    def bisect(_, bracket):
        lo, hi = bracket
        mid = 0.5 * (lo + hi)
        ok = survives(p, p.direction * mid, q_pose)
        return jnp.where(ok, mid, lo), jnp.where(ok, hi, mid)

    zero = jnp.zeros_like(p.impulse_max)
    lo, hi = jax.lax.fori_loop(0, p.n_bisect, bisect, (zero, p.impulse_max))
    x0 = fl.com(q_pose, fl.DEFAULT)[0]
    cart = max_single_support_impulse(p.com_height, ROT[0], ROT[1], fl.total_mass(fl.DEFAULT), x0)
    return dict(
        max_impulse=lo,
        cart_max_impulse=cart,
        saturated=lo >= p.impulse_max - (hi - lo) * 1.5,
        bracket_width=hi - lo,
    )


SCENARIO = register(
    Scenario(
        name="four_link_max_impulse",
        doc=__doc__.splitlines()[0],
        params=PARAMS,
        metrics={
            "max_impulse": "float",
            "cart_max_impulse": "float",
            "saturated": "bool",
            "bracket_width": "float",
        },
        run=four_link_max_impulse,
        make_params=make_params,
        static_sizes=static_sizes,
        check=check,
        tile=32,  # vmapped MPC rollouts over >= 1024 lanes hung (XLA:CPU); tiles of 32 run
        max_devices=1,  # sharded over 2 CPU devices the MPC's qpax loops hung (XLA:CPU)
    )
)
