"""Sweep engine, in process: rows vs closed form, config_id order, compile count,
padding, dtypes, metadata, resume, refusal to mix, sharding over two devices."""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import subprocess
import sys

import jax
import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from zmpjax.config import ConfigError
from zmpjax.sweep import engine
from zmpjax.sweep.storage import load
from zmpjax.testing import toy_scenario
from zmpjax.testing.toy_scenario import TOY_SWEEP, exact, write_sweep

# Independent enumeration of the TOY_SWEEP grid in file order (first axis slowest).
OMEGA = np.linspace(1.0, 5.0, 7)
ZETA = [0.0, 0.2, 0.5]
STEPS = [100, 300]
ZIP = [("forward", False), ("backward", True)]
EXPECTED = [
    dict(omega=o, zeta=z, n_steps=n, direction=d, absolute=a)
    for o, z, n, (d, a) in itertools.product(OMEGA, ZETA, STEPS, ZIP)
]


@pytest.fixture(scope="module")
def toy_dataset(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("toy")
    engine.clear_cache()
    folder = engine.run_sweep(write_sweep(tmp), tmp / "out")
    return tmp, folder, load(folder)


def test_rows_follow_grid_order_and_closed_form(toy_dataset):
    _, _, df = toy_dataset
    assert len(df) == len(EXPECTED) == 84
    assert df["config_id"].tolist() == list(range(84))
    want = pd.DataFrame(EXPECTED)
    for col in ("omega", "zeta", "n_steps", "absolute"):
        np.testing.assert_array_equal(df[col].to_numpy(), want[col].to_numpy())
    assert df["direction"].astype(str).tolist() == want["direction"].tolist()
    assert (df["x0"] == 0.5).all()
    x, v = exact(df["omega"], df["zeta"], 0.5, 1.0, df["direction"].astype(str), df["absolute"])
    np.testing.assert_allclose(df["x_end"], x, rtol=0, atol=1e-6)
    np.testing.assert_allclose(df["v_end"], v, rtol=0, atol=1e-5)
    assert (df["steps"] == df["n_steps"]).all()
    np.testing.assert_array_equal(df["settled"], np.abs(x) < 0.05)


def test_rows_equal_per_configuration_runs(toy_dataset):
    _, _, df = toy_dataset
    sc = toy_scenario.SCENARIO
    for i in (0, 17, 83):
        row = {k: df[k].iloc[i] for k in ("omega", "zeta", "n_steps", "direction", "absolute")}
        cols = sc.columns({**row, "direction": str(row["direction"]), "x0": 0.5})
        one = jax.tree.map(lambda a: a[0], sc.make_params(cols, int(row["n_steps"])))
        out = jax.jit(sc.run)(one)  # one configuration, no vmap
        assert float(out["x_end"]) == pytest.approx(df["x_end"].iloc[i], abs=1e-12)
        assert float(out["v_end"]) == pytest.approx(df["v_end"].iloc[i], abs=1e-12)


def test_types_and_metadata(toy_dataset):
    tmp, folder, df = toy_dataset
    assert df["omega"].dtype == np.float64 and df["x_end"].dtype == np.float64
    assert df["n_steps"].dtype == np.int64 and df["steps"].dtype == np.int64
    assert df["absolute"].dtype == np.bool_ and df["settled"].dtype == np.bool_
    assert list(df["direction"].cat.categories) == ["forward", "backward"]
    assert list(df["side"].cat.categories) == ["right", "left"]
    signed, _ = exact(df["omega"], df["zeta"], 0.5, 1.0, df["direction"].astype(str))
    assert df["side"].astype(str).tolist() == ["right" if x >= 0 else "left" for x in signed]
    text = (tmp / "toy.yaml").read_text()
    assert df.attrs["sweep_sha256"] == hashlib.sha256(text.encode()).hexdigest()
    assert df.attrs["sweep_text"] == text
    assert df.attrs["grid_size"] == 84 and df.attrs["complete"]
    meta = json.loads(pq.read_schema(folder / "part-000000.parquet").metadata[b"zmpjax"])
    assert meta["scenario"] == "toy_oscillator" and meta["constants"]["t_end"] == 1.0
    assert meta["columns"]["omega"]["unit"] == "rad/s"


def test_compiles_once_per_static_group(toy_dataset):
    _, folder, _ = toy_dataset
    m = json.loads((folder / "manifest.json").read_text())
    # n_steps is static with 2 values: 2 groups of 42 rows, chunk 10 -> 2 x 5 chunks of 9,9,9,9,6
    assert m["n_static_groups"] == 2 and m["n_chunks"] == 10
    assert m["compile_count"] == 2
    assert m["status"] == "complete" and m["chunks_done"] == 10
    assert all(c["status"] == "done" for c in m["chunks"])
    assert sum(c["rows"] for c in m["chunks"]) == 84
    assert m["versions"]["jax"] and m["device"]["platform"] == "cpu"


def test_second_run_in_process_does_not_recompile(toy_dataset, tmp_path):
    tmp, _, df = toy_dataset
    folder = engine.run_sweep(tmp / "toy.yaml", tmp_path / "again")
    assert json.loads((folder / "manifest.json").read_text())["compile_count"] == 0
    pd.testing.assert_frame_equal(load(folder), df)


def test_resume_skips_finished_chunks(toy_dataset, tmp_path):
    tmp, _, df = toy_dataset
    out = tmp_path / "out"
    engine.run_sweep(tmp / "toy.yaml", out)
    for i in (3, 9):
        (out / f"part-00000{i}.parquet").unlink()
    kept = {p.name: p.stat().st_mtime_ns for p in out.glob("part-*.parquet")}
    assert len(load(out)) == 84 - 9 - 6  # chunks 3 and 9 hold 9 and 6 rows (42 = 4 x 9 + 6)
    engine.run_sweep(tmp / "toy.yaml", out)
    assert {
        p.name: p.stat().st_mtime_ns for p in out.glob("part-*.parquet") if p.name in kept
    } == kept
    assert len(list(out.glob("part-*.parquet"))) == 10
    pd.testing.assert_frame_equal(load(out), df)


def test_leftover_temporary_is_ignored_and_removed(toy_dataset, tmp_path):
    tmp, _, df = toy_dataset
    out = tmp_path / "out"
    engine.run_sweep(tmp / "toy.yaml", out)
    (out / "part-000004.parquet").unlink()
    (out / ".part-000004.parquet.tmp-999").write_bytes(b"PAR1 half written")
    assert len(load(out)) == 78  # chunk 4 is the 6-row end of block 0
    engine.run_sweep(tmp / "toy.yaml", out)
    assert not list(out.glob(".*tmp*"))
    pd.testing.assert_frame_equal(load(out), df)


def test_changed_sweep_refuses_then_force_starts_over(toy_dataset, tmp_path):
    tmp, _, _ = toy_dataset
    out = tmp_path / "out"
    engine.run_sweep(tmp / "toy.yaml", out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    changed = write_sweep(tmp_path, TOY_SWEEP.replace("[0.0, 0.2, 0.5]", "[0.0, 0.3]"))
    with pytest.raises(ConfigError, match=r"different text of sweep 'toy'.*--force") as err:
        engine.run_sweep(changed, out)
    assert "\n" not in str(err.value) and str(out) in str(err.value)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    with pytest.raises(ConfigError, match=r"chunk 10 \(now 7\)"):
        engine.run_sweep(tmp / "toy.yaml", out, chunk=7)
    engine.run_sweep(changed, out, force=True)
    df = load(out)
    assert len(df) == 7 * 2 * 2 * 2 and sorted(df["zeta"].unique()) == [0.0, 0.3]


def test_last_chunk_padding_is_masked(tmp_path):
    # 42-row blocks, chunk 10: 5 chunks evened to 9 rows, the last holds 6 (+3 padded rows)
    df = load(engine.run_sweep(write_sweep(tmp_path, TOY_SWEEP), tmp_path / "out"))
    assert len(df) == 84 and df["config_id"].is_unique
    m = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert [c["rows"] for c in m["chunks"]] == [9, 9, 9, 9, 6] * 2


def test_range_axis_is_inclusive_and_int_axes(tmp_path):
    text = """\
name: r
scenario: toy_oscillator
grid:
  t_end: {range: [0.5, 2.0, 0.25]}
  n_steps: {range: [100, 300, 100]}
chunk: 4
"""
    df = load(engine.run_sweep(write_sweep(tmp_path, text), tmp_path / "out"))
    np.testing.assert_allclose(sorted(df["t_end"].unique()), [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0])
    assert sorted(df["n_steps"].unique()) == [100, 200, 300]
    x, _ = exact(2.0, 0.1, 1.0, df["t_end"])
    np.testing.assert_allclose(df["x_end"], x, atol=1e-6)


def test_progress_bar_only_on_a_terminal(tmp_path, capsys, monkeypatch):
    path = write_sweep(tmp_path)
    engine.run_sweep(path, tmp_path / "a", quiet=False)
    assert capsys.readouterr().err == ""  # pytest's stderr is not a terminal
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    engine.run_sweep(path, tmp_path / "b", quiet=False)
    err = capsys.readouterr().err
    assert "84/84" in err and "cfg/s" in err and "(10 chunks)" in err
    engine.run_sweep(path, tmp_path / "c", quiet=True)
    assert capsys.readouterr().err == ""


@pytest.mark.spawns
@pytest.mark.parametrize("tile, max_devices", [(None, None), (2, None), (None, 1)])
def test_two_devices_shard_the_batch(toy_dataset, tmp_path, tile, max_devices):
    """Sharded over 2 devices, whole or in tiles of 2 (5 rows per device: padded to 6), or
    kept on one device by the scenario's max_devices."""
    _, _, df = toy_dataset
    text = TOY_SWEEP.replace("chunk: 10", "chunk: 9")  # batch rounded up to 10 on 2 devices
    path = write_sweep(tmp_path, text)
    env = {**os.environ, "XLA_FLAGS": "--xla_force_host_platform_device_count=2"}
    code = (
        "import sys, dataclasses, jax; from zmpjax.sweep import engine;"
        "from zmpjax.testing import toy_scenario;"
        "from zmpjax.scenarios import base;"
        "assert jax.local_device_count() == 2;"
        f"base.register(dataclasses.replace(toy_scenario.SCENARIO, tile={tile}, "
        f"max_devices={max_devices}));"
        "engine.run_sweep(sys.argv[1], sys.argv[2])"
    )
    subprocess.run(
        [sys.executable, "-c", code, str(path), str(tmp_path / "out")], env=env, check=True
    )
    m = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert m["device"]["count"] == 2 and m["batch"] == 10 and m["compile_count"] == 2
    got = load(tmp_path / "out")
    np.testing.assert_allclose(got["x_end"], df["x_end"], rtol=0, atol=1e-12)
    pd.testing.assert_frame_equal(
        got.drop(columns=["x_end", "v_end"]), df.drop(columns=["x_end", "v_end"])
    )


def test_no_resume_recomputes_every_chunk(toy_dataset, tmp_path):
    tmp, _, df = toy_dataset
    out = tmp_path / "out"
    engine.run_sweep(tmp / "toy.yaml", out)
    (out / "part-000002.parquet").unlink()
    engine.run_sweep(tmp / "toy.yaml", out, resume=False)
    m = json.loads((out / "manifest.json").read_text())
    assert len(m["runs"]) == 1 and m["runs"][0]["chunks_at_start"] == 0
    pd.testing.assert_frame_equal(load(out), df)


def test_resume_of_a_folder_written_before_a_parameter_was_added(tmp_path):
    """A folder as a zmpjax without the parameter t_end wrote it (manifest and parts
    without that constant, another identity) resumes under its own identity where t_end
    is at its declared default, and ends with the rows of a fresh run; with t_end at
    another value it is refused in one line."""
    import dataclasses

    from zmpjax.sweep import storage
    from zmpjax.sweep.schema import load_sweep

    path = write_sweep(tmp_path)
    sweep = load_sweep(path)
    assert sweep.constants["t_end"] == 1.0  # the declared default
    older = dataclasses.replace(
        sweep, constants={k: v for k, v in sweep.constants.items() if k != "t_end"}
    )
    assert older.identity != sweep.identity
    out = tmp_path / "out"
    engine.run_sweep(path, out)
    # rewrite it as the older code wrote it, stopped before its last chunk
    last = max(storage.done_chunks(out))
    (out / storage.part_name(last)).unlink()
    commits = []
    for i in sorted(storage.done_chunks(out)):
        f = out / storage.part_name(i)
        table = pq.read_table(f)
        meta = json.loads(table.schema.metadata[storage.META_KEY])
        meta.update(identity=older.identity, constants=older.constants)
        table = table.replace_schema_metadata({storage.META_KEY: json.dumps(meta).encode()})
        pq.write_table(table, f)
        commits.append(
            json.dumps({"index": i, "rows": table.num_rows, "sha256": storage.file_sha256(f)})
        )
    (out / storage.COMMITS).write_text("\n".join(commits) + "\n")
    manifest = json.loads((out / "manifest.json").read_text())
    manifest.update(identity=older.identity, constants=older.constants, status="incomplete")
    manifest["chunks"] = [c for c in manifest["chunks"] if c["index"] != last]
    (out / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ConfigError, match="refusing to mix results"):  # t_end not default
        engine.run_sweep(
            dataclasses.replace(sweep, constants={**sweep.constants, "t_end": 2.0}), out
        )
    engine.run_sweep(path, out)  # today's code: resumes
    df = load(out)
    assert df.attrs["complete"] and df.attrs["identity"] == older.identity
    assert "t_end" not in df.attrs["constants"]
    fresh = load(engine.run_sweep(path, tmp_path / "fresh"))
    pd.testing.assert_frame_equal(df, fresh, check_like=True)
