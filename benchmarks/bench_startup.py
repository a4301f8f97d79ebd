"""Start-up cost of the command line (issue 26): CPU seconds of a fresh process.

Each row is a new interpreter running one command, timed by the kernel (user + system
CPU of the child, ``os.wait4``), so another process's load does not stretch it; the
baseline rows in the same run are ``python -c pass`` and ``import jax`` (what the
package no longer pays at import). Targets: ``import zmpjax`` < 1 s, ``zmpjax --help``,
a parse error and ``zmpjax show DIR`` < 0.5 s.

    python benchmarks/bench_startup.py [--repeats 5] [--smoke]
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cpu_seconds(argv: list[str]) -> float:
    """User + system CPU seconds of one run of ``argv`` (output discarded)."""
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, _, usage = os.wait4(proc.pid, 0)
    return usage.ru_utime + usage.ru_stime


def tiny_dataset(folder: Path) -> Path:
    """A small finished dataset to show (the toy scenario: no JAX compile worth timing)."""
    sweep = folder / "toy.yaml"
    sweep.write_text(
        "name: toy\nscenario: toy_oscillator\ngrid:\n  omega: {values: [1.0, 2.0, 3.0]}\n"
    )
    code = (
        "import zmpjax.testing.toy_scenario\n"
        "from zmpjax.sweep.engine import run_sweep\n"
        f"run_sweep({str(sweep)!r}, {str(folder / 'data')!r})\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    return folder / "data"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--smoke", action="store_true", help="one repeat (tests)")
    a = ap.parse_args()
    repeats = 1 if a.smoke else a.repeats
    py = sys.executable
    cli = [py, "-m", "zmpjax.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        data = tiny_dataset(Path(tmp))
        rows = [
            ("python -c pass (baseline)", [py, "-c", "pass"], None),
            ("import jax (baseline)", [py, "-c", "import jax"], None),
            ("import zmpjax", [py, "-c", "import zmpjax"], 1.0),
            ("zmpjax --help", [*cli, "--help"], 0.5),
            ("zmpjax sweep (parse error)", [*cli, "sweep"], 0.5),
            ("zmpjax show DIR (3 rows)", [*cli, "show", str(data)], 0.5),
        ]
        print(
            f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
            f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; median of {repeats}"
        )
        print("command | CPU [s] median | min | target [s] | within")
        for label, argv, target in rows:
            ts = [cpu_seconds(argv) for _ in range(repeats)]
            med = statistics.median(ts)
            ok = "" if target is None else ("yes" if med < target else "NO")
            print(f"{label} | {med:.3f} | {min(ts):.3f} | {target or ''} | {ok}", flush=True)
        shutil.rmtree(data, ignore_errors=True)


if __name__ == "__main__":
    main()
