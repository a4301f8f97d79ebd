"""A sweep of one chunk still shows progress: computed in slices, written as one part.

256 configurations in one static block and one chunk are computed in
``plan.slice_rows`` slices (4 slices of 64 rows); the bar advances
per slice, there is still one part file and one compile, and the rows equal the
closed form and the same sweep computed as one call.
"""

from __future__ import annotations

import json
import sys

import numpy as np
import pandas as pd

from zmpjax.sweep import engine
from zmpjax.sweep import plan as plan_module
from zmpjax.sweep.storage import load
from zmpjax.testing.toy_scenario import exact, write_sweep

ONE_CHUNK = """\
name: one_chunk
scenario: toy_oscillator
fixed: {x0: 0.5, zeta: 0.1, n_steps: 100}
grid:
  omega: {linspace: [1.0, 5.0, 256]}
chunk: 512
"""


def test_one_chunk_sweep_advances_per_slice(tmp_path, monkeypatch):
    calls = []
    update = engine.Progress.update
    monkeypatch.setattr(
        engine.Progress, "update", lambda self, n: calls.append(n) or update(self, n)
    )
    path = write_sweep(tmp_path, ONE_CHUNK, "one.yaml")
    sliced = load(engine.run_sweep(path, tmp_path / "sliced"))
    assert calls == [64] * 4  # 256 / min(8, 256 // 64) = 64 rows per slice
    m = json.loads((tmp_path / "sliced" / "manifest.json").read_text())
    assert m["n_chunks"] == 1 and len(list((tmp_path / "sliced").glob("part-*.parquet"))) == 1
    assert m["runs"][-1]["compile_count"] == 1 and m["batch"] == 64
    x, v = exact(sliced["omega"], 0.1, 0.5, 1.0)
    np.testing.assert_allclose(sliced["x_end"], x, rtol=0, atol=1e-6)
    np.testing.assert_allclose(sliced["v_end"], v, rtol=0, atol=1e-5)
    assert sliced["config_id"].tolist() == list(range(256))

    calls.clear()
    monkeypatch.setattr(plan_module, "MIN_STEPS", 1)  # whole chunk in one call
    whole = load(engine.run_sweep(path, tmp_path / "whole"))
    assert calls == [256]
    np.testing.assert_allclose(sliced["x_end"], whole["x_end"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(sliced["v_end"], whole["v_end"], rtol=0, atol=1e-12)
    floats = ["x_end", "v_end"]
    pd.testing.assert_frame_equal(sliced.drop(columns=floats), whole.drop(columns=floats))


def test_bar_counts_configurations_on_a_terminal(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    engine.run_sweep(write_sweep(tmp_path, ONE_CHUNK, "one.yaml"), tmp_path / "out", quiet=False)
    err = capsys.readouterr().err
    assert "256/256" in err and "cfg/s" in err and "(1 chunk)" in err


def test_slice_rows():
    class G:
        def __init__(self, chunk, n):
            self.chunk, self.chunks = chunk, [None] * n

    assert plan_module.slice_rows(G(200, 1)) == 67  # 3 slices
    assert plan_module.slice_rows(G(100, 1)) == 100  # one slice of >= 64 only: whole
    assert plan_module.slice_rows(G(512, 1)) == 64  # 8 slices
    assert plan_module.slice_rows(G(512, 2)) == 128  # 4 slices each, 8 calls in all
    assert plan_module.slice_rows(G(40, 1)) == 40  # too small to slice
    assert plan_module.slice_rows(G(512, 8)) == 512  # enough chunks already
