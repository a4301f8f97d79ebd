"""Robustness against a dense scan at 0.25 ms (issue 27, "what must hold").

Seeded gaits of both tunings (preview_R 1e-6 and 3e-3), both LQR basins (region,
symmetric) and both planes; per gait ``--slots`` random slots × both signs. For each
slot/sign pair the record mode's answer at the robustness scenarios' default step
(1 ms, :data:`zmpjax.scenarios.cart_robustness.ROBUSTNESS_SUBSTEPS`) and default
search is compared with a plain scan: one ordinary push-test run from t = 0 per push
size a = 0, 0.002, …, 1.998 P at 0.25 ms (sim_substeps 20), judged by the binary
test's rule (:func:`zmpjax.testing.push_scan.plain_scan`, as tests/test_robustness_scan.py). The scan's answer is
its first failing size f; the search agrees when lo < f ≤ lo + resolution(lo) + 0.002.

Also printed: the failure bands the scans show (a failing interval with survival
above it, the non-monotone pockets), and for scan steps 0.1 … 0.01 how many pairs a
scan from 0 on that grid would miss (the grid skips the first band), computed from
the dense scans themselves. Short walks (one regular step, as the test) for time.

    python benchmarks/converge_robustness.py [--gaits 6] [--slots 4] [--json out.json]
    python benchmarks/converge_robustness.py --smoke
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

jax.config.update("jax_enable_x64", True)

from zmpjax.scenarios.cart_robustness import (  # noqa: E402
    ROBUSTNESS_SUBSTEPS,
    robustness_static_sizes,
)
from zmpjax.sim.planes import frontal_plane, sagittal_plane  # noqa: E402
from zmpjax.sim.robustness_search import resolution  # noqa: E402
from zmpjax.testing.push_scan import plain_scan, seeded_walks  # noqa: E402

STEP, N_SCAN, REF_SUBSTEPS = 0.002, 1000, 20
SHORT = dict(n_steps=1, accel_step_time=0.0, stop_step_time=0.0, settle_time=1.5)
PLANES = {"cart_walking_robustness": sagittal_plane, "cart_frontal_robustness": frontal_plane}


def _cols(rng, n, scenario):
    combos = [(R, b) for R in (1e-6, 3e-3) for b in ("region", "symmetric")]
    return seeded_walks(
        scenario,
        rng,
        n,
        **SHORT,
        preview_R=np.array([combos[i % 4][0] for i in range(n)]),
        lqr_basin=np.array([combos[i % 4][1] for i in range(n)]),
    )


def _bands(a, fails):
    """The failing intervals [start, end) of one scan (end inf: to the scan's end)."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], fails.astype(int), [0]])))
    starts, ends = a[edges[::2]], edges[1::2]
    return [(float(s), float(a[e]) if e < len(a) else np.inf) for s, e in zip(starts, ends)]


def _skips_first_band(bands, step, scale=0.99):
    """A scan from 0 in steps of ``step`` (plus ``scale``) lands in a later failing band
    than the first (or in none): its bisection then brackets a later failure."""
    if not bands:
        return False
    grid = np.union1d(np.arange(1, int(2.0 / step) + 1) * step, [scale])
    s, e = bands[0]
    return not np.any((grid >= s) & (grid < e))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gaits", type=int, default=12, help="gaits per plane (4 tuning/basin combos)")
    ap.add_argument("--slots", type=int, default=4)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--smoke", action="store_true")
    a = ap.parse_args(argv)
    if a.smoke:
        a.gaits, a.slots = 4, 1
    rng = np.random.default_rng(27)
    rows, t0 = [], time.perf_counter()
    for scenario, plane in PLANES.items():
        sc, cols = _cols(rng, a.gaits, scenario)
        static = robustness_static_sizes(cols)
        slots = np.stack([rng.choice(static["n_impulses"] - 4, a.slots, replace=False)
                          for _ in range(a.gaits)])  # fmt: skip
        prof = jax.device_get(jax.jit(jax.vmap(sc.record))(sc.make_params(cols, static)))
        prof = prof["sagittal" if plane is sagittal_plane else "frontal"]
        ref_cols = dict(cols, sim_substeps=np.full(a.gaits, REF_SUBSTEPS))
        ref_static = robustness_static_sizes(ref_cols)
        sizes = np.broadcast_to(np.arange(N_SCAN) * STEP, (a.gaits, a.slots, 2, N_SCAN))
        scan = np.asarray(
            jax.jit(jax.vmap(functools.partial(plain_scan, plane=plane)))(
                sc.make_params(ref_cols, ref_static), jnp.asarray(slots), jnp.asarray(sizes)
            )
        )
        for g in range(a.gaits):
            if prof["nominal_failed"][g]:
                continue
            for j, slot in enumerate(slots[g]):
                if not prof["valid"][g, slot]:
                    continue
                for s in range(2):
                    x, f = sizes[g, j, s], scan[g, j, s]
                    bands = _bands(x, f)
                    lo = float(prof["robustness"][g, s, slot])
                    first = bands[0][0] if bands else np.inf
                    res = float(resolution(lo, 0.005, 0.002))
                    rows.append(dict(
                        plane=scenario.split("_")[1], preview_R=float(cols["preview_R"][g]),
                        basin=str(cols["lqr_basin"][g]), gait=g, slot=int(slot), sign=1 - 2 * s,
                        search=lo, first_failure=first, bands=bands,
                        agrees=bool((lo < first <= lo + res + STEP + 1e-9)
                                    or (first == np.inf and lo >= x[-1] - 0.01)),
                    ))  # fmt: skip
        print(f"{scenario}: {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
    n = len(rows)
    agree = sum(r["agrees"] for r in rows)
    pockets = [r for r in rows if len(r["bands"]) > 1 or (r["bands"] and r["bands"][0][1] < np.inf)]
    print(f"\n{n} slot/gait pairs (unpushed walk stable); search at {ROBUSTNESS_SUBSTEPS} substeps "
          f"vs dense scan at {REF_SUBSTEPS}: {agree} agree ({100 * agree / max(n, 1):.1f} %)")  # fmt: skip
    by = {}
    for r in rows:
        k = (r["plane"], r["preview_R"], r["basin"])
        by.setdefault(k, [0, 0])
        by[k][0] += 1
        by[k][1] += r["agrees"]
    print("| plane | preview_R | basin | pairs | agree |\n|---|---|---|---|---|")
    for (pl, R, b), (m, ok) in sorted(by.items()):
        print(f"| {pl} | {R:g} | {b} | {m} | {ok} |")
    print(f"\nscans with a failing band below a survival (non-monotone): {len(pockets)}")
    for r in pockets[:20]:
        w = [round(e - s, 4) for s, e in r["bands"] if e < np.inf]
        print(f"  {r['plane']} R={r['preview_R']:g} {r['basin']} gait {r['gait']} slot {r['slot']}"
              f" sign {r['sign']:+d}: first failure {r['first_failure']:.3f}, search "
              f"{r['search']:.4f}, band widths {w}")  # fmt: skip
    bad = [r for r in rows if not r["agrees"]]
    print(f"\ndisagreeing pairs: {len(bad)}")
    for r in bad[:30]:
        print(f"  {r['plane']} R={r['preview_R']:g} {r['basin']} gait {r['gait']} slot {r['slot']}"
              f" sign {r['sign']:+d}: dense first failure {r['first_failure']:.4f}, search "
              f"{r['search']:.4f}")  # fmt: skip
    print("\n| scan step | pairs a scan from 0 misses (first band skipped) |\n|---|---|")
    for step in (0.1, 0.05, 0.02, 0.01):
        miss = sum(_skips_first_band(r["bands"], step) for r in rows)
        print(f"| {step} | {miss} of {n} |")
    print(f"\ntotal {time.perf_counter() - t0:.0f} s")
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1, default=float))
    if not a.smoke and n < 300:
        print(f"fewer than 300 pairs ({n}): raise --gaits", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
