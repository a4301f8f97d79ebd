"""Program size and compile cost of the scenarios' batched programs (issue 26: XLA
compiles are most of the test suite's and the quick report's time).

For each scenario, its default configuration batched 4 times is lowered and compiled
ahead of time (``jax.jit(jax.vmap(run)).lower(...).compile()``, the engine's path without
its cache): StableHLO lines, lowering and compile CPU seconds of this process
(``time.process_time``: another process's load does not stretch it, though a loaded
machine still slows it a little). ``--before REV`` runs the same measurement on a
``git archive`` of REV in a child process with the same interpreter, alternating old and
new per repeat, so both sides meet the same load; the ratio is new / old of the medians.

    python benchmarks/bench_compile.py [--scenarios cart_walking ...] [--repeats 3]
        [--before REV] [--smoke]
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


def measure(name: str) -> dict:
    """One scenario's program: StableHLO lines, lowering and compile CPU seconds."""
    import jax

    jax.config.update("jax_enable_x64", True)
    from zmpjax.scenarios import get_scenario

    sc = get_scenario(name)
    cols = sc.columns({}, n=4)
    params = sc.make_params(cols, sc.static_sizes(cols))
    t0 = time.process_time()
    lowered = jax.jit(jax.vmap(sc.run)).lower(params)
    t1 = time.process_time()
    lowered.compile()
    t2 = time.process_time()
    return dict(lines=lowered.as_text().count("\n"), lower_s=t1 - t0, compile_s=t2 - t1)


def _child(src: Path | None, name: str) -> dict:
    """:func:`measure` in a fresh interpreter (``src``: an archive's package folder)."""
    env = dict(os.environ, JAX_ENABLE_COMPILATION_CACHE="false")
    if src is not None:
        env["PYTHONPATH"] = str(src)
    code = (
        f"import json, sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
        f"import bench_compile; print(json.dumps(bench_compile.measure({name!r})))"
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
    ap.add_argument("--smoke", action="store_true", help="one scenario, one repeat (tests)")
    a = ap.parse_args()
    names = ["cart_walking"] if a.smoke else a.scenarios
    repeats = 1 if a.smoke else a.repeats
    print(f"load {os.getloadavg()[0]:.2f}; median of {repeats}; CPU s of the process")
    print("scenario | side | StableHLO lines | lower s | compile s")
    with tempfile.TemporaryDirectory() as tmp:
        old = _archive(a.before, Path(tmp)) if a.before else None
        for name in names:
            runs: dict[str, list[dict]] = {"new": [], "old": []}
            for _ in range(repeats):
                runs["new"].append(_child(ROOT / "src", name))
                if old is not None:
                    runs["old"].append(_child(old, name))
            med = {}
            for side, rows in runs.items():
                if not rows:
                    continue
                med[side] = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
                m = med[side]
                print(
                    f"{name} | {side} | {m['lines']:.0f} | {m['lower_s']:.2f} | "
                    f"{m['compile_s']:.2f}"
                )
            if "old" in med:
                ratio = med["new"]["compile_s"] / med["old"]["compile_s"]
                print(f"{name} | new / old | | | {ratio:.2f}x")
    print(f"load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
