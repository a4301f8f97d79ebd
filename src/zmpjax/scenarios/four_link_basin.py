"""Four-link basin of attraction over the initial CoM state (thesis §3.3.1, Fig. 3.7; SPEC §3.5).

For an initial CoM state (x0, ẋ0) (x about the ankle, the RoT is [−0.04, 0.18] m):

1. **Cart-on-table reference** (:func:`zmpjax.sim.four_link_reference.cart_reference`):
   the cart (mass m_tot, height y_c) under the combined LQR / ZMP-limit
   controller (the ``region`` LQR basin with the 20 % margin, RoT
   [−0.04, 0.18] m) standing at the reference pose's CoM x_c = 0.07 m, started
   at (x0, ẋ0); exact ZOH at ``sim_dt``. Its trajectory (x, ẋ, ẍ = F/m) is the CoM reference
   (thesis: "from the cart-on-table analysis the CoM trajectory for any
   initial state is known"). ``cart_stable``: its ZMP stays inside the RoT
   (to 1e-6 m) and its CoM ends inside the RoT; ``cart_basin``: the closed-form
   basin of the combined controller, the ZMP-limit basin (eq. 2.25)
   ω(ξ_neg − x) < ẋ < ω(ξ_pos − x), which contains the LQR basin.
2. **Mapping**: (q_ref, q̇_ref, q̈_ref)(t) from the CoM reference through the
   quadratic mapping (eq. 3.5–3.6, variant ``mapping``); the robot starts at
   q_ref(0), q̇_ref(0) ("their initial state is set to coincide with the
   mapped CoM initial state"). Outside the RoT the parabolas are
   extrapolated: the thesis's "kinematic constraints induced by the mapping".
3. **Controller** ``mfc`` (eq. 3.8, RK4 at sim_dt) or ``mpc`` (eq. 3.12–3.25,
   the reference windows of :func:`zmpjax.sim.four_link.mpc_window`, u_ref the
   inverse-dynamics torque of the reference), in :func:`zmpjax.sim.four_link.rollout`.

``stable``: the SPEC §3.4 verdict (ZMP inside the RoT at every step, CoM back
inside the RoT and every joint within ``joint_tolerance`` of the mapped final
reference at the end, finite), for MPC also every QP converged (``qp_ok``);
``end_ok`` is its end-state part alone, so that the verdict with a ZMP
tolerance τ (e.g. the 1 cm heel margin between the RoT and the foot) is
``end_ok & (zmp_margin >= −τ)``, from the dataset.
``com_x0``/``com_v0``: the four-link's actual initial CoM state (the mapping
reproduces x only approximately away from its three poses).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.combined import LQRTuning
from zmpjax.control.zmp_limit import in_zmp_limit_basin
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT, ROT_CENTRE
from zmpjax.models.poses import make_mapping, map_com
from zmpjax.params import group, param, static_field
from zmpjax.scenarios.base import Scenario, register
from zmpjax.sim.four_link import (
    CONTROLLERS,
    ControlTuning,
    choices,
    control_static,
    make_controller,
    moving_reference,
    own_steps,
    rollout,
    verdict,
)
from zmpjax.sim.four_link_reference import MAPPINGS, MappingVariant, cart_reference, mapped

ZMP_TOLERANCE = 1e-6  # m, cart ZMP check (as cart_single_support)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class BasinParams:
    """Parameters of one initial CoM state (module docstring); columns as the field
    names, the controller gains as :class:`~zmpjax.sim.four_link.ControlTuning`."""

    controller: str = param(
        "mfc", "", "four-link controller", choices=choices(moving=True, builtin=True), static=True
    )
    com_height: Array = param(0.7, "m", "CoM height y_c", low=0.55, high=0.85)
    x0: Array = param(0.07, "m", "initial CoM x about the ankle", low=-0.5, high=0.6)
    v0: Array = param(0.0, "m/s", "initial CoM velocity", low=-3.0, high=3.0)
    mapping: Array = param("counter", "", "upper-body mapping variant", choices=MAPPINGS)
    control: ControlTuning = group(ControlTuning)
    sim_dt: Array = param(0.001, "s", "RK4 step", low=1e-4, high=0.005)
    joint_tolerance: Array = param(0.5, "rad", "final |q - q_pose| bound", low=0.0, low_open=True)
    sim_time: Array = param(2.5, "s", "simulated time", low=0.1, high=20.0)
    n_steps: int = static_field(2500)
    mpc_substeps: int = static_field(20)


def static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    """Static fields fitting every configuration of columns c: the controller's
    (:func:`~zmpjax.sim.four_link.control_static`) and the RK4 steps (a multiple of the
    RK4 steps per control sample)."""
    out = control_static(c, choices(moving=True), c["sim_dt"])
    dt = np.asarray(c["sim_dt"], float)
    n = math.ceil(float(np.max(np.asarray(c["sim_time"], float) / dt)) - 1e-9)
    sub = out["mpc_substeps"]  # the RK4 steps per control sample (1 but for MPC)
    return dict(out, n_steps=sub * math.ceil(n / sub), mpc_substeps=sub)


def simulate(p: BasinParams, record: bool = False):
    """(rollout, cart (x, ẋ, ẍ, ZMP) each (n_steps,), mapping, index of the run's last
    RK4 step) of one configuration (n_steps fits the batch's longest run; a shorter
    one ends at its own sim_time)."""
    model = fl.DEFAULT
    mapping = make_mapping(p.com_height, p.mapping == MappingVariant.COUNTER, model)
    cart = cart_reference(
        model, LQRTuning(), p.com_height, p.x0, p.v0, mapping.x0, p.sim_dt, p.n_steps
    )
    refs = mapped(mapping, *cart[:3])
    ctrl, n_hold = make_controller(p.controller, p.control, p.sim_dt, p.mpc_substeps, model)
    reference, n_samples = moving_reference(p.controller, ctrl, refs, n_hold, model)
    x0 = (refs[0][0], refs[1][0])
    n_active = -(-own_steps(p.sim_time, p.sim_dt) // n_hold)  # ⌈⌉ as static_sizes
    run = rollout(
        CONTROLLERS[p.controller],
        ctrl,
        x0,
        reference,
        n_samples,
        n_hold,
        p.sim_dt,
        model,
        record,
        n_active=n_active,
    )
    return run, cart, mapping, n_active * n_hold - 1


def four_link_basin(params: BasinParams) -> dict[str, Array]:
    """Four-link and cart verdicts of one initial CoM state (see module docstring)."""
    p = params
    run, (x, _, _, cart_zmp), mapping, last = simulate(p, record=True)
    trace, q_end, ok, on = run.trace, run.q_end, run.converged, run.active
    q_target = map_com(mapping, x[last])[0]
    com_end_x = fl.com(q_end, fl.DEFAULT)[0]
    stable, margin, _ = verdict(trace.zmp, q_end, q_target, com_end_x, p.joint_tolerance, mask=on)
    # the end-state part of the verdict alone (ZMP test replaced by finiteness), so that the
    # verdict at a ZMP tolerance is end_ok & (zmp_margin >= -tolerance), from the dataset
    finite_zmp = jnp.where(jnp.isfinite(trace.zmp), ROT_CENTRE, jnp.nan)
    end_ok, _, _ = verdict(finite_zmp, q_end, q_target, com_end_x, p.joint_tolerance, mask=on)
    cart_margin = jnp.min(jnp.where(on, jnp.minimum(cart_zmp - ROT[0], ROT[1] - cart_zmp), jnp.inf))
    r = 0.5 * (ROT[1] - ROT[0])
    q0 = trace.q[0]
    return dict(
        stable=stable & ok,
        qp_ok=ok,
        end_ok=end_ok & ok,
        zmp_margin=margin,
        cart_stable=(cart_margin >= -ZMP_TOLERANCE) & (jnp.abs(x[last] - mapping.x0) <= r),
        cart_basin=in_zmp_limit_basin(
            p.x0 - mapping.x0, p.v0, p.com_height, -r, r, fl.DEFAULT.gravity
        ),
        com_x0=fl.com(q0, fl.DEFAULT)[0],
        com_v0=fl.com_velocity(q0, trace.q_dot[0], fl.DEFAULT)[0],
        com_max_error=jnp.max(jnp.where(on, jnp.abs(trace.com[:, 0] - x), 0.0)),
    )


def record(params: BasinParams) -> dict[str, Array]:
    """Time series of one configuration for figures: t (n,) [s]; the cart reference
    cart_x, cart_v, cart_a, cart_zmp (n,); the four-link com (n, 2) [m], zmp (n,) [m],
    q (n, 4) [rad]; q_end, q_target (4,) [rad]; stable () (the scenario's verdict)."""
    p = params
    run, cart, mapping, last = simulate(p, record=True)
    q_target = map_com(mapping, cart[0][last])[0]
    com_end_x = fl.com(run.q_end, fl.DEFAULT)[0]
    stable, _, _ = verdict(
        run.zmp, run.q_end, q_target, com_end_x, p.joint_tolerance, mask=run.active
    )
    return dict(
        t=jnp.arange(p.n_steps) * p.sim_dt,
        cart_x=cart[0],
        cart_v=cart[1],
        cart_a=cart[2],
        cart_zmp=cart[3],
        com=run.trace.com,
        zmp=run.zmp,
        q=run.trace.q,
        q_end=run.q_end,
        q_target=q_target,
        stable=stable & run.converged,
    )


SCENARIO = register(
    Scenario.from_params(
        BasinParams,
        static_sizes,
        name="four_link_basin",
        doc=__doc__.splitlines()[0],
        metrics={
            "stable": "bool",
            "qp_ok": "bool",
            "end_ok": "bool",
            "zmp_margin": "float",
            "cart_stable": "bool",
            "cart_basin": "bool",
            "com_x0": "float",
            "com_v0": "float",
            "com_max_error": "float",
        },
        run=four_link_basin,
        record=record,
        accepts=lambda spec: spec.moving,  # a moving joint reference: not ATR
        tile=32,  # vmapped MPC rollouts over >= 1024 lanes hung (XLA:CPU); tiles of 32 run
    )
)
make_params = SCENARIO.make_params
