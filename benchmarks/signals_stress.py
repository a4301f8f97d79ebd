"""Ctrl-C and SIGTERM at random moments of a small sweep, counted (issue 31, "what must hold":
20 SIGINT + 20 SIGTERM, 0 segfaults, 0 tracebacks, reruns identical).

``tests/test_signals.py`` asserts the same on 5 + 5 tries (its helpers run each try
here: :func:`_signal_at` starts the sweep and signals it); this script runs the issue's
count once and reports instead of asserting: per try the exit code, the time from the
signal to the exit and what stderr shows (a traceback, a segfault, more than one line),
each try in an empty folder, the rows the interrupted run left compared with a clean
run's (duplicated or changed: ``config_id`` and every column), then the same command
again to the end and its dataset compared with the clean one (rows lost, duplicated,
changed; ``assert_frame_equal(check_exact=True)``).

Sweeps: ``toy`` (default) the toy scenario's 80-configuration ``SLOW_SWEEP`` through its
CLI (as the test), timed from when the program's exits are installed; ``cart`` the real
``python -m zmpjax.cli sweep`` of the test's two-configuration cart_walking_robustness
file from an empty compilation cache, timed from the process start. Every other try's signal falls
uniformly over the clean run's duration (import, tracing, XLA compile, run, writes); the
others' uniformly over the clean run's time from its first part file to its end (at most
1 s), counted from the moment this run's first part file appears (the chunks and their
writes: a short end of the run, where a signal over the whole seldom lands).

    python benchmarks/signals_stress.py [--tries 20] [--sweep toy|cart] [--seed 31]
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_signals import CART, CODE, LINE, _signal_at

from zmpjax.sweep.storage import load
from zmpjax.testing.toy_scenario import SLOW_SWEEP, TOY_CLI, write_sweep


def compare(got: pd.DataFrame, ref: pd.DataFrame) -> dict[str, int]:
    """Rows of ``got`` against the clean run ``ref`` (by config_id): lost (in ref, not in
    got), duplicated (a config_id twice), changed (a row whose values differ), foreign."""
    dup = int(got.config_id.duplicated().sum())
    g = got.drop_duplicates("config_id").set_index("config_id")
    r = ref.set_index("config_id")
    common = g.index.intersection(r.index)
    a = g.loc[common, r.columns].astype(object)
    b = r.loc[common].astype(object)
    same = (a == b) | (a.isna() & b.isna())
    return dict(
        lost=len(r.index.difference(g.index)),
        duplicated=dup,
        changed=int((~same.all(axis=1)).sum()),
        foreign=len(g.index.difference(r.index)),
    )


def timed_run(cmd: list[str], env: dict, ready: Path | None) -> tuple[float, float, int]:
    """(seconds to the end, seconds to the first part file, return code) of a clean run,
    timed as :func:`_signal_at` times its signals (from ``ready``, else the start)."""
    out = Path(cmd[cmd.index("--out") + 1])
    if ready is not None:
        ready.unlink(missing_ok=True)
        env = {**env, "ZMPJAX_TEST_READY": str(ready)}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    while ready is not None and not ready.exists() and proc.poll() is None:
        time.sleep(0.005)
    t0, first = time.perf_counter(), None
    while proc.poll() is None:
        if first is None and out.is_dir() and any(out.glob("part-*.parquet")):
            first = time.perf_counter() - t0
        time.sleep(0.005)
    end = time.perf_counter() - t0
    err = proc.stderr.read().decode()
    if proc.returncode != 0:
        print(err[-2000:], file=sys.stderr)
    return end, end if first is None else first, proc.returncode


def signal_after_first_part(
    cmd: list[str], delay: float, sig: signal.Signals, env: dict
) -> tuple[int, str, float]:
    """As :func:`_signal_at`, the signal ``delay`` s after the run's first part file
    appears (the chunks and their writes), or at once if it ends first."""
    out = Path(cmd[cmd.index("--out") + 1])
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    while proc.poll() is None and not (out.is_dir() and any(out.glob("part-*.parquet"))):
        time.sleep(0.002)
    try:
        proc.wait(timeout=delay)
    except subprocess.TimeoutExpired:
        pass
    t0 = time.perf_counter()
    if proc.poll() is None:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err.decode(), time.perf_counter() - t0


def classify(rc: int, err: str, sig: signal.Signals) -> dict[str, bool]:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    one_line = bool(lines) and LINE[sig] in lines[-1] and "re-run the same command" in lines[-1]
    return dict(
        segfault=rc in (-signal.SIGSEGV, 139, -signal.SIGBUS, 135) or "Segmentation" in err,
        traceback="Traceback" in err,
        clean_exit=rc == CODE[sig] and one_line and len(lines) == 1,
        finished=rc == 0,
        # the signal landed in the interpreter's shutdown after the sweep had finished
        # (Python restores the default handlers there; the test accepts it, the dataset
        # complete): no message, the shell shows 128 + sig
        in_shutdown=rc == -sig,
        other=rc not in (0, CODE[sig], -sig),
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tries", type=int, default=20, help="tries per signal")
    ap.add_argument("--sweep", choices=("toy", "cart"), default="toy")
    ap.add_argument("--seed", type=int, default=31)
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="zmpjax-signals-"))
    env = {**os.environ}
    if args.sweep == "toy":
        path = write_sweep(tmp, SLOW_SWEEP)
        base = [sys.executable, "-c", TOY_CLI, "sweep", str(path), "--quiet"]
        ready = tmp / "ready"
    else:
        path = write_sweep(tmp, CART)
        env["ZMPJAX_COMPILATION_CACHE"] = "off"
        base = [sys.executable, "-m", "zmpjax.cli", "sweep", str(path), "--quiet"]
        ready = None
    clean_s, first_s, rc = timed_run([*base, "--out", str(tmp / "reference")], env, ready)
    if rc != 0:
        return 1
    ref = load(tmp / "reference")
    # the chunks' phase of a try: at most 1 s (SLOW_SWEEP's ~20 x 40 ms), since the clean
    # run, timed on a host under another load, may have taken longer over it
    window = min(1.0, clean_s - first_s)
    print(
        f"sweep {args.sweep}: clean run {clean_s:.1f} s, first rows written at {first_s:.1f} s, "
        f"{len(ref)} rows; signals: odd tries {clean_s:.1f} s x U(0, 1) after the start (every "
        f"phase: import, tracing, compile, chunks, writes), even tries {window:.1f} s "
        "x U(0, 1) after the first part file appears (the chunks and their writes)"
    )
    rng = np.random.default_rng(args.seed)
    totals = dict.fromkeys(
        ("segfault", "traceback", "clean_exit", "finished", "in_shutdown", "other", "multi_line"), 0
    )
    rows = dict(lost=0, duplicated=0, changed=0, foreign=0)
    slowest, reruns_identical, reruns_failed, i = 0.0, 0, 0, 0
    for sig in (signal.SIGINT, signal.SIGTERM):
        whole = rng.uniform(0.0, clean_s, args.tries)
        writing = rng.uniform(0.0, window, args.tries)
        for k in range(args.tries):
            i += 1
            out = tmp / f"out-{i}"  # each try from an empty folder: its moment is its own
            cmd = [*base, "--out", str(out)]
            if k % 2 == 0:
                delay, at = float(whole[k]), "start"
                rc, err, took = _signal_at(cmd, delay, sig, env=env, ready=ready)
            else:
                delay, at = float(writing[k]), "1st part"
                rc, err, took = signal_after_first_part(cmd, delay, sig, env)
            c = classify(rc, err, sig)
            for k, v in c.items():
                totals[k] += int(v)
            n_lines = len([ln for ln in err.splitlines() if ln.strip()])
            totals["multi_line"] += int(rc == CODE[sig] and n_lines != 1)
            if rc == CODE[sig]:
                slowest = max(slowest, took)
            left = load(out) if any(out.glob("part-*.parquet")) else ref.iloc[:0]
            partial = compare(left, ref)  # what the interrupted run left: a subset of ref
            # the same command again, to the end: the dataset must be the clean run's
            done = subprocess.run(cmd, capture_output=True, text=True, env=env)
            if done.returncode != 0 or "Traceback" in done.stderr:
                reruns_failed += 1
                final = dict(lost=len(ref), duplicated=0, changed=0, foreign=0)
                print("  re-run: " + done.stderr[-1500:].replace("\n", "\n  "))
            else:
                got = load(out)
                final = compare(got, ref)
                try:
                    pd.testing.assert_frame_equal(got, ref, check_exact=True)
                    reruns_identical += 1
                except AssertionError as err_:
                    print(f"  re-run differs: {str(err_)[:300]}")
            for k in rows:
                rows[k] += final[k] + (partial[k] if k != "lost" else 0)
            flags = ",".join(k for k, v in c.items() if v) or "-"
            print(
                f"{sig.name:7s} {delay:5.2f} s after the {at:8s}: rc {rc:4d}, exit {took:5.2f} s after the "
                f"signal, {flags}, stderr lines {n_lines}; left {len(left)}/{len(ref)} rows "
                f"(dup {partial['duplicated']}, changed {partial['changed']}); re-run rc "
                f"{done.returncode}, {final}",
                flush=True,
            )
            if c["traceback"] or c["other"]:
                print("  " + err[-1500:].replace("\n", "\n  "))
            shutil.rmtree(out, ignore_errors=True)
    n = 2 * args.tries
    print(f"tries: {n} ({args.tries} SIGINT + {args.tries} SIGTERM)")
    print(f"endings: {totals}; slowest exit after a signal {slowest:.2f} s")
    print(
        f"re-runs: {reruns_identical}/{n} identical to the clean run (assert_frame_equal "
        f"exact), {reruns_failed} failed; rows vs the clean run, all tries: {rows}"
    )
    bad = totals["segfault"] + totals["traceback"] + totals["other"] + totals["multi_line"]
    return int(bad > 0 or reruns_identical < n or any(rows.values()))


if __name__ == "__main__":
    sys.exit(main())
