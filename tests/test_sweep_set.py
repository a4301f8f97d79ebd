"""``zmpjax sweep FILE --set KEY=VALUE`` (issue 26, point 4): a fixed override that gives the
dataset of the file that says the value under ``fixed:``, is checked with the same
messages, and is part of the dataset's identity, so a resume with another override (or
none) is refused in one line instead of mixing rows."""

import hashlib
import json
import pickle

import pandas as pd
import pytest

from zmpjax import cli
from zmpjax.config import ConfigError
from zmpjax.sweep import engine
from zmpjax.sweep.schema import load_sweep, parse_sets
from zmpjax.sweep.storage import load, read_manifest
from zmpjax.testing import toy_scenario  # noqa: F401  (registers toy_oscillator)
from zmpjax.testing.toy_scenario import write_sweep

# 4 configurations in 2 chunks, 50-step RK4: a fraction of a second once compiled
BASE = """\
name: toy_set
scenario: toy_oscillator
fixed: {x0: 0.5, t_end: 0.5}
grid:
  omega: {values: [1.0, 2.0]}
  zeta: {values: [0.0, 0.2]}
chunk: 2
"""


def _sweep(*args) -> int:
    return cli.main(["sweep", *map(str, args), "--quiet"])


def _error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err, err
    return err


def _files(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir()} if folder.exists() else None


@pytest.mark.parametrize(
    "sets, fixed",
    [
        (["n_steps=50"], "{x0: 0.5, t_end: 0.5, n_steps: 50}"),  # a new fixed parameter
        (["x0=0.25", "n_steps=50"], "{x0: 0.25, t_end: 0.5, n_steps: 50}"),  # one replaced
    ],
)
def test_set_gives_the_dataset_of_the_file_that_fixes_it(tmp_path, capsys, sets, fixed):
    base = write_sweep(tmp_path, BASE, "base.yaml")
    edited = write_sweep(tmp_path, BASE.replace("{x0: 0.5, t_end: 0.5}", fixed), "edited.yaml")
    args = [a for s in sets for a in ("--set", s)]
    assert _sweep(base, *args, "--out", tmp_path / "set") == 0
    assert _sweep(edited, "--out", tmp_path / "file") == 0
    by_set, by_file = load(tmp_path / "set"), load(tmp_path / "file")
    pd.testing.assert_frame_equal(by_set, by_file)  # rows, values, columns and their order
    assert by_set.attrs["columns"] == by_file.attrs["columns"]
    assert by_set.attrs["columns"]["n_steps"]["role"] == "fixed"
    for key in ("fixed", "constants", "grid_size", "chunk", "axes"):
        assert by_set.attrs[key] == by_file.attrs[key], key
    m = read_manifest(tmp_path / "set")
    assert m["overrides"] == parse_sets(sets)
    assert read_manifest(tmp_path / "file")["overrides"] == {}
    assert m["sweep_text"] == BASE  # the file as it is; the overrides are recorded beside it
    assert by_set.attrs["overrides"] == m["overrides"]  # in every part's metadata too
    capsys.readouterr()
    assert cli.main(["show", str(tmp_path / "set")]) == 0
    shown = " ".join(f"--set {s}" for s in sets)
    assert f"\noverrides: {shown}\n" in capsys.readouterr().out
    assert cli.main(["show", str(tmp_path / "file")]) == 0
    assert "overrides" not in capsys.readouterr().out


def test_resume_with_another_set_or_none_is_refused_in_one_line(tmp_path, capsys):
    path = write_sweep(tmp_path, BASE)
    out = tmp_path / "out"
    assert _sweep(path, "--set", "n_steps=50", "--out", out) == 0
    capsys.readouterr()
    before = _files(out)
    for sets, now in [(["--set", "n_steps=60"], "--set n_steps=60"), ([], "no --set")]:
        assert _sweep(path, *sets, "--out", out) == 2
        assert _error(capsys) == (
            f"zmpjax sweep: error: {out}: output folder holds results made with "
            f"--set n_steps=50 (now {now}); refusing to mix results. "
            "Use --force to start over or --out another folder"
        )
        assert _files(out) == before  # nothing deleted, nothing written
    assert _sweep(path, "--set", "n_steps=50", "--out", out) == 0  # the same one resumes
    assert "already complete" in capsys.readouterr().out


def test_set_repeating_a_constant_is_still_another_dataset(tmp_path, capsys):
    """``--set n_steps=200`` repeats the default, but n_steps becomes a fixed column: the
    folder of the plain sweep is not resumed with it (nor the other way round)."""
    path = write_sweep(tmp_path, BASE)
    plain = load_sweep(path)
    same = load_sweep(path, overrides={"n_steps": 200})
    assert plain.constants == same.constants and plain.identity != same.identity
    out = tmp_path / "out"
    assert _sweep(path, "--out", out) == 0
    capsys.readouterr()
    assert _sweep(path, "--set", "n_steps=200", "--out", out) == 2
    assert "made with no --set (now --set n_steps=200)" in _error(capsys)


def test_identity_without_overrides_is_unchanged(tmp_path):
    """Datasets written before ``--set`` existed keep resuming: the identity payload of a
    sweep without overrides is the old one (text hash, constants, chunk)."""
    s = load_sweep(write_sweep(tmp_path, BASE))
    old = repr((s.sha256, sorted((k, repr(v)) for k, v in s.constants.items()), s.chunk))
    assert s.overrides == {} and s.identity == hashlib.sha256(old.encode()).hexdigest()


@pytest.mark.parametrize(
    "key, value",
    [
        ("n_stepz", "50"),  # unknown parameter (with its did-you-mean)
        ("n_steps", "0"),  # out of range
        ("n_steps", "2.5"),  # wrong type
        ("x0", "abc"),  # a string for a float
        ("direction", "sideways"),  # not a choice
        ("x0", "[1, 2]"),  # several values, for a parameter the file fixes
        ("absolute", "maybe"),  # not a bool
    ],
)
def test_bad_key_or_value_has_the_message_of_the_file(tmp_path, capsys, key, value):
    path = write_sweep(tmp_path, BASE, "base.yaml")
    fixed = ", ".join(f"{k}: {v}" for k, v in {"x0": 0.5, "t_end": 0.5, key: value}.items())
    fixed = BASE.replace("{x0: 0.5, t_end: 0.5}", "{" + fixed + "}")
    in_file = write_sweep(tmp_path, fixed, "in_file.yaml")
    assert _sweep(in_file, "--out", tmp_path / "a") == 2
    expected = _error(capsys)
    assert _sweep(path, "--set", f"{key}={value}", "--out", tmp_path / "b") == 2
    got = _error(capsys)
    head = f"zmpjax sweep: error: {in_file}: fixed.{key}: "
    assert expected.startswith(head), expected
    assert got == f"zmpjax sweep: error: {path}: --set {key}: " + expected[len(head) :]
    assert not (tmp_path / "b").exists()  # refused before anything is written


def test_set_of_a_swept_axis_is_refused(tmp_path, capsys):
    path = write_sweep(tmp_path, BASE)
    assert _sweep(path, "--set", "omega=3.0", "--out", tmp_path / "out") == 2
    assert _error(capsys) == (
        f"zmpjax sweep: error: {path}: --set omega: omega is swept in grid.omega; --set fixes "
        "only a parameter the sweep does not sweep (change its axis in the file instead)"
    )
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "item, message",
    [
        ("n_steps", "--set 'n_steps': expected KEY=VALUE"),
        ("x0=[1", "--set 'x0=[1': line 1, column 3: malformed YAML: expected ',' or ']'"),
    ],
)
def test_malformed_set_is_one_line(tmp_path, capsys, item, message):
    path = write_sweep(tmp_path, BASE)
    assert _sweep(path, "--set", item, "--out", tmp_path / "out") == 2
    assert _error(capsys).startswith(f"zmpjax sweep: error: {message}")
    with pytest.raises(ConfigError):
        parse_sets([item])


def test_run_sweep_takes_overrides_for_a_file_or_a_sweep(tmp_path):
    """The typed entry point: ``run_sweep(..., overrides=...)`` for a path and for a
    :class:`Sweep` give one dataset; a pickled sweep (a Dask task's) keeps them."""
    path = write_sweep(tmp_path, BASE)
    a = engine.run_sweep(path, tmp_path / "a", overrides={"n_steps": 50})
    sweep = load_sweep(path)
    b = engine.run_sweep(sweep, tmp_path / "b", overrides={"n_steps": 50})
    pd.testing.assert_frame_equal(load(a), load(b))
    assert read_manifest(a)["identity"] == read_manifest(b)["identity"]
    with_set = sweep.with_overrides({"n_steps": 50})
    assert pickle.loads(pickle.dumps(with_set)).identity == with_set.identity
    assert json.loads(json.dumps(read_manifest(a)["overrides"])) == {"n_steps": 50}
