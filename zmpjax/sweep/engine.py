"""Sweep execution: one jitted, vmapped call per chunk, compiled once per static group.

Data flow: :func:`~zmpjax.sweep.schema.load_sweep` (validated sweep) ->
:func:`plan` (grid, static sizes per static block, scenario checks; nothing
traced or written yet) -> per chunk: parameter columns -> ``make_params`` ->
``jit(vmap(scenario.run))`` -> metrics -> one parquet part
(:mod:`zmpjax.sweep.storage`).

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
import contextlib
import math
import sys
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jax
import numpy as np

from zmpjax.batching import tiled_vmap
from zmpjax.config import ConfigError
from zmpjax.scenarios.base import Scenario
from zmpjax.sweep.dataset import Dataset
from zmpjax.sweep.grid import Chunk, Grid
from zmpjax.sweep.schema import Sweep, load_sweep

TRACE_COUNT: collections.Counter[str] = collections.Counter()
_COMPILED: dict[Any, tuple[Any, float]] = {}
_CHECK_BLOCK = 65_536


@dataclass(frozen=True)
class Plan:
    """A sweep ready to run: its grid and the static sizes of each static block."""

    sweep: Sweep
    grid: Grid
    statics: tuple[Any, ...]


def plan(sweep: Sweep) -> Plan:
    """Check every configuration (``scenario.check``) and fix the static sizes per block.

    Raises :class:`ConfigError` naming the sweep file for invalid combinations.
    Nothing is traced.
    """
    grid = Grid(sweep)
    scenario = sweep.scenario
    statics = []
    for b in range(grid.n_blocks):
        ids = grid.block_ids(b)
        for s in range(0, len(ids), _CHECK_BLOCK):
            try:
                scenario.check(grid.columns(ids[s : s + _CHECK_BLOCK]))
            except ValueError as err:
                raise ConfigError(f"{sweep.path}: grid: {err}") from None
        static = scenario.static_sizes(grid.columns(ids))
        hash(_freeze(static))  # it keys the compilation cache
        statics.append(static)
    return Plan(sweep, grid, tuple(statics))


def _freeze(x: Any) -> Any:
    """Hashable form of a static-sizes value (dicts and lists are accepted too)."""
    if isinstance(x, dict):
        return tuple(sorted((k, _freeze(v)) for k, v in x.items()))
    if isinstance(x, (list, tuple)):
        return tuple(_freeze(v) for v in x)
    return x


def run_one(
    scenario: Scenario, overrides: dict[str, Any] | None = None, record: bool = True
) -> dict[str, Any]:
    """One configuration of ``scenario`` (defaults + ``overrides``, validated), jitted here.

    ``record=True`` returns ``scenario.record(params)`` (time series for figures),
    otherwise ``scenario.run(params)`` (the metrics of a sweep row); as NumPy arrays.
    The compiled function is cached per (scenario, record, static sizes), so
    figures that read many single runs compile once per shape.
    """
    if record and scenario.record is None:
        raise ValueError(f"scenario {scenario.name!r} has no record mode")
    cols = scenario.columns(overrides, n=1)
    static = scenario.static_sizes(cols)
    params = scenario.make_params({k: v[0] for k, v in cols.items()}, static)
    key = ("one", scenario.name, record, _freeze(static))
    if key not in _COMPILED:
        fn = scenario.record if record else scenario.run
        t0 = time.perf_counter()
        _COMPILED[key] = (jax.jit(fn).lower(params).compile(), time.perf_counter() - t0)
    return jax.tree.map(np.asarray, _COMPILED[key][0](params))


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


def _place(params: Any, batch: int, max_devices: int | None = None) -> tuple[Any, int]:
    """Put the batch on the local devices (at most ``max_devices``), sharded along axis 0
    when there are several."""
    devices = jax.local_devices()[:max_devices]
    if len(devices) == 1:
        return params, 1  # the compiled call transfers host arrays itself
    mesh = jax.sharding.Mesh(np.array(devices), ("batch",))
    split = jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec("batch"))
    whole = jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec())

    def put(x: Any) -> Any:
        batched = np.ndim(x) >= 1 and np.shape(x)[0] == batch
        return jax.device_put(x, split if batched else whole)

    return jax.tree.map(put, params), len(devices)


def batch_size(chunk: int) -> int:
    """Rows of one call: the chunk rounded up to a multiple of the local device count."""
    n = jax.local_device_count()
    return math.ceil(chunk / n) * n


def compiled_for(
    scenario: Scenario, static: Any, params: Any, shards: int = 1
) -> tuple[Any, float]:
    """The compiled batched function for ``params``' shapes (sharded over ``shards``
    devices along the batch), and its compile time (0 if cached)."""
    leaves, treedef = jax.tree.flatten(params)
    shapes = tuple((np.shape(x), str(x.dtype), str(getattr(x, "sharding", ""))) for x in leaves)
    key = (scenario.name, id(scenario.run), _freeze(static), treedef, shapes)
    if key in _COMPILED:
        return _COMPILED[key][0], 0.0
    t0 = time.perf_counter()
    fn = jax.jit(_batched(scenario, shards)).lower(params).compile()
    seconds = time.perf_counter() - t0
    _COMPILED[key] = (fn, seconds)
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


def dispatch(p: Plan, chunk: Chunk) -> Dispatched:
    """Build the chunk's parameters and start its computation (returns before it ends)."""
    scenario = p.sweep.scenario
    t0 = time.perf_counter()
    batch = batch_size(p.grid.chunk)
    ids, valid = p.grid.chunk_ids(chunk, batch)
    cols = p.grid.columns(ids)
    static = p.statics[chunk.block]
    params, shards = _place(scenario.make_params(cols, static), batch, scenario.devices_for(static))
    fn, compile_s = compiled_for(scenario, p.statics[chunk.block], params, shards)
    outputs = fn(params)
    return Dispatched(
        chunk, ids[:valid], {k: v[:valid] for k, v in cols.items()}, outputs, compile_s, t0
    )


def metric_arrays(scenario: Scenario, outputs: Any, rows: int) -> dict[str, np.ndarray]:
    """Device outputs -> host arrays of the valid rows, checked against ``scenario.metrics``."""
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


class Progress:
    """tqdm bar over chunks with configurations/s; silent off a terminal or when quiet."""

    def __init__(self, total: int, initial: int, quiet: bool, desc: str) -> None:
        from tqdm.auto import tqdm

        disable = quiet or not sys.stderr.isatty()
        self.bar = tqdm(
            total=total, initial=initial, unit="chunk", desc=desc, disable=disable, file=sys.stderr
        )
        self.t0 = time.perf_counter()
        self.rows = 0

    def update(self, rows: int) -> None:
        self.rows += rows
        rate = self.rows / max(time.perf_counter() - self.t0, 1e-9)
        self.bar.set_postfix_str(f"{rate:,.0f} cfg/s", refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def default_out(sweep: Sweep) -> Path:
    return Path("results") / sweep.name


def run_sweep(
    sweep: str | Path | Sweep,
    out: str | Path | None = None,
    *,
    chunk: int | None = None,
    force: bool = False,
    resume: bool = True,
    quiet: bool = True,
    scheduler: str | None = None,
    local_cluster: int | None = None,
    client: Any = None,
) -> Path:
    """Run (or resume) a sweep and return its dataset folder.

    ``sweep``: a sweep YAML path or a :class:`Sweep`; ``out``: dataset folder
    (default ``results/<name>``); ``chunk`` overrides the file's chunk size;
    ``force`` deletes a dataset of a different sweep in ``out`` instead of
    refusing; ``resume=False`` recomputes every chunk of the same sweep
    instead of skipping finished ones; ``quiet`` hides the progress bar (it
    is shown only when stderr is a terminal anyway). ``scheduler`` (a Dask
    scheduler address), ``local_cluster`` (N local worker processes) or
    ``client`` (a ``distributed.Client``) run the chunks on Dask; otherwise
    they run in this process. Finished chunks are skipped. Raises
    :class:`ConfigError` (one line) for invalid input before anything is
    written.
    """
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep, chunk=chunk)
    else:
        sweep = sweep.with_chunk(chunk)
    p = plan(sweep)
    folder = Path(out) if out is not None else default_out(sweep)
    Dataset.check_folder(p, folder, force)  # refuse before connecting or writing anything
    with contextlib.ExitStack() as stack:
        if scheduler or local_cluster is not None or client is not None:
            from zmpjax.sweep.distributed import dask_client, run_on_dask

            client = stack.enter_context(dask_client(scheduler, local_cluster, client))
        ds = Dataset(p, folder, force, resume, batch=batch_size(p.grid.chunk))
        todo = [c for c in p.grid.chunks if c.index not in ds.done]
        bar = Progress(len(p.grid.chunks), len(ds.done), quiet, sweep.name)
        t0 = time.perf_counter()
        try:
            if todo and client is not None:
                ds.run["backend"] = "dask"
                run_on_dask(p, ds, todo, bar, client)
            elif todo:
                _run_local(p, ds, todo, bar)
        finally:
            bar.close()
            wall = time.perf_counter() - t0
            compile_s = ds.run["compile_seconds"]
            rows = sum(ds.chunk_info[i]["rows"] for i in ds.done) - ds.run["rows_at_start"]
            ds.run["wall_seconds"] = round(wall, 6)
            ds.run["exec_seconds"] = round(wall - compile_s, 6)
            ds.run["configs_per_second"] = round(rows / max(wall - compile_s, 1e-9), 1)
            ds.run["chunks_at_end"] = len(ds.done)
            ds.write_manifest(force=True, finished=True)
    return folder


def _run_local(p: Plan, ds: Dataset, todo: list[Chunk], bar: Progress) -> None:
    """In-process loop, pipelined: while the device computes chunk k+1, chunk k's
    metrics are fetched and handed to one writer thread (parquet + manifest), so
    host work overlaps device work. At most two parts wait for the writer, which
    bounds memory; the writer's errors are raised here."""
    scenario = p.sweep.scenario
    traces0 = TRACE_COUNT[scenario.name]
    pending: Dispatched | None = None
    writes: collections.deque[Future[None]] = collections.deque()

    def write(d: Dispatched, metrics: dict[str, np.ndarray]) -> None:
        seconds = time.perf_counter() - d.t0 - d.compile_s
        ds.write_part(d.chunk, d.config_ids, d.columns, metrics, seconds)
        bar.update(len(d.config_ids))

    def finish(d: Dispatched, writer: ThreadPoolExecutor) -> None:
        metrics = metric_arrays(scenario, d.outputs, len(d.config_ids))
        while len(writes) >= 2:
            writes.popleft().result()
        writes.append(writer.submit(write, d, metrics))

    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="zmpjax-writer") as writer:
        try:
            for c in todo:
                d = dispatch(p, c)
                if d.compile_s:
                    ds.run["compile_seconds"] = round(ds.run["compile_seconds"] + d.compile_s, 6)
                ds.run["compile_count"] = TRACE_COUNT[scenario.name] - traces0
                if pending is not None:
                    finish(pending, writer)
                pending = d
            if pending is not None:
                finish(pending, writer)
        finally:
            while writes:
                writes.popleft().result()
