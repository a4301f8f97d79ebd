"""Four-link basin of attraction over the initial CoM state (thesis §3.3.1, Fig. 3.7; SPEC §3.5).

For an initial CoM state (x0, ẋ0) (x about the ankle, the RoT is [−0.04, 0.18] m):

1. **Cart-on-table reference**: the cart (mass m_tot, height y_c) under the
   combined LQR / ZMP-limit controller (:mod:`zmpjax.control.combined`, the
   ``region`` LQR basin with the 20 % margin, RoT [−0.04, 0.18] m) standing at
   the reference pose's CoM x_c = 0.07 m, started at (x0, ẋ0); exact ZOH at
   ``sim_dt``. Its trajectory (x, ẋ, ẍ = F/m) is the CoM reference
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
   :func:`zmpjax.sim.four_link.simulate_mpc`, u_ref the
   inverse-dynamics torque of the reference).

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
from dataclasses import dataclass, field, fields
from types import SimpleNamespace

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.combined import CombinedController, combined_control
from zmpjax.control.lqr import lqr_gains
from zmpjax.control.zmp_limit import in_zmp_limit_basin
from zmpjax.models import four_link as fl
from zmpjax.models.cart_table import zoh_step
from zmpjax.models.four_link import ROT, ROT_CENTRE
from zmpjax.models.poses import make_mapping, map_com
from zmpjax.scenarios import four_link_max_impulse as mi
from zmpjax.scenarios.base import Param, Scenario, register
from zmpjax.scenarios.four_link_tracking import MAPPINGS
from zmpjax.sim.four_link import simulate_mfc, simulate_mpc, verdict

CONTROLLERS = ("mfc", "mpc")
LQR_MARGIN = 0.2  # thesis Fig. 2.6b: LQR on the RoT reduced by 20 %
ZMP_TOLERANCE = 1e-6  # m, cart ZMP check (as cart_single_support)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class BasinParams:
    com_height: Array
    x0: Array
    v0: Array
    mapping: Array  # code into MAPPINGS
    kp: Array
    kd: Array
    mpc_q_angle: Array
    mpc_q_rate: Array
    mpc_r: Array
    mpc_zmp_margin: Array
    mpc_terminal: Array
    sim_dt: Array
    joint_tolerance: Array
    controller: str = field(default="mfc", metadata={"static": True})
    n_steps: int = field(default=2500, metadata={"static": True})
    mpc_substeps: int = field(default=20, metadata={"static": True})


_SHARED = (
    "kp",
    "kd",
    "mpc_q_angle",
    "mpc_q_rate",
    "mpc_r",
    "mpc_zmp_margin",
    "mpc_terminal",
    "sim_dt",
    "joint_tolerance",
)
PARAMS = (
    Param(
        "controller",
        "category",
        "mfc",
        "",
        "four-link controller",
        choices=CONTROLLERS,
        static=True,
    ),
    Param("com_height", "float", 0.7, "m", "CoM height y_c", low=0.55, high=0.85),
    Param("x0", "float", 0.07, "m", "initial CoM x about the ankle", low=-0.5, high=0.6),
    Param("v0", "float", 0.0, "m/s", "initial CoM velocity", low=-3.0, high=3.0),
    Param("mapping", "category", "counter", "", "upper-body mapping variant", choices=MAPPINGS),
    *(mi._BY_NAME[k] for k in _SHARED),
    Param("sim_time", "float", 2.5, "s", "simulated time", low=0.1, high=20.0),
)
_BY_NAME = {p.name: p for p in PARAMS}
_STATIC = tuple(f.name for f in fields(BasinParams) if f.metadata.get("static"))
TRACED = tuple(f.name for f in fields(BasinParams) if f.name not in _STATIC)


def static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    ctrl = np.unique(np.asarray(c["controller"]))
    if ctrl.size != 1:
        raise ValueError("controller is static: one value per sweep group")
    dt = np.asarray(c["sim_dt"], float)
    subs = np.unique(np.round(0.02 / dt).astype(int))
    if ctrl[0] == "mpc" and (subs.size != 1 or not np.allclose(subs[0] * dt, 0.02)):
        raise ValueError("controller 'mpc' needs one sim_dt per sweep group dividing T_s = 0.02 s")
    n = math.ceil(float(np.max(np.asarray(c["sim_time"], float) / dt)) - 1e-9)
    sub = int(subs[0]) if ctrl[0] == "mpc" else 1
    return dict(controller=str(ctrl[0]), n_steps=sub * math.ceil(n / sub), mpc_substeps=sub)


def make_params(c: Mapping[str, np.ndarray], static: Mapping | None = None) -> BasinParams:
    full = {p.name: np.asarray(c.get(p.name, p.default)) for p in PARAMS}
    static = dict(static or static_sizes(full))
    traced = {
        k: jnp.asarray(_BY_NAME[k].to_array(np.atleast_1d(full[k])).reshape(np.shape(full[k])))
        for k in TRACED
    }
    return BasinParams(**traced, **static)


def cart_controller(com_height: Array, mass: Array) -> CombinedController:
    """The combined controller of the cart on the four-link RoT (region basin, 20 % margin)."""
    Kp, Kd = lqr_gains(mass)
    r = 0.5 * (ROT[1] - ROT[0])
    return CombinedController(
        mass, com_height, Kp, Kd, (1 - LQR_MARGIN) * r, LQR_MARGIN * r, True, fl.GRAVITY
    )


def cart_reference(p: BasinParams, x_c: Array):
    """Cart closed loop from (x0, v0) to standing at x_c: (x, ẋ, ẍ, ZMP), each (n_steps,)."""
    mass = fl.total_mass(fl.DEFAULT)
    ctrl = cart_controller(p.com_height, mass)
    zero = jnp.zeros_like(x_c)

    def step(state, _):
        x, v = state
        force, _, zmp = combined_control(ctrl, x, v, x_c, zero, zero, ROT[0], ROT[1])
        return zoh_step(x, v, force, mass, p.sim_dt), (x, v, force / mass, zmp)

    _, (x, v, a, zmp) = jax.lax.scan(step, (p.x0 + zero, p.v0 + zero), None, length=p.n_steps)
    return x, v, a, zmp


def simulate(p: BasinParams):
    """(trace, q_end, all QPs ok, cart (x, ẋ, ẍ, ZMP), mapping) of one configuration."""
    model = fl.DEFAULT
    mapping = make_mapping(p.com_height, p.mapping == 1, model)
    cart = cart_reference(p, mapping.x0)
    refs = jax.vmap(lambda x, v, a: map_com(mapping, x, v, a))(*cart[:3])
    q0, v0 = refs[0][0], refs[1][0]
    if p.controller == "mfc":
        trace, q_end, _ = simulate_mfc(q0, v0, refs, p.kp, p.kd, p.sim_dt, model)
        ok = jnp.asarray(True)
    elif p.controller == "mpc":
        ctrl = mi.mpc_controller(p)
        trace, q_end, _, ok = simulate_mpc(q0, v0, refs, ctrl, p.mpc_substeps, p.sim_dt, model)
    else:
        raise ValueError(f"unknown controller {p.controller!r}; allowed: {CONTROLLERS}")
    return trace, q_end, ok, cart, mapping


def four_link_basin(params: BasinParams) -> dict[str, Array]:
    """Four-link and cart verdicts of one initial CoM state (see module docstring)."""
    p = params
    trace, q_end, ok, (x, _, _, cart_zmp), mapping = simulate(p)
    q_target = map_com(mapping, x[-1])[0]
    com_end_x = fl.com(q_end)[0]
    stable, margin, _ = verdict(trace, q_end, q_target, com_end_x, p.joint_tolerance)
    # the end-state part of the verdict alone (ZMP test replaced by finiteness), so that the
    # verdict at a ZMP tolerance is end_ok & (zmp_margin >= -tolerance), from the dataset
    finite_zmp = SimpleNamespace(zmp=jnp.where(jnp.isfinite(trace.zmp), ROT_CENTRE, jnp.nan))
    end_ok, _, _ = verdict(finite_zmp, q_end, q_target, com_end_x, p.joint_tolerance)
    cart_margin = jnp.min(jnp.minimum(cart_zmp - ROT[0], ROT[1] - cart_zmp))
    r = 0.5 * (ROT[1] - ROT[0])
    q0 = trace.q[0]
    return dict(
        stable=stable & ok,
        qp_ok=ok,
        end_ok=end_ok & ok,
        zmp_margin=margin,
        cart_stable=(cart_margin >= -ZMP_TOLERANCE) & (jnp.abs(x[-1] - mapping.x0) <= r),
        cart_basin=in_zmp_limit_basin(p.x0 - mapping.x0, p.v0, p.com_height, -r, r),
        com_x0=fl.com(q0)[0],
        com_v0=fl.com_velocity(q0, trace.q_dot[0])[0],
        com_max_error=jnp.max(jnp.abs(trace.com[:, 0] - x)),
    )


SCENARIO = register(
    Scenario(
        name="four_link_basin",
        doc=__doc__.splitlines()[0],
        params=PARAMS,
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
        make_params=make_params,
        static_sizes=static_sizes,
        tile=32,  # vmapped MPC rollouts over >= 1024 lanes hung (XLA:CPU); tiles of 32 run
        max_devices=1,  # sharded over 2 CPU devices the MPC's qpax loops hung (XLA:CPU)
    )
)
