"""Acceptance check of issue 3 on the real physics: ``sweeps/engine_check.yaml``
(2,160 ``cart_walking`` configurations) runs from the CLI on the CPU, compiles
once, and its rows equal per-configuration (unbatched) scenario results."""

from __future__ import annotations

import json
from pathlib import Path

import jax
import numpy as np
import pytest

from zmpjax.config import load_config
from zmpjax.scenarios import get_scenario
from zmpjax.sweep.storage import load

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def dataset(engine_check_cli):
    out, proc = engine_check_cli  # the CLI run (conftest.py), shared with test_robustness.py
    assert proc.stderr == ""  # no progress bar off a terminal
    return out, load(out)


@pytest.mark.spawns
@pytest.mark.slow
def test_engine_check_runs_complete_and_compiles_once(dataset):
    out, df = dataset
    m = json.loads((out / "manifest.json").read_text())
    assert m["grid_size"] == len(df) == 2160 >= 2000
    assert m["status"] == "complete" and m["compile_count"] == 1
    assert df["config_id"].tolist() == list(range(2160))
    assert df.attrs["scenario"] == "cart_walking"
    assert df["stable"].dtype == np.bool_ and df["n_failed"].dtype == np.int64
    assert df["zmp_limit_region"].dtype == "category"
    assert set(df["zmp_limit_region"].astype(str)) == {"support", "desired", "stance"}


def _config(df, i: int) -> dict:
    sc = get_scenario("cart_walking")
    base = {
        k: v
        for k, v in load_config(ROOT / "configs" / "atlas_cart.yaml").items()
        if k in sc.param_names
    }
    row = {}
    for name, spec in df.attrs["columns"].items():
        if spec["role"] in ("swept", "fixed"):
            v = df[name].iloc[i]
            row[name] = str(v) if spec["kind"] == "category" else v.item()
    return {**base, **row}


def _assert_row_equals(df, i: int, out: dict) -> None:
    sc = get_scenario("cart_walking")
    for name, kind in sc.metrics.items():
        want, got = df[name].iloc[i], np.asarray(out[name])
        if kind == "float":
            np.testing.assert_allclose(float(got), want, rtol=1e-9, atol=1e-12, err_msg=name)
        elif kind == "category":
            assert sc.metric_choices[name][int(got)] == str(want), name
        else:
            assert got.item() == want, name


@pytest.mark.spawns
@pytest.mark.slow
def test_engine_check_rows_equal_per_configuration_runs(dataset):
    out, df = dataset
    sc = get_scenario("cart_walking")
    static = json.loads((out / "manifest.json").read_text())["static_sizes"][0]
    run_one = jax.jit(sc.run)  # one configuration, no vmap
    rng = np.random.default_rng(3)
    rows = sorted({0, len(df) - 1, *rng.choice(len(df), 8, replace=False).tolist()})
    for i in rows:
        cols = sc.columns(_config(df, i), n=1)
        params = jax.tree.map(lambda a: a[0], sc.make_params(cols, static))
        _assert_row_equals(df, i, run_one(params))
    # and one configuration with its own (smaller) static sizes: padding must not matter
    i = rows[len(rows) // 2]
    cols = sc.columns(_config(df, i), n=1)
    own = jax.tree.map(lambda a: a[0], sc.make_params(cols, sc.static_sizes(cols)))
    _assert_row_equals(df, i, jax.jit(sc.run)(own))
