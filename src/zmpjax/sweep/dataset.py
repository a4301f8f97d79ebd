"""Writing one sweep's dataset folder: identity checks, typed parquet parts, manifest.

:class:`Dataset` owns the folder while a sweep runs: it refuses a folder that
holds another sweep (or foreign files), removes a stale dataset on ``--force``
or ``--no-resume``, writes each chunk's rows as a part (via
:mod:`zmpjax.sweep.storage`, atomically) and rewrites ``manifest.json``
(sweep text and hashes, grid, versions, device, timings, per-chunk status) at
most every ``MANIFEST_EVERY_S`` seconds and at the end. Each committed part's
row count and SHA-256 are appended to ``commits.jsonl`` at once (O(1) per part,
where rewriting a 1,000-chunk manifest per part cost 18 ms each). A resumed run
trusts a part only when it checks out against that record.
"""

from __future__ import annotations

import datetime as dt
import json
import platform
import sys
import time
from pathlib import Path
from typing import Any

import jax
import numpy as np
import pyarrow as pa

from zmpjax.config import ConfigError
from zmpjax.sweep import storage
from zmpjax.sweep.columns import arrow_column
from zmpjax.sweep.grid import Chunk
from zmpjax.sweep.plan import Plan
from zmpjax.sweep.schema import Sweep

MANIFEST_EVERY_S = 2.0


def column_specs(sweep: Sweep) -> dict[str, dict[str, Any]]:
    """Name -> {kind, role, unit, choices} of every dataset column (config_id first)."""
    scenario = sweep.scenario
    specs: dict[str, dict[str, Any]] = {"config_id": {"kind": "int", "role": "index"}}
    for name in (*sweep.swept, *sweep.fixed):
        p = scenario.param(name)
        role = "swept" if name in sweep.swept else "fixed"
        specs[name] = {"kind": p.kind, "role": role, "unit": p.unit, "choices": p.choices}
    for name, kind in scenario.metrics.items():
        specs[name] = {"kind": kind, "role": "metric", "choices": scenario.metric_choices.get(name)}
    return specs


def part_columns(
    specs: dict[str, dict[str, Any]],
    config_ids: np.ndarray,
    cols: dict[str, np.ndarray],
    metrics: dict[str, np.ndarray],
) -> dict[str, pa.Array]:
    """Arrow columns of one part: config_id, swept and fixed parameters, metrics."""
    out: dict[str, pa.Array] = {}
    for name, spec in specs.items():
        values = config_ids if name == "config_id" else metrics.get(name, cols.get(name))
        out[name] = arrow_column(np.asarray(values), spec["kind"], spec.get("choices"))
    return out


def versions() -> dict[str, str]:
    """Versions of zmpjax and the libraries that decide the numbers (manifest, part metadata)."""
    import pandas
    import pydantic

    from zmpjax._version import __version__

    return {
        "zmpjax": __version__,
        "jax": jax.__version__,
        "jaxlib": getattr(jax.lib, "__version__", jax.__version__),
        "numpy": np.__version__,
        "pandas": pandas.__version__,
        "pyarrow": pa.__version__,
        "pydantic": pydantic.__version__,
        "python": platform.python_version(),
    }


def device_info() -> dict[str, Any]:
    """Platform, kind and count of the local JAX devices, host name and machine."""
    devices = jax.local_devices()
    return {
        "platform": devices[0].platform,
        "kind": devices[0].device_kind,
        "count": len(devices),
        "host": platform.node(),
        "machine": platform.machine(),
    }


def _as_json(value: Any) -> str:
    return json.dumps(value, sort_keys=True, default=str)


def made_before_new_defaults(sweep: Sweep, manifest: dict[str, Any]) -> bool:
    """Whether the folder's sweep (its ``manifest``) is ``sweep``, written by a zmpjax
    that had fewer parameters: the same text, chunk and ``--set`` overrides, every
    constant it recorded unchanged, and each constant it lacks at its parameter's
    declared default. A
    parameter is added with the default that keeps the old behaviour (e.g.
    ``mpc_qp_backend`` = ``"dual"``), so its rows are this sweep's rows."""
    old = manifest.get("constants")
    if (
        manifest.get("sweep_sha256") != sweep.sha256
        or manifest.get("chunk") != sweep.chunk
        or _as_json(manifest.get("overrides") or {}) != _as_json(sweep.overrides)
        or (manifest.get("plugins") or []) != sweep.plugin_hashes
        or not isinstance(old, dict)
        or not set(old) <= set(sweep.constants)
    ):
        return False
    for name, value in sweep.constants.items():
        if name in old:
            if _as_json(old[name]) != _as_json(value):
                return False
        else:
            try:
                default = sweep.scenario.param(name).default
            except KeyError:
                return False
            if _as_json(default) != _as_json(value):
                return False
    return True


class Dataset:
    """Writer of one sweep's dataset folder: identity checks, parts, manifest.

    A folder written before parameters were added to its scenario
    (:func:`made_before_new_defaults`) resumes under its own identity and constants."""

    def __init__(
        self, p: Plan, folder: Path, force: bool, resume: bool = True, batch: int | None = None
    ) -> None:
        self.plan = p
        self.batch = batch or p.grid.chunk
        self.folder = folder
        sweep = p.sweep
        self._check_folder(force)
        if not resume and folder.is_dir():
            storage.remove_dataset(folder)
        folder.mkdir(parents=True, exist_ok=True)
        storage.clean_temporaries(folder)
        old = storage.read_manifest(folder, damaged="rebuild") or {}
        previous = {c["index"]: c for c in old.get("chunks", []) if c.get("status") == "done"}
        for i, rec in storage.read_commits(folder).items():
            previous[i] = {**previous.get(i, {"index": i, "status": "done"}), **rec}
        self.done = self._verified_parts(previous)
        self.chunk_info = {
            c.index: previous.get(c.index, {"index": c.index, "rows": c.rows, "status": "done"})
            if c.index in self.done
            else {"index": c.index, "rows": c.rows, "status": "pending"}
            for c in p.grid.chunks
        }
        self.identity, self.constants = sweep.identity, sweep.constants
        if old.get("identity") not in (None, sweep.identity):  # made_before_new_defaults
            self.identity, self.constants = old["identity"], old["constants"]
        self.runs = old.get("runs", [])
        self.run = {
            "started": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
            "backend": "in-process",
            "chunks_at_start": len(self.done),
            "rows_at_start": sum(self.chunk_info[i]["rows"] for i in self.done),
            "compile_count": 0,
            "compile_seconds": 0.0,
            "exec_seconds": 0.0,
        }
        self.columns = column_specs(sweep)
        self.part_meta = {
            "identity": self.identity,
            "sweep_sha256": sweep.sha256,
            "name": sweep.name,
            "scenario": sweep.scenario_name,
            "grid_size": sweep.size,
            "chunk": sweep.chunk,
            "n_chunks": len(p.grid.chunks),
            "sweep_path": sweep.path,
            "sweep_text": sweep.text,
            "config_path": sweep.config_path,
            "fixed": sweep.fixed,
            "overrides": sweep.overrides,
            **({"plugins": sweep.plugin_hashes} if sweep.plugins else {}),
            "constants": self.constants,
            "columns": self.columns,
            "versions": versions(),
        }
        self._last_write = 0.0
        self.write_manifest(force=True)

    def _verified_parts(self, previous: dict[int, dict[str, Any]]) -> set[int]:
        """Chunks whose part is on disk and checks out (:func:`storage.part_problem`:
        against the SHA-256 the manifest recorded, or read whole where it has none);
        a damaged part is removed, with a one-line notice, and computed again."""
        rows = {c.index: c.rows for c in self.plan.grid.chunks}
        done = set()
        for i in sorted(storage.done_chunks(self.folder) & set(rows)):
            recorded = previous.get(i, {})
            sha = recorded.get("sha256") if recorded.get("rows") == rows[i] else None
            problem = storage.part_problem(self.folder, i, rows[i], sha, self.plan.sweep.identity)
            if problem is None:
                done.add(i)
                if sha is None:  # killed before its commit record: record it now
                    sha = storage.file_sha256(self.folder / storage.part_name(i))
                    storage.append_commit(self.folder, i, rows[i], sha)
                    previous[i] = {"index": i, "rows": rows[i], "status": "done", "sha256": sha}
                continue
            name = storage.part_name(i)
            print(f"zmpjax: {self.folder / name}: {problem}; recomputing it", file=sys.stderr)
            (self.folder / name).unlink()
        return done

    def _check_folder(self, force: bool) -> None:
        if Dataset.check_folder(self.plan, self.folder, force) == "replace":
            storage.remove_dataset(self.folder)

    @staticmethod
    def check_folder(p: Plan, folder: Path, force: bool) -> str:
        """Whether ``folder`` may take this sweep: "new", "resume" or "replace" (with
        ``force``); raises ConfigError (one line) otherwise. Writes nothing."""
        sweep = p.sweep
        if folder.exists() and not folder.is_dir():
            raise ConfigError(f"{folder}: output exists and is not a folder; choose another --out")
        if not folder.is_dir():
            return "new"
        manifest = storage.read_manifest(folder, damaged="ignore")
        identity = manifest.get("identity") if manifest else storage.part_identity(folder)
        if identity is None:
            foreign = [
                f
                for f in folder.iterdir()
                if not f.name.startswith(".") and f.name != storage.COMMITS
            ]
            if foreign:
                raise ConfigError(
                    f"{folder}: output folder holds files that are not a zmpjax dataset "
                    f"(e.g. {foreign[0].name}); choose an empty or new --out"
                )
            return "new"
        if identity == sweep.identity or (manifest and made_before_new_defaults(sweep, manifest)):
            return "resume"
        if force:
            return "replace"
        what = "another sweep"
        if manifest:
            if manifest.get("name") != sweep.name:
                what = f"another sweep ({manifest.get('name')!r})"
            elif manifest.get("sweep_sha256") != sweep.sha256:
                what = f"results of a different text of sweep {sweep.name!r}"
            elif manifest.get("chunk") != sweep.chunk:
                what = f"results with chunk {manifest.get('chunk')} (now {sweep.chunk})"
            elif (manifest.get("plugins") or []) != sweep.plugin_hashes:
                what = "results made with other plug-in sources (their sha256 differ)"
            elif _as_json(manifest.get("overrides") or {}) != _as_json(sweep.overrides):
                was = storage.describe_sets(manifest.get("overrides") or {})
                what = f"results made with {was} (now {storage.describe_sets(sweep.overrides)})"
            else:
                what = "results made with different base-config values"
        raise ConfigError(
            f"{folder}: output folder holds {what}; refusing to mix results. "
            "Use --force to start over or --out another folder"
        )

    def write_part(
        self,
        chunk: Chunk,
        config_ids: np.ndarray,
        cols: dict[str, np.ndarray],
        metrics: dict[str, np.ndarray],
        seconds: float,
        worker: str = "local",
    ) -> None:
        """Write one chunk's rows as its part and mark the chunk done.

        ``config_ids`` (rows,) int; ``cols`` and ``metrics``: (rows,) arrays by name;
        ``seconds``: the chunk's execution time [s]; ``worker``: who computed it.
        """
        columns = part_columns(self.columns, config_ids, cols, metrics)
        sha = storage.write_part(
            self.folder, chunk.index, columns, {**self.part_meta, "chunk_index": chunk.index}
        )
        storage.append_commit(self.folder, chunk.index, chunk.rows, sha)
        self.done.add(chunk.index)
        self.chunk_info[chunk.index] = {
            "index": chunk.index,
            "rows": chunk.rows,
            "status": "done",
            "sha256": sha,
            "seconds": round(seconds, 6),
            "worker": worker,
        }
        self.write_manifest()

    def write_manifest(self, force: bool = False, finished: bool = False) -> None:
        """Rewrite ``manifest.json`` (at most every ``MANIFEST_EVERY_S`` s unless ``force``);
        ``finished`` stamps the end time of this run."""
        now = time.perf_counter()
        if not force and now - self._last_write < MANIFEST_EVERY_S:
            return
        self._last_write = now
        sweep, grid = self.plan.sweep, self.plan.grid
        complete = len(self.done) == len(grid.chunks)
        run = dict(self.run)
        if finished:
            run["finished"] = dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")
        manifest = {
            "format": 1,
            "name": sweep.name,
            "scenario": sweep.scenario_name,
            "status": "complete" if complete else "incomplete",
            "identity": self.identity,
            "sweep_sha256": sweep.sha256,
            "sweep_path": sweep.path,
            "sweep_text": sweep.text,
            "config_path": sweep.config_path,
            "grid_size": sweep.size,
            "grid_shape": list(grid.shape),
            "axes": {g.source: {n: g.columns[n].tolist() for n in g.names} for g in sweep.groups},
            "fixed": sweep.fixed,
            "overrides": sweep.overrides,
            **({"plugins": sweep.plugin_hashes} if sweep.plugins else {}),
            "constants": self.constants,
            "chunk": sweep.chunk,
            "batch": self.batch,
            "n_chunks": len(grid.chunks),
            "n_static_groups": grid.n_blocks,
            "static_sizes": list(self.plan.statics),
            "chunks_done": len(self.done),
            "rows_done": sum(self.chunk_info[i]["rows"] for i in self.done),
            "compile_count": run["compile_count"],
            "compile_seconds": run["compile_seconds"],
            "columns": self.columns,
            "versions": versions(),
            "device": device_info(),
            "runs": [*self.runs, run],
            "chunks": [self.chunk_info[c.index] for c in grid.chunks],
        }
        storage.write_json(self.folder / storage.MANIFEST, manifest)
