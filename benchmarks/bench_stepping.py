"""How much stepping buys (issue 32): the robustness map with and without step adjustment.

Runs the quick Table 2.2 robustness grid (``sweeps/quick/table_2_2_robustness.yaml``:
24 gaits of the grid of ``sweeps/quick/table_2_2.yaml``, ``cart_walking_robustness``
at 1 ms) twice through the sweep engine in one process: fixed footholds
(``max_steps`` 0, today's walk) and with step adjustment (``max_steps`` N,
``max_step_length``, ``min_step_time``; :mod:`zmpjax.control.stepping`),
alternating ``--reps`` times. Compile time (from the dataset manifest) and run time
(wall − compile) are reported apart, with the stepping / fixed ratio (issue 32's
target: ≤ 3×), and the process CPU time of each map (compile and run, all threads;
other processes' load moves it far less than wall time) with its ratio. Then both maps side by side per gait (robustness in units of the
single-support push m ω r, and their ratio) and the Table 2.2 box at each
``--levels`` robustness level with and without stepping (:mod:`zmpjax.analysis.bounds`).

    python benchmarks/bench_stepping.py [--steps 2] [--step-length 0.4] [--step-time 0.3]
    python benchmarks/bench_stepping.py --smoke   # tiny, seconds, exit 0
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import yaml

from zmpjax.analysis.stepping import format_boxes, stepping_boxes, stepping_ratio
from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load

ROOT = Path(__file__).resolve().parents[1]
GRID = ROOT / "sweeps" / "quick" / "table_2_2_robustness.yaml"
AXES = ("com_height", "step_size", "step_time", "double_support")


def _sweep(tmp: Path, tag: str, steps: int, args) -> Path:
    spec = yaml.safe_load(GRID.read_text())
    spec["name"] = f"bench_stepping_{tag}"
    spec["config"] = str(ROOT / "configs" / "atlas_cart.yaml")
    fixed = dict(spec.get("fixed") or {})
    fixed.update(max_steps=steps)
    if steps:
        fixed.update(max_step_length=args.step_length, min_step_time=args.step_time)
        if args.stepping_scan_step is not None:
            fixed.update(robustness_scan_step=args.stepping_scan_step)
    if args.smoke:
        spec["grid"] = {
            "com_height": {"values": [0.8]},
            "step_size": {"values": [0.3]},
            "step_time": {"values": [0.6]},
            "double_support": {"values": [0.2, 0.5]},
        }
        spec["chunk"] = 2
        fixed.update(
            n_steps=1, accel_step_time=0.0, stop_step_time=0.0, settle_time=0.5,
            impulse_every=0.1, sim_substeps=1,
        )  # fmt: skip
        # the fixed map is then bench_robustness's smoke 5 ms map: the same program, which
        # the test run's persistent compilation cache compiles once for both
    spec["fixed"] = fixed
    path = tmp / f"{tag}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def _run(tmp: Path, tag: str, steps: int, args) -> dict:
    path = _sweep(tmp, tag, steps, args)
    out = tmp / tag
    t0, c0 = time.perf_counter(), time.process_time()
    run_sweep(path, out, force=True, resume=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    manifest = json.loads((out / "manifest.json").read_text())
    compile_s = float(manifest.get("compile_seconds", 0.0))
    df = load(out).sort_values(list(AXES)).reset_index(drop=True)
    return dict(wall=wall, compile=compile_s, run=wall - compile_s, cpu=cpu, n=len(df), df=df)


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime unavailable"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2, help="max_steps of the stepping map")
    ap.add_argument("--step-length", type=float, default=0.4, help="max_step_length [m]")
    ap.add_argument("--step-time", type=float, default=0.3, help="min_step_time [s]")
    ap.add_argument(
        "--stepping-scan-step", type=float, default=None,
        help="robustness_scan_step of the stepping map (default: the sweep's, 0.1)",
    )  # fmt: skip
    ap.add_argument("--levels", default="0.99,1.5,2.0", help="robustness levels of the boxes")
    ap.add_argument("--reps", type=int, default=1, help="alternated repetitions")
    ap.add_argument("--smoke", action="store_true", help="tiny grid, seconds")
    args = ap.parse_args(argv)
    print(f"start: {_uptime()}")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(max(args.reps, 1)):
            fixed = _run(Path(tmp), f"fixed_{rep}", 0, args)
            stepped = _run(Path(tmp), f"stepping_{rep}", args.steps, args)
            rows.append((fixed, stepped))
            print(f"rep {rep}: done; {_uptime()}")
    print()
    print(
        "| rep | gaits | fixed run [s] | fixed compile [s] | stepping run [s] "
        "| stepping compile [s] | stepping / fixed (run) | CPU fixed / stepping [s] "
        "| stepping / fixed (CPU) | evaluations fixed / stepping |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for i, (f, s) in enumerate(rows):
        print(
            f"| {i} | {f['n']} | {f['run']:.1f} | {f['compile']:.1f} | {s['run']:.1f} | "
            f"{s['compile']:.1f} | {s['run'] / f['run']:.2f}x | {f['cpu']:.1f} / {s['cpu']:.1f} "
            f"| {s['cpu'] / f['cpu']:.2f}x | "
            f"{f['df'].evaluations.mean():.1f} / {s['df'].evaluations.mean():.1f} |"
        )
    f, s = rows[-1][0]["df"], rows[-1][1]["df"]
    both = pd.concat([f.assign(max_steps=0), s.assign(max_steps=args.steps)], ignore_index=True)
    r = stepping_ratio(both, args.steps)  # per gait, both maps (zmpjax.analysis.stepping)
    assert len(r) == len(f) == len(s)
    print(
        f"\nmax_steps {args.steps}, max_step_length {args.step_length} m, min_step_time "
        f"{args.step_time} s, stepping scan step {args.stepping_scan_step or 'default'}. "
        "Robustness [x m w r] per gait, fixed | stepping | ratio:"
    )
    print("| z_c | d_S | T_S | f_DS | fixed | stepping | ratio | stepping weakest phase |")
    print("|---:|---:|---:|---:|---:|---:|---:|---|")
    for g in r.itertuples():
        print(
            f"| {g.com_height:g} | {g.step_size:g} | {g.step_time:g} | {g.double_support:g} "
            f"| {g.fixed:.3f} | {g.stepping:.3f} | {g.ratio:.2f} | {g.weakest_phase_stepping} |"
        )
    print(
        f"\nratio: min {r.ratio.min():.2f}, median {r.ratio.median():.2f}, max {r.ratio.max():.2f}; "
        f"stepping below fixed (beyond 1 %): {int((r.ratio < 0.99).sum())}; capped rows "
        f"fixed {int(r.robustness_capped_fixed.sum())}, stepping "
        f"{int(r.robustness_capped_stepping.sum())}"
    )
    levels = [float(v) for v in args.levels.split(",")]
    print("\nTable 2.2 box per robustness level, fixed (max_steps 0) and with stepping:")
    print(format_boxes(stepping_boxes(both, levels, args.steps)))
    print(f"end: {_uptime()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
