"""Where the test suite's time goes (issue 26): a summary of the per-test account that
``ZMPJAX_COMPILE_LOG=FILE python -m pytest ...`` appends to FILE (tests/conftest.py).

    python tests/compile_account.py FILE [--top N]

Per test file: CPU seconds, XLA backend compiles (count, seconds), persistent-cache
hits, tracing and lowering seconds, and the CPU of the processes the tests started
(``child``: CLI runs, benchmark smoke modes, Dask workers); then the N tests of most wall
time. Compile seconds are those of the pytest process only."""

from __future__ import annotations

import argparse
import collections
import json

COMPILE = "/jax/core/compile/backend_compile_duration"
TRACE = "/jax/core/compile/jaxpr_trace_duration"
LOWER = "/jax/core/compile/jaxpr_to_mlir_module_duration"
HITS = "/jax/compilation_cache/cache_hits#n"
READ = "/jax/compilation_cache/cache_retrieval_time_sec"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("--top", type=int, default=25)
    args = ap.parse_args()
    rows = [json.loads(line) for line in open(args.log) if line.strip()]
    files: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    for r in rows:
        f = files[r["test"].split("::")[0]]
        f["tests"] += 1
        for k in (
            "cpu_s",
            "child_cpu_s",
            "wall_s",
            COMPILE,
            COMPILE + "#n",
            TRACE,
            LOWER,
            HITS,
            READ,
        ):
            f[k] += r.get(k, 0)
    total = collections.Counter()
    for f in files.values():
        total.update(f)
    head = f"{'file':44} {'tests':>5} {'cpu_s':>8} {'child':>7} {'wall_s':>8} {'compile_s':>9} {'n':>5} {'hits':>5} {'read_s':>6} {'trace+lower':>11}"
    print(head)
    for name, f in [*sorted(files.items(), key=lambda kv: -kv[1]["wall_s"]), ("TOTAL", total)]:
        print(
            f"{name:44} {f['tests']:5d} {f['cpu_s']:8.1f} {f['child_cpu_s']:7.1f} {f['wall_s']:8.1f} {f[COMPILE]:9.1f} "
            f"{int(f[COMPILE + '#n']):5d} {int(f[HITS]):5d} {f[READ]:6.1f} {f[TRACE] + f[LOWER]:11.1f}"
        )
    print(f"\nthe {args.top} tests of most wall time:")
    for r in sorted(rows, key=lambda r: -r["wall_s"])[: args.top]:
        print(
            f"{r['wall_s']:8.1f} s wall {r['cpu_s']:8.1f} CPU-s {r.get('child_cpu_s', 0):7.1f} child  compile {r.get(COMPILE, 0):6.1f} s  {r['test']}"
        )


if __name__ == "__main__":
    main()
