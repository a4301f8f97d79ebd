"""Execution: one jitted, vmapped call per chunk, compiled once per static group.

Per chunk: parameter columns (:meth:`~zmpjax.sweep.grid.Grid.param_columns`)
-> ``scenario.make_params`` -> ``jit(vmap(scenario.run))`` -> metric arrays.
Nothing here writes files; :mod:`zmpjax.sweep.engine` (in process) and
:mod:`zmpjax.sweep.distributed` (Dask workers) both compute chunks with
:func:`dispatch` and :func:`metric_arrays`.

The compiled function of a (scenario, static sizes, batch shape, devices) is
kept in a module-level cache, so a second sweep in the same process, or a
Dask worker computing many chunks, compiles nothing. Compilation is done
ahead of time (``jit(...).lower(...).compile()``): the executable refuses
inputs of another shape instead of silently recompiling, and its time is
measured apart from execution. ``TRACE_COUNT`` counts traces of the batched
function; the manifest records how many happened in a run.

With several local devices the batch (the chunk, rounded up to a multiple
of the device count) is sharded along its leading axis.
"""

from __future__ import annotations

import collections
import math
import time
from dataclasses import dataclass
from typing import Any

import jax
import numpy as np

from zmpjax.batching import tiled_vmap
from zmpjax.scenarios.base import Scenario
from zmpjax.sweep import xcache
from zmpjax.sweep.grid import Chunk
from zmpjax.sweep.plan import Plan, freeze

TRACE_COUNT: collections.Counter[str] = collections.Counter()
_COMPILED: dict[Any, tuple[Any, float]] = {}
# compiled functions kept per process: a long-lived process (a Dask worker, a design
# loop) must not keep every program it ever compiled, since each XLA:CPU executable holds
# ~6-15 memory mappings and Linux refuses a process more than vm.max_map_count (65,530
# by default; past it XLA segfaults, NOTES.md). The oldest goes first.
MAX_COMPILED = 256


def _keep(key: Any, entry: tuple[Any, float]) -> None:
    while len(_COMPILED) >= MAX_COMPILED:
        del _COMPILED[next(iter(_COMPILED))]
    _COMPILED[key] = entry


def _mode(scenario: Scenario, record: bool) -> Any:
    """The scenario function a single-configuration call runs: ``record`` or ``run``."""
    if record and scenario.record is None:
        raise ValueError(f"scenario {scenario.name!r} has no record mode")
    return scenario.record if record else scenario.run


def _call_compiled(key: Any, fn: Any, params: Any) -> dict[str, Any]:
    """``jit(fn)(params)`` as NumPy, compiled once per ``key`` (kept in ``_COMPILED``)."""
    if key not in _COMPILED:
        t0 = time.perf_counter()
        _keep(key, (jax.jit(fn).lower(params).compile(), time.perf_counter() - t0))
    return jax.tree.map(np.asarray, _COMPILED[key][0](params))


def run_one(
    scenario: Scenario, overrides: dict[str, Any] | None = None, record: bool = True
) -> dict[str, Any]:
    """One configuration of ``scenario`` (defaults + ``overrides``, validated), jitted here.

    ``record=True`` returns ``scenario.record(params)`` (time series for figures),
    otherwise ``scenario.run(params)`` (the metrics of a sweep row); as NumPy arrays.
    Unbatched, so code paths for a single run apply (e.g. the MPC's QP shortcut).
    The compiled function is cached per (scenario, record, static sizes), so
    figures that read many single runs compile once per shape.
    """
    fn = _mode(scenario, record)
    cols = scenario.columns(overrides, n=1)
    static = scenario.static_sizes(cols)
    params = scenario.make_params({k: v[0] for k, v in cols.items()}, static)
    return _call_compiled(("one", scenario.name, record, freeze(static)), fn, params)


def run_batch(scenario: Scenario, columns: dict[str, Any], record: bool = True) -> dict[str, Any]:
    """Several configurations of ``scenario`` at once, vmapped and jitted here.

    ``columns``: parameter name -> (n,) values (or scalars, broadcast); the rest
    are defaults. The static sizes are fitted to the whole batch (one compile).
    Returns ``vmap(scenario.record)`` (or ``scenario.run``) with a leading axis n,
    as NumPy arrays.
    """
    fn = jax.vmap(_mode(scenario, record))
    n = max([int(np.size(v)) for v in columns.values() if np.ndim(v) > 0] or [1])
    cols = scenario.columns(columns, n=n)
    static = scenario.static_sizes(cols)
    params = scenario.make_params(cols, static)
    return _call_compiled(("batch", scenario.name, record, n, freeze(static)), fn, params)


def clear_cache() -> None:
    """Forget compiled functions (tests use it to count compilations from scratch)."""
    _COMPILED.clear()


def _batched(scenario: Scenario, shards: int = 1) -> Any:
    """vmap of the scenario, tile by tile when it names a tile (zmpjax.batching)."""
    run = tiled_vmap(scenario.run, scenario.tile, shards)

    def batched(params: Any) -> dict[str, Any]:
        TRACE_COUNT[scenario.name] += 1
        return run(params)

    return batched


def place_batch(params: Any, batch: int, max_devices: int | None = None) -> tuple[Any, int]:
    """Put a batched pytree on the local devices (at most ``max_devices``).

    ``params``: leaves of shape (batch, ...) are sharded along axis 0 when there
    are several devices, other leaves replicated. Returns (placed pytree, number
    of devices); with one device the pytree is returned as is (the compiled call
    transfers host arrays itself).
    """
    devices = jax.local_devices()[:max_devices]
    if len(devices) == 1:
        return params, 1
    mesh = jax.sharding.Mesh(np.array(devices), ("batch",))
    split = jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec("batch"))
    whole = jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec())

    def put(x: Any) -> Any:
        batched = np.ndim(x) >= 1 and np.shape(x)[0] == batch
        return jax.device_put(x, split if batched else whole)

    return jax.tree.map(put, params), len(devices)


def batch_size(chunk: int) -> int:
    """Rows of one call: ``chunk`` rounded up to a multiple of the local device count."""
    n = jax.local_device_count()
    return math.ceil(chunk / n) * n


def compiled_for(
    scenario: Scenario, static: Any, params: Any, shards: int = 1
) -> tuple[Any, float]:
    """The compiled batched function for ``params``' shapes (sharded over ``shards``
    devices along the batch), and its compile time in s (0 if cached)."""
    leaves, treedef = jax.tree.flatten(params)
    shapes = tuple((np.shape(x), str(x.dtype), str(getattr(x, "sharding", ""))) for x in leaves)
    key = (scenario.name, id(scenario.run), scenario.plugins, freeze(static), treedef, shapes)
    if key in _COMPILED:
        return _COMPILED[key][0], 0.0
    t0 = time.perf_counter()
    traces = TRACE_COUNT[scenario.name]
    fn = None
    if shards == 1:  # unsharded: through the exported-function cache when one is set
        fn = xcache.compile_cached(_batched(scenario), scenario, static, params)
        if fn is not None and TRACE_COUNT[scenario.name] == traces:
            TRACE_COUNT[scenario.name] += 1  # loaded from disk: counts as this compile
    if fn is None:
        fn = jax.jit(_batched(scenario, shards)).lower(params).compile()
    seconds = time.perf_counter() - t0
    _keep(key, (fn, seconds))
    return fn, seconds


@dataclass
class Dispatched:
    """A chunk whose computation has been dispatched (JAX runs it asynchronously)."""

    chunk: Chunk
    config_ids: np.ndarray  # (rows,) valid rows only
    columns: dict[str, np.ndarray]  # (rows,) each
    outputs: Any
    compile_s: float
    t0: float


def dispatch(p: Plan, chunk: Chunk, batch: int | None = None) -> Dispatched:
    """Build the chunk's parameters and start its computation (returns before it ends).

    The batch is the chunk padded to ``batch`` rows (default :func:`batch_size` of the
    grid's chunk); the returned ``config_ids`` and ``columns`` hold the valid rows only.
    """
    scenario = p.sweep.scenario
    t0 = time.perf_counter()
    batch = batch or batch_size(p.grid.chunk)
    ids, valid = p.grid.chunk_ids(chunk, batch)
    cols = p.grid.param_columns(ids)
    static = p.statics[chunk.block]
    params, shards = place_batch(
        scenario.make_params(cols, static), batch, scenario.devices_for(static)
    )
    fn, compile_s = compiled_for(scenario, static, params, shards)
    outputs = fn(params)
    return Dispatched(
        chunk, ids[:valid], {k: v[:valid] for k, v in cols.items()}, outputs, compile_s, t0
    )


def metric_arrays(scenario: Scenario, outputs: Any, rows: int) -> dict[str, np.ndarray]:
    """Device outputs -> host arrays of the first ``rows`` (valid) rows, one (rows,) array
    per metric, checked against ``scenario.metrics``."""
    host = jax.device_get(outputs)
    if set(host) != set(scenario.metrics):
        raise ValueError(
            f"scenario {scenario.name!r} returned metrics {sorted(host)}, "
            f"declared {sorted(scenario.metrics)}"
        )
    out = {}
    for name in scenario.metrics:
        v = np.asarray(host[name])
        if v.ndim != 1:
            raise ValueError(
                f"scenario {scenario.name!r}: metric {name!r} is not a scalar per configuration"
            )
        out[name] = v[:rows]
    return out


def compute_chunk(p: Plan, chunk: Chunk) -> dict[str, Any]:
    """Compute one chunk to host arrays (blocking): ``metrics`` ((rows,) per metric),
    ``seconds`` (execution, s), ``compile_s`` (s, 0 when cached), ``traces`` (new traces)."""
    scenario = p.sweep.scenario
    traces0 = TRACE_COUNT[scenario.name]
    d = dispatch(p, chunk)
    metrics = metric_arrays(scenario, d.outputs, len(d.config_ids))
    return {
        "metrics": metrics,
        "seconds": time.perf_counter() - d.t0 - d.compile_s,
        "compile_s": d.compile_s,
        "traces": TRACE_COUNT[scenario.name] - traces0,
    }
