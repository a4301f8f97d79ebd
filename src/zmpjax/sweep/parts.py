"""The part files of a dataset folder: their names, the commit records of
``commits.jsonl``, their hashes, and which of them the dataset can trust.

A part is trusted when it is this dataset's: zmpjax metadata with the dataset's
identity, for the chunk its name says, and (where the chunk has a commit record) the
bytes that were committed (issue 31: a part copied in from another sweep of the same
grid, or another tool's ``part-*.parquet``, is named and left out, never read as rows).
The writer (:mod:`zmpjax.sweep.dataset`) and the readers (:mod:`zmpjax.sweep.storage`)
both go through here.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

COMMITS = "commits.jsonl"  # appended (and fsynced) each time a part is committed
META_KEY = b"zmpjax"
_PART = re.compile(r"^part-(\d{6})\.parquet$")


def part_name(index: int) -> str:
    """File name of chunk ``index``'s part: ``part-<index, 6 digits>.parquet``."""
    return f"part-{index:06d}.parquet"


def append_commit(folder: Path, index: int, rows: int, sha256: str) -> None:
    """Record a committed part (its chunk index, row count and SHA-256) in
    ``commits.jsonl``: one appended, fsynced line, O(1) however many chunks."""
    line = json.dumps({"index": index, "rows": rows, "sha256": sha256}) + "\n"
    fd = os.open(folder / COMMITS, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line.encode())
        os.fsync(fd)
    finally:
        os.close(fd)


def read_commits(folder: Path) -> dict[int, dict[str, Any]]:
    """The latest commit record of each chunk (a torn last line, from a kill during the
    append, is ignored: its part is then checked by reading it whole)."""
    records: dict[int, dict[str, Any]] = {}
    try:
        lines = (Path(folder) / COMMITS).read_bytes().splitlines()
    except FileNotFoundError:
        return records
    for raw in lines:
        try:
            rec = json.loads(raw)
            records[int(rec["index"])] = {"rows": int(rec["rows"]), "sha256": str(rec["sha256"])}
        except (ValueError, KeyError, TypeError):
            continue
    return records


def done_chunks(folder: str | Path) -> set[int]:
    """Indices of the chunks whose part file exists (complete by construction)."""
    folder = Path(folder)
    if not folder.is_dir():
        return set()
    return {int(m.group(1)) for f in os.listdir(folder) if (m := _PART.match(f))}


def file_sha256(path: Path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def part_problem(
    folder: Path, index: int, rows: int, sha256: str | None = None, identity: str | None = None
) -> str | None:
    """Why the part of chunk ``index`` cannot be trusted, or None if it can.

    With ``sha256`` (recorded in the manifest when the part was committed) the
    file's bytes must hash to it. Without one (the run died between writing the
    part and the manifest, or the manifest was rebuilt) the whole file must read
    as parquet with its page checksums verified (a truncated file has no footer, a
    changed byte fails its page's CRC) and, with ``identity``, be a part of that sweep
    and of chunk ``index`` (:func:`foreign_part`). Either way it must hold ``rows`` rows.
    """
    path = folder / part_name(index)
    try:
        if sha256 is not None:
            if file_sha256(path) != sha256:
                return "checksum differs from the manifest's"
            found = pq.read_metadata(path).num_rows
        else:
            if identity is not None and (why := foreign_part(path, index, identity)):
                return why
            found = pq.read_table(path, page_checksum_verification=True).num_rows
    except (OSError, pa.ArrowException) as err:
        return f"unreadable ({str(err).splitlines()[0][:80]})"
    return None if found == rows else f"{found} rows, expected {rows}"


def part_meta(path: Path) -> dict[str, Any] | None:
    """The zmpjax metadata of a part file (None: the file has none, another tool's)."""
    raw = (pq.read_schema(path).metadata or {}).get(META_KEY)
    if raw is None:
        return None
    try:
        meta = json.loads(raw)
    except ValueError:
        return None
    return meta if isinstance(meta, dict) else None


def foreign_part(path: Path, index: int, identity: str | None) -> str | None:
    """Why the part file ``path``, named for chunk ``index``, is not one of the sweep of
    ``identity`` (None: any sweep's), or None: no zmpjax metadata (another tool's
    parquet), another sweep's identity, or another chunk's rows under this name."""
    meta = part_meta(path)
    if meta is None:
        return "not written by zmpjax (no sweep metadata)"
    if identity is not None and meta.get("identity") != identity:
        return "a part of another sweep (its identity differs)"
    if "chunk_index" in meta and meta["chunk_index"] != index:
        return f"the part of chunk {meta['chunk_index']} under another chunk's name"
    return None


def trusted_parts(
    folder: Path, parts: list[int], manifest: dict[str, Any] | None
) -> tuple[list[int], dict[str, str]]:
    """(the chunks whose parts this dataset wrote, {file name: why left out} for the others).

    A part is this dataset's when it carries zmpjax metadata of the dataset's identity
    (the manifest's; without a manifest, the first part's) for the chunk its name says,
    and, where ``commits.jsonl`` records that chunk, its bytes hash to the recorded
    SHA-256 (issue 31: a part copied in from another sweep of the same grid, or another
    tool's ``part-*.parquet``). Raises ValueError "not a zmpjax dataset" when no manifest
    exists and no part is zmpjax's."""
    identity = (manifest or {}).get("identity")
    commits = read_commits(folder)
    kept, left_out = [], {}
    for i in parts:
        path = folder / part_name(i)
        try:
            why = foreign_part(path, i, identity)
            if why is None and identity is None:
                identity = (part_meta(path) or {}).get("identity")
            rec = commits.get(i)
            if why is None and rec is not None and file_sha256(path) != rec["sha256"]:
                why = "not the part this dataset committed (SHA-256 differs from commits.jsonl)"
        except (OSError, pa.ArrowException) as err:
            why = f"unreadable ({str(err).splitlines()[0][:60]})"
        if why is None:
            kept.append(i)
        else:
            left_out[path.name] = why
    if not kept and manifest is None:
        raise ValueError(
            f"{folder}: not a zmpjax dataset (its part-*.parquet files are not zmpjax's)"
        )
    return kept, left_out
