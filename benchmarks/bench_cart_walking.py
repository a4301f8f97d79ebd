"""Throughput of the walking push test (issue 2, SPEC §2.4) on this machine.

    python benchmarks/bench_cart_walking.py [--quick] [--batches 64 256 ...]
    python benchmarks/bench_cart_walking.py --step-check [--quick]

Default mode: ``jax.jit(tiled_vmap(cart_walking, 64))`` (zmpjax.batching) for batches of gait
configurations (compile time by ``.lower().compile()``, kept apart from the
execution, timed with ``block_until_ready``), side by side in the same
process with (a) the NumPy implementation vectorised over (configs, runs)
and (b) the per-configuration scalar Python loop of
``zmpjax.testing.numpy_cart`` (timed on a few configurations and
extrapolated per configuration). Configurations are drawn on a grid over
CoM height, step time, step size and double support with the default pattern
(4 regular steps, impulses every 0.05 s, both signs, + one unpushed run).

Simulated cart steps = Σ over configurations of runs × samples up to the end
of the settle phase (the work every implementation must do; the JAX batch
also scans padding samples and padding impulse slots of shorter
configurations, which are not counted).

``--step-check``: fraction of verdicts that change between sim_substeps 1
and 2 on a stated grid, impulse_scale chosen so verdicts are mixed.
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import platform
import subprocess
import time

import jax
import numpy as np

import zmpjax  # noqa: F401  (float64)
from zmpjax.batching import tiled_vmap
from zmpjax.scenarios.cart_walking import SCENARIO, cart_walking, make_params, static_sizes
from zmpjax.testing import numpy_cart as ref

GRID = dict(
    com_height=np.linspace(0.5, 0.9, 5),
    step_time=np.linspace(0.6, 1.2, 4),
    step_size=np.linspace(0.2, 0.45, 6),
    double_support=np.linspace(0.2, 0.8, 7),
)
# hand-counted float64 operations per lane of one cart step (sim.cart.rollout
# step with the precomputed CombinedLaw: kick 1, errors 2, a/b/c1/c2 linear in (e, ė) 12,
# atan(c2/c1) 31 (reduction 4, 2 divisions, the two Cephes polynomials 17, assembly 8),
# phase 1, ρ 3 + sqrt 1, exponent 1, extrema 3, min/max 4, LQR force 5, divergent
# component 2, limit force 2, ZMP 2, margin 4, limit count 1, ZOH 6 = 80; per-configuration
# and per-sample terms (the allowed band, p_plan) are computed outside the lane loop and
# left out; compares and selects are not counted) plus one exp. XLA's cost_analysis() is
# printed too but counts the scan body once, not per iteration, so it is not used.
TILE = 64  # configurations per vmap inside one call (zmpjax.batching.tiled_vmap)
FLOPS_ARITH = 80
N_TRANSCENDENTAL = 1
FLOPS_PER_TRANSCENDENTAL = 20  # a vectorised polynomial evaluation (assumption)


def machine() -> dict:
    out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    info = dict(line.split(":", 1) for line in out.splitlines() if ":" in line)
    info = {k.strip(): v.strip() for k, v in info.items()}
    flags = info.get("Flags", "")
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    bogo = float(info.get("BogoMIPS", "0") or 0)
    mhz = float(info.get("CPU max MHz", info.get("CPU MHz", 0)) or 0) or bogo / 2
    return dict(
        model=info.get("Model name", platform.processor()),
        cores=os.cpu_count(),
        ghz=mhz / 1000,
        avx512="avx512f" in flags,
        mem_gib=mem,
        jax=jax.__version__,
        numpy=np.__version__,
        python=platform.python_version(),
        load=os.getloadavg(),
    )


def peak_flops(m: dict) -> tuple[float, str]:
    lanes = 8 if m["avx512"] else 4
    per_cycle = 2 * 2 * lanes  # 2 FMA units × (mul + add) × float64 lanes
    note = (
        f"{m['cores']} cores × {m['ghz']:.2f} GHz × {per_cycle} float64 FLOP/cycle "
        f"({'AVX-512' if m['avx512'] else 'AVX2'}, 2 FMA units)"
    )
    return m["cores"] * m["ghz"] * 1e9 * per_cycle, note


def grid_columns(n: int, seed: int = 0, **extra) -> dict:
    """n configurations: the grid points in a fixed shuffled order (repeated if n > grid)."""
    points = list(itertools.product(*GRID.values()))
    order = np.random.default_rng(seed).permutation(len(points))
    pick = [points[order[i % len(points)]] for i in range(n)]
    cols = {k: np.array([p[j] for p in pick]) for j, k in enumerate(GRID)}
    for k, v in extra.items():
        cols[k] = np.broadcast_to(np.asarray(v), (n,)).copy()
    return SCENARIO.columns(cols, n=n)


def useful_steps(cols: dict) -> np.ndarray:
    """runs × samples (to the end of the settle phase) of every configuration."""
    walk = cols["accel_step_time"] + cols["n_steps"] * cols["step_time"] + cols["stop_step_time"]
    h = cols["preview_T"] / cols["sim_substeps"]
    n_imp = np.floor(walk / cols["impulse_every"] + 1e-9) + 1
    samples = np.round((walk + cols["settle_time"]) / h) + 1
    return (2 * n_imp + 1) * samples


def time_jax(cols: dict, reps: int, tile: int | None = TILE) -> dict:
    """jit(tiled vmap(cart_walking)) with the batch sharded over the local devices (as the
    engine does); ``tile`` configurations per vmap (zmpjax.batching), None: one vmap."""
    from zmpjax.sweep.execute import place_batch

    n = len(next(iter(cols.values())))
    params, shards = place_batch(make_params(cols, static_sizes(cols)), n)
    f = jax.jit(tiled_vmap(cart_walking, tile, shards))
    t0 = time.perf_counter()
    compiled = f.lower(params).compile()
    t_compile = time.perf_counter() - t0
    best = math.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        out = jax.block_until_ready(compiled(params))
        best = min(best, time.perf_counter() - t0)
    cost = compiled.cost_analysis()
    cost = cost[0] if isinstance(cost, list) else cost
    return dict(compile=t_compile, run=best, out=out, cost_flops=(cost or {}).get("flops"))


def time_numpy(cols: dict) -> tuple[float, list]:
    t0 = time.perf_counter()
    res = ref.cart_walking_vectorised(cols)
    return time.perf_counter() - t0, res


def time_loop(cols: dict) -> tuple[float, list]:
    t0 = time.perf_counter()
    res = ref.cart_walking_loop(cols)
    return time.perf_counter() - t0, res


def bench(args) -> None:
    m = machine()
    peak, peak_note = peak_flops(m)
    flops_step = FLOPS_ARITH + N_TRANSCENDENTAL * FLOPS_PER_TRANSCENDENTAL
    print(f"machine: {m}")
    print(
        f"JAX devices: {jax.device_count()} ({jax.devices()[0].platform}), batch sharded over them"
    )
    print(f"peak: {peak / 1e9:.1f} GFLOP/s = {peak_note}")
    print(
        f"FLOPs per cart step (hand count): {FLOPS_ARITH} arithmetic + {N_TRANSCENDENTAL} "
        f"transcendentals × {FLOPS_PER_TRANSCENDENTAL} = {flops_step}"
    )
    loop_cols = grid_columns(args.loop_configs, seed=1)
    t_loop, _ = time_loop(loop_cols)
    loop_per_cfg = t_loop / args.loop_configs
    loop_steps_s = useful_steps(loop_cols).sum() / t_loop
    print(
        f"(b) Python loop: {args.loop_configs} configs in {t_loop:.2f} s -> "
        f"{loop_per_cfg:.3f} s/config, {loop_steps_s:.3g} steps/s (extrapolated per config)"
    )
    rows = []
    np_rate = None  # configs/s of the vectorised NumPy at the largest batch it ran
    for B in args.batches:
        cols = grid_columns(B)
        steps = useful_steps(cols).sum()
        j = time_jax(cols, args.reps if B <= 256 else 1)
        row = dict(
            batch=B,
            compile=j["compile"],
            jax_run=j["run"],
            jax_cfg_s=B / j["run"],
            jax_steps_s=steps / j["run"],
            steps_per_cfg=steps / B,
            cost_flops=j["cost_flops"],
        )
        if B <= args.numpy_max_batch:
            t_np, res = time_numpy(cols)
            np_rate = B / t_np
            row.update(np_run=t_np, np_measured=True)
            jo = {k: np.asarray(v) for k, v in j["out"].items()}
            agree = np.array_equal(jo["stable"], [r["stable"] for r in res]) and np.array_equal(
                jo["n_failed"], [r["n_failed"] for r in res]
            )
            row["verdicts_agree"] = bool(agree)  # verdicts and failure counts
            bounded = np.abs([r["final_capture_point"] for r in res]) < 1.0  # no run diverged
            dm = np.abs(jo["worst_zmp_margin"] - [r["worst_zmp_margin"] for r in res])
            row["margin_diff"] = float(dm[bounded].max()) if bounded.any() else math.nan
        else:
            row.update(np_run=B / np_rate, np_measured=False)
        row["np_cfg_s"] = B / row["np_run"]
        row["np_steps_s"] = steps / row["np_run"]
        row["loop_run"] = loop_per_cfg * B
        row["loop_cfg_s"] = 1 / loop_per_cfg
        row["jax_over_np"] = row["np_run"] / row["jax_run"]
        row["jax_over_loop"] = row["loop_run"] / row["jax_run"]
        row["peak_fraction"] = row["jax_steps_s"] * flops_step / peak
        rows.append(row)
        print(
            f"B={B:5d}  compile {row['compile']:.2f} s  JAX {row['jax_run']:.2f} s "
            f"({row['jax_cfg_s']:.1f} cfg/s, {row['jax_steps_s']:.3g} steps/s)  "
            f"NumPy {'' if row['np_measured'] else '~'}{row['np_run']:.2f} s "
            f"({row['np_steps_s']:.3g} steps/s)  loop ~{row['loop_run']:.0f} s  "
            f"JAX/(a) {row['jax_over_np']:.2f}x  JAX/(b) {row['jax_over_loop']:.0f}x  "
            f"peak {100 * row['peak_fraction']:.3f} %  "
            f"verdicts+counts agree {row.get('verdicts_agree', 'n/a')} "
            f"(max |d margin| {row.get('margin_diff', math.nan):.1e} m)  "
            f"XLA cost_analysis flops {row['cost_flops']}",
            flush=True,
        )
    print(f"load average at the end: {os.getloadavg()}")


STEP_CHECK_VARIANTS = {
    # the thesis's likely 0.8 s preview: overshoot makes gait variables decide (mixed verdicts)
    "horizon0.8": dict(impulse_scale=0.99, preview_horizon=0.8),
    # a sluggish generator (R = 1e-2): likewise
    "R1e-2": dict(impulse_scale=0.99, preview_R=1e-2),
    # the single-support knife edge: impulse within 0.5 % above the continuous-time limit
    "knife": dict(impulse_scale=[1.0, 1.001, 1.002, 1.003, 1.004, 1.005]),
}


def step_check(args) -> None:
    n = 200 if not args.quick else 40
    f = jax.jit(jax.vmap(cart_walking))
    grid = {k: (float(v.min()), float(v.max()), len(v)) for k, v in GRID.items()}
    print(f"step check grid: {n} of the {math.prod(len(v) for v in GRID.values())} points {grid}")
    for name in args.variants:
        extra = dict(STEP_CHECK_VARIANTS[name])
        extra["impulse_scale"] = np.resize(np.asarray(extra["impulse_scale"]), n)  # cycled
        cols1 = grid_columns(n, seed=2, **extra)
        cols2 = grid_columns(n, seed=2, sim_substeps=2, **extra)
        t0 = time.perf_counter()
        v1 = np.asarray(f(make_params(cols1, static_sizes(cols1)))["stable"])
        v2 = np.asarray(f(make_params(cols2, static_sizes(cols2)))["stable"])
        changed = v1 != v2
        print(
            f"  {name} {STEP_CHECK_VARIANTS[name]}: stable {v1.mean():.1%} at h = T, "
            f"{v2.mean():.1%} at h = T/2; verdicts changed {changed.sum()}/{n} = "
            f"{changed.mean():.2%} (stable->unstable {np.sum(v1 & ~v2)}, "
            f"unstable->stable {np.sum(~v1 & v2)}; {time.perf_counter() - t0:.0f} s)",
            flush=True,
        )
        for i in np.flatnonzero(changed)[: args.show]:
            shown = {k: round(float(cols1[k][i]), 4) for k in (*GRID, "impulse_scale")}
            print("    changed:", shown, v1[i], "->", v2[i])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="batches 64, 256; 1 rep")
    ap.add_argument("--smoke", action="store_true", help="batch 8, 1 rep, 1 loop config (seconds)")
    ap.add_argument("--step-check", action="store_true")
    ap.add_argument("--batches", type=int, nargs="*")
    ap.add_argument("--reps", type=int, default=None)
    ap.add_argument(
        "--numpy-max-batch",
        type=int,
        default=1024,
        help="largest batch run with NumPy; larger ones extrapolate its configs/s",
    )
    ap.add_argument("--loop-configs", type=int, default=3)
    ap.add_argument(
        "--variants", nargs="+", default=list(STEP_CHECK_VARIANTS), choices=STEP_CHECK_VARIANTS
    )
    ap.add_argument("--show", type=int, default=5, help="step check: changed configs to print")
    ap.add_argument(
        "--devices",
        type=int,
        default=0,
        help="JAX CPU devices the batch is sharded over (0: one per core, as the zmpjax CLI)",
    )
    args = ap.parse_args()
    if args.devices != 1:
        from zmpjax.cli import use_all_cpu_cores

        if args.devices > 1:
            jax.config.update("jax_num_cpu_devices", args.devices)
        else:
            use_all_cpu_cores()
    if args.smoke:
        args.batches, args.reps, args.loop_configs, args.numpy_max_batch = [8], 1, 1, 8
    if args.batches is None:
        args.batches = [64, 256] if args.quick else [64, 256, 1024, 4096]
    if args.reps is None:
        args.reps = 1 if args.quick else 2
    if args.step_check:
        step_check(args)
    else:
        bench(args)


if __name__ == "__main__":
    main()
