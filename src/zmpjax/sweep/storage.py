"""Dataset folder of a sweep: parquet parts, manifest, loading.

Layout of ``results/<name>/``::

    manifest.json          sweep text and hashes, grid, versions, device, timings, chunk status
    commits.jsonl          one line per committed part: chunk index, rows, SHA-256
    part-000000.parquet    rows of chunk 0 (config_id, swept + fixed parameters, metrics)
    part-000001.parquet    ...

Every file is written to a hidden temporary name in the same folder, flushed
to disk and renamed over its final name (``os.replace``, atomic on POSIX), so
a run killed at any moment leaves only complete parts and a complete
manifest. The parts are the truth about which chunks are done; the manifest
is rewritten from them on every run. Each part carries the sweep's identity,
parameters and provenance in its parquet schema metadata.

Reading is in two layers: :func:`read_table` (pyarrow and NumPy only, no pandas, no
JAX: what ``zmpjax show`` needs, ~0.4 s to import) and :func:`load` (the DataFrame).
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from zmpjax.sweep.columns import numpy_column
from zmpjax.sweep.parts import (  # noqa: F401  (storage's names since the start)
    COMMITS,
    META_KEY,
    append_commit,
    done_chunks,
    file_sha256,
    part_name,
    part_problem,
    read_commits,
    trusted_parts,
)

if TYPE_CHECKING:
    import pandas as pd

MANIFEST = "manifest.json"
LOCK = ".lock"  # held (fcntl.flock) by the one process writing the dataset


def _atomic_write(path: Path, write: Any) -> None:
    tmp = path.parent / f".{path.name}.tmp-{os.getpid()}"
    try:
        write(tmp)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except OSError as err:
        if err.filename is None:  # pyarrow's errors (e.g. a full disk) name no file
            raise OSError(err.errno, err.strerror or str(err), str(path)) from None
        raise
    finally:
        if tmp.exists():
            tmp.unlink()


def write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as JSON to ``path`` atomically."""
    _atomic_write(path, lambda tmp: tmp.write_text(json.dumps(obj, indent=1, default=str)))


def read_manifest(folder: str | Path, damaged: str = "raise") -> dict[str, Any] | None:
    """The dataset folder's ``manifest.json`` as a dict, or None when there is none.

    A manifest that is not a JSON object (truncated, hand-edited) raises a one-line
    ConfigError naming it (``damaged="raise"``, for readers), or with
    ``damaged="rebuild"`` (for the writer, which recovers from the parts: each carries
    the sweep's identity) prints a one-line notice and counts as absent;
    ``damaged="ignore"`` counts it as absent silently.
    """
    from zmpjax.config import ConfigError

    path = Path(folder) / MANIFEST
    if not path.is_file():
        return None
    try:
        manifest = json.loads(path.read_text())
        if not isinstance(manifest, dict):
            raise ValueError(f"a JSON {type(manifest).__name__}, not an object")
    except (ValueError, UnicodeDecodeError) as err:
        problem = str(err).splitlines()[0]
        if damaged == "ignore":
            return None
        if damaged == "rebuild":
            print(
                f"zmpjax: {path}: damaged ({problem}); rebuilding it from the parts",
                file=sys.stderr,
            )
            return None
        raise ConfigError(
            f"{path}: damaged manifest ({problem}); re-run the sweep into this folder to rebuild it"
        ) from None
    return manifest


def describe_sets(overrides: dict[str, Any]) -> str:
    """A dataset's ``--set`` overrides as a user types them (``--set n_steps=2``), or
    ``no --set`` (refusals to resume, ``zmpjax show``)."""
    if not overrides:
        return "no --set"
    return " ".join(
        f"--set {k}={v if isinstance(v, str) else json.dumps(v)}" for k, v in overrides.items()
    )


@contextlib.contextmanager
def writer_lock(folder: Path) -> Iterator[None]:
    """Hold the exclusive writer lock of a dataset folder (created if missing).

    One process writes a dataset at a time: a second run into the same folder
    gets a one-line ConfigError naming the holder's pid instead of deleting the
    first run's temporary files or interleaving parts. The lock is an
    ``fcntl.flock`` on ``FOLDER/.lock``, so the kernel releases it when the
    holder exits, even when it is killed; a run that ends removes the file.
    """
    import fcntl

    from zmpjax.config import ConfigError

    folder.mkdir(parents=True, exist_ok=True)
    fd = os.open(folder / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            raise ConfigError(
                f"{folder}: another zmpjax run (pid {holder}) is writing this dataset; "
                "wait for it to finish or choose another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        try:
            yield
        finally:
            # still holding it: a run that opened the file now fails its flock and
            # refuses; one that starts after the unlink locks a new file
            (folder / LOCK).unlink(missing_ok=True)
    finally:
        os.close(fd)  # closing the descriptor releases the lock (a kill does too)


def clean_temporaries(folder: Path) -> None:
    """Remove temporary files left by a killed run (never complete parts)."""
    for f in folder.glob(".*.tmp-*"):
        f.unlink(missing_ok=True)


def remove_dataset(folder: Path) -> None:
    """Delete this engine's files in ``folder`` (``--force``); other files stay."""
    clean_temporaries(folder)
    for i in done_chunks(folder):
        (folder / part_name(i)).unlink(missing_ok=True)
    (folder / MANIFEST).unlink(missing_ok=True)
    (folder / COMMITS).unlink(missing_ok=True)


def part_identity(folder: Path) -> str | None:
    """Sweep identity stored in the metadata of any part, or None without parts."""
    for i in sorted(done_chunks(folder)):
        try:
            meta = pq.read_schema(folder / part_name(i)).metadata or {}
        except (OSError, pa.ArrowException):
            continue  # a damaged part: the next one tells, and resume recomputes it
        return json.loads(meta.get(META_KEY, b"{}")).get("identity")
    return None


def write_part(
    folder: Path, index: int, columns: dict[str, pa.Array], metadata: dict[str, Any]
) -> str:
    """Write one chunk's rows as ``part-<index>.parquet`` atomically (with parquet page
    checksums); return the file's SHA-256, for the manifest."""
    table = pa.table(columns)
    table = table.replace_schema_metadata({META_KEY: json.dumps(metadata, default=str).encode()})
    digest: list[str] = []

    def write(tmp: Path) -> None:
        pq.write_table(table, tmp, write_page_checksum=True)
        digest.append(file_sha256(tmp))

    _atomic_write(folder / part_name(index), write)
    return digest[0]


def _check_manifest(folder: Path, manifest: dict, meta: dict, part: str) -> None:
    """One-line ConfigError where a (hand-edited) manifest disagrees with the parts."""
    from zmpjax.config import ConfigError

    for key in ("identity", "grid_size", "chunk", "columns"):
        if key in meta and manifest.get(key) != meta[key]:
            shown = sorted(meta[key]) if key == "columns" else meta[key]
            raise ConfigError(
                f"{folder / MANIFEST}: {key} disagrees with {part} ({str(shown)[:60]}); "
                "re-run the sweep into this folder to rebuild the manifest"
            )


def _read_part(path: str) -> pa.Table:
    # ParquetFile, not pq.read_table: that one imports pyarrow.dataset and pandas (~1 s)
    with pq.ParquetFile(path) as f:
        return f.read()


def read_table(path: str | Path) -> tuple[pa.Table, dict[str, Any]]:
    """A sweep dataset folder's rows as one Arrow table and its metadata, with
    pyarrow and NumPy alone (``zmpjax show``; :func:`load` builds its DataFrame on it).

    Rows are sorted by ``config_id``; the columns are those of the parts (categories
    as dictionary arrays). The metadata dict is :func:`load`'s ``df.attrs``. Raises
    FileNotFoundError / ValueError / ConfigError (one line) for a missing folder, a
    folder that is no dataset, duplicated rows or a manifest that disagrees with the
    parts; pyarrow's error (an ``ArrowInvalid`` is a ValueError) for a damaged part.
    """
    folder = Path(path)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such dataset folder")
    parts = sorted(done_chunks(folder))
    manifest = read_manifest(folder)
    if not parts and manifest is None:
        raise ValueError(f"{folder}: not a zmpjax dataset (no manifest.json, no part-*.parquet)")
    parts, left_out = trusted_parts(folder, parts, manifest)
    if left_out:
        shown = "; ".join(f"{name} ({why})" for name, why in list(left_out.items())[:3])
        more = f" and {len(left_out) - 3} more" if len(left_out) > 3 else ""
        print(f"zmpjax: {folder}: left out {shown}{more}", file=sys.stderr)
    if parts:
        files = [str(folder / part_name(i)) for i in parts]
        table = pa.concat_tables([_read_part(f) for f in files], promote_options="default")
        meta = json.loads((pq.read_schema(files[0]).metadata or {}).get(META_KEY, b"{}"))
        table = table.replace_schema_metadata(None)
    else:
        meta = {k: manifest[k] for k in ("columns",) if k in manifest}
        empty = pa.Array.from_buffers(pa.int64(), 0, [None, pa.py_buffer(b"")])
        table = pa.table({"config_id": empty})
    ids = numpy_column(table.column("config_id"))[0]
    if np.any(ids[1:] < ids[:-1]):
        order = np.argsort(ids, kind="stable").astype(np.int64)
        take = pa.Array.from_buffers(pa.int64(), len(order), [None, pa.py_buffer(order)])
        table, ids = table.take(take), ids[order]
    if np.any(ids[1:] == ids[:-1]):
        raise ValueError(f"{folder}: duplicated config_id rows; the dataset is corrupt")
    if parts and manifest is not None:
        _check_manifest(folder, manifest, meta, part_name(parts[0]))
    attrs = {**(manifest or {}), **meta}  # the parts are the truth
    attrs.pop("chunks", None)
    attrs.pop("chunk_index", None)
    attrs["n_rows"] = attrs["rows_done"] = table.num_rows
    attrs["chunks_done"] = len(parts)
    attrs["complete"] = table.num_rows == attrs.get("grid_size", -1)
    attrs["left_out"] = left_out
    return table, attrs


def load(path: str | Path) -> pd.DataFrame:
    """Load a sweep dataset folder as a DataFrame, one row per finished configuration.

    Columns: ``config_id`` (grid index, int64), one per swept or fixed
    parameter and one per metric, typed bool / int64 / float64 / category.
    Rows are sorted by ``config_id``. ``df.attrs`` holds the sweep metadata
    (name, scenario, sweep text and hashes, grid size, constants, axes,
    versions, device, ``complete``). ``path``: a folder name (str or path-like; an empty
    name is a ValueError, anything else a TypeError naming it).
    """
    import pandas as pd

    if not isinstance(path, str | os.PathLike) or isinstance(os.fspath(path), bytes):
        raise TypeError(f"load: path must be a dataset folder (str or Path), got {path!r:.80}")
    if not os.fspath(path):
        raise ValueError("load: path is empty; name the dataset folder ('.' for this one)")
    table, attrs = read_table(path)
    df = table.to_pandas()
    for name, spec in attrs.get("columns", {}).items():
        if spec["kind"] == "category":
            df[name] = pd.Categorical(
                df[name] if name in df else [], categories=list(spec.get("choices") or ())
            )
    df.attrs = attrs
    return df
