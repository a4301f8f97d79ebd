"""Bisection vs a brute-force scan of the push size (issue 15, "validity").

For seeded random gaits of both tunings (atlas_cart.yaml: preview_R 1e-6;
thesis_match.yaml: 3e-3) and both planes, the record mode's per-slot largest
push (:func:`zmpjax.sim.robustness.robustness_profile`: restarted runs, paired
lanes, bisection) is compared with a plain scan: for each chosen slot and sign,
one ordinary push-test run from t = 0 (:func:`zmpjax.sim.cart.rollout`, the
binary test's loop) per push size a = 0, STEP, 2·STEP, … (× the worst
single-support push P), judged by the binary test's rule. The scan's answer is
the first failing size; a survival above a failure is a non-monotone pocket
(counted and printed; none in this sample). ≥ 200 slot/gait pairs.
"""

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.scenarios.cart_robustness import SCENARIOS, robustness_static_sizes
from zmpjax.sim.cart import CONTROLLERS, Pushes, rollout
from zmpjax.sim.planes import frontal_plane, sagittal_plane
from zmpjax.sim.push_test import ZMP_TOLERANCE, push_plan

STEP = 0.01  # scan resolution, x P (the 1 % the issue asks)
TOL = 0.005  # the bisection's resolution, x P
N_SCAN = 450  # push sizes 0 .. 4.49 P
FINE, N_FINE = 0.0005, 40  # and 80 sizes 0.0005 P apart about the bisection's result
N_GAITS = 6  # per (tuning, plane)
N_SLOTS = 6  # slots per gait, each with both signs: 6 x 6 x 2 x 4 = 288 pairs
SHORT = dict(n_steps=1, accel_step_time=0.0, stop_step_time=0.0, settle_time=1.5)
TUNINGS = {"default": 1e-6, "thesis_match": 3e-3}  # preview_R
PLANES = {
    "cart_walking_robustness": ("sagittal", sagittal_plane),
    "cart_frontal_robustness": ("frontal", frontal_plane),
}


def _gaits(rng, scenario):
    """N_GAITS seeded gaits of each tuning (the first N_GAITS default, then thesis_match)."""
    n = N_GAITS * len(TUNINGS)
    cfg = dict(
        SHORT,
        com_height=rng.uniform(0.5, 0.9, n),
        step_time=rng.choice([0.6, 0.8, 1.0], n),
        double_support=rng.uniform(0.2, 0.8, n),
        impulse_every=0.05,
        preview_R=np.repeat(list(TUNINGS.values()), N_GAITS),
        robustness_tol=np.full(n, TOL),
    )
    if scenario == "cart_walking_robustness":
        cfg["step_size"] = rng.uniform(0.1, 0.5, n)
    else:
        cfg["step_width"] = rng.uniform(0.16, 0.3, n)
    sc = SCENARIOS[scenario]
    cols = sc.columns({k: np.broadcast_to(v, (n,)) for k, v in cfg.items()}, n=n)
    sc.check(cols)
    return sc, cols


def _sizes(around):
    """(..., M) sorted push sizes [x P]: the coarse grid and a fine one about ``around``."""
    coarse = np.broadcast_to(np.arange(N_SCAN) * STEP, (*around.shape, N_SCAN))
    fine = np.clip(around[..., None] + np.arange(-N_FINE, N_FINE) * FINE, 0.0, None)
    return np.sort(np.concatenate([coarse, fine], axis=-1), axis=-1)


def _scan(p, slots, sizes, plane):
    """(N_SLOTS, 2, M) bool: the plain run pushed by sizes·P at each slot fails."""
    pattern_on, r, final = plane(p)
    plan = push_plan(p, pattern_on, r)
    signs = jnp.array([1.0, -1.0])
    dv = (signs[None, :, None] * sizes * plan.ss_impulse / p.model.mass).ravel()
    at = jnp.broadcast_to(plan.kick_index[slots][:, None, None], sizes.shape)
    out = rollout(
        CONTROLLERS["combined"],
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


@pytest.fixture(scope="module")
def cases():
    rng = np.random.default_rng(15)
    results = []
    for scenario, (plane_name, plane) in PLANES.items():
        sc, cols = _gaits(rng, scenario)
        static = robustness_static_sizes(cols)
        params = sc.make_params(cols, static)
        n_gaits = len(cols["com_height"])
        # slots inside every gait's walk (the last few may fall after a short one)
        slots = np.stack(
            [rng.choice(static["n_impulses"] - 4, N_SLOTS, replace=False) for _ in range(n_gaits)]
        )
        prof = jax.device_get(jax.jit(jax.vmap(sc.record))(params)[plane_name])
        found = np.take_along_axis(prof["robustness"], slots[:, None, :], axis=2)
        sizes = _sizes(np.where(np.isfinite(found), found, 0.0).transpose(0, 2, 1))
        scan = jax.jit(jax.vmap(functools.partial(_scan, plane=plane)))(
            params, jnp.asarray(slots), jnp.asarray(sizes)
        )
        tuning = np.repeat(list(TUNINGS), N_GAITS)
        results.append((scenario, tuning, slots, prof, sizes, np.asarray(scan)))
    return results


@pytest.mark.slow
def test_bisection_agrees_with_a_brute_force_scan(cases):
    """Monotone pairs: the scan's first failing size f satisfies lo < f ≤ lo + TOL +
    grid step (lo the bisection's largest surviving push). Non-monotone pairs
    (a survival above a failure): lo lies in the band between f and the last
    survival; the band's width is printed and bounded."""
    pairs, pockets, worst = 0, [], 0.0
    for scenario, tuning, slots, prof, sizes, scan in cases:
        for g in range(len(slots)):
            for j, slot in enumerate(slots[g]):
                if not prof["valid"][g, slot]:
                    continue
                for s in range(2):
                    a, fails = sizes[g, j, s], scan[g, j, s]
                    where = (scenario, tuning[g], g, int(slot), s)
                    assert fails.any(), where  # the scan reaches past the threshold
                    assert not fails[0], where  # the unpushed run survives
                    first = int(np.argmax(fails))
                    last_ok = int(np.nonzero(~fails)[0].max())
                    lo = prof["robustness"][g, s, slot]
                    gap = a[first] - a[first - 1]  # grid step at the threshold
                    assert a[first] - gap - TOL - 1e-9 < lo, where
                    if last_ok < first:  # monotone on the scan
                        assert lo < a[first] <= lo + TOL + gap + 1e-9, where
                        worst = max(worst, a[first] - lo)
                    else:
                        band = a[last_ok + 1] - a[first - 1]
                        pockets.append((*where, round(float(a[first]), 4), round(float(band), 4)))
                        assert lo < a[last_ok + 1] + 1e-9, where
                    pairs += 1
    width = max((b for *_, b in pockets), default=0.0)
    print(
        f"\n{pairs} slot/gait pairs; monotone: worst (first failure - bisection) = {worst:.4f} P;"
        f" {len(pockets)} non-monotone pockets, widest band {width:.4f} P: {pockets}"
    )
    assert pairs >= 200
    assert width <= 0.02  # pockets are narrow bands at the threshold (a finding)


@pytest.mark.slow
def test_binary_runs_of_the_profile_equal_the_scan(cases):
    """The profile's first evaluation is the binary test (a = impulse_scale = 0.99)."""
    n = 0
    for _, _, slots, prof, sizes, scan in cases:
        for g in range(len(slots)):
            for j, slot in enumerate(slots[g]):
                if prof["valid"][g, slot]:
                    for s in range(2):
                        k = int(np.argmin(np.abs(sizes[g, j, s] - 0.99)))
                        assert abs(sizes[g, j, s, k] - 0.99) < 1e-12
                        assert prof["binary_failed"][g, s, slot] == scan[g, j, s, k]
                        n += 1
    assert n >= 200
