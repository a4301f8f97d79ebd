"""A batched 60 × 60 Cholesky as an XLA FFI kernel with one matrix per SIMD lane, against
the LAPACK path the QP uses (issue 14: what the 50× qpax target would need).

``benchmarks/ffi/batched_cholesky.cc`` is compiled here with the system's C++ compiler
(``g++ -O3 -march=native``) against jaxlib's FFI headers, registered with
``jax.ffi.register_ffi_target`` and called on 1,024 SPD matrices in one call. Rows: the
kernel, the same kernel with only its two layout copies (``-DIO_ONLY``),
``zmpjax.control.qp.linalg.cholesky`` under ``tiled_vmap`` (tiles of 32: LAPACK in inline
chunks, what the MPC runs), NumPy's batched Cholesky; µs per matrix, fastest of 9. The
kernel's factor is checked against NumPy. The package does not use the kernel (it is not
built at install); without a compiler, or where it does not build, the script says so
and stops.

    python benchmarks/bench_ffi_cholesky.py [--smoke]
"""

from __future__ import annotations

import argparse
import ctypes
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

import zmpjax  # noqa: F401  (float64, OpenBLAS threads)
from zmpjax.batching import tiled_vmap
from zmpjax.control import qp

SOURCE = Path(__file__).parent / "ffi" / "batched_cholesky.cc"


def build(out: Path, io_only: bool) -> Path:
    lib = out / ("libbc_io.so" if io_only else "libbc.so")
    cmd = ["g++", "-O3", "-march=native", "-mprefer-vector-width=512", "-fopenmp-simd"]
    cmd += ["-std=c++17", "-shared", "-fPIC", "-w", f"-I{jax.ffi.include_dir()}"]
    cmd += ["-DIO_ONLY"] if io_only else []
    subprocess.run([*cmd, "-o", str(lib), str(SOURCE)], check=True)
    return lib


def best_us(f, args, batch: int, repeats: int = 9) -> float:
    jax.block_until_ready(f(*args))
    t = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(f(*args))
        t = min(t, time.perf_counter() - t0)
    return t / batch * 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "--smoke", action="store_true", help="a batch of 32, one timed call (a check that it runs)"
    )
    a = ap.parse_args()
    batch, n = (32, 60) if a.smoke else (1024, 60)
    repeats = 1 if a.smoke else 9
    print(
        f"jax {jax.__version__}, batch {batch}, {n} x {n}, load {open('/proc/loadavg').read().split()[:3]}"
    )
    if shutil.which("g++") is None:
        print("no g++ on this machine: the FFI kernel is not built, nothing measured")
        return
    rng = np.random.default_rng(0)
    A = rng.normal(size=(batch, n, n))
    H = A @ A.transpose(0, 2, 1) / n + np.eye(n)
    Hj = jnp.asarray(H)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, io_only in (("batched_cholesky", False), ("batched_cholesky_io", True)):
            try:
                lib = ctypes.cdll.LoadLibrary(str(build(Path(tmp), io_only)))
            except (subprocess.CalledProcessError, OSError) as e:
                print(f"the FFI kernel did not build here ({e}): nothing measured")
                return
            jax.ffi.register_ffi_target(
                name, jax.ffi.pycapsule(lib.BatchedCholesky), platform="cpu"
            )
            f = jax.jit(
                lambda h, name=name: jax.ffi.ffi_call(name, jax.ShapeDtypeStruct(h.shape, h.dtype))(
                    h
                )
            )
            if not io_only:
                L = np.asarray(f(Hj))
                err = np.max(np.abs(L - np.linalg.cholesky(H))) / np.max(np.abs(L))
                assert err < 1e-13, err
            label = (
                "FFI kernel, layout copies only"
                if io_only
                else "FFI kernel, 8 matrices per SIMD vector"
            )
            rows.append((label + ", one call on the batch", best_us(f, (Hj,), batch, repeats)))
            tiled = jax.jit(  # tiles of 32 stay in cache, as the MPC's tiled_vmap would call it
                lambda h, f=f: jax.lax.map(f, h.reshape(-1, 32, n, n)).reshape(h.shape)
            )
            rows.append((label + ", tiles of 32 (lax.map)", best_us(tiled, (Hj,), batch, repeats)))
    lapack = jax.jit(tiled_vmap(lambda h: qp.linalg.cholesky(h)[0], 32))
    rows.append(
        (
            "qp.linalg.cholesky (LAPACK, inline chunks, tiles of 32)",
            best_us(lapack, (Hj,), batch, repeats),
        )
    )
    rows.append(("NumPy batched Cholesky", best_us(np.linalg.cholesky, (H,), batch, repeats)))
    print("what | us per matrix")
    for label, t in rows:
        print(f"{label} | {t:.1f}")
    print(f"FFI factor vs NumPy: max relative error {err:.1e}")


if __name__ == "__main__":
    sys.exit(main())
