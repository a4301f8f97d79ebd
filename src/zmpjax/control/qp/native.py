"""Backend ``"native"``: the ``"dual"`` algorithm as one compiled XLA FFI kernel.

``native_dual.cc`` (beside this file) is :mod:`zmpjax.control.qp.dual` step for step —
scaling, Cholesky of P, M = L⁻¹Gᵀ, D = MᵀM, the primal-dual active set, the interior-point
fallback, the polish, the KKT check and the Farkas certificate — in C++, with 8 problems in
the lanes of one AVX-512 vector, or 4 in one AVX2 vector where the CPU has no AVX-512
(issue 30: the 8-wide code on AVX2 ran 3-6x slower than the AVX-512 build on one CPU,
benchmarks/RESULTS.md). Where XLA:CPU runs the dual's ~40 small operations per
active-set step as separate kernels and LAPACK one matrix per call, the kernel keeps a
group of 8 problems in cache from P to x (benchmarks/RESULTS.md, issue 14). Its results
equal the ``"dual"`` backend's to rounding (tests/test_qp.py); it calls no LAPACK and
no thread pool, so it cannot reach the XLA:CPU hang of ``linalg``. Batched (``vmap``) the
kernel gets the whole batch in groups of 8; a single problem (unbatched, or a batch of one)
runs the kernel's one-problem path (W = 1), whose factorisation is vectorised within the
problem instead (:func:`solve`). The library also holds the MPC's condensing kernel
(``zmpjax/control/mpc_native.cc``, :data:`MPC_TARGET`).

The kernel is compiled at first use with the system's C++ compiler (``$CXX``, else
``g++`` or ``c++``; ``-O3 -march=native``, :func:`_flags`) against jaxlib's FFI headers, into
``$ZMPJAX_CACHE/native`` (default ``~/.cache/zmpjax``; the system's temporary folder where
that cannot be made) under a name that hashes the source, the flags, jaxlib's version and
the CPU, so a second process loads it (~12 s the first time, both kernels).

The folder is private (issue 31): created with mode 0700, and nothing in it is loaded
unless the folder and the library are the user's own, neither group- nor world-writable,
the library a regular file (not a link), and its SHA-256 the one recorded beside it when
it was built (``<name>.sha256``, written after the atomic rename). A folder that fails
the check is not used (a fresh private one is made, with one notice); a library that fails
it is rebuilt, with one notice, and never mapped, so a truncated file cannot end the
process with SIGBUS nor another user's planted file run its constructor here.
Without a compiler :func:`available` is False and :func:`solve` raises
:class:`NativeUnavailable` with the reason; nothing falls back silently.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import platform
import shutil
import stat
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array
from jax.custom_batching import custom_vmap

from zmpjax.control.qp.linalg import batched_args

SOURCE = Path(__file__).with_name("native_dual.cc")
# the MPC's condensing (zmpjax.control.mpc_qp, backend "native") is built into the same library
MPC_SOURCE = Path(__file__).parents[1] / "mpc_native.cc"
SOURCES = (SOURCE, MPC_SOURCE)
HEADERS = (Path(__file__).with_name("native_single.h"),)  # included by native_dual.cc
TARGET = "zmpjax_dual_qp"
MPC_TARGET = "zmpjax_mpc_condense"
# where the CPU has AVX-512F: the kernels' 8-lane path, these flags unchanged since issue 14
FLAGS = ("-O3", "-march=native", "-mprefer-vector-width=512", "-fopenmp-simd", "-std=c++17")
FLAGS += ("-shared", "-fPIC", "-w")
# elsewhere (issue 30): the 4-lane batch path and v8 as two 4-wide halves (native_single.h);
# every a·b + c contracted to one FMA, as in the AVX-512 build: GCC's AMD tunings otherwise
# keep 256-bit accumulation chains as multiply + add (avoid-fma-max-bits), in some loops
# and not others, so that a lane's result depended on its group's other problems (the
# active set's size picks the Cholesky's row blocks; tests/test_qp.py, lanes independent)
NARROW_FLAGS = ("-O3", "-march=native", "--param=avoid-fma-max-bits=0", "-fopenmp-simd")
NARROW_FLAGS += ("-std=c++17", "-shared", "-fPIC", "-w")
# "avx2": build the path of a CPU without AVX-512 on one that has it (-mno-avx512f), to
# test and time it there (tests/test_native_isa.py, benchmarks/bench_native_isa.py)
ISA_ENV = "ZMPJAX_NATIVE_ISA"


class NativeUnavailable(RuntimeError):
    """The ``"native"`` QP backend cannot be built or loaded here (the message says why)."""


_lock = threading.Lock()
_state: dict[str, object] = {}


def _compiler() -> str | None:
    for name in (os.environ.get("CXX"), "g++", "c++"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _cpu_id() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            lines = [ln for ln in f if ln.startswith(("model name", "flags"))][:2]
    except OSError:
        lines = []
    return platform.machine() + "".join(lines)


def _flags() -> tuple[str, ...]:
    """The compiler flags: :data:`FLAGS` where the CPU has AVX-512F, else
    :data:`NARROW_FLAGS`; ``ZMPJAX_NATIVE_ISA=avx2`` gives the narrow build everywhere.

    ``-march=native`` is safe in a shared cache: the library's name hashes the flags and
    :func:`_cpu_id` (model name and flag list), so a build is only loaded on the CPU kind
    that made it; the kernels pick their vector width from ``__AVX512F__`` at compile time.
    """
    isa = os.environ.get(ISA_ENV, "").strip().lower()
    if isa == "avx2":
        return (*NARROW_FLAGS, "-mno-avx512f")
    if isa not in ("", "native"):
        raise NativeUnavailable(f"{ISA_ENV}={isa!r}: expected 'avx2' or 'native'")
    return FLAGS if " avx512f" in _cpu_id() else NARROW_FLAGS


def _library_path(cxx: str) -> Path:
    """Where the library built with ``cxx`` lives: :func:`_library_name` in the private
    cache folder (:func:`_private_folder`)."""
    root = Path(os.environ.get("ZMPJAX_CACHE") or Path.home() / ".cache" / "zmpjax")
    return _private_folder(root / "native") / _library_name(cxx)


def _library_name(cxx: str) -> str:
    """The library's file name: a hash of the sources, flags, compiler, jaxlib and CPU."""
    key = hashlib.sha256()
    files = (*SOURCES, *HEADERS)
    for part in (*(f.read_bytes() for f in files), " ".join(_flags()).encode(), cxx.encode()):
        key.update(part)
    key.update(jax.__version__.encode() + _cpu_id().encode())
    return f"dual_qp_{key.hexdigest()[:16]}.so"


def _notice(message: str) -> None:
    print(f"zmpjax: {message}", file=sys.stderr)


def _unsafe(st: os.stat_result, kind: str) -> str | None:
    """Why a file or folder with status ``st`` may not be trusted, or None."""
    uid = getattr(os, "getuid", lambda: None)()
    if uid is not None and st.st_uid != uid:
        return f"{kind} is owned by uid {st.st_uid}, not by this user ({uid})"
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"{kind} is writable by other users (mode {stat.filemode(st.st_mode)})"
    return None


@functools.cache  # one decision (and notice) per folder and process
def _private_folder(folder: Path) -> Path:
    """``folder`` made with mode 0700 if absent and checked: the user's own, a real folder,
    writable by no one else. Where it cannot be made (a read-only home), the system's
    temporary folder, per user; where it fails the check, a new private temporary folder
    for this process, with one notice."""
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
    except OSError:  # a read-only home: the system's temporary folder, per user
        uid = getattr(os, "getuid", lambda: 0)()
        folder = Path(tempfile.gettempdir()) / f"zmpjax-native-{uid}"
        try:
            folder.mkdir(mode=0o700, exist_ok=True)
        except OSError:
            pass
    try:
        st = os.lstat(folder)
        why = "is not a folder" if not stat.S_ISDIR(st.st_mode) else _unsafe(st, "it")
    except OSError as e:
        why = f"cannot be read ({e.strerror})"
    if why is None:
        return folder
    fresh = Path(tempfile.mkdtemp(prefix="zmpjax-native-"))  # mode 0700
    _notice(f"native kernel cache {folder} not used: {why}; building in {fresh}")
    return fresh


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _trusted(lib: Path) -> str | None:
    """Why the built library ``lib`` may not be loaded (None: it may): absent, not a regular
    file, not the user's own or writable by others, or not the bytes recorded at its build."""
    try:
        st = os.lstat(lib)
    except FileNotFoundError:
        return "absent"
    if not stat.S_ISREG(st.st_mode):
        return f"{lib.name} is not a regular file"
    why = _unsafe(st, lib.name)
    if why:
        return why
    try:
        recorded = lib.with_suffix(".sha256").read_text().strip()
    except OSError:
        return f"{lib.name} has no recorded SHA-256 (not built here)"
    if _digest(lib) != recorded:
        return f"{lib.name} is not the library built here (SHA-256 differs: damaged or replaced)"
    return None


def _build(cxx: str, lib: Path) -> None:
    with tempfile.TemporaryDirectory(dir=lib.parent) as tmp:
        out = Path(tmp) / lib.name
        cmd = [
            cxx,
            *_flags(),
            "-isystem",
            jax.ffi.include_dir(),
            "-o",
            str(out),
            *map(str, SOURCES),
        ]
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            last = (run.stderr.strip().splitlines() or ["(no message)"])[-1]
            names = " and ".join(src.name for src in SOURCES)
            raise NativeUnavailable(f"{cxx} could not compile {names}: {last}")
        os.chmod(out, 0o700)
        record = Path(tmp) / "sha256"
        record.write_text(_digest(out) + "\n")
        # atomic, library first: a concurrent process sees the old pair, or the new library
        # with the old record (a mismatch: it rebuilds), or the new pair
        os.replace(out, lib)
        os.replace(record, lib.with_suffix(".sha256"))


def load() -> None:
    """Build (once per machine) and register the kernel; raises :class:`NativeUnavailable`."""
    with _lock:
        if "error" in _state:
            raise NativeUnavailable(_state["error"])
        if "lib" in _state:
            return
        try:
            cxx = _compiler()
            if cxx is None:
                raise NativeUnavailable(
                    "QP backend 'native' needs a C++ compiler (set CXX, or install g++)"
                )
            lib = _library_path(cxx)
            why = _trusted(lib)
            if why is not None:
                if why != "absent":
                    _notice(f"native kernel {lib}: {why}; rebuilding it")
                _build(cxx, lib)
                why = _trusted(lib)
                if why is not None:
                    raise NativeUnavailable(
                        f"the native kernel just built cannot be trusted: {why}"
                    )
            handle = ctypes.cdll.LoadLibrary(str(lib))
            for target, symbol in ((TARGET, "ZmpjaxDualQP"), (MPC_TARGET, "ZmpjaxMPCCondense")):
                fn = getattr(handle, symbol)
                jax.ffi.register_ffi_target(target, jax.ffi.pycapsule(fn), platform="cpu")
        except (OSError, NativeUnavailable) as e:
            _state["error"] = str(e)
            raise NativeUnavailable(str(e)) from None
        _state["lib"] = handle


def available() -> bool:
    """Whether the kernel builds and loads here (builds it if needed)."""
    try:
        load()
    except NativeUnavailable:
        return False
    return True


def _kernel(P, q, G, h, lam0, tol: float, max_iter: int, pdas_iter: int):
    """The FFI call on a batch (leading axis) of problems."""
    B, n, p = P.shape[0], P.shape[-1], G.shape[-2]
    out = (
        jax.ShapeDtypeStruct((B, n), jnp.float64),
        jax.ShapeDtypeStruct((B, p), jnp.float64),
        jax.ShapeDtypeStruct((B,), jnp.int32),
        jax.ShapeDtypeStruct((B,), jnp.int32),
    )
    call = jax.ffi.ffi_call(TARGET, out, vmap_method="broadcast_all")
    f64 = (jnp.asarray(a, jnp.float64) for a in (P, q, G, h, lam0))
    return call(
        *f64, tol=np.float64(tol), max_iter=np.int64(max_iter), pdas_iter=np.int64(pdas_iter)
    )


@functools.cache
def _solver(tol: float, max_iter: int, pdas_iter: int):
    def single(P, q, G, h, lam0):  # the kernel's one-problem path (W = 1)
        out = _kernel(*(a[None] for a in (P, q, G, h, lam0)), tol, max_iter, pdas_iter)
        return tuple(o[0] for o in out)

    f = custom_vmap(single)

    @f.def_vmap
    def rule(axis_size, in_batched, *args):
        args = batched_args(axis_size, in_batched, args)
        return _kernel(*args, tol, max_iter, pdas_iter), (True, True, True, True)

    return f


def solve(
    P: Array,
    q: Array,
    G: Array,
    h: Array,
    lam0: Array | None,
    tol: float,
    max_iter: int,
    pdas_iter: int,
) -> tuple[Array, Array, Array, Array]:
    """(x, λ, status, iterations) of one QP, as :func:`zmpjax.control.qp.dual.solve`.

    Under ``vmap`` the whole batch goes to the kernel in one call (nested ``vmap`` levels
    fold into it), 8 problems per SIMD vector. A single, unbatched problem goes to it as a
    batch of one, which the kernel solves with its one-problem path: the O(n³) steps
    vectorised within the problem (2× the XLA path's speed, benchmarks/RESULTS.md). The
    two paths round differently (results within 1e-9 of ``"dual"`` either way).
    """
    load()
    lam0 = jnp.zeros(G.shape[-2], jnp.float64) if lam0 is None else lam0
    return _solver(float(tol), int(max_iter), int(pdas_iter))(P, q, G, h, lam0)
