"""Shared persistent compilation cache of Dask workers (issue 16).

Each run starts a fresh ``LocalCluster`` of one worker process, so every
worker is a new process with nothing compiled in memory:

1. *first worker*: empty cache folder -> it compiles and writes the cache;
2. *second worker*: a new worker process, same cache folder -> it loads;
3. *no cache* (baseline, same command): a new worker with the cache off.

The number is the compile time the worker reports (``compile_seconds`` of
the run in ``manifest.json``: trace + lower + XLA compile or cache load,
timed apart from execution). Target: second / first < 0.2. Run from the
repo root: ``python benchmarks/bench_cluster_cache.py`` (~2 min on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
from pathlib import Path

from zmpjax.sweep import engine

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = {
    "four_link_basin_mfc_quick (225 cfg)": ROOT / "sweeps/quick/four_link_basin_mfc.yaml",
    "engine_check, cart_walking (2,160 cfg)": ROOT / "sweeps/engine_check.yaml",
}


def run(sweep: Path, out: Path, cache) -> dict:
    engine.run_sweep(sweep, out, local_cluster=1, compilation_cache=cache, quiet=True)
    return json.loads((out / "manifest.json").read_text())["runs"][-1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="the toy sweep only (seconds)")
    smoke = ap.parse_args().smoke
    print(subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    rows = []
    for label, sweep in ({"toy (84 cfg)": None} if smoke else SWEEPS).items():
        with tempfile.TemporaryDirectory() as tmp:
            tmp = Path(tmp)
            if sweep is None:
                from zmpjax.testing.toy_scenario import write_sweep

                sweep = write_sweep(tmp)
            first = run(sweep, tmp / "a", tmp / "cache")
            second = run(sweep, tmp / "b", tmp / "cache")
            none = run(sweep, tmp / "c", "off")
        r = second["compile_seconds"] / first["compile_seconds"]
        rows.append(
            f"| {label} | {first['compile_seconds']:.2f} | {second['compile_seconds']:.2f} | "
            f"{none['compile_seconds']:.2f} | {r:.3f} | {first['wall_seconds']:.1f} / "
            f"{second['wall_seconds']:.1f} / {none['wall_seconds']:.1f} |"
        )
        print(rows[-1], flush=True)
    print(subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    print(
        "| sweep | first worker compile [s] | second worker compile [s] | no cache [s] | "
        "second / first | wall first / second / no cache [s] |\n|---|---|---|---|---|---|"
    )
    print("\n".join(rows))


if __name__ == "__main__":
    main()
