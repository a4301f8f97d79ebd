"""Wall time of ``zmpjax reproduce --quick`` (issue 26: < 4 min on 2 quiet cores), one
part at a time (``--jobs 1``, the baseline) and two at once (``--jobs 2``, the
default), side by side in one command.

Each run is a fresh process in an empty folder with empty caches (JAX's persistent
compilation cache off, the native kernels' cache in a new temporary folder), timed from
the command to the report. Per run: wall seconds, the CPU seconds of the process tree
(``os.wait4``), each part's wall seconds (its step lines), and its sweeps' compile and
execution seconds summed from their manifests (compile timed apart from execution by
the engine). The two reports' summaries must list the same claims with the same
verdicts; a Table 3.2 speed-up is measured, not compared (it is a timing).

    python benchmarks/bench_reproduce.py [--jobs 1 2] [--tier quick|tiny] [--smoke]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

STEP = re.compile(r"\[reproduce\] part (\w+): done in ([\d.]+) s")
CLAIM = re.compile(r"^\| \[([^\]]+)\]\([^)]*\) \| [^|]* \| \*\*([^*]+)\*\* \|", re.M)


def run(tier: str, jobs: int, folder: Path, parts: list[str]) -> dict:
    """One ``zmpjax reproduce`` in ``folder``: its timings and the report's verdicts."""
    env = dict(os.environ, ZMPJAX_COMPILATION_CACHE="off", ZMPJAX_CACHE=str(folder / "cache"))
    env.pop("JAX_COMPILATION_CACHE_DIR", None)
    argv = [sys.executable, "-m", "zmpjax.cli", "reproduce", f"--{tier}", "--out", "out"]
    argv += ["--jobs", str(jobs), *(f"--part={p}" for p in parts)]
    t0 = time.perf_counter()
    proc = subprocess.Popen(argv, cwd=folder, env=env, stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    if status != 0:
        sys.exit(f"reproduce --jobs {jobs} failed:\n{err[-3000:]}")
    compile_s = exec_s = 0.0
    for manifest in (folder / "out" / "data").glob("*/manifest.json"):
        last = json.loads(manifest.read_text())["runs"][-1]
        compile_s += last.get("compile_seconds", 0.0)
        exec_s += last.get("exec_seconds", 0.0)
    report = (folder / "out" / "report.md").read_text()
    # children's CPU: the process's own rusage covers its waited-for workers
    return dict(
        wall=wall,
        cpu=usage.ru_utime + usage.ru_stime,
        parts={m.group(1): float(m.group(2)) for m in STEP.finditer(err)},
        compile=compile_s,
        exec=exec_s,
        verdicts=dict(CLAIM.findall(report)),
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--tier", choices=("quick", "tiny"), default="quick")
    ap.add_argument("--part", action="append", default=[], help="only these parts")
    ap.add_argument("--smoke", action="store_true", help="one tiny part, one job (tests)")
    a = ap.parse_args()
    if a.smoke:
        a.tier, a.jobs, a.part = "tiny", [1], ["frontal"]
    print(
        f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, load "
        f"{os.getloadavg()[0]:.1f} at start; reproduce --{a.tier}, empty caches"
    )
    print(
        "jobs | wall [s] | CPU [s] | sweeps compile [s] | sweeps exec [s] | parts [s] | vs jobs 1"
    )
    results = {}
    for jobs in a.jobs:
        with tempfile.TemporaryDirectory() as tmp:
            r = results[jobs] = run(a.tier, jobs, Path(tmp), a.part)
        base = results[a.jobs[0]]["wall"]  # the first listed is the reference
        parts = ", ".join(f"{k} {v:.0f}" for k, v in r["parts"].items())
        print(
            f"{jobs} | {r['wall']:.0f} | {r['cpu']:.0f} | {r['compile']:.0f} | {r['exec']:.0f} | "
            f"{parts} | {base / r['wall']:.2f}x",
            flush=True,
        )
    first = results[a.jobs[0]]["verdicts"]
    for jobs, r in results.items():
        moved = {k: (first.get(k), v) for k, v in r["verdicts"].items() if first.get(k) != v}
        moved.pop("Table 3.2", None)  # a timing: measured, not compared
        print(
            f"# jobs {jobs}: {len(r['verdicts'])} claims, verdicts moved vs jobs "
            f"{a.jobs[0]}: {moved or 'none'}"
        )
    print(f"# load {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
