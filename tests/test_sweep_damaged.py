"""Resume trusts only parts that check out: a truncated or emptied part is recomputed
with a one-line notice instead of "already complete" over an unloadable dataset (issue 13)."""

import pandas as pd
import pytest

from zmpjax.sweep import engine
from zmpjax.sweep.storage import load, part_name
from zmpjax.testing import toy_scenario  # noqa: F401  (registers toy_oscillator)
from zmpjax.testing.toy_scenario import TOY_SWEEP, write_sweep


@pytest.mark.parametrize("damage", ["truncate", "empty"])
def test_damaged_part_is_recomputed(tmp_path, capsys, damage):
    path = write_sweep(tmp_path, TOY_SWEEP)
    reference = load(engine.run_sweep(path, tmp_path / "ref", quiet=True))
    out = engine.run_sweep(path, tmp_path / "out", quiet=True)
    part = out / part_name(1)
    data = part.read_bytes()
    part.write_bytes(data[: len(data) // 2] if damage == "truncate" else b"")
    with pytest.raises(Exception):  # noqa: B017  (pyarrow's error type varies)
        load(out)
    capsys.readouterr()
    engine.run_sweep(path, out, quiet=True)
    err = [line for line in capsys.readouterr().err.splitlines() if part.name in line]
    assert len(err) == 1 and "recomputing it" in err[0], err
    pd.testing.assert_frame_equal(load(out), reference)


def test_sound_parts_are_kept(tmp_path, capsys):
    path = write_sweep(tmp_path, TOY_SWEEP)
    out = engine.run_sweep(path, tmp_path / "out", quiet=True)
    before = {p.name: p.stat().st_mtime_ns for p in out.glob("part-*.parquet")}
    capsys.readouterr()
    engine.run_sweep(path, out, quiet=True)
    assert "recomputing" not in capsys.readouterr().err
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("part-*.parquet")} == before


@pytest.mark.parametrize("text", ['{"name": "toy", "iden', "[1, 2]", ""])
def test_damaged_manifest(tmp_path, capsys, text):
    from zmpjax.config import ConfigError

    path = write_sweep(tmp_path, TOY_SWEEP)
    out = engine.run_sweep(path, tmp_path / "out", quiet=True)
    reference = load(out)
    before = {p.name: p.stat().st_mtime_ns for p in out.glob("part-*.parquet")}
    (out / "manifest.json").write_text(text)
    # a reader gets one line naming the file
    with pytest.raises(ConfigError, match=r"manifest\.json: damaged manifest") as err:
        load(out)
    assert "\n" not in str(err.value)
    # the writer rebuilds it from the parts, recomputing nothing, with one notice
    capsys.readouterr()
    engine.run_sweep(path, out, quiet=True)
    notices = [line for line in capsys.readouterr().err.splitlines() if "manifest.json" in line]
    assert len(notices) == 1 and "rebuilding it from the parts" in notices[0]
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("part-*.parquet")} == before
    pd.testing.assert_frame_equal(load(out), reference)
