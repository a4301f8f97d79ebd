"""Admissible standing poses for pose optimisation: CoM constraints by parametrisation,
joint limits by a smooth penalty (thesis §3.2, Fig. 3.2; SPEC §3.3, §4).

**CoM constraints by parametrisation.** A pose q (4,) has two degrees of freedom
left once its CoM is fixed at (x_c, y_c) = (RoT centre 0.07 m, ``com_height``):
the upper-body absolute angles u = (φ3, φ4). The legs follow in closed form
from the two-link inverse kinematics of :func:`zmpjax.models.poses.leg_ik`
(knee in front, θ2 > 0), the same map the energy-optimised reference pose
uses, so every pose of the optimiser has its CoM exactly (to round-off) at
the RoT centre and the chosen height. It exists only where the legs reach:
``|cos θ2| < 1`` (:func:`knee_cosine`).

**Joint limits by penalty.** The thesis gives none. ``JOINT_LIMITS`` are
ATLAS-like (the thesis's robot, Table 3.1) ranges of the relative angles
(positive counter-clockwise, i.e. a positive angle tilts the link backwards):

* θ1 ankle ∈ [−0.8, 1.0] rad: the ATLAS ankle pitch range [−1.0, 0.8] with
  our sign (dorsiflexion = shank forward = θ1 < 0);
* θ2 knee ∈ [0, 2.36] rad: ATLAS knee;
* θ3 hip ∈ [−2.1, 0.52] rad: ATLAS hip pitch extension 0.52; flexion widened
  from 1.75 to 2.1 rad (a human's with the knee bent) so that the thesis's own
  energy-optimised poses at 0.55–0.85 m (θ3 down to −2.03) are admissible;
* θ4 shoulder ∈ [π − 1.05, 2π] rad: the arms hang at θ4 = π; 60° extension
  (arms backwards) to 180° flexion (arms forward and overhead), a human range.

:func:`limit_penalty` is a squared hinge on the violation of the limits shrunk
by ``margin`` (default 0.02 rad), so a converged pose lies inside the true
limits; the knee's reach is penalised the same way on ``cos θ2``. The limits
are parameters of ``configs/optimize_pose.yaml``.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT_CENTRE, FourLinkParams
from zmpjax.models.poses import _knee_cosine, leg_ik, reference_pose

JOINT_LIMITS = (
    np.array([-0.8, 0.0, -2.1, np.pi - 1.05]),
    np.array([1.0, 2.36, 0.52, 2 * np.pi]),
)
"""(lower (4,), upper (4,)) relative joint angles [rad]: ankle, knee, hip, shoulder."""

KNEE_REACH = 0.995  # |cos θ2| bound of the legs' reach in the penalty
MARGIN = 0.02  # rad


def pose(u: Array, com_height: Array, params: FourLinkParams) -> Array:
    """Pose q (4,) [rad] with CoM at (RoT centre, com_height [m]) and upper body u = (φ3, φ4)."""
    return leg_ik(ROT_CENTRE, com_height, u[0], u[1], params)


_SOLVES: dict[int, tuple[FourLinkParams, Any]] = {}


def reference_poses(heights: Array, params: FourLinkParams) -> Array:
    """Energy-optimised poses (n, 4) [rad] of robot ``params`` at heights (n,) [m] (one
    jitted, vmapped solve per robot, its parameters compile-time constants)."""
    if id(params) not in _SOLVES:  # the robot kept with its solve, so its id stays its own
        solve = jax.jit(jax.vmap(lambda h: reference_pose(h, params)))
        _SOLVES[id(params)] = (params, solve)
    return _SOLVES[id(params)][1](jnp.asarray(heights, float))


def upper_body(q: Array) -> Array:
    """u = (φ3, φ4) (2,) [rad]: the absolute torso and arm angles of pose q (4,)."""
    return fl.absolute_angles(q)[2:]


def knee_cosine(u: Array, com_height: Array, params: FourLinkParams) -> Array:
    """cos θ2 () the legs need for u at com_height; the pose exists iff |cos θ2| < 1."""
    return _knee_cosine(ROT_CENTRE, com_height, u[0], u[1], params)


def limit_penalty(
    q: Array,
    u: Array,
    com_height: Array,
    params: FourLinkParams,
    limits: tuple[Array, Array] = JOINT_LIMITS,
    margin: float = MARGIN,
) -> Array:
    """Squared hinge () [rad²] on the joint limits shrunk by margin and on the knee's reach."""
    lo, hi = jnp.asarray(limits[0]) + margin, jnp.asarray(limits[1]) - margin
    over = jnp.maximum(q - hi, 0.0) + jnp.maximum(lo - q, 0.0)
    reach = jnp.maximum(jnp.abs(knee_cosine(u, com_height, params)) - KNEE_REACH, 0.0)
    return jnp.sum(over**2) + reach**2


def admissible(
    q: Array,
    u: Array,
    com_height: Array,
    params: FourLinkParams,
    limits: tuple[Array, Array] = JOINT_LIMITS,
    tol: float = 1e-3,
) -> Array:
    """True () if q is finite, within the joint limits and has its CoM within tol [m] of the target."""
    c = fl.com(q, params)
    com_ok = (jnp.abs(c[0] - ROT_CENTRE) <= tol) & (jnp.abs(c[1] - com_height) <= tol)
    in_limits = jnp.all((q >= jnp.asarray(limits[0])) & (q <= jnp.asarray(limits[1])))
    reach = jnp.abs(knee_cosine(u, com_height, params)) < 1.0
    return jnp.all(jnp.isfinite(q)) & com_ok & in_limits & reach


def random_admissible(
    key: Array,
    n: int,
    com_height: float,
    params: FourLinkParams,
    limits: tuple[Array, Array] = JOINT_LIMITS,
) -> np.ndarray:
    """n upper-body angles u (n, 2) [rad] drawn uniformly over φ3 ∈ [−2.5, 1], φ4 ∈ [0, 2π + 1]
    and kept if the pose is admissible (rejection sampling)."""
    draws = 64 * n
    lo, hi = np.array([-2.5, 0.0]), np.array([1.0, 2 * np.pi + 1.0])
    us = np.asarray(jax.random.uniform(key, (draws, 2), minval=lo, maxval=hi))

    def ok(u):
        return admissible(pose(u, com_height, params), u, com_height, params, limits)

    keep = np.asarray(jax.jit(jax.vmap(ok))(jnp.asarray(us)))
    if keep.sum() < n:
        raise ValueError(
            f"joint_limits: only {int(keep.sum())} of {draws} random poses at com_height "
            f"{float(com_height):g} m are admissible (within the joint limits, the legs "
            f"reaching), need {n}; the joint limits exclude (nearly) every pose"
        )
    return us[keep][:n]
