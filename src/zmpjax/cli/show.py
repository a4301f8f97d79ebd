"""``zmpjax show DATASET``: a dataset's size, progress and metric summary.

A thin shell over :func:`zmpjax.sweep.storage.read_table` (pyarrow and NumPy, no JAX).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``show`` verb to the ``zmpjax`` parser."""
    s = sub.add_parser("show", help="size, progress and metric summary of a dataset")
    s.add_argument("dataset", type=Path, help="dataset folder, e.g. results/table_2_2")
    s.set_defaults(func=_show)


def _show(args: argparse.Namespace) -> int:
    """Print a dataset's size, progress and metric summary; pyarrow and NumPy only (no
    pandas, no JAX: ~0.5 s), the numbers those :func:`~zmpjax.sweep.storage.load`'s
    DataFrame gives (same row order, so the same float sums)."""
    import numpy as np

    from zmpjax.sweep.columns import numpy_column
    from zmpjax.sweep.storage import describe_sets, read_table

    table, a = read_table(args.dataset)
    n = table.num_rows
    out = sys.stdout
    print(f"{args.dataset}: sweep {a.get('name')!r}, scenario {a.get('scenario')!r}", file=out)
    size = a.get("grid_size") or 0
    pct = 100.0 * n / size if size else 0.0
    print(
        f"rows: {n}/{size} ({pct:.1f}%), {'complete' if a['complete'] else 'incomplete'}",
        file=out,
    )
    if a.get("n_chunks"):
        print(
            f"chunks: {a.get('chunks_done')}/{a.get('n_chunks')} on disk "
            f"({a.get('chunk')} configurations each)",
            file=out,
        )
    print(f"sha256: {a.get('sweep_sha256')}", file=out)
    if a.get("overrides"):  # made with zmpjax sweep --set
        print(f"overrides: {describe_sets(a['overrides'])}", file=out)
    cols = a.get("columns", {})
    present = set(table.column_names)

    def values(name: str) -> np.ndarray:
        """A column's non-null values; a category's as positions in its choices."""
        c = cols[name]
        if name not in present:
            return np.zeros(0)
        if c["kind"] == "category":
            v = _category_codes(table.column(name), list(c.get("choices") or ()))
            return v[v >= 0]
        v, valid = numpy_column(table.column(name))
        return v[valid & ~np.isnan(v)] if v.dtype.kind == "f" else v[valid]

    swept = [name for name, c in cols.items() if c.get("role") == "swept"]
    print(
        "swept: " + ", ".join(f"{name} ({len(np.unique(values(name)))} values)" for name in swept),
        file=out,
    )
    for name, c in cols.items():
        if c.get("role") != "metric" or name not in present or not n:
            continue
        if c["kind"] in ("float", "int"):
            v, valid = numpy_column(table.column(name))
            v = np.where(valid, v, np.nan).astype(float)  # a null counts as non-finite
            fin = np.isfinite(v)
            vf = v[fin] if fin.any() else np.array([np.nan])
            print(
                f"  {name}: min {vf.min():.6g}  mean {vf.mean():.6g}  max {vf.max():.6g}"
                f"  non-finite {int((~fin).sum())}",
                file=out,
            )
        elif c["kind"] == "bool":  # in order of first appearance, as pandas' value_counts
            v = values(name)
            keys, first, counts = np.unique(v, return_index=True, return_counts=True)
            order = np.argsort(first)
            counts_text = ", ".join(f"{keys[i]}: {counts[i]}" for i in order)
            print(f"  {name}: {counts_text}", file=out)
        elif c["kind"] == "category":  # every choice, in the declared order
            choices = list(c.get("choices") or ())
            counts = np.bincount(values(name), minlength=len(choices))
            counts_text = ", ".join(f"{k}: {m}" for k, m in zip(choices, counts, strict=True))
            print(f"  {name}: {counts_text}", file=out)
    return 0


def _category_codes(column: Any, choices: list[str]) -> Any:
    """Positions in ``choices`` of a category column's values, (rows,) int; -1 for a null
    or a value that is no choice (a pandas Categorical over ``choices`` drops those)."""
    import numpy as np
    import pyarrow as pa

    from zmpjax.sweep.columns import numpy_column

    lookup = {c: i for i, c in enumerate(choices)}
    out = [np.zeros(0, dtype=np.int64)]
    for chunk in column.chunks:
        if not pa.types.is_dictionary(chunk.type):
            chunk = chunk.dictionary_encode()
        codes = np.asarray([lookup.get(w, -1) for w in chunk.dictionary.to_pylist()] + [-1])
        indices, valid = numpy_column(chunk)
        out.append(codes[np.where(valid, indices, -1)])  # -1: the trailing "no choice"
    return np.concatenate(out)
