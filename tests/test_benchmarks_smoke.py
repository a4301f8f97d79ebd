"""Every benchmark runs (issue 13: they were run by nothing, so they rotted —
``bench_mpc.py --batches 1 8`` crashed at batch 8). Each ``benchmarks/bench_*.py``
must take ``--smoke`` (tiny sizes, seconds), exit 0 and print its rows; a new
benchmark is picked up by the glob."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = sorted((ROOT / "benchmarks").glob("bench_*.py"))


def test_there_are_benchmarks():
    assert len(BENCHMARKS) >= 6, BENCHMARKS


@pytest.mark.spawns
@pytest.mark.slow
@pytest.mark.parametrize("bench", BENCHMARKS, ids=[b.stem for b in BENCHMARKS])
def test_benchmark_smoke_mode_runs(bench):
    results = (ROOT / "benchmarks" / "RESULTS.md").read_bytes()
    proc = subprocess.run(
        [sys.executable, str(bench), "--smoke"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=400,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert len(proc.stdout.strip().splitlines()) >= 2, proc.stdout
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    # a smoke run measures nothing worth keeping: RESULTS.md stays as it was
    assert (ROOT / "benchmarks" / "RESULTS.md").read_bytes() == results
