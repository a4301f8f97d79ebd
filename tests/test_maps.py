"""Stability maps from a table: aggregation per cell, stable-region outline, files written."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from zmpjax.analysis.maps import KINDS, _outline, map_table, plot_kind, plot_map


def table() -> pd.DataFrame:
    # z in {.5,.9}, s in {.2,.4}, t in {.5,1}, f in {.3,.5,.7,.9}; unstable iff s/t > .5 and f < .6
    rows = list(itertools.product([0.5, 0.9], [0.2, 0.4], [0.5, 1.0], [0.3, 0.5, 0.7, 0.9]))
    df = pd.DataFrame(rows, columns=["com_height", "step_size", "step_time", "double_support"])
    df["stable"] = ~((df.step_size / df.step_time > 0.5) & (df.double_support < 0.6))
    df["worst_zmp_margin"] = 0.1 * df.step_time - df.step_size / 10
    df["config_id"] = np.arange(len(df))
    return df


def test_map_table_is_the_stable_fraction_per_cell():
    m = map_table(table(), "step_time", "step_size")
    # only (s .4, t .5) is fast (0.8 m/s): 2 of its 4 f values fail -> 0.5; the rest 1.0
    assert m.loc[0.4, 0.5] == pytest.approx(0.5)
    assert m.loc[0.2, 0.5] == m.loc[0.2, 1.0] == m.loc[0.4, 1.0] == 1.0
    assert list(m.index) == [0.2, 0.4] and list(m.columns) == [0.5, 1.0]
    sp = map_table(table(), "double_support", "speed")  # km/h: .72 1.44 1.44 2.88
    assert list(sp.index) == pytest.approx([0.72, 1.44, 2.88])
    assert sp.loc[2.88].tolist() == [0.0, 0.0, 1.0, 1.0]
    low = map_table(table(), "step_time", "step_size", value="worst_zmp_margin", agg="min")
    assert low.loc[0.4, 0.5] == pytest.approx(0.05 - 0.04)


def test_outline_is_the_perimeter_of_the_fully_stable_cells():
    full = np.array([[True, True], [True, False]])  # an L of three cells
    segs = _outline(full, np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 2.0]))
    assert len(segs) == 8  # perimeter of the L: 8 unit edges
    assert [(1.0, 1.0), (2.0, 1.0)] in segs and [(1.0, 1.0), (1.0, 2.0)] in segs
    assert _outline(np.zeros((2, 2), bool), np.arange(3.0), np.arange(3.0)) == []


@pytest.mark.parametrize("kind", list(KINDS))
def test_every_kind_writes_png_and_pdf(tmp_path, kind):
    paths = plot_kind(table(), kind, tmp_path)
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    assert all(p.stat().st_size > 1000 for p in paths)


def test_plot_map_rejects_unknown_columns_and_kinds(tmp_path):
    with pytest.raises(ValueError, match="no column 'nope'"):
        plot_map(table(), "step_time", "nope", out_dir=tmp_path)
    with pytest.raises(ValueError, match="unknown map kind"):
        plot_kind(table(), "heat", tmp_path)
