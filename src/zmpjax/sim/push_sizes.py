"""Consistency checks and static sizes of the push-test columns (SPEC §2.4, §1).

Split from :mod:`zmpjax.sim.push_test` (which re-exports them): what a sweep's
columns must satisfy beyond each parameter's range, and the static sizes (time
grid, preview slots, impulse slots, regular-step slots ``step_slots``) that
cover every configuration of a batch, so one compilation serves it. NumPy on
the columns; nothing is traced.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from zmpjax.control.generators import check_generator, generator_static
from zmpjax.sim.cart import check_stabiliser, stabiliser_static

MIN_DS_SAMPLES = 4  # double support must last at least this many generator samples


def _durations(c: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    walk = c["accel_step_time"] + c["n_steps"] * c["step_time"] + c["stop_step_time"]
    return walk, walk + c["settle_time"]


def check_push(c: Mapping[str, np.ndarray], rot_half_width: np.ndarray) -> None:
    """Timing consistency of push-test columns beyond per-parameter ranges (ValueError):
    double support of at least MIN_DS_SAMPLES generator samples, impulses on the
    simulation grid, a feasible generator and stabiliser (r: the RoT half-width [m])."""
    T = np.asarray(c["preview_T"], float)
    for time_key, frac_key in (
        ("step_time", "double_support"),
        ("accel_step_time", "accel_double_support"),
        ("stop_step_time", "stop_double_support"),
    ):
        ds = np.asarray(c[time_key]) * np.asarray(c[frac_key])
        short = (np.asarray(c[time_key]) > 0) & (ds < MIN_DS_SAMPLES * T - 1e-12)
        if np.any(short):
            i = int(np.argmax(short))
            raise ValueError(
                f"{frac_key} x {time_key} = {np.ravel(ds)[i]:g} s is too short: double support "
                f"must last >= {MIN_DS_SAMPLES} samples of preview_T "
                f"({MIN_DS_SAMPLES * np.ravel(np.broadcast_to(T, short.shape))[i]:g} s)"
            )
    check_generator(c, rot_half_width)
    check_stabiliser(c, rot_half_width)
    h = T / np.asarray(c["sim_substeps"])
    ratio = np.asarray(c["impulse_every"]) / h
    if np.any(np.abs(ratio - np.round(ratio)) > 1e-6):
        raise ValueError(
            "impulse_every must be a multiple of the simulation step preview_T/sim_substeps"
        )


def push_static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    """Static sizes covering every configuration of the columns (one compile per sweep):
    n_samples, n_preview, n_impulses, step_slots, sim_substeps, generator, n_horizon and
    the stabiliser ``controller``."""
    walk, end = _durations(c)
    T = np.asarray(c["preview_T"], float)
    return dict(
        n_samples=math.ceil(np.max(end / T) - 1e-9) + 1,
        n_preview=int(np.max(np.round(np.asarray(c["preview_horizon"]) / T))),
        n_impulses=int(np.max(np.floor(walk / np.asarray(c["impulse_every"]) + 1e-9))) + 1,
        step_slots=max(int(np.max(c["n_steps"])), 1),
        sim_substeps=int(np.max(c["sim_substeps"])),
        **generator_static(c),
        **stabiliser_static(c),
    )
