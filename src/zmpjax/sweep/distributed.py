"""Dask backend: one task per chunk, compiled functions kept warm on each worker.

The client plans the sweep (validation, static sizes) and submits one task
per unfinished chunk. A worker computes the chunk with the same code as the
in-process loop (:mod:`zmpjax.sweep.execute`); its compiled
function stays in the worker process's module-level cache
(``execute._COMPILED``), so a worker compiles once per static group however
many chunks it runs. The task returns the metric arrays; the client writes
the part atomically and updates the manifest, so workers need no shared
file system and a lost worker never leaves a partial file. Dask re-runs the
tasks of a lost worker (``retries`` covers errors raised inside a task).

A sweep's plug-ins (:mod:`zmpjax.sweep.plugins`) are installed on every worker
first (a file plug-in from the text the sweep carries; a worker that cannot import a
module plug-in is a one-line ConfigError before any task). The scenario is looked up
on the worker by name after importing the module that defines it (``Sweep.scenario_module``; done when the :class:`Sweep` is
unpickled), so scenarios registered outside
``zmpjax.scenarios`` (e.g. in tests) work as long as that module is importable
there.

Workers share JAX's persistent compilation cache (``jax_compilation_cache_dir``):
the task sets it before its first compile (:func:`use_compilation_cache`), so a
worker that starts later, a restarted one or the next run loads the executable
from disk instead of compiling it again. The folder is ``--compilation-cache
DIR`` (or ``$ZMPJAX_COMPILATION_CACHE``, default ``~/.cache/zmpjax/jax``), one
subfolder per CPU kind (:func:`~zmpjax.sweep.xcache.machine_key`: XLA:CPU code is specific to the
host's instruction set), so machines of different kinds can share one folder.
``off`` disables it. Exported batched functions are kept there too
(:mod:`zmpjax.sweep.xcache`), so a new worker does not even trace.
"""

from __future__ import annotations

import contextlib
import os
import sys
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from zmpjax.config import ConfigError
from zmpjax.sweep.execute import compute_chunk as _compute
from zmpjax.sweep.grid import Chunk, Grid
from zmpjax.sweep.plan import Plan
from zmpjax.sweep.plugins import worker_problem
from zmpjax.sweep.schema import Sweep
from zmpjax.sweep.xcache import machine_key, replace_damaged_entries, set_folder

_PLANS: dict[str, Plan] = {}
CONNECT_TIMEOUT_S = 10
CACHE_ENV = "ZMPJAX_COMPILATION_CACHE"


def cache_dir(path: str | Path | None = None) -> Path | None:
    """The compilation cache folder: ``path``, else ``$ZMPJAX_COMPILATION_CACHE``, else
    ``~/.cache/zmpjax/jax``; None when it is ``off``."""
    value = str(path) if path is not None else os.environ.get(CACHE_ENV, "")
    if value.lower() == "off":
        return None
    return Path(value).expanduser() if value else Path.home() / ".cache" / "zmpjax" / "jax"


def use_compilation_cache(path: str | Path | None) -> Path | None:
    """Point JAX's persistent compilation cache at ``path/<machine_key()>`` (every
    executable cached, however quick its compile) and keep exported batched functions
    there too (:mod:`zmpjax.sweep.xcache`); idempotent. None: leave JAX as is."""
    if path is None:
        return None
    import jax

    folder = Path(path) / machine_key()
    if jax.config.jax_compilation_cache_dir != str(folder):
        folder.mkdir(parents=True, exist_ok=True)
        jax.config.update("jax_compilation_cache_dir", str(folder))
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
        jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
        with contextlib.suppress(ImportError, AttributeError):  # a cache opened before
            from jax._src import compilation_cache

            compilation_cache.reset_cache()
    replace_damaged_entries()
    set_folder(folder)
    return folder


def compute_chunk(
    sweep: Sweep, statics: tuple[Any, ...], chunk: Chunk, cache: str | None = None
) -> dict[str, Any]:
    """Worker task: compute one chunk (:func:`zmpjax.sweep.execute.compute_chunk`) with the
    shared compilation cache ``cache``; returns its metrics, timings and the worker's
    identity (``host:pid``)."""
    use_compilation_cache(cache)
    key = sweep.identity
    if key not in _PLANS:
        _PLANS.clear()
        _PLANS[key] = Plan(sweep, Grid(sweep), statics)
    return {**_compute(_PLANS[key], chunk), "worker": f"{os.uname().nodename}:{os.getpid()}"}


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
    cores = usable_cores()
    if n > cores:  # single-threaded workers: more than one per core only adds processes
        print(
            f"zmpjax: --local-cluster {n}: this machine has {cores} cores; starting {cores} "
            "workers (a larger cluster: --scheduler ADDR)",
            file=sys.stderr,
        )
        n = cores
    with (
        LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as own,
    ):
        yield own


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity, else the machine's count)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def run_on_dask(
    p: Plan, ds: Any, todo: list[Chunk], bar: Any, client: Any, cache: Path | None = None
) -> None:
    """Run ``todo`` chunks of plan ``p`` on ``client``'s cluster; write each into ``ds``
    (a :class:`~zmpjax.sweep.dataset.Dataset`) as it arrives and advance ``bar``.
    ``cache``: the workers' shared compilation cache folder (None: none)."""
    from distributed import as_completed

    sweep = p.sweep
    if sweep.plugins:  # every worker must run them: say which cannot, in one line
        problems = [m for m in client.run(worker_problem, sweep.plugins).values() if m]
        if problems:
            raise ConfigError(f"{sweep.path}: plugins: {problems[0]}")
    token = uuid.uuid4().hex[:8]
    [sweep_f] = client.scatter([sweep], broadcast=True, hash=False)
    futures = {
        client.submit(
            compute_chunk,
            sweep_f,
            p.statics,
            c,
            None if cache is None else str(cache),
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
        ds.write_part(
            c, ids, p.grid.param_columns(ids), res["metrics"], res["seconds"], res["worker"]
        )
        bar.update(c.rows)
        fut.release()
