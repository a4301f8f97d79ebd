"""Shared closed-loop simulation of the four-link robot under MFC (SPEC §3.4).

RK4 at ``dt`` with the MFC torque held over each step; per step the ZMP
ξ = τ1/F_GRF (F_GRF from the same q̈ as the first RK4 stage), CoM, ankle and
centroidal angular momentum are recorded. The stability verdict of SPEC §3.4:
ZMP inside the RoT at every step, CoM x back inside the RoT at the end, and
every joint within ``joint_tolerance`` of its final reference.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.mfc import mfc_torque
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT, FourLinkParams
from zmpjax.scenarios.base import Param


class Trace(NamedTuple):
    """Per-step records, each with leading axis n_steps (state *before* the step)."""

    q: Array  # (n, 4)
    q_dot: Array  # (n, 4)
    tau: Array  # (n, 4)
    zmp: Array  # (n,)
    com: Array  # (n, 2)
    ankle_momentum: Array  # (n,)
    centroidal_momentum: Array  # (n,)


def simulate_mfc(
    q0: Array,
    q_dot0: Array,
    refs: tuple[Array, Array, Array],
    kp: Array,
    kd: Array,
    dt: Array,
    params: FourLinkParams,
) -> tuple[Trace, Array, Array]:
    """MFC tracking of refs = (q_ref, q̇_ref, q̈_ref), each (n, 4); returns
    (trace, q_end (4,), q̇_end (4,))."""

    def body(state, ref):
        q, v = state
        tau = mfc_torque(q, v, *ref, kp=kp, kd=kd, params=params)
        qdd = fl.forward_dynamics(q, v, tau, params)
        ydd = fl.com_acceleration(q, v, qdd, params)[1]
        xi = tau[0] / (fl.total_mass(params) * (params.gravity + ydd))
        rec = Trace(
            q,
            v,
            tau,
            xi,
            fl.com(q, params),
            fl.ankle_angular_momentum(q, v, params),
            fl.centroidal_angular_momentum(q, v, params),
        )
        return fl.rk4_step(q, v, tau, dt, params), rec

    (q_end, v_end), trace = jax.lax.scan(body, (q0, q_dot0), refs)
    return trace, q_end, v_end


def zmp_margin(zmp: Array, mask: Array | None = None) -> Array:
    """Smallest distance [m] of the ZMP to the RoT edges (< 0 outside) over the masked steps."""
    m = jnp.minimum(zmp - ROT[0], ROT[1] - zmp)
    if mask is not None:
        m = jnp.where(mask, m, jnp.inf)
    return jnp.min(m)


def verdict(trace: Trace, q_end: Array, q_target: Array, com_end_x: Array, joint_tolerance: Array):
    """(stable, zmp margin, failure time index or -1) per SPEC §3.4."""
    margin = zmp_margin(trace.zmp)
    outside = (trace.zmp < ROT[0]) | (trace.zmp > ROT[1])
    first = jnp.where(jnp.any(outside), jnp.argmax(outside), -1)
    finite = jnp.all(jnp.isfinite(trace.zmp)) & jnp.all(jnp.isfinite(q_end))
    com_back = (com_end_x >= ROT[0]) & (com_end_x <= ROT[1])
    joints_ok = jnp.all(jnp.abs(q_end - q_target) <= joint_tolerance)
    stable = finite & (margin >= 0) & com_back & joints_ok
    return stable, margin, first


POSE_OFFSET_PARAMS = tuple(
    Param(
        f"pose_offset_{i}",
        "float",
        0.0,
        "rad",
        f"offset of θ{i} from the reference pose",
        low=-0.5,
        high=0.5,
    )
    for i in range(1, 5)
)
"""Sweepable offsets of the reference pose's joint angles (for pose optimisation)."""


def pose_offset(columns) -> Array:
    """(..., 4) pose offsets [rad] stacked from the ``pose_offset_1..4`` columns."""
    return jnp.stack(
        [jnp.asarray(columns[f"pose_offset_{i}"], float) for i in range(1, 5)], axis=-1
    )
