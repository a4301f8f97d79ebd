"""Model-based feedforward control of the four-link robot (thesis §3.2.1, eq. 3.7–3.9; SPEC §3.4).

Desired joint acceleration with high-gain feedback on the angle errors (eq. 3.7)

    q̈_d = q̈_ref + K_p (q_ref − q) + K_d (q̇_ref − q̇),

and the computed torque through the model (eq. 3.8)

    τ = M(q) q̈_d + H(q, q̇),   K_p = 255 I, K_d = 18 I (eq. 3.9).

The gains are scalars (equal on every joint, as in the thesis) or (4,) arrays.
As a controller (:mod:`zmpjax.sim.protocol`) MFC is stateless: ``init`` returns
``()`` and ``step`` applies eq. 3.8 to the reference of the sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
from jax import Array

from zmpjax.models import four_link as fl
from zmpjax.models.four_link import FourLinkParams
from zmpjax.params import param

KP = 255.0  # 1/s²
KD = 18.0  # 1/s


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class MFCGains:
    """MFC feedback gains (eq. 3.9): the sweepable group ``kp``, ``kd`` (no column prefix)."""

    kp: Array = param(KP, "1/s^2", "MFC position gain", low=0.0, low_open=True)
    kd: Array = param(KD, "1/s", "MFC velocity gain", low=0.0)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class MFCController:
    """MFC parameters: its gains and the model it inverts."""

    gains: MFCGains
    params: FourLinkParams


def mfc_torque(
    q: Array,
    q_dot: Array,
    q_ref: Array,
    q_dot_ref: Array,
    q_ddot_ref: Array,
    kp: Array,
    kd: Array,
    params: FourLinkParams,
) -> Array:
    """MFC joint torques τ (4,) [N m] (eq. 3.8).

    q, q_dot: (4,) state [rad, rad/s]; q_ref, q_dot_ref, q_ddot_ref: (4,)
    reference [rad, rad/s, rad/s²]; kp [1/s²], kd [1/s]: () or (4,).
    """
    q_ddot_des = q_ddot_ref + kp * (q_ref - q) + kd * (q_dot_ref - q_dot)
    return fl.mass_matrix_times(q, q_ddot_des, params) + fl.bias(q, q_dot, params)


def init(ctrl: MFCController, x0: tuple[Array, Array]) -> tuple:
    """No controller state: ``()`` (x0 = (q, q̇), each (4,), unused)."""
    return ()


def step(
    ctrl: MFCController, cstate: tuple, x: tuple[Array, Array], ref: tuple[Array, Array, Array]
) -> tuple[Array, tuple, tuple]:
    """τ (4,) [N m] of eq. 3.8, the unchanged state ``()`` and no diagnostics ``()``.

    x = (q, q̇), each (4,) [rad, rad/s]; ref = (q_ref, q̇_ref, q̈_ref), each (4,).
    """
    q, q_dot = x
    tau = mfc_torque(q, q_dot, *ref, ctrl.gains.kp, ctrl.gains.kd, ctrl.params)
    return tau, cstate, ()
