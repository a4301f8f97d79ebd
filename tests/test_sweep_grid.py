"""Grid index arithmetic (property-based): chunks cover every configuration exactly
once, each chunk lies in one static group, and config_id is the row-major index of
the axes in file order."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from zmpjax.sweep.grid import Grid
from zmpjax.sweep.schema import resolve
from zmpjax.testing import toy_scenario  # noqa: F401  (registers toy_oscillator)


@settings(max_examples=60, deadline=None)
@given(
    n_omega=st.integers(1, 6),
    n_steps=st.integers(1, 4),
    n_zeta=st.integers(1, 5),
    n_zip=st.integers(1, 2),
    chunk=st.integers(1, 23),
    steps_first=st.booleans(),
)
def test_chunks_partition_the_grid(n_omega, n_steps, n_zeta, n_zip, chunk, steps_first):
    omega = [1.0 + i for i in range(n_omega)]
    steps = [10 * (i + 1) for i in range(n_steps)]
    zeta = [0.1 * i for i in range(n_zeta)]
    grid_axes = {"omega": {"values": omega}, "n_steps": {"values": steps}, "zeta": {"values": zeta}}
    if steps_first:
        grid_axes = {"n_steps": grid_axes.pop("n_steps"), **grid_axes}
    data = {
        "name": "h",
        "scenario": "toy_oscillator",
        "grid": grid_axes,
        "zip": [{"direction": ["forward", "backward"][:n_zip], "absolute": [False, True][:n_zip]}],
        "chunk": chunk,
    }
    g = Grid(resolve(data, "h.yaml", "text"))
    order = [*grid_axes, "zip"]
    values = {"omega": omega, "n_steps": steps, "zeta": zeta, "zip": list(range(n_zip))}
    expected = list(itertools.product(*(values[a] for a in order)))  # row-major, file order
    assert g.size == len(expected)

    seen = []
    per_block = len(g.chunks) // g.n_blocks
    assert g.chunk <= chunk and per_block == -(
        -g.block_size // chunk
    )  # fewest chunks of <= chunk rows
    assert (
        per_block * g.chunk - g.block_size < per_block
    )  # evened out: padding below one row per chunk
    for c in g.chunks:
        ids, valid = g.chunk_ids(c)
        assert len(ids) == g.chunk and valid == c.rows and 1 <= valid <= g.chunk
        cols = g.param_columns(ids)
        assert len(set(cols["n_steps"].tolist())) == 1  # one static group per chunk, padding too
        assert np.all(ids[valid:] == ids[valid - 1])  # padding repeats the last valid row
        for k, i in enumerate(ids[:valid].tolist()):
            row = expected[i]
            got = [cols[a][k] for a in order if a != "zip"]
            assert got == [row[order.index(a)] for a in order if a != "zip"]
            assert cols["direction"][k] == ["forward", "backward"][row[-1]]
        seen.extend(ids[:valid].tolist())
    assert sorted(seen) == list(range(g.size))  # every configuration exactly once
    assert g.n_blocks == n_steps
