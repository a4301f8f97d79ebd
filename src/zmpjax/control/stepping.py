"""Step adjustment: where and when a pushed cart-table walker puts its next foot (issue 32).

The law plays the optimal strategy of N-step capturability (Koolen et al. 2012,
part 1; :mod:`zmpjax.control.capturability`) on the walker's own support timeline:

1. **trigger** (:func:`trigger`): once the instantaneous capture point
   ξ = x + ẋ/ω leaves the fixed-foothold capture interval [ξ_min(t), ξ_max(t)],
   ξ_max(t) = ω ∫_t^∞ e^{−ω(s−t)} U(s) ds of the planned RoT's upper bound U (and
   likewise below; the capture-point bound of :mod:`zmpjax.sim.robustness`), no
   ZMP inside the planned supports can bring the CoM back: the planned walk is
   given up and the robot captures itself. In single support (or standing) on its
   current support (centre F, edge distance r_0 = the RoT half-width); in a
   transfer on the foot on the side of the excursion (the front foot of the hull
   for ξ > ξ_max, the back one below; edge r), the other foot lifting at once;
2. **touchdown time**: the swing foot that lifted at the start of this single
   support (t_lift) lands at the earliest t_lift + min_step_time, or at the
   planned touchdown if that is sooner (in a transfer: min_step_time after the
   trigger), never before the trigger; every later step lands at the earliest
   min_step_time after the previous touchdown (the instantaneous support transfer
   of Koolen's model, no double support);
3. **foothold** (:func:`foothold`): at a touchdown time, if ξ lies outside the
   current support, the foot lands on the capture point, clipped to
   ±max_step_length from the current support's centre (the DCM step adjustment;
   where the capture point is out of reach this is the full step of the
   recursion d_N = (d_{N−1} − r + ℓ_max) e^{−ω Δt_s} + r); otherwise no step is
   needed yet and the law waits, stepping at the first sample that needs it.

Between steps the stabiliser (the combined LQR / ZMP-limit controller) tracks the
re-planned pattern: standing at rest on the current foothold. It holds the ZMP on
the support's edge while the capture point lies outside the support (the LQR
basin lies inside the ZMP-limit basin, eq. 2.25), which is the CoP of the
recursion. So the re-plan after a capture step is a stop on the adjusted
foothold (Koolen's capture), not a resumed walk.

Pure elementwise ``jnp`` functions (broadcast over runs); parameters declared once
in :class:`Stepping` (sweep columns ``max_steps``, ``max_step_length``,
``min_step_time``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.params import param

TIME_EPS = 1e-9  # s: a touchdown time this close before a sample lands on it
_STEPPING = dict(acts_with={"max_steps": 1})  # the limits act where steps are allowed


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class Stepping:
    """Step adjustment after a push (module docstring); sweep columns are the field names.
    ``max_steps`` 0 (the default) is the fixed-foothold walk, unchanged."""

    max_steps: int = param(
        0, "", "capture steps allowed after a push (0: fixed footholds)", low=0, high=4, static=True
    )
    max_step_length: Array = param(
        0.4, "m", "largest foot displacement per capture step", low=0.0, low_open=True,
        high=2.0, **_STEPPING,
    )  # fmt: skip
    min_step_time: Array = param(
        0.3, "s", "least time from lift-off (or touchdown) to touchdown", low=0.01, high=5.0,
        **_STEPPING,
    )  # fmt: skip


class StepSample(NamedTuple):
    """The planned support timeline at one sample (each () or (n,) over samples).

    t [s]; xi_min, xi_max [m]: the fixed-foothold capture interval; single: single
    support or standing (else a transfer, whose hull is the support); centre, edge [m]: the planned support's centre
    and half-width; lift [s]: when the current single support began (the swing foot
    lifted); touchdown [s]: the planned touchdown ending it (inf: none planned).
    """

    t: Array
    xi_min: Array
    xi_max: Array
    single: Array
    centre: Array
    edge: Array
    lift: Array
    touchdown: Array


class StepState(NamedTuple):
    """Per run (n_runs,): capturing (the planned walk given up), foot / edge [m]: the
    current support's centre and half-width while capturing, earliest [s]: the
    earliest next touchdown the limits allow (rule 2), taken: steps taken;
    within: every step so far moved the foot by at most max_step_length and landed
    no sooner than its earliest allowed time (one flag: the loop carries fewer
    arrays, each one a fused loop per sample on XLA:CPU)."""

    capturing: Array
    foot: Array
    edge: Array
    earliest: Array
    taken: Array
    within: Array


def init_state(n_runs: int) -> StepState:
    """No run capturing, no step taken."""
    z = jnp.zeros(n_runs)
    return StepState(
        jnp.zeros(n_runs, bool), z, z, z, jnp.zeros(n_runs, jnp.int32), jnp.ones(n_runs, bool)
    )


def trigger(xi: Array, s: StepSample) -> Array:
    """True where the capture point ξ [m] lies outside the fixed-foothold capture
    interval (rule 1)."""
    return (xi > s.xi_max) | (xi < s.xi_min)


def foothold(foot: Array, xi: Array, max_step_length: Array) -> Array:
    """The next foothold [m]: the capture point ξ, at most max_step_length from the
    current support's centre ``foot`` (rule 3)."""
    return foot + jnp.clip(xi - foot, -max_step_length, max_step_length)


def update(
    steps: Stepping,
    state: StepState,
    xi: Array,
    s: StepSample,
    foot_edge: Array,
    active: Array = True,
) -> tuple[StepState, Array]:
    """One sample of the law: (new state, landed (n_runs,) bool), before the controller
    acts. xi: (n_runs,) capture points [m]; foot_edge: the edge distance [m] of a
    foot placed by a step (the foot's RoT half-width); active: () bool, False past the
    run's last checked sample (the state is then held)."""
    go = ~state.capturing & trigger(xi, s) & (steps.max_steps > 0) & active
    capturing = state.capturing | go
    # in a transfer: stand on the foot on the side of the excursion, lift the other now
    ahead = xi > s.xi_max
    front_or_back = jnp.where(ahead, s.centre + s.edge - foot_edge, s.centre - s.edge + foot_edge)
    foot = jnp.where(go, jnp.where(s.single, s.centre, front_or_back), state.foot)
    edge = jnp.where(go, jnp.where(s.single, s.edge, foot_edge), state.edge)
    first = jnp.where(
        s.single, jnp.minimum(s.lift + steps.min_step_time, s.touchdown), s.t + steps.min_step_time
    )
    earliest = jnp.where(go, first, state.earliest)
    need = jnp.abs(xi - foot) > edge
    land = capturing & (state.taken < steps.max_steps) & (s.t >= earliest - TIME_EPS) & need
    land = land & active
    new = foothold(foot, xi, steps.max_step_length)
    length = jnp.abs(new - foot)
    return (
        StepState(
            capturing=capturing,
            foot=jnp.where(land, new, foot),
            edge=jnp.where(land, foot_edge, edge),
            earliest=jnp.where(land, s.t + steps.min_step_time, earliest),
            taken=state.taken + land.astype(jnp.int32),
            within=state.within
            & (
                ~land
                | ((length <= steps.max_step_length * (1 + 1e-12)) & (s.t >= earliest - TIME_EPS))
            ),
        ),
        land,
    )


def within_limits(steps: Stepping, state: StepState) -> Array:
    """(n_runs,) bool: every step taken respects max_step_length and its earliest
    touchdown time (the survival rule's step check)."""
    return state.within
