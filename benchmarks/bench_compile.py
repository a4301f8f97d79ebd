"""Program size and compile cost of the scenarios' batched programs (issue 26: XLA
compiles are most of the test suite's and the quick report's time).

For each scenario, its default configuration batched 4 times is lowered and compiled
ahead of time (``jax.jit(jax.vmap(run)).lower(...).compile()``, the engine's path without
its cache): StableHLO lines, lowering and compile CPU seconds of this process
(``time.process_time``: another process's load does not stretch it, though a loaded
machine still slows it a little). ``--before REV`` runs the same measurement on a
``git archive`` of REV in a child process with the same interpreter, alternating old and
new per repeat, so both sides meet the same load; the ratio is new / old of the medians.

``--run`` also times the compiled program's run (CPU s) on a 48-gait grid of the
sagittal walk (z_c 0.7 m, 4 step sizes × 2 step times × 6 double supports; every
scenario named must take these columns) instead of the 4 default configurations, and
``--substeps N`` sets its ``sim_substeps``.

    python benchmarks/bench_compile.py [--scenarios cart_walking ...] [--repeats 3]
        [--before REV] [--run [--substeps N]] [--smoke]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("cart_walking", "cart_walking_robustness", "cart_frontal")


GRID = dict(
    com_height=[0.7],
    step_size=[0.2, 0.3, 0.45, 0.5],
    step_time=[0.5, 1.0],
    double_support=[0.1, 0.2, 0.3, 0.5, 0.8, 0.9],
)


def measure(name: str, run: bool = False, substeps: int | None = None) -> dict:
    """One scenario's program: StableHLO lines, lowering and compile CPU seconds; with
    ``run``, its run on the :data:`GRID` gaits too (the engine's vmap over configurations,
    :func:`zmpjax.batching.tiled_vmap`), and a checksum (the sum of every metric's absolute values, NaN left out)."""
    import itertools

    import jax
    import numpy as np

    jax.config.update("jax_enable_x64", True)
    from zmpjax.batching import tiled_vmap
    from zmpjax.scenarios import get_scenario

    sc = get_scenario(name)
    if run:
        rows = list(itertools.product(*GRID.values()))
        given = {k: np.array([r[i] for r in rows]) for i, k in enumerate(GRID)}
        if substeps is not None:
            given["sim_substeps"] = np.full(len(rows), substeps)
        cols = sc.columns(given, n=len(rows))
    else:
        cols = sc.columns({}, n=4)
    params = sc.make_params(cols, sc.static_sizes(cols))
    fn = jax.jit(tiled_vmap(sc.run, None)) if run else jax.jit(jax.vmap(sc.run))
    t0 = time.process_time()
    lowered = fn.lower(params)
    t1 = time.process_time()
    compiled = lowered.compile()
    t2 = time.process_time()
    out = dict(lines=lowered.as_text().count("\n"), lower_s=t1 - t0, compile_s=t2 - t1)
    if run:
        res = jax.block_until_ready(compiled(params))
        out["run_s"] = time.process_time() - t2
        out["checksum"] = float(sum(np.nansum(np.abs(np.asarray(v, float))) for v in res.values()))
    return out


def _child(src: Path | None, name: str, run: bool = False, substeps: int | None = None) -> dict:
    """:func:`measure` in a fresh interpreter (``src``: an archive's package folder)."""
    env = dict(os.environ, JAX_ENABLE_COMPILATION_CACHE="false")
    if src is not None:
        env["PYTHONPATH"] = str(src)
    code = (
        f"import json, sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
        f"import bench_compile; print(json.dumps(bench_compile.measure({name!r}, {run!r}, "
        f"{substeps!r})))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def _archive(rev: str, folder: Path) -> Path:
    tar = folder / "old.tar"
    subprocess.run(["git", "-C", str(ROOT), "archive", "-o", str(tar), rev], check=True)
    with tarfile.open(tar) as t:
        t.extractall(folder / "old", filter="data")
    return folder / "old" / "src"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--before", default=None, metavar="REV", help="also measure REV, alternated")
    ap.add_argument("--run", action="store_true", help="also time the run on a 48-gait grid")
    ap.add_argument("--substeps", type=int, default=None, help="sim_substeps of --run's grid")
    ap.add_argument("--smoke", action="store_true", help="one scenario, one repeat (tests)")
    a = ap.parse_args()
    names = ["cart_walking"] if a.smoke else a.scenarios
    repeats = 1 if a.smoke else a.repeats
    print(f"load {os.getloadavg()[0]:.2f}; median of {repeats}; CPU s of the process")
    print("scenario | side | StableHLO lines | lower s | compile s" + (" | run s" if a.run else ""))
    with tempfile.TemporaryDirectory() as tmp:
        old = _archive(a.before, Path(tmp)) if a.before else None
        for name in names:
            runs: dict[str, list[dict]] = {"new": [], "old": []}
            for _ in range(repeats):
                runs["new"].append(_child(ROOT / "src", name, a.run, a.substeps))
                if old is not None:
                    runs["old"].append(_child(old, name, a.run, a.substeps))
            med = {}
            for side, rows in runs.items():
                if not rows:
                    continue
                med[side] = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
                m = med[side]
                run_s = f" | {m['run_s']:.2f} (checksum {m['checksum']:.6f})" if a.run else ""
                print(
                    f"{name} | {side} | {m['lines']:.0f} | {m['lower_s']:.2f} | "
                    f"{m['compile_s']:.2f}{run_s}"
                )
            if "old" in med:
                ratio = med["new"]["compile_s"] / med["old"]["compile_s"]
                run_ratio = f" | {med['new']['run_s'] / med['old']['run_s']:.2f}x" if a.run else ""
                print(f"{name} | new / old | | | {ratio:.2f}x{run_ratio}")
    print(f"load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
