"""The first failure from below vs a brute-force scan of the push size (issues 15, 27).

For seeded random gaits of both tunings (atlas_cart.yaml: preview_R 1e-6;
thesis_match.yaml: 3e-3), both LQR basins and both planes, the record mode's
per-slot search (:func:`zmpjax.sim.robustness.robustness_profile`: restarted
runs, a scan from 0 in steps of robustness_scan_step, bisection of the first
failing interval) is compared with a plain scan: for each chosen slot and sign,
one ordinary push-test run from t = 0 (:func:`zmpjax.sim.cart.rollout`, the
binary test's loop) per push size a = 0, STEP, 2·STEP, … (× the worst
single-support push P), judged by the binary test's rule. The scan's answer is
its first failing size. Both at the same simulation step (5 ms here, for time:
the property checked is the search's; the step's convergence to 0.25 ms is
benchmarks/converge_robustness.py). ≥ 200 slot/gait pairs.
"""

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.scenarios.cart_robustness import robustness_static_sizes
from zmpjax.sim.planes import frontal_plane, sagittal_plane
from zmpjax.sim.robustness_search import resolution
from zmpjax.testing.push_scan import plain_scan, seeded_walks

STEP = 0.002  # scan resolution, x P (issue 27)
N_SCAN = 1000  # push sizes 0 .. 1.998 P
N_GAITS = 6  # per (tuning, plane), basins alternating
N_SLOTS = 6  # slots per gait, each with both signs: 6 x 6 x 2 x 4 = 288 pairs
SHORT = dict(n_steps=1, accel_step_time=0.0, stop_step_time=0.0, settle_time=1.5, sim_substeps=1)
TUNINGS = {"default": 1e-6, "thesis_match": 3e-3}  # preview_R
PLANES = {
    "cart_walking_robustness": ("sagittal", sagittal_plane),
    "cart_frontal_robustness": ("frontal", frontal_plane),
}


def _gaits(rng, scenario):
    """N_GAITS seeded gaits of each tuning (the first N_GAITS default, then thesis_match)."""
    n = N_GAITS * len(TUNINGS)
    return seeded_walks(
        scenario,
        rng,
        n,
        **SHORT,
        preview_R=np.repeat(list(TUNINGS.values()), N_GAITS),
        lqr_basin=np.tile(["region", "symmetric"], n // 2),
    )


def _record_run_scan(sc, plane):
    """The record mode, the sweep metric and the plain scan of the same gaits, as one
    program: one compile per plane instead of three (their common part, the gaits' plans
    and gains, compiled and computed once; each output is the function's own)."""
    scan = jax.vmap(functools.partial(plain_scan, plane=plane))

    def run(params, slots, sizes):
        return jax.vmap(sc.record)(params), jax.vmap(sc.run)(params), scan(params, slots, sizes)

    return jax.jit(run)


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
        sizes = np.broadcast_to(np.arange(N_SCAN) * STEP, (n_gaits, N_SLOTS, 2, N_SCAN))
        prof, metric, scan = jax.device_get(
            _record_run_scan(sc, plane)(params, jnp.asarray(slots), jnp.asarray(sizes))
        )
        prof = prof[plane_name]
        tuning = np.repeat(list(TUNINGS), N_GAITS)
        results.append((scenario, tuning, slots, prof, sizes, np.asarray(scan), metric))
    return results


@pytest.mark.slow
def test_search_finds_the_scans_first_failure(cases):
    """The scan's first failing size f and the search's answer lo (every evaluated push
    up to lo survived): lo < f ≤ lo + resolution(lo) + STEP. A failure of the scan
    below lo is a pocket narrower than the search's scan step between two of its
    points (a failing band with survival on both sides): counted, printed, bounded."""
    pairs, missed, worst, pockets = 0, [], 0.0, 0
    for scenario, tuning, slots, prof, sizes, scan, _ in cases:
        for g in range(len(slots)):
            if prof["nominal_failed"][g]:
                continue  # the unpushed walk fails: robustness 0 (the scan's a = 0 fails)
            for j, slot in enumerate(slots[g]):
                if not prof["valid"][g, slot]:
                    continue
                for s in range(2):
                    a, fails = sizes[g, j, s], scan[g, j, s]
                    where = (scenario, tuning[g], g, int(slot), s)
                    assert not fails[0], where  # the unpushed run survives
                    lo = prof["robustness"][g, s, slot]
                    if not fails.any():  # survives the whole scan: so does the search
                        assert lo >= a[-1] - 0.01, (*where, lo)
                        pairs += 1
                        continue
                    f = a[int(np.argmax(fails))]
                    pockets += bool(fails[a > f].size and not fails[a > f].all())
                    if f <= lo:
                        missed.append((*where, round(float(f), 4), round(float(lo), 4)))
                    else:
                        res = float(resolution(lo, 0.005, 0.002))
                        assert f <= lo + res + STEP + 1e-9, (*where, f, lo)
                        worst = max(worst, f - lo)
                    pairs += 1
    print(
        f"\n{pairs} slot/gait pairs; worst (first failure - search) = {worst:.4f} P; "
        f"{pockets} scans survive above their first failure; missed narrow pockets: {missed}"
    )
    assert pairs >= 200
    assert len(missed) <= 0.02 * pairs


@pytest.mark.slow
def test_sweep_metric_is_the_least_slot(cases):
    """The sweep metric (one search over all slots and signs at once) equals the least
    per-slot answer of the record mode to the resolution; its verdict is robustness ≥
    impulse_scale and implies the binary test's (its runs at impulse_scale)."""
    n = 0
    for _, _, _, prof, _, _, metric in cases:
        for g in range(len(metric["robustness"])):
            rob = prof["robustness"][g][:, prof["valid"][g]]
            least = 0.0 if prof["nominal_failed"][g] else float(rob.min())
            got = float(metric["robustness"][g])
            assert abs(got - least) <= float(resolution(least, 0.005, 0.002)) + 1e-9, (g, got)
            assert bool(metric["stable"][g]) == (got >= 0.99)
            if metric["stable"][g]:
                assert not prof["binary_failed"][g].any()
            n += 1
    assert n == 4 * N_GAITS
