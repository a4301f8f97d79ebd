"""Dask backend: one task per chunk, compiled functions kept warm on each worker.

The client plans the sweep (validation, static sizes) and submits one task
per unfinished chunk. A worker computes the chunk with the same code as the
in-process loop (:func:`zmpjax.sweep.engine.dispatch`); its compiled
function stays in the worker process's module-level cache
(``engine._COMPILED``), so a worker compiles once per static group however
many chunks it runs. The task returns the metric arrays; the client writes
the part atomically and updates the manifest, so workers need no shared
file system and a lost worker never leaves a partial file. Dask re-runs the
tasks of a lost worker (``retries`` covers errors raised inside a task).

The scenario is looked up on the worker by name after importing the module
that defines it (``Sweep.scenario_module``), so scenarios registered outside
``zmpjax.scenarios`` (e.g. in tests) work as long as that module is importable
there.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import time
import uuid
from collections.abc import Iterator
from typing import Any

from zmpjax.sweep.grid import Chunk
from zmpjax.sweep.schema import Sweep

_PLANS: dict[str, Any] = {}
CONNECT_TIMEOUT_S = 10


def compute_chunk(sweep: Sweep, statics: tuple[Any, ...], chunk: Chunk) -> dict[str, Any]:
    """Worker task: compute one chunk; returns its metrics, timings and the worker's identity."""
    from zmpjax.sweep import engine

    importlib.import_module(sweep.scenario_module)
    key = sweep.identity
    if key not in _PLANS:
        _PLANS.clear()
        from zmpjax.sweep.grid import Grid

        _PLANS[key] = engine.Plan(sweep, Grid(sweep), statics)
    p = _PLANS[key]
    scenario = sweep.scenario
    traces0 = engine.TRACE_COUNT[scenario.name]
    d = engine.dispatch(p, chunk)
    metrics = engine.metric_arrays(scenario, d.outputs, len(d.config_ids))
    return {
        "metrics": metrics,
        "seconds": time.perf_counter() - d.t0 - d.compile_s,
        "compile_s": d.compile_s,
        "traces": engine.TRACE_COUNT[scenario.name] - traces0,
        "worker": f"{os.uname().nodename}:{os.getpid()}",
    }


@contextlib.contextmanager
def dask_client(
    scheduler: str | None = None, local_cluster: int | None = None, client: Any = None
) -> Iterator[Any]:
    """A ``distributed.Client``: the one given, one connected to ``scheduler``, or one
    on a new ``LocalCluster`` of ``local_cluster`` single-threaded worker processes."""
    from distributed import Client, LocalCluster

    if client is not None:
        yield client
        return
    if scheduler is not None:
        try:
            own = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as err:
            raise ValueError(
                f"--scheduler {scheduler}: cannot reach a Dask scheduler there "
                f"({type(err).__name__}); give its address as tcp://HOST:PORT"
            ) from None
        with own:
            yield own
        return
    n = int(local_cluster or 1)
    if n < 1:
        raise ValueError(f"--local-cluster {n}: must be >= 1 workers")
    with (
        LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as own,
    ):
        yield own


def run_on_dask(p: Any, ds: Any, todo: list[Chunk], bar: Any, client: Any) -> None:
    """Run ``todo`` chunks of plan ``p`` on ``client``'s cluster and write them into ``ds``."""
    from distributed import as_completed

    sweep = p.sweep
    token = uuid.uuid4().hex[:8]
    [sweep_f] = client.scatter([sweep], broadcast=True, hash=False)
    futures = {
        client.submit(
            compute_chunk,
            sweep_f,
            p.statics,
            c,
            key=f"zmpjax-{sweep.name}-{token}-{c.index}",
            retries=2,
            pure=False,
        ): c
        for c in todo
    }
    for fut in as_completed(futures):
        c = futures[fut]
        res = fut.result()
        ids, _ = p.grid.chunk_ids(c)
        ids = ids[: c.rows]
        ds.run["compile_count"] += res["traces"]
        ds.run["compile_seconds"] = round(ds.run["compile_seconds"] + res["compile_s"], 6)
        ds.write_part(c, ids, p.grid.columns(ids), res["metrics"], res["seconds"], res["worker"])
        bar.update(c.rows)
        fut.release()
