"""Run time of one pose optimisation (issue 7): n_iter Adam iterations x a batch of
(start, CoM height) lanes, surrogate 'linear' (MFC) and 'capture' (ATR).

Side by side in one process: (a) the jitted, vmapped optimisation with jax.grad;
(b) the same compiled single-lane optimisation called once per lane (per-start loop);
(c) (a) with central finite-difference gradients instead of jax.grad.
Compilation (first call) and execution (best of 3 warm calls) are timed separately.
``--smoke``: 5 iterations on one lane, one warm call; (a) and (b) are then the same
compiled program, so (b)'s compile reads about 0 s.

    python benchmarks/bench_pose_opt.py [--n-iter 400] [--starts 4]
"""

from __future__ import annotations

import argparse
import time

import jax
import numpy as np

import zmpjax  # noqa: F401  (float64)
from zmpjax.optimize import constraints as cons
from zmpjax.optimize import pose_opt as po
from zmpjax.optimize.config import PoseOptConfig
from zmpjax.optimize.run import starting_poses


def timed(f, repeats=3):
    t0 = time.perf_counter()
    jax.block_until_ready(f().q)
    first = time.perf_counter() - t0
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(f().q)
        best = min(best, time.perf_counter() - t0)
    return first - best, best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n-iter", type=int, default=400)
    ap.add_argument("--starts", type=int, default=4)
    ap.add_argument("--smoke", action="store_true", help="5 iterations, 1 lane, 1 repeat (tests)")
    args = ap.parse_args()
    if args.smoke:
        args.n_iter, args.starts = 5, 1
    cfg = PoseOptConfig(n_starts=args.starts)
    u0, hs, _ = starting_poses(cfg)
    repeats = 3
    if args.smoke:  # one lane: (a) and (b) are then one compiled program, compiled once
        u0, hs, repeats = u0[:1], hs[:1], 1
    B, n = len(hs), args.n_iter
    print(
        f"load {open('/proc/loadavg').read().split()[:3]}, jax {jax.__version__}, "
        f"{jax.devices()[0].device_kind}, batch {B} lanes x {n} iterations"
    )
    for name in ("linear",) if args.smoke else ("linear", "capture"):
        kw = dict(
            surrogate=name, n_iter=n, learning_rate=cfg.learning_rate, limits=cons.JOINT_LIMITS
        )
        comp_v, run_v = timed(lambda kw=kw: po.optimise(u0, hs, **kw), repeats)
        comp_l, run_l1 = timed(lambda kw=kw: po.optimise(u0[:1], hs[:1], **kw), repeats)
        run_l = run_l1 * B  # the per-start loop: B calls of the compiled single-lane function
        comp_f, run_f = timed(lambda kw=kw: po.optimise(u0, hs, fd_step=1e-5, **kw), repeats)
        evals = B * n
        print(
            f"{name}: (a) vmapped grad: compile {comp_v:.1f} s, run {run_v:.3f} s "
            f"({evals / run_v:.0f} lane-iterations/s)"
        )
        print(
            f"{name}: (b) per-start loop: compile {comp_l:.1f} s, run {run_l:.3f} s "
            f"-> (a) is {run_l / run_v:.1f}x faster"
        )
        print(
            f"{name}: (c) vmapped FD gradient: compile {comp_f:.1f} s, run {run_f:.3f} s "
            f"-> grad is {run_f / run_v:.1f}x faster"
        )
    print(f"load after {open('/proc/loadavg').read().split()[:3]}")


if __name__ == "__main__":
    main()
