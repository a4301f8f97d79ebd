"""Compiled functions kept on disk, so a new worker process neither traces nor compiles.

JAX's persistent compilation cache (``jax_compilation_cache_dir``) skips XLA's
compile but not Python's trace and lowering, which for a walking push test is
1–3 s of a 7–10 s compile (benchmarks/RESULTS.md, "Cluster compilation
cache"). So, when a folder is set (:func:`set_folder`, done by
:func:`zmpjax.sweep.distributed.use_compilation_cache`), the batched function of
an unsharded call is exported once (``jax.export``: its StableHLO, serialized)
to ``FOLDER/exported/<scenario>-<key>.jaxexport`` and later processes
deserialize it and compile it through the persistent cache: no trace, no XLA
compile. The key hashes everything that decides the program: scenario name,
tile and function, static sizes, argument structure, shapes and dtypes, the JAX
and jaxlib versions, float64, ``XLA_FLAGS``, the CPU kind and the source of the
zmpjax package and of the scenario's module. Unreadable entries are rebuilt.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import inspect
import os
import platform
import tempfile
import threading
from pathlib import Path
from typing import Any

import jax
import numpy as np

_FOLDER: Path | None = None


@functools.cache
def machine_key() -> str:
    """The CPU kind: architecture and a hash of the CPU feature flags (``/proc/cpuinfo``)."""
    flags = ""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith(("flags", "Features")):
                flags = " ".join(sorted(line.split(":", 1)[1].split()))
                break
    return f"{platform.machine()}-{hashlib.sha256(flags.encode()).hexdigest()[:12]}"


def replace_damaged_entries() -> None:
    """Make JAX's persistent cache replace what it fails to read (issue 31, item 10).

    JAX's file cache (``jax._src.lru_cache.LRUCache``) writes an entry in place and never
    overwrites one, so an entry cut short (a run killed while writing it, a full disk) was
    read, failed (three warnings) and compiled again by every later run, forever. JAX
    writes an entry only after a miss or a failed read, so here its write replaces the
    file that is there, atomically (a temporary name in the folder, then ``os.replace``):
    one recompile, then hits. Local folders without eviction (zmpjax's settings) only;
    elsewhere, and where JAX's internals differ, JAX's own write stays. Idempotent."""
    try:
        from jax._src import lru_cache
    except ImportError:
        return
    cls = getattr(lru_cache, "LRUCache", None)
    suffix = getattr(lru_cache, "_CACHE_SUFFIX", None)
    if cls is None or suffix is None or getattr(cls.put, "zmpjax", False):
        return
    original = cls.put

    def put(self: Any, key: str, value: bytes) -> None:
        folder = getattr(self, "path", None)
        if not key or getattr(self, "eviction_enabled", True) or not isinstance(folder, Path):
            return original(self, key, value)
        path = folder / f"{key}{suffix}"
        tmp = folder / f".{path.name}.tmp-{os.getpid()}-{threading.get_ident()}"
        try:
            tmp.write_bytes(value)
            os.replace(tmp, path)
        except OSError:
            tmp.unlink(missing_ok=True)

    put.zmpjax = True  # type: ignore[attr-defined]
    cls.put = put


def set_folder(folder: Path | None) -> None:
    """Where exported functions live (None: keep nothing on disk)."""
    global _FOLDER
    _FOLDER = None if folder is None else Path(folder)


@functools.cache
def _source_hash(module_file: str | None) -> str:
    """sha256 of the package's .py and data files and of ``module_file``."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    files = sorted([*root.rglob("*.py"), *root.rglob("*.yaml")])
    if module_file:
        files.append(Path(module_file))
    for f in files:
        h.update(str(f.relative_to(root) if f.is_relative_to(root) else f).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def _module_file(fn: Any) -> str | None:
    """The file defining ``fn`` (None for a function without one)."""
    try:
        return inspect.getsourcefile(fn)
    except TypeError:
        return None


def _key(scenario: Any, static: Any, leaves: list, treedef: Any) -> str:
    import jaxlib

    run = scenario.run
    parts = (
        scenario.name,
        scenario.tile,
        getattr(run, "__module__", ""),
        getattr(run, "__qualname__", repr(type(run))),
        repr(static),
        str(treedef),
        tuple((np.shape(x), str(np.asarray(x).dtype)) for x in leaves),
        jax.__version__,
        jaxlib.__version__,
        bool(jax.config.jax_enable_x64),
        os.environ.get("XLA_FLAGS", ""),
        machine_key(),
        _source_hash(_module_file(run)),
    )
    if getattr(scenario, "plugins", ""):  # the plug-ins' sources (Scenario.extended)
        parts += (scenario.plugins,)
    return hashlib.sha256(repr(parts).encode()).hexdigest()[:32]


def compile_cached(batched: Any, scenario: Any, static: Any, params: Any) -> Any:
    """The compiled ``batched`` for ``params`` via an exported module on disk, or None
    when no folder is set. Returns a function of the params pytree."""
    if _FOLDER is None:
        return None
    from jax import export

    leaves, treedef = jax.tree.flatten(params)
    name = f"{scenario.name}-{_key(scenario, static, leaves, treedef)}.jaxexport"
    path = _FOLDER / "exported" / name
    exported = None
    if path.exists():
        try:
            exported = export.deserialize(bytearray(path.read_bytes()))
        except Exception:  # a damaged or foreign entry: rebuild it below
            exported = None
    if exported is None:
        flat = jax.jit(lambda *xs: batched(jax.tree.unflatten(treedef, xs)))
        exported = export.export(flat)(*leaves)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            f.write(exported.serialize())
        os.replace(tmp, path)
    compiled = jax.jit(exported.call).lower(*leaves).compile()
    return lambda p: compiled(*jax.tree.leaves(p))
