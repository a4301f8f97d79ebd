"""The native kernels per instruction set, side by side in one process (issue 30).

Builds ``native_dual.cc`` + ``mpc_native.cc`` once per variant (a label, a source tree —
the working tree or ``git archive`` of a commit — and the ISA, ``avx512`` or ``avx2``;
``avx2`` on an AVX-512 CPU adds ``-mno-avx512f``, what a CPU without AVX-512 compiles),
registers each library under its own FFI target names and times, variant after variant
within each repeat (so that the shared machine's load falls on all alike), medians of the
repeats, compile apart:

- ``qp1``: one MPC QP (60 variables, 30 rows) at a time, a ``lax.map`` over sampled QPs of
  MPC runs (the kernel's one-problem path, W = 1), µs per solve;
- ``qpB``: the same QPs as one batch (``vmap``: one kernel call, the lane path), µs per solve;
- ``cond1``: ``mpc.build_qp`` (the XLA linearisation + the condensing kernel) one sample
  at a time, µs per sample;
- ``run1``: one 2 s MPC run, 5 kg m/s, unbatched (benchmarks/bench_mpc.py's scenario), ms;
- ``runB`` (``--batch``): per run in a batch on ``--devices`` devices, ms.

The ``dual`` backend is timed in the same repeats as the reference (``qp1``, ``qpB``,
``cond1`` with the XLA condensing, ``run1``, ``runB``).

    python benchmarks/bench_native_isa.py --variants new:avx512 new:avx2 old:avx2 \\
        --old 3229e92 --repeats 5 [--batch 1024 --devices 2]
    python benchmarks/bench_native_isa.py --smoke   # the flags of each variant, no build
"""

from __future__ import annotations

import argparse
import ctypes
import functools
import hashlib
import io
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))


def _sources(tree: str) -> Path:
    """The control/ folder of ``tree``: the working tree ("new") or a commit's archive."""
    if tree == "new":
        return ROOT / "src" / "zmpjax" / "control"
    out = Path(tempfile.gettempdir()) / f"zmpjax-isa-src-{tree}"
    if not out.exists():
        blob = subprocess.run(
            ["git", "-C", str(ROOT), "archive", tree, "src/zmpjax/control"],
            capture_output=True,
            check=True,
        ).stdout
        with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
            tar.extractall(out, filter="data")
    return out / "src" / "zmpjax" / "control"


def _flags(isa: str, tree: str, src: Path) -> list[str]:
    """The flags native.py builds with on a CPU of kind ``isa``: the working tree's
    ``native._flags()`` (``ZMPJAX_NATIVE_ISA``); an older tree's FLAGS, and for ``avx2``
    those without AVX-512 (``-mno-avx512f``), what such a CPU compiled from them."""
    if tree == "new":
        from zmpjax.control.qp import native

        saved = os.environ.get(native.ISA_ENV)
        os.environ[native.ISA_ENV] = "avx2" if isa == "avx2" else "native"
        try:
            return list(native._flags())
        finally:
            os.environ.pop(native.ISA_ENV)
            if saved is not None:
                os.environ[native.ISA_ENV] = saved
    ns: dict = {}
    text = (src / "qp" / "native.py").read_text()
    start = text.index("FLAGS = ")
    exec(text[start : text.index("\n\n", start)], ns)  # the tree's own flag table
    flags = list(ns["FLAGS"])
    if isa == "avx2":
        flags = [f for f in flags if f != "-mprefer-vector-width=512"] + ["-mno-avx512f"]
    return flags


def build(label: str, tree: str, isa: str) -> Path:
    import jax

    src = _sources(tree)
    files = [src / "qp" / "native_dual.cc", src / "mpc_native.cc"]
    flags = _flags(isa, tree, src)
    key = hashlib.sha256()
    for f in [*files, src / "qp" / "native_single.h"]:
        key.update(f.read_bytes())
    key.update(" ".join(flags).encode())
    lib = Path(tempfile.gettempdir()) / f"zmpjax-isa-{key.hexdigest()[:16]}.so"
    if not lib.exists():
        t0 = time.perf_counter()
        cmd = ["g++", *flags, "-isystem", jax.ffi.include_dir(), "-o", str(lib), *map(str, files)]
        subprocess.run(cmd, check=True)
        print(f"# built {label} ({' '.join(flags)}) in {time.perf_counter() - t0:.0f} s")
    return lib


def register(label: str, lib: Path) -> tuple[str, str]:
    import jax

    handle = ctypes.cdll.LoadLibrary(str(lib))
    names = (f"zmpjax_dual_qp_{label}", f"zmpjax_mpc_condense_{label}")
    for name, symbol in zip(names, ("ZmpjaxDualQP", "ZmpjaxMPCCondense")):
        jax.ffi.register_ffi_target(
            name, jax.ffi.pycapsule(getattr(handle, symbol)), platform="cpu"
        )
    return names


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--variants", nargs="+", default=["new:avx512", "new:avx2"])
    ap.add_argument("--old", default="HEAD", help="the commit of the 'old' tree")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--batch", type=int, default=0, help="also runB at this batch")
    ap.add_argument("--devices", type=int, default=2)
    ap.add_argument("--no-run", action="store_true", help="kernels only (no 2 s runs)")
    ap.add_argument(
        "--smoke", action="store_true", help="the variants' flags only, no build (tests)"
    )
    a = ap.parse_args()
    if a.smoke:  # tests/test_benchmarks_smoke.py: seconds; a build takes 25-100 s
        for v in a.variants:
            tree, isa = v.split(":")
            src = _sources(a.old if tree == "old" else "new")
            print(f"{v}: g++ {' '.join(_flags(isa, tree, src))}")
        return
    import jax

    jax.config.update("jax_num_cpu_devices", a.devices)
    import dataclasses

    import bench_mpc as bm
    import jax.numpy as jnp
    import numpy as np

    from zmpjax.control import mpc, qp
    from zmpjax.control.qp import native

    print(f"load {open('/proc/loadavg').read().split()[:3]}, jax {jax.__version__}")
    native.load()
    targets = {}
    for v in a.variants:
        tree, isa = v.split(":")
        label = f"{tree}_{isa}"
        targets[v] = register(label, build(label, a.old if tree == "old" else "new", isa))

    cache = Path(tempfile.gettempdir()) / "zmpjax-isa-qps.npz"
    if not cache.exists():
        (m, _g) = bm.sampled_qps(2)
        np.savez(cache, *m)
    z = np.load(cache)
    P, q, G, h = (jnp.asarray(z[f"arr_{i}"]) for i in range(4))
    K = P.shape[0]  # 2 runs x 100 samples
    # the states of one 2 s run (5 kg m/s, dual): the condensing's inputs
    q_pose, v0, refs = bm._inputs(1, 5.0)
    qs, vs, _ = jax.jit(lambda v: bm._mpc_run(bm.CTRL, (q_pose, v), refs))(v0[0])

    def ctrl_of(backend):
        return dataclasses.replace(
            bm.CTRL, tuning=dataclasses.replace(bm.CTRL.tuning, qp_backend=backend)
        )

    def use(v):  # route the native backend to variant v's library
        if v != "dual":
            native.TARGET, native.MPC_TARGET = targets[v]

    cases = {
        "qp1": lambda be: (
            jax.jit(lambda *d: jax.lax.map(lambda x: qp.solve(*x, backend=be).x, d)),
            (P, q, G, h),
            K,
            1e6,
        ),
        "qpB": lambda be: (
            jax.jit(jax.vmap(lambda *x: qp.solve(*x, backend=be).x)),
            (P, q, G, h),
            K,
            1e6,
        ),
        "cond1": lambda be: (
            jax.jit(
                lambda a_, b_: jax.lax.map(
                    lambda x: mpc.build_qp(ctrl_of(be), *x, q_pose).P, (a_, b_)
                )
            ),
            (qs, vs),
            qs.shape[0],
            1e6,
        ),
    }
    if not a.no_run:
        cases["run1"] = lambda be: (
            jax.jit(lambda v: bm._mpc_run(ctrl_of(be), (q_pose, v), refs)),
            (v0[0],),
            1,
            1e3,
        )
    if a.batch:
        _, vB, _ = bm._inputs(a.batch)
        lanes = functools.partial(bm.tiled_vmap, tile=bm.TILE, shards=jax.local_device_count())
        cases["runB"] = lambda be: (
            jax.jit(lanes(lambda v: bm._mpc_run(ctrl_of(be), (q_pose, v), refs))),
            (vB,),
            a.batch,
            1e3,
        )
    names = [*a.variants, "dual"]
    compiled, results, times = {}, {}, {}
    for c, make in cases.items():
        for v in names:
            use(v)
            f, args, count, unit = make("dual" if v == "dual" else "native")
            t0 = time.perf_counter()
            exe = f.lower(*args).compile()
            ct = time.perf_counter() - t0
            results[c, v] = np.asarray(jax.tree.leaves(jax.block_until_ready(exe(*args)))[0])
            compiled[c, v] = (exe, args, count, unit, ct)
            times[c, v] = []
    for _ in range(a.repeats):
        for c in cases:
            for v in names:
                exe, args, count, unit, _ = compiled[c, v]
                t0 = time.perf_counter()
                jax.block_until_ready(exe(*args))
                times[c, v].append((time.perf_counter() - t0) / count * unit)
    print("case | unit | " + " | ".join(f"{v} median (fastest)" for v in names) + " | dual / each")
    for c in cases:
        unit = (
            "us per solve"
            if c.startswith("qp")
            else ("us per sample" if c == "cond1" else "ms per run")
        )
        cells, ratios = [], []
        for v in names:
            ts = times[c, v]
            cells.append(f"{np.median(ts):.1f} ({min(ts):.1f}) c{compiled[c, v][4]:.1f}s")
            ratios.append(f"{np.median(times[c, 'dual']) / np.median(ts):.2f}")
        print(f"{c} | {unit} | " + " | ".join(cells) + " | " + " / ".join(ratios[:-1]))
        for v in a.variants:
            d = np.max(np.abs(results[c, v] - results[c, "dual"]))
            same = np.array_equal(results[c, v], results[c, a.variants[0]], equal_nan=True)
            print(f"#   {c} {v}: max |native - dual| = {d:.2e}, bits of {a.variants[0]}: {same}")
    print(f"load after {open('/proc/loadavg').read().split()[:3]}")


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    main()
