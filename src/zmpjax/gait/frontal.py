"""Frontal-plane walking pattern: lateral desired ZMP and support / RoT timeline.

Thesis §1.3 (the sagittal and frontal motions of the cart-table model are
decoupled) and its outlook §4.2 ("this could be repeated for the robot's
frontal plane"); SPEC §4. The lateral pattern uses the *same step table* as
the sagittal one (:func:`zmpjax.gait.step_table`: acceleration step,
``n_steps`` regular steps, stopping step, settle phase, each step single
support for ``(1 − f_j) T_j`` then a transfer for ``f_j T_j``), so both
planes share the gait timing. Foothold k of the sagittal pattern (its stance
foot F_k) is the lateral position

    y_0 = y_K = 0                      both feet on the ground, the middle,
    y_k = s (w/2) (−1)^(k+1),  0 < k < K   alternating feet,

with K the number of steps taken, w = ``step_width`` the lateral distance of
the foot centres and s = +1 when the first support foot is the left one (y
points to the robot's left). So the acceleration step's single-support part
is a stand in the middle and its transfer is the weight shift onto the first
support foot; the stopping step's transfer shifts the weight back to the
middle, where the settle phase stands. Transfers follow the sagittal half
cosine ``p = y_a + (y_b − y_a)(1 − cos πs)/2``.

Regions of trust (lateral half-width of one foot r = foot_width/2 −
safety_margin, the sagittal margin convention applied to the foot width):

* a foot: [y_k − r, y_k + r]; both feet (the middle): the hull of the two
  feet's RoTs, [−w/2 − r, w/2 + r];
* ``support``: the current support polygon's RoT — the stance foot in single
  support; in double support (a transfer, or standing in the middle) both
  feet are on the ground, so the hull [−w/2 − r, w/2 + r];
* ``desired``: a band [p_des − r, p_des + r] travelling with the desired ZMP;
* ``stance``: the stance foothold only (the hull while standing in the
  middle), switching to the next one at the transfer's midpoint.

The sagittal pattern of the thesis has no swing phase before its first
foothold; the lateral one inherits that (the planes are independent, a foot
placement shared by both planes is not modelled).
"""

from __future__ import annotations

from enum import IntEnum

import jax.numpy as jnp
from jax import Array

from zmpjax.gait.sagittal import (
    REGIONS,
    Region,
    WalkingPattern,
    half_cosine,
    pattern_duration,
    slot_samples,
    step_table,
    transfer_progress,
)
from zmpjax.params import category_names


class Foot(IntEnum):
    """The first support foot (the ``first_support`` codes; left: y > 0)."""

    LEFT = 0
    RIGHT = 1


FEET = category_names(Foot)


def lateral_footholds(
    taken: Array, step_width: Array, rot_half_width: Array, first_support: Array
) -> tuple[Array, Array, Array, Array]:
    """Lateral footholds of a step table.

    Args:
      taken: (S,) bool, the step slots present (duration > 0).
      step_width: lateral distance w of the foot centres [m].
      rot_half_width: lateral RoT half-width r of one foot [m].
      first_support: code into :data:`FEET` (:attr:`Foot.LEFT`: the left foot first, y > 0).
    Returns:
      index: (S,) foothold index each slot stands on (exclusive count of taken slots);
      centre, lower, upper: (S + 1,) lateral position of foothold k and its RoT [m].
    """
    taken = taken.astype(jnp.int32)
    index = jnp.cumsum(taken) - taken
    k = jnp.arange(taken.shape[0] + 1)
    n_taken = jnp.sum(taken)
    middle = (k == 0) | (k == n_taken)
    side = jnp.where(first_support == Foot.LEFT, 1.0, -1.0) * jnp.where(k % 2 == 1, 1.0, -1.0)
    half = step_width / 2
    centre = jnp.where(middle, 0.0, side * half)
    lower = jnp.where(middle, -half - rot_half_width, centre - rot_half_width)
    upper = jnp.where(middle, half + rot_half_width, centre + rot_half_width)
    return index, centre, lower, upper


def frontal_pattern(
    dt: Array,
    n_samples: int | None = None,
    *,
    step_width: Array,
    step_time: Array,
    double_support: Array,
    n_steps: Array,
    accel_step_time: Array,
    accel_double_support: Array,
    stop_step_time: Array,
    stop_double_support: Array,
    settle_time: Array,
    rot_half_width: Array,
    first_support: Array | str,
    region: Array | str,
    max_steps: int | None = None,
) -> WalkingPattern:
    """Lateral desired ZMP and RoT on ``n_samples`` samples of ``dt`` [s] (module docstring).

    Args: the gait timing of :func:`zmpjax.gait.walking_pattern` (SI units, all
      required), ``step_width`` w [m], ``rot_half_width`` r of one foot [m] (declared:
      :class:`~zmpjax.gait.timing.LateralGait`),
      ``first_support`` one of :data:`FEET` or its code, ``region`` one of
      :data:`zmpjax.gait.REGIONS` or its code. Returns a
      :class:`~zmpjax.gait.WalkingPattern` of (n,) lateral positions [m];
      ``final_foothold`` is the middle, 0.
    """
    if max_steps is None:
        max_steps = int(n_steps)
    if n_samples is None:
        duration = pattern_duration(
            step_time, n_steps, accel_step_time, stop_step_time, settle_time
        )
        n_samples = round(float(duration) / float(dt)) + 1
    if isinstance(region, str):
        region = REGIONS.index(region)
    if isinstance(first_support, str):
        first_support = FEET.index(first_support)
    durations, fractions, _ = step_table(
        0.0,
        step_time,
        double_support,
        n_steps,
        max_steps,
        accel_step_time,
        accel_double_support,
        stop_step_time,
        stop_double_support,
    )
    index, centre, low, high = lateral_footholds(
        durations > 0, step_width, rot_half_width, first_support
    )
    k = jnp.arange(n_samples)
    t = k * dt
    starts = jnp.concatenate([jnp.zeros(1), jnp.cumsum(durations)])
    walk_end = starts[-1]
    r = rot_half_width

    # settle phase / beyond the pattern: stand on the last foothold (the middle)
    last = jnp.sum(durations > 0)
    at = slot_samples(k, starts[:-1], durations, fractions, dt)
    j = at.slot
    a, b = index[j], index[j] + 1
    ya, yb = centre[a], centre[b]
    s = transfer_progress(t, j, starts, durations, fractions)
    p = jnp.where(at.transfer, half_cosine(ya, yb, s), ya)
    zmp = jnp.where(at.in_step, p, centre[last])
    # support: the stance foothold, or the hull of both footholds in a transfer
    lo = jnp.where(at.transfer, jnp.minimum(low[a], low[b]), low[a])
    hi = jnp.where(at.transfer, jnp.maximum(high[a], high[b]), high[a])
    lo_support = jnp.where(at.in_step, lo, low[last])
    hi_support = jnp.where(at.in_step, hi, high[last])
    lo_stance = jnp.where(at.in_step, jnp.where(at.second_half, low[b], low[a]), low[last])
    hi_stance = jnp.where(at.in_step, jnp.where(at.second_half, high[b], high[a]), high[last])
    in_ds = at.double_support
    support, desired = region == Region.SUPPORT, region == Region.DESIRED
    lower = jnp.select([support, desired], [lo_support, zmp - r], lo_stance)
    upper = jnp.select([support, desired], [hi_support, zmp + r], hi_stance)
    return WalkingPattern(
        t=t,
        zmp=zmp,
        lower=lower,
        upper=upper,
        double_support=in_ds,
        walk_end=walk_end,
        end=walk_end + settle_time,
        final_foothold=centre[last],
    )
