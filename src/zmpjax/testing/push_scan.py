"""Plain push-test runs per push size: the brute-force reference of the robustness search.

:func:`plain_scan` pushes one configuration at chosen slots by a grid of sizes, each
run from t = 0 in the binary test's own loop (:func:`zmpjax.sim.cart.rollout`, not
the restarted windows of :mod:`zmpjax.sim.robustness`), judged by the binary test's
rule. Used by ``tests/test_robustness_scan.py`` and
``benchmarks/converge_robustness.py`` (issue 27), on the seeded short walks of
:func:`seeded_walks`.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.scenarios import get_scenario
from zmpjax.sim.cart import Pushes, rollout
from zmpjax.sim.push_test import ZMP_TOLERANCE, push_plan


def plain_scan(p, slots: Array, sizes: Array, plane) -> Array:
    """(n_slots, 2, M) bool: the plain run pushed by ``sizes`` (n_slots, 2, M) × P at
    each of ``slots`` (n_slots,) fails; row 0 forward pushes, row 1 backward.
    ``plane``: :func:`zmpjax.sim.planes.sagittal_plane` or ``frontal_plane``."""
    pattern_on, r, final = plane(p)
    plan = push_plan(p, pattern_on, r)
    signs = jnp.array([1.0, -1.0])
    dv = (signs[None, :, None] * sizes * plan.ss_impulse / p.model.mass).ravel()
    at = jnp.broadcast_to(plan.kick_index[slots][:, None, None], sizes.shape)
    out = rollout(
        plan.controller,  # the configuration's stabiliser (column ``controller``)
        plan.law,
        p.model,
        plan.h,
        (plan.ref[0, 0], plan.ref[0, 1]),
        plan.reference,
        Pushes(dv, at.ravel(), plan.end_index),
    )
    bad = ~jnp.isfinite(out.x_end) | jnp.isnan(out.min_margin)
    fail = (out.min_margin < -ZMP_TOLERANCE) | (out.x_end < final[0]) | (out.x_end > final[1]) | bad
    return fail.reshape(sizes.shape)


def seeded_walks(scenario: str, rng: np.random.Generator, n: int, **fixed):
    """(scenario, checked columns) of ``n`` seeded walks of a robustness ``scenario``:
    z_c U(0.5, 0.9) m, T_S of {0.6, 0.8, 1.0} s, f_DS U(0.2, 0.8), pushes every 0.05 s,
    then d_S U(0.1, 0.5) m (sagittal) or the step width U(0.16, 0.3) m (frontal), drawn
    in that order; ``fixed``: the other columns (scalars or (n,) arrays)."""
    cfg = dict(
        fixed,
        com_height=rng.uniform(0.5, 0.9, n),
        step_time=rng.choice([0.6, 0.8, 1.0], n),
        double_support=rng.uniform(0.2, 0.8, n),
        impulse_every=0.05,
    )
    if scenario == "cart_walking_robustness":
        cfg["step_size"] = rng.uniform(0.1, 0.5, n)
    else:
        cfg["step_width"] = rng.uniform(0.16, 0.3, n)
    sc = get_scenario(scenario)
    cols = sc.columns({k: np.broadcast_to(v, (n,)) for k, v in cfg.items()}, n=n)
    sc.check(cols)
    return sc, cols
