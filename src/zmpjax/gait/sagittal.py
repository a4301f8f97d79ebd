"""Walking pattern: desired ZMP and support / region-of-trust timeline.

Thesis §2.3.2 and Fig. 2.6a, 2.9; SPEC §2.2. A pattern is a sequence of
steps, each ``(duration T_j, double-support fraction f_j)``:

    acceleration step (T_acc, f_acc), n_steps regular steps (T_S, f_DS),
    stopping step (T_stop, f_stop), then a settle phase on the last foothold

(the thesis's durations and fractions are the declared defaults of
:class:`zmpjax.gait.timing.GaitTiming`).

Step j stands on foothold F_j for ``(1 − f_j) T_j`` (single support, desired
ZMP at the foot centre), then transfers to F_{j+1} for ``f_j T_j`` (double
support) along the half cosine ``p = F_a + (F_b − F_a)(1 − cos πs)/2``.
A step of zero duration is left out (``accel_step_time = 0`` removes the
acceleration step, thesis Fig. 2.9b); footholds advance by the step size
``d_S`` per step taken, so F_j = j·d_S over the steps present.

Regions of trust (RoT, half-width r = support_polygon/2 − safety_margin):

* ``support``: the current support polygon's RoT — [F − r, F + r] in single
  support, the hull [F_a − r, F_b + r] in double support;
* ``desired``: a band [p_des − r, p_des + r] travelling with the desired ZMP;
* ``stance``: the stance foot only, switching to the next foot at the
  transfer's midpoint.

Shapes are static: the number of step slots (``max_steps + 2``) and of time
samples are fixed per sweep; unused slots have zero duration.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.params import category_names


class Region(IntEnum):
    """The RoT definitions (the ``zmp_limit_region`` codes; module docstring)."""

    SUPPORT = 0
    DESIRED = 1
    STANCE = 2


REGIONS = category_names(Region)
BOUNDARY_EPS = 1e-6  # samples: a phase boundary this close to a sample lies on it


def first_sample(t: Array, dt: Array) -> Array:
    """The index of the first sample t_k = k·dt at or after the time ``t`` [s] (int).

    Phases are decided by these integer indices, never by comparing float times:
    a boundary on the grid (3.13 s = 626 × 5 ms) is on it whatever the round-off
    of the sums that give it (3.13 − 2.5 = 0.6299999…; issue 27).
    """
    return jnp.ceil(t / dt - BOUNDARY_EPS).astype(jnp.int32)


class SlotSamples(NamedTuple):
    """Which step slot each sample k lies in (:func:`slot_samples`; (n,) arrays).

    slot: the slot's index (int; the last slot when ``in_step`` is False, a valid index to
    gather with); in_step: the sample lies in a step (else the settle phase or beyond);
    transfer, second_half: the slot's phases at the sample; double_support: in any
    slot's transfer.
    """

    slot: Array
    in_step: Array
    transfer: Array
    second_half: Array
    double_support: Array


def slot_samples(k: Array, starts: Array, durations: Array, fractions: Array, dt: Array):
    """:class:`SlotSamples` of the samples k (n,) int for S slots starting at ``starts``
    (S,) [s], lasting ``durations`` (S,) [s] with transfer ``fractions`` (S,).

    A slot holds the samples from its start's :func:`first_sample` up to (not including)
    its end's; its transfer (double support) the last ``fraction`` of it, and the
    transfer's second half, each from its boundary's :func:`first_sample`. Computed for
    every slot at every sample at once as (S, n) masks. Consecutive slots meet at one
    boundary (up to the round-off of a cumulative sum, which :func:`first_sample`'s
    tolerance absorbs); were two to overlap, the later one holds the sample, as in a loop
    over the slots that overwrites. Written as a few (S, n) array
    operations rather than a loop over the slots: the same values with ~1/S of the
    program (a cart robustness program had ~1,600 of its ~5,600 operations in the
    patterns' unrolled slot loops; issue 26, compile time).
    """
    col = lambda a: a[:, None]  # noqa: E731
    k0 = first_sample(starts, dt)
    in_step = (k >= col(k0)) & (k < col(first_sample(starts + durations, dt)))
    transfer = in_step & (k >= col(first_sample(starts + (1.0 - fractions) * durations, dt)))
    second = transfer & (k >= col(first_sample(starts + (1.0 - fractions / 2) * durations, dt)))
    n_slots = starts.shape[0]
    slot = jnp.max(jnp.where(in_step, col(jnp.arange(n_slots)), -1), axis=0)
    inside = slot >= 0
    slot = jnp.where(inside, slot, n_slots - 1)
    pick = lambda m: jnp.take_along_axis(m, slot[None, :], axis=0)[0]  # noqa: E731
    return SlotSamples(slot, inside, pick(transfer), pick(second), jnp.any(transfer, axis=0))


def transfer_progress(t: Array, slot: Array, starts: Array, durations: Array, fractions: Array):
    """Progress s in [0, 1] through its slot's transfer of each sample at time t (n,) [s]
    (0 before the transfer, 1 after it), ``slot`` (n,) its :class:`SlotSamples` slot."""
    tau = t - starts[slot]
    ss = (1.0 - fractions[slot]) * durations[slot]
    # x 1/(f T) per slot: as XLA computed the per-slot loop this replaced (its division by a
    # per-configuration scalar became that product), 1 ulp from a division
    inv = (1.0 / jnp.maximum(fractions * durations, 1e-12))[slot]
    return jnp.clip((tau - ss) * inv, 0.0, 1.0)


def half_cosine(a: Array, b: Array, s: Array) -> Array:
    """The transfer's desired ZMP from a to b at progress s: a + (b − a)(1 − cos πs)/2."""
    return a + (b - a) * (1 - jnp.cos(jnp.pi * s)) / 2


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class WalkingPattern:
    """Desired ZMP and RoT on the sample grid t_k = k·dt (all (n,) arrays, m)."""

    t: Array
    zmp: Array
    lower: Array  # RoT lower bound of the chosen region
    upper: Array  # RoT upper bound
    double_support: Array  # bool: in a transfer
    walk_end: Array  # () end of the stopping step [s]
    end: Array  # () end of the settle phase [s]
    final_foothold: Array  # () [m]


def step_table(
    step_size: Array,
    step_time: Array,
    double_support: Array,
    n_steps: Array,
    max_steps: int,
    accel_step_time: Array,
    accel_double_support: Array,
    stop_step_time: Array,
    stop_double_support: Array,
) -> tuple[Array, Array, Array]:
    """Durations (S,), double-support fractions (S,), stance footholds (S + 1,) of S = max_steps + 2 slots."""
    slot = jnp.arange(max_steps)
    regular = jnp.where(slot < n_steps, step_time, 0.0)
    durations = jnp.concatenate(
        [jnp.atleast_1d(accel_step_time), regular, jnp.atleast_1d(stop_step_time)]
    )
    fractions = jnp.concatenate(
        [
            jnp.atleast_1d(accel_double_support),
            jnp.full(max_steps, double_support),
            jnp.atleast_1d(stop_double_support),
        ]
    )
    taken = (durations > 0).astype(float)
    footholds = step_size * jnp.concatenate([jnp.zeros(1), jnp.cumsum(taken)])
    return durations, fractions, footholds


def walking_pattern(
    dt: Array,
    n_samples: int | None = None,
    *,
    step_size: Array,
    step_time: Array,
    double_support: Array,
    n_steps: Array,
    accel_step_time: Array,
    accel_double_support: Array,
    stop_step_time: Array,
    stop_double_support: Array,
    settle_time: Array,
    rot_half_width: Array,
    region: Array | str,
    max_steps: int | None = None,
) -> WalkingPattern:
    """Desired ZMP and RoT timeline on ``n_samples`` samples of ``dt`` [s].

    Args: the gait variables of SPEC §2.2, all required (their declared defaults:
      :class:`~zmpjax.gait.timing.GaitTiming`, :class:`~zmpjax.gait.timing.SagittalGait`,
      ``rot_half_width`` r = :meth:`zmpjax.models.cart_table.Foot.rot_half_width`;
      SI units, fractions in (0, 1), a negative step size walks backwards),
      ``region`` one of :data:`REGIONS` or its integer code; ``n_samples`` the static
      grid length (None: the whole pattern, for concrete arguments), ``max_steps`` the
      static number of regular-step slots (None: ``n_steps``, then a Python int).
    """
    if max_steps is None:
        max_steps = int(n_steps)
    if n_samples is None:  # concrete arguments: the whole pattern
        duration = pattern_duration(
            step_time, n_steps, accel_step_time, stop_step_time, settle_time
        )
        n_samples = round(float(duration) / float(dt)) + 1
    if isinstance(region, str):
        region = REGIONS.index(region)
    durations, fractions, footholds = step_table(
        step_size,
        step_time,
        double_support,
        n_steps,
        max_steps,
        accel_step_time,
        accel_double_support,
        stop_step_time,
        stop_double_support,
    )
    k = jnp.arange(n_samples)
    t = k * dt
    starts = jnp.concatenate([jnp.zeros(1), jnp.cumsum(durations)])
    walk_end = starts[-1]
    r = rot_half_width

    # each sample's slot; the settle phase and beyond stand on the last foothold
    at = slot_samples(k, starts[:-1], durations, fractions, dt)
    j = at.slot
    Fa, Fb = footholds[j], footholds[j + 1]
    s = transfer_progress(t, j, starts, durations, fractions)
    p = jnp.where(at.transfer, half_cosine(Fa, Fb, s), Fa)
    last = footholds[-1]
    zmp = jnp.where(at.in_step, p, last)
    # support hull: both feet in a transfer (either walking direction)
    lo_support = jnp.where(
        at.in_step, jnp.where(at.transfer, jnp.minimum(Fa, Fb), Fa) - r, last - r
    )
    hi_support = jnp.where(
        at.in_step, jnp.where(at.transfer, jnp.maximum(Fa, Fb), Fa) + r, last + r
    )
    stance = jnp.where(at.in_step, jnp.where(at.second_half, Fb, Fa), last)
    in_ds = at.double_support
    support, desired = region == Region.SUPPORT, region == Region.DESIRED
    lower = jnp.select([support, desired], [lo_support, zmp - r], stance - r)
    upper = jnp.select([support, desired], [hi_support, zmp + r], stance + r)
    return WalkingPattern(
        t=t,
        zmp=zmp,
        lower=lower,
        upper=upper,
        double_support=in_ds,
        walk_end=walk_end,
        end=walk_end + settle_time,
        final_foothold=footholds[-1],
    )


def pattern_duration(
    step_time: Array,
    n_steps: Array,
    accel_step_time: Array,
    stop_step_time: Array,
    settle_time: Array,
) -> Array:
    """Total duration [s] of a pattern (NumPy-friendly; used to size time grids): the
    acceleration step, ``n_steps`` regular steps of ``step_time``, the stopping step and
    the settle phase, each [s]."""
    return accel_step_time + n_steps * step_time + stop_step_time + settle_time
