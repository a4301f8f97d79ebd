"""Shared test setup: float64 JAX, headless matplotlib, a persistent compilation cache,
and the datasets that several test files read.

Compilation cache: XLA compiles dominate the suite's time, and the same programs are
compiled again by the processes that tests start (``python -m zmpjax.cli``, Dask
workers, benchmark smoke runs) and by the next run. JAX's persistent compilation cache
is set here, before any compile, to ``<rootdir>/.pytest_cache/jax/<CPU kind>``
(:func:`zmpjax.sweep.xcache.machine_key`: XLA:CPU code is specific to the host's
instruction set, NOTES.md), for this process through ``jax.config`` and for every child
process through the environment: JAX's own variables (``JAX_COMPILATION_CACHE_DIR`` …,
read when a child imports jax) and ``ZMPJAX_COMPILATION_CACHE`` (the folder Dask
workers use, :func:`zmpjax.sweep.distributed.cache_dir`; its ``<CPU kind>`` subfolder
is the same one). A cache entry is keyed by the program, the compile options, the XLA
flags and the JAX version, so a hit is the executable XLA would build. A
``ZMPJAX_COMPILATION_CACHE`` set by the caller wins; ``off`` turns the cache off.
Tests that check the cache itself (test_compilation_cache, test_cluster_cli) pass
their own folders.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

import jax

import zmpjax  # noqa: F401  (jax_enable_x64, OPENBLAS_NUM_THREADS=1)
from zmpjax.sweep.xcache import machine_key

ROOT = Path(__file__).resolve().parents[1]
ENGINE_CHECK = ROOT / "sweeps" / "engine_check.yaml"
CACHE_ENV = "ZMPJAX_COMPILATION_CACHE"  # zmpjax.sweep.distributed.CACHE_ENV
# compiles quicker than this are not written (nor worth a file each); the suite's long
# compiles (push tests, MPC, QP) take 1-30 s
MIN_COMPILE_S = 0.5


def _use_compilation_cache() -> Path | None:
    value = os.environ.get(CACHE_ENV, "")
    if value.lower() == "off":
        return None
    base = Path(value).expanduser() if value else ROOT / ".pytest_cache" / "jax"
    folder = base / machine_key()
    folder.mkdir(parents=True, exist_ok=True)
    os.environ[CACHE_ENV] = str(base)
    os.environ["JAX_COMPILATION_CACHE_DIR"] = str(folder)
    os.environ["JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"] = str(MIN_COMPILE_S)
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", MIN_COMPILE_S)
    return folder


COMPILATION_CACHE = _use_compilation_cache()


@pytest.fixture(autouse=True)
def _compile_settings_unchanged():
    """A test must leave this process's compilation settings as it found them: an in-process
    ``run_sweep(..., compilation_cache=DIR)`` repoints JAX's persistent cache (to a folder
    deleted later), lowers its threshold to 0 s (every later compile serialized) and
    routes every later sweep through exported modules, for every test after it on the
    same pytest-xdist worker."""
    from zmpjax.sweep import xcache

    def settings():
        c = jax.config
        return (
            c.jax_compilation_cache_dir,
            c.jax_persistent_cache_min_compile_time_secs,
            c.read("jax_disable_most_optimizations"),
            xcache._FOLDER,
        )

    before = settings()
    yield
    assert settings() == before, "the test changed process-wide compilation settings"


COMPILE_LOG = os.environ.get("ZMPJAX_COMPILE_LOG")  # a .jsonl path: per-test compile account


def _compile_account():
    """With ``ZMPJAX_COMPILE_LOG=FILE`` set, one JSON line per test appended to FILE: its
    CPU seconds, and the seconds and counts of JAX's compile events in this process
    (tracing, lowering, XLA's backend compile, persistent-cache hits and their read
    time), from :mod:`jax.monitoring`; and ``child_cpu_s``, the CPU of the processes the
    test started and waited for (CLI runs, benchmark smoke modes, Dask workers: their own
    compiles are not in the counts above). Where the suite's time goes (issue 26):
    ``python tests/compile_account.py FILE``."""
    import collections
    import json
    import resource
    import time

    from jax import monitoring

    totals: collections.Counter = collections.Counter()

    def on_duration(event: str, duration: float, **_: object) -> None:
        totals[event] += duration
        totals[event + "#n"] += 1

    def on_event(event: str, **_: object) -> None:
        totals[event + "#n"] += 1

    monitoring.register_event_duration_secs_listener(on_duration)
    monitoring.register_event_listener(on_event)

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_protocol(item, nextitem):
        # setup, call and teardown: a module fixture counts with the test that builds it
        def children() -> float:
            r = resource.getrusage(resource.RUSAGE_CHILDREN)
            return r.ru_utime + r.ru_stime

        before, cpu, wall = dict(totals), time.process_time(), time.perf_counter()
        child = children()
        yield
        line = {
            k: round(v - before.get(k, 0), 4) for k, v in totals.items() if v != before.get(k, 0)
        }
        line.update(
            test=item.nodeid,
            cpu_s=round(time.process_time() - cpu, 3),
            wall_s=round(time.perf_counter() - wall, 3),
            child_cpu_s=round(children() - child, 3),
            maps=_maps()[0],
        )
        with open(COMPILE_LOG, "a") as f:
            f.write(json.dumps(line) + "\n")

    return pytest_runtest_protocol


if COMPILE_LOG:
    pytest_runtest_protocol = _compile_account()


MAX_MAPS_SHARE = 0.6  # of vm.max_map_count, left after a module's programs are released


def _maps() -> tuple[int, int]:
    """(memory mappings of this process, the kernel's limit vm.max_map_count)."""
    try:
        with open("/proc/self/maps") as f:
            n = sum(1 for _ in f)
        limit = int(Path("/proc/sys/vm/max_map_count").read_text())
    except OSError:
        return 0, 1
    return n, limit


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Release every compiled program (JAX's caches, the engine's compiled functions) after
    each test file. Each XLA:CPU executable keeps ~6-15 memory mappings of its code until
    it is freed, and Linux refuses a process more than ``vm.max_map_count``
    (65,530 by default): past it LLVM's JIT logs "Cannot allocate
    memory" and XLA segfaults (measured: the limit set to 12,000, a loop of jits died at
    11,909 maps). A pytest-xdist worker that keeps every program of half the suite got
    there 30-45 min in: three full runs from an empty cache (2026-12-24, twice here and
    once in CI) each lost a worker to a segfault inside a compile or the cache write that
    follows it. Releasing only past a share (0.2 of the limit, tried 2026-12-25) saves
    little: each release drops the small programs of JAX's eager operations, which a
    later file compiles again, but measured that is ~10 of test_basins' 205 compiles;
    and the .ci/run with it took 35 min 16 s (30 min 20 s the day before with a release
    after every file; the cause not isolated: a worker's live heap of kept programs
    slowing Python's garbage collector while tracing is one candidate), so every file
    releases; later files reload their programs from the persistent cache."""
    yield
    import gc

    from zmpjax.sweep import execute

    execute.clear_cache()
    jax.clear_caches()
    gc.collect()
    n, limit = _maps()
    assert n < MAX_MAPS_SHARE * limit, (
        f"{n} memory mappings after releasing this file's programs (limit {limit})"
    )


@pytest.fixture(scope="session")
def engine_check_cli(tmp_path_factory):
    """``zmpjax sweep sweeps/engine_check.yaml`` (2,160 cart_walking configurations) run
    once per test run as a user runs it, in a new process from the checkout: (its
    dataset folder, the completed process). tests/test_sweep_cart.py checks the run,
    tests/test_robustness.py compares the robustness sweep of the same grid with it.

    Under pytest-xdist each worker has its own session; the first worker to ask runs the
    sweep under a file lock in the folder all workers share (the parent of the basetemp,
    xdist's documented pattern) and writes the completed process next to the dataset;
    the others wait for the lock and read both (the sweep takes ~1 min of a core)."""
    import fcntl
    import json
    import subprocess
    import sys

    if os.environ.get("PYTEST_XDIST_WORKER"):
        shared = tmp_path_factory.getbasetemp().parent / "engine_check"
    else:
        shared = tmp_path_factory.mktemp("engine_check")
    shared.mkdir(parents=True, exist_ok=True)
    out, record = shared / "out", shared / "completed.json"
    with open(shared / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if record.exists():
            proc = subprocess.CompletedProcess(**json.loads(record.read_text()))
        else:
            proc = subprocess.run(
                [sys.executable, "-m", "zmpjax.cli", "sweep", str(ENGINE_CHECK), "--out", str(out)],
                capture_output=True,
                text=True,
                timeout=900,
                cwd=ROOT,
            )
            fields = ("args", "returncode", "stdout", "stderr")
            record.write_text(json.dumps({k: getattr(proc, k) for k in fields}))
    assert proc.returncode == 0, proc.stderr
    return out, proc


# pytest-xdist, ``--dist loadfile`` (the README's full-suite command): a file's tests run on
# one worker, so a module fixture is built once, and the workers take files in collection
# order, as each finishes its last. The files that take longest (``--durations``, 2-core
# machine, 2026-12-22) go first, so that no worker starts a several-minute file when the
# other has nothing left; the rest keep their order. Scheduling only: a serial run keeps
# pytest's order.
LONGEST_FIRST = (
    "test_benchmarks_smoke.py",
    "test_mpc.py",
    "test_reproduce_chapter3.py",
    "test_four_link_max_impulse.py",
    "test_robustness.py",
    "test_four_link.py",
    "test_reproduce_jobs.py",
    "test_optimize_pose.py",
    "test_qp_hang.py",
    "test_qp.py",
    "test_reproduce.py",
    "test_reproduce_predictive.py",
    "test_robustness_scan.py",
    "test_reproduce_robustness.py",
)


def pytest_collection_modifyitems(config, items):
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable
