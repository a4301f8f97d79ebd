"""The walking push test of each plane: its pattern through :mod:`zmpjax.sim.push_test`.

Sagittal (thesis §2.3.2): the desired ZMP of :func:`zmpjax.gait.walking_pattern`
with the foot's RoT r = support_polygon/2 − safety_margin; the CoM must end
inside the final foothold's RoT. Frontal (thesis §1.3, §4.2; SPEC §4): the
lateral pattern of :func:`zmpjax.gait.frontal.frontal_pattern` with
r_y = foot_width/2 − safety_margin; the CoM must end inside the final support,
both feet [−w/2 − r_y, w/2 + r_y].

``p`` is any params with the push-test groups (:mod:`zmpjax.sim.push_test`),
``gait`` (:class:`~zmpjax.gait.timing.GaitTiming`), ``step_slots`` and the
plane's own groups: ``foot`` (:class:`~zmpjax.models.cart_table.Foot`) and
``sagittal`` (:class:`~zmpjax.gait.timing.SagittalGait`)
or ``lateral`` (:class:`~zmpjax.gait.timing.LateralGait`). The 3-D scenario
passes one params holding both to both planes.
"""

from __future__ import annotations

from collections.abc import Mapping

import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.gait import walking_pattern
from zmpjax.gait.frontal import frontal_pattern
from zmpjax.sim.push_test import (
    METRICS,
    PushSetup,
    check_push,
    push_metrics,
    push_record,
    pushed_runs,
)

FRONTAL_METRICS = {**METRICS, "sway": "float"}


def check_sagittal(c: Mapping[str, np.ndarray]) -> None:
    """Sagittal columns' consistency beyond per-parameter ranges (raises ValueError)."""
    rot = np.asarray(c["support_polygon"]) / 2 - np.asarray(c["safety_margin"])
    if np.any(rot <= 0):
        raise ValueError(
            "safety_margin must be smaller than support_polygon/2 (the RoT would be empty)"
        )
    check_push(c, rot)


def check_frontal(c: Mapping[str, np.ndarray]) -> None:
    """Frontal columns' consistency (raises ValueError naming the parameter): the feet,
    then the push-test timing and generator."""
    width = np.ravel(np.asarray(c["foot_width"], float))
    margin = np.ravel(np.asarray(c["safety_margin"], float))
    step_width = np.ravel(np.asarray(c["step_width"], float))
    width, margin, step_width = np.broadcast_arrays(width, margin, step_width)
    empty = width / 2 - margin <= 0
    if np.any(empty):
        i = int(np.argmax(empty))
        raise ValueError(
            f"safety_margin = {margin[i]:g} m is out of range; allowed: smaller than "
            f"foot_width/2 = {width[i] / 2:g} m (the lateral RoT would be empty)"
        )
    overlap = step_width < width - 1e-12
    if np.any(overlap):
        i = int(np.argmax(overlap))
        raise ValueError(
            f"step_width = {step_width[i]:g} m is out of range; allowed: step_width >= "
            f"foot_width = {width[i]:g} m (the feet would overlap)"
        )
    check_push(c, np.asarray(c["foot_width"]) / 2 - np.asarray(c["safety_margin"]))


def sagittal_plane(p) -> tuple:
    """The sagittal push test's ``(pattern_on, r, (final lower, final upper))``:
    the pattern on any grid, the RoT half-width [m], the final foothold's RoT."""
    r = p.foot.rot_half_width(p.model.safety_margin)
    gait = dict(
        step_size=p.sagittal.step_size, rot_half_width=r, **p.gait.pattern_kwargs(p.step_slots)
    )

    def pattern_on(dt, n):
        return walking_pattern(dt, n, **gait)

    foothold = pattern_on(p.preview.T, p.n_samples).final_foothold
    return pattern_on, r, (foothold - r, foothold + r)


def frontal_plane(p) -> tuple:
    """The frontal push test's ``(pattern_on, r_y, final support)``: the final
    support is both feet, [−w/2 − r_y, w/2 + r_y]."""
    lat = p.lateral
    r = lat.rot_half_width(p.model.safety_margin)
    gait = dict(
        step_width=lat.step_width,
        rot_half_width=r,
        first_support=lat.first_support,
        **p.gait.pattern_kwargs(p.step_slots),
    )

    def pattern_on(dt, n):
        return frontal_pattern(dt, n, **gait)

    both_feet = lat.step_width / 2 + r  # the final support: both feet, in the middle
    return pattern_on, r, (-both_feet, both_feet)


def sagittal_setup(p, record: bool = False) -> PushSetup:
    """Pattern, reference and the pushed runs of the sagittal plane (module docstring).

    Runs: +impulse at every impulse time, −impulse at every impulse time, then
    one unpushed run (n_runs = 2 n_impulses + 1); record: static, keep the
    (n_sim, n_runs) trajectories.
    """
    return pushed_runs(p, *sagittal_plane(p), record)


def frontal_setup(p, record: bool = False) -> PushSetup:
    """Lateral pattern, reference and the pushed runs of the frontal plane (runs as
    :func:`sagittal_setup`'s, pushed from the side)."""
    return pushed_runs(p, *frontal_plane(p), record)


def sway(setup: PushSetup, p) -> Array:
    """() the largest lateral excursion [m] of the reference CoM up to the pattern's end."""
    n_gen = setup.pattern.t.shape[0]
    valid = jnp.arange(n_gen) <= jnp.round(setup.pattern.end / p.preview.T)
    ref_gen = setup.reference[:: p.push.sim_substeps, 0][:n_gen]
    return jnp.max(jnp.where(valid, jnp.abs(ref_gen), 0.0))


def sagittal_metrics(p) -> dict[str, Array]:
    """The sagittal push test's metrics (:data:`~zmpjax.sim.push_test.METRICS`)."""
    return push_metrics(sagittal_setup(p), p.n_impulses, p.model)


def frontal_metrics(p) -> dict[str, Array]:
    """The frontal push test's metrics (:data:`FRONTAL_METRICS`: those of the push test
    and ``sway`` [m], the largest lateral excursion of the reference CoM)."""
    setup = frontal_setup(p)
    return dict(push_metrics(setup, p.n_impulses, p.model), sway=sway(setup, p))


def sagittal_record(p) -> dict:
    """The sagittal record (:func:`~zmpjax.sim.push_test.push_record`)."""
    return push_record(sagittal_setup(p, record=True), p)


def frontal_record(p) -> dict:
    """The frontal record (:func:`~zmpjax.sim.push_test.push_record`, ``metrics`` with sway)."""
    setup = frontal_setup(p, record=True)
    out = push_record(setup, p)
    out["metrics"]["sway"] = sway(setup, p)
    return out
