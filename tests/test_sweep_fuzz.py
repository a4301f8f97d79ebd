"""Fuzzed sweep files (issue 13): random structure and values, and random edits of a
valid file's text. Every outcome must be either a complete, loadable dataset of
exactly the grid's size (exit 0) or one line on stderr naming what is wrong (exit
2) with nothing written — never a traceback, never an incomplete "complete"."""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import tempfile
from pathlib import Path

import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from zmpjax import cli
from zmpjax.sweep.storage import load
from zmpjax.testing import toy_scenario  # noqa: F401  (registers toy_oscillator)
from zmpjax.testing.toy_scenario import TOY_SWEEP

NAMES = ["omega", "zeta", "x0", "t_end", "direction", "absolute", "n_steps", "bogus", "chunk"]
SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=0.05, max_value=5.0),
    st.integers(min_value=-3, max_value=400),
    st.integers(min_value=-(10**25), max_value=10**25),
    st.sampled_from(["forward", "backward", "sideways", "", "1e-6", "true", ".inf"]),
    st.booleans(),
    st.none(),
)
SMALL_N = st.integers(min_value=-1, max_value=5)
AXIS = st.one_of(
    st.fixed_dictionaries({"values": st.lists(SCALARS, min_size=0, max_size=4)}),
    st.fixed_dictionaries(
        {"linspace": st.tuples(SCALARS, SCALARS, SMALL_N).map(list) | st.lists(SCALARS)}
    ),
    st.fixed_dictionaries({"range": st.lists(SCALARS, min_size=0, max_size=4)}),
    SCALARS,
    st.dictionaries(st.sampled_from(["values", "linspace", "range", "step"]), SCALARS),
)
GOOD = {  # values each parameter allows, so that many fuzzed sweeps are valid
    "omega": st.floats(min_value=0.5, max_value=5.0),
    "zeta": st.floats(min_value=0.0, max_value=0.9),
    "x0": st.floats(min_value=-2.0, max_value=2.0),
    "t_end": st.floats(min_value=0.1, max_value=3.0),
    "direction": st.sampled_from(["forward", "backward"]),
    "absolute": st.booleans(),
    "n_steps": st.integers(min_value=1, max_value=300),
}


def _axis(name: str):
    good = GOOD[name]
    valid = st.fixed_dictionaries({"values": st.lists(good, min_size=1, max_size=3)})
    if name in ("omega", "zeta", "x0", "t_end"):
        valid |= st.tuples(good, good, st.integers(min_value=1, max_value=4)).map(
            lambda t: {"linspace": [min(t[:2]), max(t[:2]), t[2]]}
        )
    mixed = st.fixed_dictionaries({"values": st.lists(st.one_of(good, SCALARS), max_size=3)})
    return st.one_of(valid, valid, valid, mixed, AXIS)


GOOD_GRID = st.lists(st.sampled_from(sorted(GOOD)), min_size=1, max_size=3, unique=True).flatmap(
    lambda names: st.fixed_dictionaries({n: _axis(n) for n in names})
)
SWEEPS = st.fixed_dictionaries(
    {
        "name": st.sampled_from(["fz", "fz", "fz", "", 5, None]),
        "scenario": st.sampled_from(["toy_oscillator"] * 8 + ["nope", 3]),
        "grid": GOOD_GRID
        | GOOD_GRID
        | st.dictionaries(st.sampled_from(NAMES), AXIS, max_size=3)
        | SCALARS,
    },
    optional={
        "fixed": st.dictionaries(st.sampled_from(NAMES), SCALARS, max_size=3),
        "zip": st.lists(
            st.dictionaries(
                st.sampled_from(NAMES), st.lists(SCALARS, min_size=0, max_size=3), max_size=2
            ),
            max_size=2,
        ),
        "chunk": st.one_of(st.integers(min_value=-2, max_value=40), SCALARS),
        "junk": SCALARS,
    },
)
MOSTLY_VALID = st.fixed_dictionaries(
    {"name": st.just("fz"), "scenario": st.just("toy_oscillator"), "grid": GOOD_GRID},
    optional={
        "chunk": st.integers(min_value=1, max_value=12),
        "fixed": st.sampled_from(sorted(GOOD)).flatmap(
            lambda n: st.fixed_dictionaries({n: GOOD[n]})
        ),
    },
)
EDITS = st.lists(
    st.tuples(
        st.integers(min_value=0, max_value=len(TOY_SWEEP)),
        st.integers(min_value=0, max_value=3),
        st.sampled_from(list(":{}[]-,# \n\t\"'0.5e9xz")),
    ),
    min_size=1,
    max_size=4,
)


def _outcome(text: str) -> None:
    """Run ``zmpjax sweep`` on ``text`` and check the outcome is one of the two allowed."""
    work = Path(tempfile.mkdtemp(prefix="zmpjax-fuzz-"))
    try:
        path, out = work / "fuzz.yaml", work / "out"
        path.write_text(text)
        err, stdout = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(stdout):
            rc = cli.main(["sweep", str(path), "--out", str(out), "--quiet"])
        lines = err.getvalue().strip().splitlines()
        event(f"exit {rc}")
        if rc == 2:
            assert len(lines) == 1 and lines[0].startswith("zmpjax sweep: error: "), lines
            assert "Traceback" not in lines[0]
            assert not out.exists() or not any(out.iterdir()), sorted(out.iterdir())
            return
        assert rc == 0, (rc, lines, text)
        df = load(out)
        manifest = json.loads((out / "manifest.json").read_text())
        assert manifest["status"] == "complete" and df.attrs["complete"]
        assert len(df) == manifest["grid_size"] == df["config_id"].nunique(), text
        assert df["config_id"].tolist() == list(range(len(df)))
    finally:
        shutil.rmtree(work, ignore_errors=True)


FUZZ = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,  # the same examples on every run: CI stays deterministic
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@FUZZ
@given(st.one_of(MOSTLY_VALID, SWEEPS))
def test_random_sweep_structure(sweep):
    _outcome(yaml.safe_dump(sweep, sort_keys=False))


@FUZZ
@given(EDITS)
def test_random_edits_of_a_valid_sweep_text(edits):
    text = TOY_SWEEP
    for at, delete, char in edits:
        at = min(at, len(text))
        text = text[:at] + char + text[at + delete :]
    _outcome(text)
