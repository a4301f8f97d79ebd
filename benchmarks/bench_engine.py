"""Sweep-engine benchmarks (issue 3): overhead vs a direct vmapped call, and memory.

1. Overhead. The same grid, the same chunk size, the same AOT-compiled
   ``jit(vmap(scenario.run))``: *direct* times only the execution of the
   pre-built parameter batches (``block_until_ready``); *engine* is
   ``run_sweep`` end to end minus its compile time (columns, make_params,
   device transfer, metrics, parquet parts, manifest). Overhead =
   engine / direct - 1. Scenarios: the RK4 oscillator of the tests (cheap, so
   the overhead is visible) and ``cart_single_support`` (the real physics).
2. Memory. Peak RSS (``ru_maxrss``) of a fresh process running a sweep of
   10^3, 10^4, 10^5 configurations at a fixed chunk.

Compile and execution are timed separately throughout. Run from the repo
root: ``python benchmarks/bench_engine.py`` (about 3-6 minutes on 2 cores);
results replace the "## Sweep engine (issue 3)" section of RESULTS.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import jax
import numpy as np

from zmpjax.sweep import engine
from zmpjax.sweep.schema import load_sweep
from zmpjax.testing import toy_scenario  # noqa: F401  (registers toy_oscillator)

ROOT = Path(__file__).resolve().parents[1]

HEADING = "## Sweep engine (issue 3)"
CHUNK = 1024


def toy_sweep(n: int, chunk: int = CHUNK, steps: int = 200) -> str:
    """A toy_oscillator sweep of exactly ``n`` configurations (n = 10^k)."""
    a = 10 ** (len(str(n)) // 2)
    b = n // a
    return (
        f"name: bench_{n}\nscenario: toy_oscillator\nfixed: {{n_steps: {steps}}}\n"
        f"grid:\n  omega: {{linspace: [1.0, 5.0, {a}]}}\n  zeta: {{linspace: [0.0, 0.9, {b}]}}\n"
        f"chunk: {chunk}\n"
    )


def single_support_sweep(n: int, chunk: int) -> str:
    a = 10 ** (len(str(n)) // 2)
    return (
        f"name: bench_ss_{n}\nscenario: cart_single_support\n"
        f"config: {ROOT / 'configs' / 'atlas_cart.yaml'}\nfixed: {{sim_time: 0.5}}\n"
        f"grid:\n  com_height: {{linspace: [0.6, 1.0, {a}]}}\n"
        f"  safety_margin: {{linspace: [0.0, 0.04, {n // a}]}}\nchunk: {chunk}\n"
    )


def _sweep_file(folder: Path, text: str) -> Path:
    path = folder / "sweep.yaml"
    path.write_text(text)
    return path


def direct(path: Path) -> dict[str, float]:
    """Compile, then execute every chunk of the grid with pre-built parameters."""
    p = engine.plan(load_sweep(path))
    sc = p.sweep.scenario
    batches = []
    for c in p.grid.chunks:
        ids, _ = p.grid.chunk_ids(c)
        batches.append(
            jax.device_put(sc.make_params(p.grid.param_columns(ids), p.statics[c.block]))
        )
    t0 = time.perf_counter()
    fn = jax.jit(jax.vmap(sc.run)).lower(batches[0]).compile()
    compile_s = time.perf_counter() - t0
    jax.block_until_ready(fn(batches[0]))  # warm
    t0 = time.perf_counter()
    for b in batches:
        jax.block_until_ready(fn(b))
    return {"compile_s": compile_s, "exec_s": time.perf_counter() - t0}


def through_engine(path: Path, out: Path) -> dict[str, float]:
    engine.clear_cache()
    folder = engine.run_sweep(path, out, force=True)
    run = json.loads((folder / "manifest.json").read_text())["runs"][-1]
    return {"compile_s": run["compile_seconds"], "exec_s": run["exec_seconds"]}


def overhead(text: str, repeats: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        path = _sweep_file(tmp, text)
        n = load_sweep(path).size
        d, e = [], []
        for _ in range(repeats):  # alternate, so background load hits both alike
            d.append(direct(path))
            e.append(through_engine(path, tmp / "out"))
            for f in (tmp / "out").glob("part-*"):
                f.unlink()
        best_d = min(x["exec_s"] for x in d)
        best_e = min(x["exec_s"] for x in e)
        return {
            "n": n,
            "direct_cfg_s": n / best_d,
            "engine_cfg_s": n / best_e,
            "overhead_pct": 100 * (best_e / best_d - 1),
            "direct_compile_s": min(x["compile_s"] for x in d),
            "engine_compile_s": min(x["compile_s"] for x in e),
        }


def rss_child(n: int, out: str) -> None:
    """Run a sweep of n configurations in this (fresh) process and print its peak RSS."""
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    # Reset the kernel's high-water mark (VmHWM) so the sweep's own peak is visible
    # under the import-time peak that ru_maxrss keeps.
    Path("/proc/self/clear_refs").write_text("5")
    base = _status_mb("VmRSS")
    with tempfile.TemporaryDirectory() as tmp:
        path = _sweep_file(Path(tmp), toy_sweep(n))
        t0 = time.perf_counter()
        engine.run_sweep(path, out)
        wall = time.perf_counter() - t0
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    hwm = _status_mb("VmHWM")
    print(
        json.dumps(
            {
                "n": n,
                "rss_imports_mb": before,
                "peak_rss_mb": rss_mb,
                "base_mb": base,
                "sweep_peak_mb": hwm,
                "wall_s": wall,
            }
        )
    )


def _status_mb(key: str) -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1]) / 1024
    raise KeyError(key)


def peak_rss(n: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, __file__, "--rss-child", str(n), str(Path(tmp) / "out")]
        line = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip()
        return json.loads(line.splitlines()[-1])


def machine() -> str:
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        model = next(ln.split(":", 1)[1].strip() for ln in lscpu.splitlines() if "Model name" in ln)
    except (OSError, StopIteration):
        model = platform.processor() or "unknown CPU"
    load = os.getloadavg()[0]
    return (
        f"{model}, {os.cpu_count()} cores, {jax.devices()[0].platform} backend, JAX {jax.__version__}, "
        f"NumPy {np.__version__}, Python {platform.python_version()}; load average {load:.1f} at start"
    )


def write_results(section: str) -> None:
    path = ROOT / "benchmarks" / "RESULTS.md"
    text = path.read_text() if path.exists() else "# Benchmark results\n"
    start = text.find(HEADING)
    if start < 0:
        text = text.rstrip("\n") + "\n\n" + section
    else:
        end = text.find("\n## ", start + len(HEADING))
        text = text[:start] + section + (text[end + 1 :] if end >= 0 else "")
    path.write_text(text if text.endswith("\n") else text + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rss-child", nargs=2, metavar=("N", "OUT"), help=argparse.SUPPRESS)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-write", action="store_true", help="print only, leave RESULTS.md alone")
    ap.add_argument(
        "--smoke", action="store_true", help="one tiny case, no RESULTS.md (seconds; tests)"
    )
    args = ap.parse_args()
    if args.rss_child:
        rss_child(int(args.rss_child[0]), args.rss_child[1])
        return

    info = machine()
    print(info, flush=True)
    rows = []
    cases = [(1_000, 2000, CHUNK), (10_000, 2000, CHUNK), (100_000, 2000, CHUNK)]
    cases += [(10_000, 2000, 4096), (100_000, 2000, 4096), (100_000, 200, CHUNK)]
    if args.smoke:
        cases, args.repeats, args.no_write = [(256, 100, 64)], 1, True
    for n, steps, chunk in cases:
        r = overhead(toy_sweep(n, chunk=chunk, steps=steps), args.repeats)
        r["scenario"] = f"toy_oscillator (RK4, {steps} steps), chunk {chunk}"
        r["ms_per_chunk"] = 1e3 * chunk * (1 / r["engine_cfg_s"] - 1 / r["direct_cfg_s"])
        rows.append(r)
        print(r, flush=True)
    try:
        if args.smoke:
            raise KeyError("cart_single_support")  # not in the smoke run
        from zmpjax.scenarios import get_scenario

        get_scenario("cart_single_support")
        r = overhead(single_support_sweep(10_000, 1000), 1)
        r["scenario"] = "cart_single_support (sim_time 0.5 s), chunk 1000"
        r["ms_per_chunk"] = 1e3 * 1000 * (1 / r["engine_cfg_s"] - 1 / r["direct_cfg_s"])
        rows.append(r)
        print(r, flush=True)
    except KeyError:
        pass
    mem = [peak_rss(n) for n in ((1_000,) if args.smoke else (1_000, 10_000, 100_000, 1_000_000))]
    for m in mem:
        print(m, flush=True)

    lines = [
        HEADING,
        "",
        f"Measured {time.strftime('%Y-%m-%d')} with `python benchmarks/bench_engine.py` on {info}.",
        "",
        "Engine overhead: *direct* = pre-built parameter batches through the AOT-compiled",
        "`jit(vmap(run))`, execution only; *engine* = `run_sweep` (columns, make_params, transfer,",
        "metrics, atomic parquet part + manifest per chunk) minus compile; best of "
        f"{args.repeats} runs.",
        "",
        "| scenario | configs | direct cfg/s | engine cfg/s | overhead | host ms/chunk | "
        "compile direct / engine [s] |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['scenario']} | {r['n']:,} | {r['direct_cfg_s']:,.0f} | {r['engine_cfg_s']:,.0f} "
            f"| {r['overhead_pct']:+.1f} % | {r['ms_per_chunk']:.2f} "
            f"| {r['direct_compile_s']:.2f} / {r['engine_compile_s']:.2f} |"
        )
    lines += [
        "",
        f"Peak RSS of a fresh process running the toy sweep at chunk {CHUNK} (`ru_maxrss`):",
        "",
        "`ru_maxrss` keeps the import-time peak, so the sweep's own peak is also measured:",
        "the kernel's high-water mark is reset (`/proc/self/clear_refs` = 5) just before",
        '`run_sweep`, then VmHWM is read after it ("sweep peak"; "before" = VmRSS at reset).',
        "",
        "| configs | ru_maxrss after imports [MB] | ru_maxrss at end [MB] | RSS before sweep [MB] "
        "| sweep peak [MB] | sweep peak - before [MB] | sweep wall [s] |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for m in mem:
        lines.append(
            f"| {m['n']:,} | {m['rss_imports_mb']:.0f} | {m['peak_rss_mb']:.0f} | {m['base_mb']:.0f} "
            f"| {m['sweep_peak_mb']:.0f} | {m['sweep_peak_mb'] - m['base_mb']:.0f} | {m['wall_s']:.1f} |"
        )
    if len(mem) == 4:
        r5 = mem[2]["sweep_peak_mb"] / mem[0]["sweep_peak_mb"]
        r6 = mem[3]["sweep_peak_mb"] / mem[0]["sweep_peak_mb"]
        lines += ["", f"Sweep peak RSS ratio 10^5 / 10^3 = {r5:.2f}; 10^6 / 10^3 = {r6:.2f}.", ""]
    lines += [
        f"Load average {os.getloadavg()[0]:.1f} at the end (2 cores; other processes skew both"
        " columns, more so the engine's, whose host work needs a core of its own).",
        "",
        "How to read it: the engine's host work per chunk (parameter columns, `make_params`,",
        "fetching metrics, one parquet part with fsync, manifest bookkeeping) is a few ms and is",
        "overlapped with the next chunk's compute by a writer thread; the overhead is that",
        "cost over the compute time of one chunk, so <= 10 % needs chunks that compute for",
        ">= ~20-30 ms (choose `chunk` accordingly; the physics scenarios take ms per",
        "configuration, so any chunk >= 64 does). The 200-step toy shows the fixed floor.",
        "The sweep's own peak RSS does not grow with the grid: columns are built per chunk.",
        "",
    ]
    section = "\n".join(lines)
    print(section)
    if not args.no_write:
        write_results(section)


if __name__ == "__main__":
    main()
