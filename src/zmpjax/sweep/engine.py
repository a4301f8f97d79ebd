"""``run_sweep``: a sweep file in, a dataset folder out; wires plan, execute and dataset.

Data flow: :func:`~zmpjax.sweep.schema.load_sweep` (validated sweep) ->
:func:`~zmpjax.sweep.plan.plan` (grid, static sizes per static block, scenario
checks; nothing traced or written yet) -> per chunk
:func:`~zmpjax.sweep.execute.dispatch` (parameter columns -> ``make_params`` ->
``jit(vmap(scenario.run))``) -> metrics -> one parquet part written by
:class:`~zmpjax.sweep.dataset.Dataset`. Chunks run in this process (pipelined
with one writer thread) or on Dask (:mod:`zmpjax.sweep.distributed`, imported
only when asked for).

The names of the old single-module engine stay importable from here
(``plan``, ``Plan``, ``run_one``, ``clear_cache``, ``TRACE_COUNT``,
``load_sweep``, ...).
"""

from __future__ import annotations

import collections
import contextlib
import sys
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from zmpjax.sweep import storage
from zmpjax.sweep.dataset import Dataset
from zmpjax.sweep.execute import (
    TRACE_COUNT,
    Dispatched,
    batch_size,
    clear_cache,
    compiled_for,
    dispatch,
    metric_arrays,
    place_batch,
    run_batch,
    run_one,
)
from zmpjax.sweep.grid import Chunk
from zmpjax.sweep.plan import Plan, plan, slice_rows
from zmpjax.sweep.schema import Sweep, load_sweep

__all__ = [
    "TRACE_COUNT",
    "Dispatched",
    "Plan",
    "Progress",
    "batch_size",
    "clear_cache",
    "compiled_for",
    "default_out",
    "dispatch",
    "load_sweep",
    "metric_arrays",
    "place_batch",
    "plan",
    "run_batch",
    "run_one",
    "run_sweep",
]


class Progress:
    """tqdm bar over configurations with configurations/s; silent off a terminal or when
    quiet. It advances per computed call, so a sweep of one chunk computed in slices
    (:func:`~zmpjax.sweep.plan.slice_rows`) still moves."""

    def __init__(self, total: int, initial: int, quiet: bool, desc: str) -> None:
        from tqdm.auto import tqdm

        disable = quiet or not sys.stderr.isatty()
        self.bar = tqdm(
            total=total, initial=initial, unit="cfg", desc=desc, disable=disable, file=sys.stderr
        )
        self.t0 = time.perf_counter()
        self.rows = 0

    def update(self, rows: int) -> None:
        """``rows`` more configurations done."""
        self.rows += rows
        rate = self.rows / max(time.perf_counter() - self.t0, 1e-9)
        self.bar.set_postfix_str(f"{rate:,.0f} cfg/s", refresh=False)
        self.bar.update(rows)

    def close(self) -> None:
        """Close the bar."""
        self.bar.close()


def default_out(sweep: Sweep) -> Path:
    """The default dataset folder of a sweep: ``results/<name>``."""
    return Path("results") / sweep.name


def run_sweep(
    sweep: str | Path | Sweep,
    out: str | Path | None = None,
    *,
    chunk: int | None = None,
    overrides: dict[str, Any] | None = None,
    force: bool = False,
    resume: bool = True,
    quiet: bool = True,
    scheduler: str | None = None,
    local_cluster: int | None = None,
    client: Any = None,
    compilation_cache: str | Path | None = None,
) -> Path:
    """Run (or resume) a sweep and return its dataset folder.

    ``sweep``: a sweep YAML path or a :class:`Sweep`; ``out``: dataset folder
    (default ``results/<name>``); ``chunk`` overrides the file's chunk size;
    ``overrides`` ({parameter: value}, ``zmpjax sweep --set``) replace or extend the
    file's ``fixed`` values: the dataset is the one of the sweep whose file says them
    under ``fixed``, and they are part of its identity (a resume with other overrides,
    or none, is refused like one of another sweep); ``force`` deletes a dataset of a different sweep in ``out`` instead of
    refusing; ``resume=False`` recomputes every chunk of the same sweep
    instead of skipping finished ones; ``quiet`` hides the progress bar (it
    is shown only when stderr is a terminal anyway). ``scheduler`` (a Dask
    scheduler address), ``local_cluster`` (N local worker processes) or
    ``client`` (a ``distributed.Client``) run the chunks on Dask; otherwise
    they run in this process. ``compilation_cache``: the folder of JAX's persistent
    compilation cache (``"off"``: none); Dask workers use it by default
    (:func:`zmpjax.sweep.distributed.cache_dir`), this process only when it is
    given. Finished chunks are skipped. Raises
    :class:`ConfigError` (one line) for invalid input before anything is
    written.
    """
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep, chunk=chunk, overrides=overrides)
    else:
        sweep = sweep.with_chunk(chunk).with_overrides(overrides)
    p = plan(sweep)
    folder = Path(out) if out is not None else default_out(sweep)
    Dataset.check_folder(p, folder, force)  # refuse before connecting or writing anything
    with contextlib.ExitStack() as stack:
        cache = None
        if scheduler or local_cluster is not None or client is not None:
            from zmpjax.sweep.distributed import cache_dir, dask_client, run_on_dask

            cache = cache_dir(compilation_cache)
            client = stack.enter_context(dask_client(scheduler, local_cluster, client))
        elif compilation_cache is not None:
            from zmpjax.sweep.distributed import cache_dir, use_compilation_cache

            use_compilation_cache(cache_dir(compilation_cache))
        stack.enter_context(storage.writer_lock(folder))  # one writer per dataset
        local = client is None
        batch = batch_size(slice_rows(p.grid) if local else p.grid.chunk)
        ds = Dataset(p, folder, force, resume, batch=batch)
        todo = [c for c in p.grid.chunks if c.index not in ds.done]
        done_rows = sum(c.rows for c in p.grid.chunks if c.index in ds.done)
        n = len(p.grid.chunks)
        bar = Progress(p.grid.size, done_rows, quiet, f"{sweep.name} ({n} chunk{'s' * (n > 1)})")
        t0 = time.perf_counter()
        try:
            if todo and client is not None:
                ds.run["backend"] = "dask"
                run_on_dask(p, ds, todo, bar, client, cache)
            elif todo:
                _run_local(p, ds, todo, bar, slice_rows(p.grid))
        finally:
            bar.close()
            wall = time.perf_counter() - t0
            compile_s = ds.run["compile_seconds"]
            rows = sum(ds.chunk_info[i]["rows"] for i in ds.done) - ds.run["rows_at_start"]
            ds.run["wall_seconds"] = round(wall, 6)
            # in process, compilation and execution take turns; on Dask the workers
            # compile while others compute, so their summed compile time is no part of
            # the wall time to subtract: the rate there is over the whole wall time
            busy = wall if ds.run.get("backend") == "dask" else wall - compile_s
            ds.run["exec_seconds"] = round(busy, 6)
            ds.run["configs_per_second"] = round(rows / max(busy, 1e-9), 1)
            ds.run["chunks_at_end"] = len(ds.done)
            ds.write_manifest(force=True, finished=True)
    return folder


def _slices(c: Chunk, rows: int) -> list[Chunk]:
    """Chunk ``c`` as consecutive pieces of at most ``rows`` rows (same index and block)."""
    return [Chunk(c.index, c.block, a, min(a + rows, c.stop)) for a in range(c.start, c.stop, rows)]


def _run_local(p: Plan, ds: Dataset, todo: list[Chunk], bar: Progress, rows: int) -> None:
    """In-process loop, pipelined: while the device computes call k+1, call k's
    metrics are fetched; a chunk whose calls are all fetched is handed to one writer
    thread (parquet + manifest), so host work overlaps device work. A call is a whole
    chunk, or a slice of ``rows`` rows of it (:func:`~zmpjax.sweep.plan.slice_rows`;
    one part per chunk either way). At most two parts wait for the writer, which
    bounds memory; the writer's errors are raised here."""
    scenario = p.sweep.scenario
    traces0 = TRACE_COUNT[scenario.name]
    batch = batch_size(rows)
    pending: tuple[Chunk, int, Dispatched] | None = None
    pieces: dict[int, list[tuple[Dispatched, dict[str, np.ndarray]]]] = {}
    writes: collections.deque[Future[None]] = collections.deque()

    def write(c: Chunk, done: list[tuple[Dispatched, dict[str, np.ndarray]]]) -> None:
        ds_ = [d for d, _ in done]
        seconds = time.perf_counter() - ds_[0].t0 - sum(d.compile_s for d in ds_)
        ids = np.concatenate([d.config_ids for d in ds_])
        cols = {k: np.concatenate([d.columns[k] for d in ds_]) for k in ds_[0].columns}
        metrics = {k: np.concatenate([m[k] for _, m in done]) for k in done[0][1]}
        ds.write_part(c, ids, cols, metrics, seconds)

    def finish(c: Chunk, n: int, d: Dispatched, writer: ThreadPoolExecutor) -> None:
        metrics = metric_arrays(scenario, d.outputs, len(d.config_ids))
        bar.update(len(d.config_ids))
        pieces.setdefault(c.index, []).append((d, metrics))
        if len(pieces[c.index]) == n:
            while len(writes) >= 2:
                writes.popleft().result()
            writes.append(writer.submit(write, c, pieces.pop(c.index)))

    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="zmpjax-writer") as writer:
        try:
            for c in todo:
                parts = _slices(c, rows)
                for piece in parts:
                    d = dispatch(p, piece, batch)
                    if d.compile_s:
                        ds.run["compile_seconds"] = round(
                            ds.run["compile_seconds"] + d.compile_s, 6
                        )
                    ds.run["compile_count"] = TRACE_COUNT[scenario.name] - traces0
                    if pending is not None:
                        finish(*pending, writer)
                    pending = (c, len(parts), d)
            if pending is not None:
                finish(*pending, writer)
        finally:
            while writes:
                writes.popleft().result()
