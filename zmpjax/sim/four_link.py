"""Shared closed-loop simulation of the four-link robot under MFC or MPC (SPEC §3.4).

RK4 at ``dt`` with the MFC torque held over each step (the MPC torque over
``n_sub`` steps, one T_s); per step the ZMP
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
from zmpjax.params import Param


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


def simulate_mpc(
    q0: Array,
    q_dot0: Array,
    refs: tuple[Array, Array, Array],
    ctrl,
    n_sub: int,
    dt: Array,
    params: FourLinkParams,
) -> tuple[Trace, Array, Array, Array]:
    """MPC tracking (:func:`zmpjax.control.mpc.mpc_step_tracking`) of refs = (q_ref,
    q̇_ref, q̈_ref), each (n, 4) on the RK4 grid, n a multiple of n_sub (T_s = n_sub·dt).

    The QP at control sample i sees the reference states at samples i+1..i+N
    (the last reference held beyond the end) and the inverse-dynamics torques
    M(q_ref) q̈_ref + H(q_ref, q̇_ref) at samples i..i+N−1 as u_ref. Returns
    (trace, q_end, q̇_end, all QPs converged ()).
    """
    from zmpjax.control import mpc

    n = refs[0].shape[0]
    n_outer, N = n // n_sub, ctrl.horizon
    idx = jnp.minimum(jnp.arange(n_outer + N + 1) * n_sub, n - 1)  # control samples
    qr, vr, ar = (r[idx] for r in refs)
    x_refs = jnp.concatenate([qr, vr], axis=-1)  # (n_outer + N + 1, 8)
    u_refs = jax.vmap(lambda q, v, a: fl.mass_matrix_times(q, a, params) + fl.bias(q, v, params))(
        qr, vr, ar
    )
    m, g = fl.total_mass(params), params.gravity

    def fine(state, _):
        q, v, tau = state
        qdd = fl.forward_dynamics(q, v, tau, params)
        ydd = fl.com_acceleration(q, v, qdd, params)[1]
        rec = Trace(
            q,
            v,
            tau,
            tau[0] / (m * (g + ydd)),
            fl.com(q, params),
            fl.ankle_angular_momentum(q, v, params),
            fl.centroidal_angular_momentum(q, v, params),
        )
        return (*fl.rk4_step(q, v, tau, dt, params), tau), rec

    def outer(carry, i):
        q, v, cs, ok = carry
        xr = jax.lax.dynamic_slice_in_dim(x_refs, i + 1, N)
        ur = jax.lax.dynamic_slice_in_dim(u_refs, i, N)
        tau, cs, info = mpc.mpc_step_tracking(ctrl, cs, q, v, xr, ur)
        (q, v, _), rec = jax.lax.scan(fine, (q, v, tau), None, length=n_sub)
        return (q, v, cs, ok & info.converged), rec

    init = (q0, q_dot0, mpc.init_state(ctrl), jnp.asarray(True))
    (q, v, _, ok), trace = jax.lax.scan(outer, init, jnp.arange(n_outer))
    trace = jax.tree_util.tree_map(lambda a: a.reshape(n_outer * n_sub, *a.shape[2:]), trace)
    return trace, q, v, ok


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
