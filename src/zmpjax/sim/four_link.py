"""The closed-loop rollout of the four-link robot and its stability verdict (SPEC §3.4).

One loop for every four-link controller (:mod:`zmpjax.sim.protocol`): at each
control sample i the controller sees x = (q, q̇) and ``reference(i)`` and
returns a torque τ, held over ``n_hold`` RK4 steps of ``dt``
(:func:`zmpjax.models.four_link.rk4_step`). Per fine step the ZMP
ξ = τ1/F_GRF, F_GRF = m_tot (g + ÿ_CoM) with ÿ_CoM from the q̈ of the held
torque (the first RK4 stage), is recorded; with ``record`` also q, q̇, τ, CoM,
ankle and centroidal angular momentum (:class:`Trace`). The stability verdict
of SPEC §3.4: ZMP inside the RoT at every step, CoM x back inside the RoT at
the end, and every joint within ``joint_tolerance`` of its final reference.

The controllers are the :class:`~zmpjax.control.registry.ControllerSpec` entries
of :data:`zmpjax.control.registry.CONTROLLERS`, registered (MFC, ATR, MPC) with their
tuning, :func:`make_controller` and :func:`control_static` in
:mod:`zmpjax.sim.four_link_controllers` (re-exported here); the reference forms
(:func:`standing`, :func:`moving_reference`) read the registry too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control import mpc
from zmpjax.control.registry import CONTROLLERS as REGISTRY
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT, ROT_CENTRE, FourLinkParams
from zmpjax.params import param
from zmpjax.sim.four_link_controllers import (
    CONTROLLERS,
    ControlTuning,
    choices,
    control_static,
    make_controller,
    static_value,
)
from zmpjax.sim.protocol import Controller

__all__ = [
    "CONTROLLERS",
    "ControlTuning",
    "PoseOffset",
    "Rollout",
    "Trace",
    "choices",
    "constant",
    "control_static",
    "make_controller",
    "moving_reference",
    "mpc_window",
    "own_steps",
    "rollout",
    "sampled",
    "standing",
    "static_value",
    "verdict",
    "zmp_margin",
]


def moving_reference(
    name: str, ctrl: Any, refs: tuple[Array, Array, Array], n_hold: int, params: FourLinkParams
) -> tuple[Callable[[Array], Any], int]:
    """(reference(i), control samples) of a moving joint reference refs = (q_ref, q̇_ref,
    q̈_ref), each (n, 4) on the RK4 grid, in the form controller ``name`` takes:
    :func:`mpc_window` for a ``"window"`` one, else :func:`sampled` every n_hold steps."""
    if REGISTRY[name].reference == "window":
        return mpc_window(refs, n_hold, ctrl.horizon, params)
    return sampled(refs, n_hold), refs[0].shape[0] // n_hold


class Trace(NamedTuple):
    """Per-step records, each with leading axis n_steps (state *before* the step)."""

    q: Array  # (n, 4)
    q_dot: Array  # (n, 4)
    tau: Array  # (n, 4)
    zmp: Array  # (n,)
    com: Array  # (n, 2)
    ankle_momentum: Array  # (n,)
    centroidal_momentum: Array  # (n,)


class Rollout(NamedTuple):
    """Result of :func:`rollout`: q_end, q_dot_end (4,) [rad, rad/s] (at the run's own
    end); cstate (the controller's final state); converged () (every ``info.converged``
    of the run, True when the controller reports none); zmp (n,) [m] per fine step;
    trace (:class:`Trace`, n steps) with ``record``, else None; active (n,) bool: the
    fine steps of the run (those after its own end hold its end state), None when it
    lasts all n steps."""

    q_end: Array
    q_dot_end: Array
    cstate: Any
    converged: Array
    zmp: Array
    trace: Trace | None
    active: Array | None = None


def rollout(
    controller: Controller,
    ctrl: Any,
    x0: tuple[Array, Array],
    reference: Callable[[Array], Any],
    n_samples: int,
    n_hold: int,
    dt: Array,
    params: FourLinkParams,
    record: bool = False,
    n_active: Array | None = None,
) -> Rollout:
    """Closed loop of ``controller`` on the four-link plant for n_samples · n_hold RK4 steps.

    controller: an (init, step) pair (:data:`CONTROLLERS`); ctrl: its parameters;
    x0 = (q0, q̇0), each (4,) [rad, rad/s]; reference(i): the reference at control
    sample i (a traced int), e.g. :func:`sampled`, :func:`constant`,
    :func:`mpc_window`; n_samples, n_hold (static): control samples and RK4 steps
    per sample (the torque is held over them); dt: RK4 step [s]; params: the
    plant; record (static): also return the full :class:`Trace`; n_active () int: the
    control samples this run lasts (its own end, e.g. its sim_time in a batch sized for
    the longest): later samples hold the state, their records are not of the run
    (``Rollout.active``); None: all n_samples.
    """
    m, g = fl.total_mass(params), params.gravity

    def fine(state, _):
        q, v, tau = state
        qdd = fl.forward_dynamics(q, v, tau, params)
        ydd = fl.com_acceleration(q, v, qdd, params)[1]
        xi = tau[0] / (m * (g + ydd))
        if record:
            rec = Trace(
                q,
                v,
                tau,
                xi,
                fl.com(q, params),
                fl.ankle_angular_momentum(q, v, params),
                fl.centroidal_angular_momentum(q, v, params),
            )
        else:
            rec = xi
        return (*fl.rk4_step(q, v, tau, dt, params, qdd), tau), rec

    def outer(carry, i):
        q, v, cs, ok = carry
        tau, cs1, info = controller.step(ctrl, cs, (q, v), reference(i))
        if n_hold == 1:
            (q1, v1, _), rec = fine((q, v, tau), None)
        else:
            (q1, v1, _), rec = jax.lax.scan(fine, (q, v, tau), None, length=n_hold)
        converged = getattr(info, "converged", True)
        if n_active is None:
            return (q1, v1, cs1, ok & converged), rec
        live = i < n_active  # after the run's own end: hold its end state
        keep = lambda new, old: jnp.where(live, new, old)  # noqa: E731
        cs1 = jax.tree_util.tree_map(keep, cs1, cs)
        return (keep(q1, q), keep(v1, v), cs1, ok & (converged | ~live)), rec

    init = (*x0, controller.init(ctrl, x0), jnp.asarray(True))
    (q, v, cs, ok), rec = jax.lax.scan(outer, init, jnp.arange(n_samples))
    if n_hold > 1:
        rec = jax.tree_util.tree_map(lambda a: a.reshape(n_samples * n_hold, *a.shape[2:]), rec)
    trace = rec if record else None
    active = None
    if n_active is not None:
        active = jnp.arange(n_samples * n_hold) < n_active * n_hold
    return Rollout(q, v, cs, ok, rec.zmp if record else rec, trace, active)


def sampled(table: Any, every: int = 1) -> Callable[[Array], Any]:
    """reference(i) = every leaf of ``table`` at row i · every (leaves (n, ...) on the RK4
    grid, ``every`` = n_hold: the reference at each control sample)."""
    return lambda i: jax.tree_util.tree_map(lambda a: a[i * every], table)


def constant(ref: Any) -> Callable[[Array], Any]:
    """reference(i) = ref at every sample (e.g. (q_pose, 0, 0), each (4,), for MFC/ATR)."""
    return lambda i: ref


def standing(name: str, ctrl: Any, q_pose: Array) -> Callable[[Array], Any]:
    """The reference of holding pose q_pose (4,) [rad] at rest, in the form controller
    ``name`` takes: (q_pose, 0, 0) for a joint-reference one, the standing window for a
    ``"window"`` one (MPC)."""
    if REGISTRY[name].reference == "window":
        return constant(mpc.standing_reference(ctrl, q_pose))
    zero = jnp.zeros(4)
    return constant((q_pose, zero, zero))


def mpc_window(
    refs: tuple[Array, Array, Array], n_hold: int, horizon: int, params: FourLinkParams
) -> tuple[Callable[[Array], Any], int]:
    """MPC reference windows of a moving reference on the RK4 grid: (reference, n_samples).

    refs = (q_ref, q̇_ref, q̈_ref), each (n, 4), n a multiple of n_hold (T_s = n_hold·dt).
    The QP at control sample i sees the reference states at samples i+1..i+N (the
    last reference held beyond the end) and the inverse-dynamics torques
    M(q_ref) q̈_ref + H(q_ref, q̇_ref) at samples i..i+N−1 as u_ref.
    """
    n = refs[0].shape[0]
    n_outer, N = n // n_hold, horizon
    idx = jnp.minimum(jnp.arange(n_outer + N + 1) * n_hold, n - 1)  # control samples
    qr, vr, ar = (r[idx] for r in refs)
    x_refs = jnp.concatenate([qr, vr], axis=-1)  # (n_outer + N + 1, 8)
    u_refs = jax.vmap(lambda q, v, a: fl.mass_matrix_times(q, a, params) + fl.bias(q, v, params))(
        qr, vr, ar
    )

    def reference(i):
        xr = jax.lax.dynamic_slice_in_dim(x_refs, i + 1, N)
        ur = jax.lax.dynamic_slice_in_dim(u_refs, i, N)
        return xr, ur

    return reference, n_outer


def own_steps(sim_time: Array, dt: Array) -> Array:
    """() int: the RK4 steps ⌈sim_time/dt⌉ of a run of sim_time [s] at step dt [s], as the
    scenarios' static ``n_steps`` of a batch whose longest run it is (so that a shorter
    run of the batch ends at its own time: the ``n_active`` of :func:`rollout`)."""
    return jnp.ceil(sim_time / dt - 1e-9).astype(jnp.int32)


def zmp_margin(zmp: Array, mask: Array | None = None) -> Array:
    """Smallest distance [m] of the ZMP to the RoT edges (< 0 outside) over the masked steps."""
    m = jnp.minimum(zmp - ROT[0], ROT[1] - zmp)
    if mask is not None:
        m = jnp.where(mask, m, jnp.inf)
    return jnp.min(m)


def verdict(
    zmp: Array,
    q_end: Array,
    q_target: Array,
    com_end_x: Array,
    joint_tolerance: Array,
    zmp_tolerance: Array = 0.0,
    mask: Array | None = None,
):
    """(stable (), zmp margin () [m], failure step index () or -1) per SPEC §3.4.

    zmp: (n,) ZMP per fine step [m]; q_end, q_target: (4,) [rad]; com_end_x: () [m];
    joint_tolerance: () [rad]; zmp_tolerance: () [m] the ZMP may leave the RoT by
    (0: the strict test; the study's screen of the test, docs/thesis_match.md);
    mask: (n,) bool, the steps of the run (``Rollout.active``; None: all).
    """
    margin = zmp_margin(zmp, mask)
    if mask is not None:
        zmp = jnp.where(mask, zmp, ROT_CENTRE)
    outside = (zmp < ROT[0] - zmp_tolerance) | (zmp > ROT[1] + zmp_tolerance)
    first = jnp.where(jnp.any(outside), jnp.argmax(outside), -1)
    finite = jnp.all(jnp.isfinite(zmp)) & jnp.all(jnp.isfinite(q_end))
    com_back = (com_end_x >= ROT[0]) & (com_end_x <= ROT[1])
    joints_ok = jnp.all(jnp.abs(q_end - q_target) <= joint_tolerance)
    stable = finite & (margin >= -zmp_tolerance) & com_back & joints_ok
    return stable, margin, first


_OFFSET = dict(low=-0.5, high=0.5)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PoseOffset:
    """Sweepable offsets [rad] of the reference pose's joint angles θ1..θ4 (pose
    optimisation); a group with no column prefix (columns ``pose_offset_1..4``)."""

    pose_offset_1: Array = param(0.0, "rad", "offset of θ1 from the reference pose", **_OFFSET)
    pose_offset_2: Array = param(0.0, "rad", "offset of θ2 from the reference pose", **_OFFSET)
    pose_offset_3: Array = param(0.0, "rad", "offset of θ3 from the reference pose", **_OFFSET)
    pose_offset_4: Array = param(0.0, "rad", "offset of θ4 from the reference pose", **_OFFSET)

    def vector(self) -> Array:
        """(..., 4) offsets [rad] stacked along the last axis."""
        return jnp.stack(
            [self.pose_offset_1, self.pose_offset_2, self.pose_offset_3, self.pose_offset_4],
            axis=-1,
        )

    @classmethod
    def of(cls, offset: Array) -> PoseOffset:
        """From a (4,) offset vector [rad] (e.g. the argument of a gradient)."""
        return cls(*(offset[..., j] for j in range(4)))
