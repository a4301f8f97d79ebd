"""Robustness map vs binary push test (issue 15): the same grid, side by side, one process.

Runs ``sweeps/table_2_2.yaml`` (``cart_walking``, the thesis's binary test, 6,885
gaits) and the same grid with ``cart_walking_robustness`` (the largest push every
slot and sign survives, :mod:`zmpjax.sim.robustness`) through the sweep engine
(:func:`zmpjax.sweep.engine.run_sweep`), alternating them ``--reps`` times; compile
time (from the dataset manifest) and run time (wall − compile) are reported apart.
The robustness map runs twice: at the binary test's 5 ms step (the same-step cost,
and its verdict check: every push up to impulse_scale surviving implies the binary
verdict, row by row) and at the robustness scenarios' default 1 ms (issue 27).
``--before REV`` also runs this benchmark of the code at git revision REV (a
temporary worktree, its own process), first, so both stand side by side with
their ratios. ``--com-heights`` restricts the grid to a stated subset of z_c
values (the cost per gait does not depend on z_c; say so when extrapolating).

    python benchmarks/bench_robustness.py [--com-heights 0.5,0.7,0.9] [--reps 1] [--before REV]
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

from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load

ROOT = Path(__file__).resolve().parents[1]


def _yaml(scenario: str, com_heights: str | None, smoke: bool, subset=(), substeps=None) -> str:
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
        elif smoke and line.startswith("chunk:"):
            line = "chunk: 2"
        for item in subset:
            axis, values = item.split("=", 1)
            if line.strip().startswith(f"{axis}:"):
                line = f"  {axis}: {{values: [{values}]}}"
        out.append(line)
    fixed = []
    if smoke:  # the 5 ms robustness map is then bench_stepping's smoke fixed map: one program
        fixed.append(
            "n_steps: 1, accel_step_time: 0.0, stop_step_time: 0.0, "
            "settle_time: 0.5, impulse_every: 0.1"
        )
        if scenario != "cart_walking":
            fixed.append("robustness_tol: 0.01, robustness_rel_tol: 0.01")
    if substeps is not None:
        fixed.append(f"sim_substeps: {substeps}")
    if fixed:
        out.append("fixed: {" + ", ".join(fixed) + "}")
    return "\n".join(out) + "\n"


def _run(scenario: str, tmp: Path, rep: int, args, substeps=None) -> dict:
    tag = f"{scenario}_{rep}_{substeps}"
    path = tmp / f"{tag}.yaml"
    path.write_text(_yaml(scenario, args.com_heights, args.smoke, args.subset, substeps))
    out = tmp / tag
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


def _before(rev: str, argv: list[str]) -> dict | None:
    """Run this benchmark as it was at git revision ``rev`` (its own worktree and process);
    its last table row as {binary, robustness} run seconds."""
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(tree), rev],
                       check=True)  # fmt: skip
        try:
            env = dict(os.environ, PYTHONPATH=str(tree))
            cmd = [sys.executable, str(tree / "benchmarks" / "bench_robustness.py"), *argv]
            out = subprocess.run(cmd, env=env, capture_output=True, text=True).stdout
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)])
    print(f"--- before ({rev}) ---\n{out}--- end before ---")
    rows = [ln for ln in out.splitlines() if ln.startswith("| ") and ln[2].isdigit()]
    if not rows:
        return None
    cells = [c.strip() for c in rows[-1].strip("|").split("|")]
    return dict(binary=float(cells[2]), robustness=float(cells[4]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--com-heights", default=None, help="comma list: a subset of z_c values")
    ap.add_argument(
        "--subset", action="append", default=[], metavar="AXIS=V1,V2", help="values of an axis"
    )
    ap.add_argument("--reps", type=int, default=1, help="alternated repetitions")
    ap.add_argument("--smoke", action="store_true", help="tiny grid, seconds")
    ap.add_argument("--before", metavar="REV", help="also run the code at this git revision")
    args = ap.parse_args(argv)
    print(f"start: {_uptime()}")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    before = None
    if args.before:
        own = list(argv if argv is not None else sys.argv[1:])
        i = own.index("--before")
        before = _before(args.before, own[:i] + own[i + 2 :])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(max(args.reps, 1)):
            b = _run("cart_walking", Path(tmp), rep, args)
            r5 = _run("cart_walking_robustness", Path(tmp), rep, args, substeps=1)
            r = _run("cart_walking_robustness", Path(tmp), rep, args)
            bs, rs = b["df"].stable.to_numpy(), r5["df"].stable.to_numpy()
            implied = bool(not (rs & ~bs).any())
            rows.append((b, r5, r, implied, int((bs & ~rs).sum())))
            print(
                f"rep {rep}: binary {b['n']} gaits run {b['run']:.1f} s (compile {b['compile']:.1f}"
                f" s); robustness at 5 ms run {r5['run']:.1f} s, at 1 ms {r['run']:.1f} s "
                f"(compile {r['compile']:.1f} s); {_uptime()}"
            )
    print()
    print(
        "| rep | gaits | binary run [s] | binary compile [s] | robustness 5 ms run [s] "
        "| robustness 1 ms run [s] | robustness compile [s] | 5 ms / binary | 1 ms / binary "
        "| robust-stable implies stable | stable, a smaller push fails |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|")
    for i, (b, r5, r, implied, pocket) in enumerate(rows):
        print(
            f"| {i} | {b['n']} | {b['run']:.1f} | {b['compile']:.1f} | {r5['run']:.1f} | "
            f"{r['run']:.1f} | {r['compile']:.1f} | {r5['run'] / b['run']:.2f}x | "
            f"{r['run'] / b['run']:.2f}x | {implied} | {pocket} |"
        )
    if before:
        b, r5, r = rows[-1][:3]
        print(
            f"\nbefore ({args.before}): binary run {before['binary']:.1f} s, robustness run "
            f"{before['robustness']:.1f} s. Now / before: binary {b['run'] / before['binary']:.2f}x,"
            f" robustness at the same 5 ms step {r5['run'] / before['robustness']:.2f}x, at the "
            f"1 ms default {r['run'] / before['robustness']:.2f}x"
        )
    df = rows[-1][2]["df"]
    print(
        f"\nrobustness (1 ms): min {df.robustness.min():.3f}, median {df.robustness.median():.3f},"
        f" max {df.robustness.max():.3f}; capped rows {int(df.robustness_capped.sum())}; "
        f"mean evaluations {df.evaluations.mean():.1f}; rows with pockets {int((df.pockets > 0).sum())}"
    )
    print(f"end: {_uptime()}")
    return 0 if all(row[3] for row in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
