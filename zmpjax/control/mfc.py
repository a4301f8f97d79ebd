"""Model-based feedforward control of the four-link robot (thesis §3.2.1, eq. 3.7–3.9; SPEC §3.4).

Desired joint acceleration with high-gain feedback on the angle errors (eq. 3.7)

    q̈_d = q̈_ref + K_p (q_ref − q) + K_d (q̇_ref − q̇),

and the computed torque through the model (eq. 3.8)

    τ = M(q) q̈_d + H(q, q̇),   K_p = 255 I, K_d = 18 I (eq. 3.9).

The gains are scalars (equal on every joint, as in the thesis) or (4,) arrays.
"""

from __future__ import annotations

from jax import Array

from zmpjax.models import four_link as fl
from zmpjax.models.four_link import DEFAULT, FourLinkParams

KP = 255.0  # 1/s²
KD = 18.0  # 1/s


def mfc_torque(
    q: Array,
    q_dot: Array,
    q_ref: Array,
    q_dot_ref: Array,
    q_ddot_ref: Array,
    kp: Array = KP,
    kd: Array = KD,
    params: FourLinkParams = DEFAULT,
) -> Array:
    """MFC joint torques τ (4,) [N m] (eq. 3.8).

    q, q_dot: (4,) state [rad, rad/s]; q_ref, q_dot_ref, q_ddot_ref: (4,)
    reference [rad, rad/s, rad/s²]; kp [1/s²], kd [1/s]: () or (4,).
    """
    q_ddot_des = q_ddot_ref + kp * (q_ref - q) + kd * (q_dot_ref - q_dot)
    return fl.mass_matrix_times(q, q_ddot_des, params) + fl.bias(q, q_dot, params)
