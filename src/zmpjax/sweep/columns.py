"""Arrow <-> NumPy columns of a dataset part: typed Arrow columns from metric and parameter
arrays (categories as dictionary arrays over all their choices), and NumPy views of an
Arrow column read from its buffers (pyarrow's ``to_numpy`` imports pandas, ~0.7 s,
which ``zmpjax show`` must not pay)."""

from __future__ import annotations

import numpy as np
import pyarrow as pa


def arrow_column(values: np.ndarray, kind: str, choices: tuple[str, ...] | None) -> pa.Array:
    """Typed Arrow column; categories become dictionary arrays over all choices."""
    if kind == "category":
        choices = tuple(choices or ())
        values = np.asarray(values)
        if values.dtype.kind in "iu":
            codes = values.astype(np.int32)
        else:
            lookup = {c: i for i, c in enumerate(choices)}
            uniq, inverse = np.unique(values, return_inverse=True)
            codes = np.asarray([lookup[v] for v in uniq], dtype=np.int32)[inverse.reshape(-1)]
        return pa.DictionaryArray.from_arrays(pa.array(codes), pa.array(list(choices), pa.string()))
    dtype = {"float": np.float64, "int": np.int64, "bool": np.bool_}[kind]
    return pa.array(np.asarray(values).astype(dtype))


def _bits(buffer: pa.Buffer, offset: int, n: int) -> np.ndarray:
    """``n`` bits of an Arrow bitmap from bit ``offset`` on, as a bool array."""
    bits = np.unpackbits(np.frombuffer(buffer, np.uint8), bitorder="little")
    return bits[offset : offset + n].astype(bool)


def _dtype(t: pa.DataType) -> np.dtype:
    if pa.types.is_boolean(t):
        return np.dtype(bool)
    kind = "f" if pa.types.is_floating(t) else "i" if pa.types.is_signed_integer(t) else "u"
    return np.dtype(f"{kind}{t.bit_width // 8}")


def numpy_column(column: pa.Array | pa.ChunkedArray) -> tuple[np.ndarray, np.ndarray]:
    """``(values, valid)`` of a numeric or bool Arrow column, (rows,) each, read from its
    buffers (pyarrow's ``to_numpy`` imports pandas, ~0.7 s, wherever it is installed);
    ``values`` at null rows are unspecified. A dictionary column gives its indices."""
    chunks = column.chunks if isinstance(column, pa.ChunkedArray) else [column]
    t = column.type.index_type if pa.types.is_dictionary(column.type) else column.type
    values, valid = [np.zeros(0, _dtype(t))], [np.zeros(0, bool)]
    for chunk in chunks:
        if pa.types.is_dictionary(chunk.type):
            chunk = chunk.indices
        n, offset = len(chunk), chunk.offset
        if not n:
            continue
        mask, data = chunk.buffers()[:2]
        valid.append(_bits(mask, offset, n) if chunk.null_count else np.ones(n, bool))
        if pa.types.is_boolean(t):
            values.append(_bits(data, offset, n))
        else:
            dtype = _dtype(t)
            values.append(np.frombuffer(data, dtype, count=n, offset=offset * dtype.itemsize))
    return np.concatenate(values), np.concatenate(valid)
