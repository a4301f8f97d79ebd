"""Model predictive control of the four-link robot (thesis §3.2.3, eq. 3.12–3.25; SPEC §3.4).

At every sample (T_s = 0.02 s) the condensed QP about the current state
(:mod:`zmpjax.control.mpc_qp`: linearisation, ZOH, DARE terminal weight, linearised ZMP
rows; its names are re-exported here) is solved by :mod:`zmpjax.control.qp` (its default
dual active-set backend) for x_ref = (q_pose, 0), u_ref = H(q_pose, 0) when standing, or a
moving reference window.

As a controller (:mod:`zmpjax.sim.protocol`): ``init(ctrl, x0)`` and
``step(ctrl, state, x, ref)`` with ref = (x_refs (N, 8), u_refs (N, 4)), the
reference window the QP sees (:func:`build_qp_tracking`;
:func:`standing_reference` for a standing pose). The first torque u₀* is
applied (held) for T_s. A QP that does not converge is
reported in :class:`MPCInfo` (the scenario counts the run as failed); its
torque falls back to u_ref so that the rollout stays finite. Warm start: the
state carries the previous QP's multipliers, whose active set is the first guess
of the next QP's (:mod:`zmpjax.control.qp.dual`; the solution does not depend on
it, tests/test_qp.py). The QP's LAPACK calls are kept small enough for jaxlib to run
inline (:mod:`zmpjax.control.qp.linalg`): larger batched calls hung sharded over CPU
devices.

``relinearise_every`` = k > 1 (column ``mpc_relinearise_every``; default 1, every sample,
as the thesis: "linearized around its current state") holds a linearisation with its QP
factorisation for k samples (:func:`step`): on this grid the largest admissible impulses
of Fig. 3.8a are unchanged for k ≤ 4, but 11–12 of the 899 basin starts of Fig. 3.7b
change verdict for every k ≥ 2 (``sweeps/study/c3_*_relinearise.yaml``,
benchmarks/RESULTS.md issue 14).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control import qp
from zmpjax.control.mpc_qp import (
    DARE_DOUBLINGS,
    DARE_TOL,
    HORIZON,
    TERMINALS,
    TS,
    Linearisation,
    MPCController,
    MPCTuning,
    QPData,
    build_qp_tracking,
    discretise,
    free_response,
    linearisation,
    linearise,
    qp_vectors,
    terminal_weight,
)
from zmpjax.models import four_link as fl

__all__ = [
    "DARE_DOUBLINGS",
    "DARE_TOL",
    "HORIZON",
    "TERMINALS",
    "TS",
    "Held",
    "Linearisation",
    "MPCController",
    "MPCInfo",
    "MPCState",
    "MPCTuning",
    "QPData",
    "build_qp",
    "build_qp_tracking",
    "discretise",
    "free_response",
    "init",
    "linearisation",
    "linearise",
    "qp_vectors",
    "standing_reference",
    "step",
    "terminal_weight",
]


class Held(NamedTuple):
    """What ``relinearise_every`` > 1 keeps between linearisations: the QP's factor
    (:func:`zmpjax.control.qp.factor` of P, G) and the :class:`Linearisation` without them."""

    factor: Any
    lin: Linearisation


class MPCState(NamedTuple):
    """Number of QPs solved so far, the last converged QP's multipliers (2N,), the
    warm start of the next (zeros: none yet), and the held linearisation (:class:`Held`,
    None when every sample re-linearises)."""

    solves: Array
    lam: Array
    held: Held | None = None


class MPCInfo(NamedTuple):
    """Per-sample diagnostics of the QP: converged (bool), iterations, max violation."""

    converged: Array
    iterations: Array
    max_violation: Array


def init(ctrl: MPCController, x0: tuple[Array, Array]) -> MPCState:
    """No QP solved yet (x0 = (q, q̇), each (4,); with ``relinearise_every`` > 1 the
    shapes of the held linearisation, zeros: the first sample linearises)."""
    held = None
    if ctrl.tuning.relinearise_every > 1:
        shapes = jax.eval_shape(lambda q, v: _linearise_held(ctrl, q, v), *x0)
        held = jax.tree.map(lambda a: jnp.zeros(a.shape, a.dtype), shapes)
    return MPCState(solves=jnp.asarray(0), lam=jnp.zeros(2 * ctrl.horizon), held=held)


def standing_reference(ctrl: MPCController, q_pose: Array) -> tuple[Array, Array]:
    """The window (x_refs (N, 8), u_refs (N, 4)) of standing still in pose q_pose (4,) [rad]:
    x_ref = (q_pose, 0), u_ref = H(q_pose, 0) [N m]."""
    N = ctrl.horizon
    x_ref = jnp.concatenate([q_pose, jnp.zeros(4)])
    u_ref = fl.gravity_torque(q_pose, ctrl.params)
    return jnp.broadcast_to(x_ref, (N, 8)), jnp.broadcast_to(u_ref, (N, 4))


def build_qp(ctrl: MPCController, q: Array, q_dot: Array, q_pose: Array) -> QPData:
    """Condensed MPC QP at state (q, q̇) (4,) for the standing reference q_pose (4,)."""
    return build_qp_tracking(ctrl, q, q_dot, *standing_reference(ctrl, q_pose))


def step(
    ctrl: MPCController,
    state: MPCState,
    x: tuple[Array, Array],
    ref: tuple[Array, Array],
) -> tuple[Array, MPCState, MPCInfo]:
    """Torque τ (4,) [N m] to hold for T_s, next state, :class:`MPCInfo`.

    x = (q, q̇), each (4,) [rad, rad/s]; ref = (x_refs (N, 8), u_refs (N, 4)),
    see :func:`build_qp_tracking`. A QP that does not converge falls back to u_refs[0].

    With ``relinearise_every`` = k > 1 the linearisation, its condensed P, G, their QP
    factorisation and Q_N are computed at every k-th sample and held for the k − 1 after:
    those samples build only the free response from the current state, q and h (the
    model stays affine about the held point, :func:`free_response`). The sample counter
    is the same for every lane of a batch, so under ``vmap`` the branch stays a branch.
    """
    q, q_dot = x
    x_refs, u_refs = ref
    t = ctrl.tuning
    if t.relinearise_every == 1:
        data = build_qp_tracking(ctrl, q, q_dot, x_refs, u_refs)
        res = qp.solve(
            data.P,
            data.q,
            data.G,
            data.h,
            state.lam,
            backend=t.qp_backend,
            unconstrained_first=t.qp_shortcut,
        )
        return _next(res, state, u_refs[0], state.held)
    if t.qp_backend != "dual":
        raise ValueError("mpc relinearise_every > 1 needs the 'dual' QP backend (its factor)")
    held = jax.lax.cond(
        state.solves % t.relinearise_every == 0,
        lambda: _linearise_held(ctrl, q, q_dot),
        lambda: state.held,
    )
    xbar = free_response(held.lin, jnp.concatenate([q, q_dot]))
    qv, hv = qp_vectors(ctrl, held.lin, xbar, x_refs, u_refs)
    res = qp.solve_factored(held.factor, qv, hv, state.lam)
    return _next(res, state, u_refs[0], held)


def _linearise_held(ctrl: MPCController, q: Array, q_dot: Array) -> Held:
    lin = linearisation(ctrl, q, q_dot, powers=True)
    return Held(qp.factor(lin.P, lin.G), lin._replace(P=None, G=None))


def _next(res, state: MPCState, fallback: Array, held: Held | None):
    tau = jnp.where(res.converged, res.x[:4], fallback)
    lam = jnp.where(res.converged, res.lam, state.lam)
    info = MPCInfo(res.converged, res.iterations, res.max_violation)
    return tau, MPCState(state.solves + 1, lam, held), info
