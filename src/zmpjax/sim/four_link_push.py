"""The four-link push test: survival of one impulse and the largest admissible one (SPEC §3.5).

The robot stands at rest in pose q_pose. A horizontal impulse p [kg m/s] hits
the torso CoM (q̇ ← M⁻¹ J_c3ᵀ [p, 0], appendix C) and a controller of
:data:`zmpjax.sim.four_link.CONTROLLERS` holds the pose
(:func:`zmpjax.sim.four_link.rollout`). It *survives* when the SPEC §3.4
verdict holds (:func:`zmpjax.sim.four_link.verdict`: ZMP inside the RoT at
every step, CoM back inside the RoT and every joint within the tolerance of
the pose at the end, all finite) and every QP converged. The largest
admissible impulse is found by bisection on [0, p_max], assuming survival is
monotone in p: after n rounds lo is the largest impulse found to survive and
hi − lo = p_max / 2ⁿ.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.models import four_link as fl
from zmpjax.models.four_link import FourLinkParams
from zmpjax.sim.four_link import CONTROLLERS, rollout, standing, verdict


def survives(
    name: str,
    ctrl: Any,
    q_pose: Array,
    impulse: Array,
    n_steps: int,
    n_hold: int,
    dt: Array,
    joint_tolerance: Array,
    params: FourLinkParams,
    point: str | Array = "torso",
    zmp_tolerance: Array = 0.0,
    n_active: Array | None = None,
) -> Array:
    """Stable () after a signed impulse [kg m/s] on the torso CoM of pose q_pose (4,) [rad]
    (or on ``point``, a name of :data:`zmpjax.models.four_link.IMPULSE_POINTS` or its traced
    index, :func:`zmpjax.models.four_link.impulse_velocity`);
    zmp_tolerance [m]: how far the ZMP may leave the RoT (0: the strict test).

    name: the controller (:data:`~zmpjax.sim.four_link.CONTROLLERS`), ctrl its
    parameters, holding q_pose; n_steps RK4 steps of dt [s], n_hold per control
    sample (static); joint_tolerance [rad]: final |q − q_pose| bound; params: the
    plant; n_active: the control samples the run lasts (its own end in a batch whose
    n_steps fit the longest, :func:`~zmpjax.sim.four_link.rollout`; None: all).
    """
    v0 = fl.impulse_velocity(q_pose, impulse, params, point)
    run = rollout(
        CONTROLLERS[name],
        ctrl,
        (q_pose, v0),
        standing(name, ctrl, q_pose),
        n_steps // n_hold,
        n_hold,
        dt,
        params,
        n_active=n_active,
    )
    com_end = fl.com(run.q_end, params)
    stable, _, _ = verdict(
        run.zmp, run.q_end, q_pose, com_end[0], joint_tolerance, zmp_tolerance, run.active
    )
    return stable & run.converged


def largest_admissible(
    ok: Callable[[Array], Array], upper: Array, n_bisect: int, n_own: Array | None = None
) -> tuple[Array, Array]:
    """Bisection bracket (lo, hi) [kg m/s] of the largest p in [0, upper] with ok(p).

    ok: p () -> bool (), assumed monotone (true below the boundary); n_bisect
    (static) rounds; n_own () int: the rounds of this search (its own resolution in a batch
    whose n_bisect fits the finest; None: n_bisect); lo is the largest value found ok (0 if
    none).
    """

    def bisect(i, bracket):
        lo, hi = bracket
        mid = 0.5 * (lo + hi)
        good = ok(mid)
        if n_own is not None:
            good = jnp.where(i < n_own, good, False)
            mid = jnp.where(i < n_own, mid, hi)
        return jnp.where(good, mid, lo), jnp.where(good, hi, mid)

    zero = jnp.zeros_like(upper)
    return jax.lax.fori_loop(0, n_bisect, bisect, (zero, upper))
