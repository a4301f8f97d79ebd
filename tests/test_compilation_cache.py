"""The on-disk compiled-function cache (``--compilation-cache``): a new process reuses it.

Three fresh processes run the toy sweep (two static groups) with one CPU device
and the same cache folder. The first exports (traces) both groups' functions;
the second exports nothing and writes the same rows; a scenario that differs
only in its tile gets its own entries (the key sees it). Exports are counted by
wrapping ``jax.export.export`` in the child process.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pandas as pd
import pytest

from zmpjax.sweep.storage import load
from zmpjax.testing.toy_scenario import write_sweep

CHILD = """
import dataclasses, sys, jax
from jax import export
from zmpjax.sweep import engine
from zmpjax.scenarios import base
from zmpjax.testing import toy_scenario
calls = []
real = export.export
export.export = lambda *a, **k: calls.append(1) or real(*a, **k)
tile = None if sys.argv[4] == "none" else int(sys.argv[4])
base.register(dataclasses.replace(toy_scenario.SCENARIO, tile=tile))
engine.run_sweep(sys.argv[1], sys.argv[2], compilation_cache=sys.argv[3])
print("exports", len(calls))
"""


def _run(path, out, cache, tile="none") -> int:
    env = {**os.environ, "JAX_NUM_CPU_DEVICES": "1"}
    r = subprocess.run(
        [sys.executable, "-c", CHILD, str(path), str(out), str(cache), tile],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return int(r.stdout.split("exports")[-1])


@pytest.mark.spawns
def test_second_process_loads_instead_of_tracing(tmp_path):
    path, cache = write_sweep(tmp_path), tmp_path / "cache"
    assert _run(path, tmp_path / "a", cache) == 2  # two static groups (n_steps 100, 300)
    assert _run(path, tmp_path / "b", cache) == 0  # loaded from disk
    pd.testing.assert_frame_equal(load(tmp_path / "b"), load(tmp_path / "a"))
    assert len(list(cache.rglob("exported/*.jaxexport"))) == 2
    assert _run(path, tmp_path / "c", cache, tile="2") == 2  # another program, another key
    pd.testing.assert_frame_equal(load(tmp_path / "c"), load(tmp_path / "a"))
