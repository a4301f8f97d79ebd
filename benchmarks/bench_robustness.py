"""Robustness map vs binary push test (issue 15): the same grid, side by side, one process.

Runs ``sweeps/table_2_2.yaml`` (``cart_walking``, the thesis's binary test, 6,885
gaits) and the same grid with ``cart_walking_robustness`` (the largest push every
slot and sign survives, :mod:`zmpjax.sim.robustness`) through the sweep engine
(:func:`zmpjax.sweep.engine.run_sweep`), alternating them ``--reps`` times; compile
time (from the dataset manifest) and run time (wall − compile) are reported apart.
Also checks that the robustness dataset's ``stable`` equals the binary one row by
row. ``--com-heights`` restricts the grid to a stated subset of z_c values (the
cost per gait does not depend on z_c; say so when extrapolating).

    python benchmarks/bench_robustness.py [--com-heights 0.5,0.7,0.9] [--reps 1]
    python benchmarks/bench_robustness.py --smoke   # tiny, seconds, exit 0

Results go to the "## Robustness maps (issue 15)" section of benchmarks/RESULTS.md
(copy the printed table; the machine is shared, so record ``uptime`` beside it).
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

import numpy as np

from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load

ROOT = Path(__file__).resolve().parents[1]


def _yaml(scenario: str, com_heights: str | None, smoke: bool, subset=()) -> str:
    src = (ROOT / "sweeps" / "table_2_2.yaml").read_text().splitlines()
    out = []
    for line in src:
        if line.startswith("name:"):
            line = f"name: bench_{scenario}"
        elif line.startswith("scenario:"):
            line = f"scenario: {scenario}"
        elif line.startswith("config:"):
            line = f"config: {ROOT / 'configs' / 'atlas_cart.yaml'}"
        elif line.strip().startswith("com_height:") and (com_heights or smoke):
            line = f"  com_height: {{values: [{com_heights or '0.8'}]}}"
        elif smoke and line.strip().startswith("step_size:"):
            line = "  step_size: {values: [0.3]}"
        elif smoke and line.strip().startswith("step_time:"):
            line = "  step_time: {values: [0.6]}"
        elif smoke and line.strip().startswith("double_support:"):
            line = "  double_support: {values: [0.2, 0.5]}"
        for item in subset:
            axis, values = item.split("=", 1)
            if line.strip().startswith(f"{axis}:"):
                line = f"  {axis}: {{values: [{values}]}}"
        out.append(line)
    if smoke:
        out.append(
            "fixed: {n_steps: 1, accel_step_time: 0.0, stop_step_time: 0.0, "
            "settle_time: 0.5, impulse_every: 0.1}"
        )
    return "\n".join(out) + "\n"


def _run(scenario: str, tmp: Path, rep: int, args) -> dict:
    path = tmp / f"{scenario}_{rep}.yaml"
    path.write_text(_yaml(scenario, args.com_heights, args.smoke, args.subset))
    out = tmp / f"{scenario}_{rep}"
    t0 = time.perf_counter()
    run_sweep(path, out, force=True, resume=False)
    wall = time.perf_counter() - t0
    manifest = json.loads((out / "manifest.json").read_text())
    compile_s = float(manifest.get("compile_seconds", 0.0))
    df = load(out).sort_values("config_id").reset_index(drop=True)
    return dict(wall=wall, compile=compile_s, run=wall - compile_s, n=len(df), df=df)


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime unavailable"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--com-heights", default=None, help="comma list: a subset of z_c values")
    ap.add_argument(
        "--subset", action="append", default=[], metavar="AXIS=V1,V2", help="values of an axis"
    )
    ap.add_argument("--reps", type=int, default=1, help="alternated repetitions")
    ap.add_argument("--smoke", action="store_true", help="tiny grid, seconds")
    args = ap.parse_args(argv)
    print(f"start: {_uptime()}")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(max(args.reps, 1)):
            b = _run("cart_walking", Path(tmp), rep, args)
            r = _run("cart_walking_robustness", Path(tmp), rep, args)
            same = bool(np.array_equal(b["df"].stable.to_numpy(), r["df"].stable.to_numpy()))
            rows.append((b, r, same))
            print(
                f"rep {rep}: binary {b['n']} gaits run {b['run']:.1f} s (compile {b['compile']:.1f}"
                f" s); robustness run {r['run']:.1f} s (compile {r['compile']:.1f} s); "
                f"ratio {r['run'] / b['run']:.2f}x; verdicts equal: {same}; {_uptime()}"
            )
    print()
    print(
        "| rep | gaits | binary run [s] | binary compile [s] | robustness run [s] "
        "| robustness compile [s] | run ratio | wall ratio | verdicts equal |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for i, (b, r, same) in enumerate(rows):
        print(
            f"| {i} | {b['n']} | {b['run']:.1f} | {b['compile']:.1f} | {r['run']:.1f} | "
            f"{r['compile']:.1f} | {r['run'] / b['run']:.2f}x | {r['wall'] / b['wall']:.2f}x | {same} |"
        )
    df = rows[-1][1]["df"]
    print(
        f"\nrobustness: min {df.robustness.min():.3f}, median {df.robustness.median():.3f}, "
        f"max {df.robustness.max():.3f}; capped rows {int(df.robustness_capped.sum())}"
    )
    print(f"end: {_uptime()}")
    return 0 if all(same for *_, same in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
