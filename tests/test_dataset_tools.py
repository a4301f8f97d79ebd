"""A dataset opened by other tools: DuckDB and polars read the same rows and values as
``zj.load``, and a lone part file carries the sweep's provenance in its schema metadata.

The toy sweep has categorical (``direction``), integer (``n_steps``, ``steps``),
boolean (``absolute``, ``settled``) and float (``omega``, ``x_end`` ...) columns
in 10 part files; each tool reads the folder with the glob the README gives.
"""

from __future__ import annotations

import json

import duckdb
import numpy as np
import pandas as pd
import polars as pl
import pyarrow.parquet as pq
import pytest

import zmpjax as zj
from zmpjax.sweep import engine
from zmpjax.testing.toy_scenario import TOY_SWEEP, write_sweep


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("tools")
    folder = engine.run_sweep(write_sweep(tmp), tmp / "toy")
    return folder, zj.load(folder)


def _same(got: pd.DataFrame, want: pd.DataFrame) -> None:
    """Same columns, rows and values; categories compared as their labels."""
    assert list(got.columns) == list(want.columns)
    assert len(got) == len(want) == 84
    for name in want.columns:
        w, g = want[name], got[name]
        if isinstance(w.dtype, pd.CategoricalDtype):
            assert g.astype(str).tolist() == w.astype(str).tolist(), name
        elif w.dtype.kind == "f":
            np.testing.assert_array_equal(g.to_numpy(float), w.to_numpy(float), err_msg=name)
        else:
            assert g.dtype.kind == w.dtype.kind, (name, g.dtype, w.dtype)
            np.testing.assert_array_equal(g.to_numpy(), w.to_numpy(), err_msg=name)


def test_kinds_of_columns(toy):
    _, df = toy
    kinds = {n: df[n].dtype.kind for n in ("omega", "n_steps", "absolute", "x_end", "steps")}
    assert kinds == {"omega": "f", "n_steps": "i", "absolute": "b", "x_end": "f", "steps": "i"}
    assert isinstance(df["direction"].dtype, pd.CategoricalDtype)
    assert len(list(toy[0].glob("part-*.parquet"))) == 10


def test_duckdb_reads_the_same_rows(toy):
    folder, df = toy
    got = duckdb.sql(
        f"SELECT * FROM read_parquet('{folder}/part-*.parquet') ORDER BY config_id"
    ).df()
    _same(got[list(df.columns)], df)
    # a query a researcher writes: stable fraction per direction, against pandas
    q = duckdb.sql(
        f"SELECT direction, avg(settled::INT) AS f FROM read_parquet('{folder}/part-*.parquet') "
        "GROUP BY direction ORDER BY direction"
    ).df()
    want = (
        df.groupby("direction", observed=True)["settled"]
        .mean()
        .sort_index(key=lambda s: s.astype(str))
    )
    np.testing.assert_allclose(q["f"].to_numpy(), want.to_numpy())


def test_polars_reads_the_same_rows(toy):
    folder, df = toy
    got = pl.scan_parquet(f"{folder}/part-*.parquet").sort("config_id").collect()
    _same(got.to_pandas()[list(df.columns)], df)


def test_a_lone_part_explains_itself(toy):
    """Depends on the sweep provenance in each part's schema metadata (issue 16, point 4):
    the sweep file's text and the library versions, readable with pyarrow alone."""
    folder, _ = toy
    meta = json.loads(pq.read_schema(folder / "part-000003.parquet").metadata[b"zmpjax"])

    def strings(x):
        if isinstance(x, dict):
            for v in x.values():
                yield from strings(v)
        elif isinstance(x, list):
            for v in x:
                yield from strings(v)
        elif isinstance(x, str):
            yield x

    assert TOY_SWEEP in set(strings(meta)), "the sweep text is not in the part's metadata"
    assert meta["versions"]["zmpjax"] == zj.__version__
    assert meta["chunk_index"] == 3 and meta["scenario"] == "toy_oscillator"
