"""Every sweep file shipped under sweeps/ (full, quick, study) loads and plans: its keys,
values and combinations pass the checks a run would make first (nothing is simulated)."""

from pathlib import Path

import pytest

from zmpjax.sweep.plan import plan
from zmpjax.sweep.schema import load_sweep

SWEEPS = sorted((Path(__file__).resolve().parents[1] / "sweeps").rglob("*.yaml"))


def test_there_are_sweep_files():
    assert len(SWEEPS) > 30


@pytest.mark.parametrize("path", SWEEPS, ids=lambda p: str(p.relative_to(p.parents[1])))
def test_sweep_file_plans(path):
    p = plan(load_sweep(path))
    assert p.grid.size == load_sweep(path).size > 0
