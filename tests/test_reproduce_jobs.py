"""``zmpjax reproduce --jobs 2``: parts in worker processes give the report of one process.

The workers are spawned processes with this process's CPU device count, so a part's
datasets are those it writes in process, bit for bit, and the sections come back in
the report's order whatever order the workers finish in.
"""

from __future__ import annotations

import ast
import os
import time

import jax
import numpy as np
import pytest

from zmpjax.analysis.report import frontal
from zmpjax.analysis.report.claims import Claim, Section
from zmpjax.analysis.report.reproduce import PartRun, run_parts
from zmpjax.analysis.report.steps import quiet, step
from zmpjax.sweep.storage import load


def where_am_i(out, *, quick, quiet, tiny=False):
    """A part that says which process ran it and what JAX saw there."""
    facts = f"{os.getpid()} {len(jax.devices('cpu'))} {jax.numpy.zeros(1).dtype}"
    return Section("where", [Claim("pid", "", facts, True)], timings={"tiny": float(tiny)})


def busy(out, *, quick, quiet, tiny=False):
    """A part that computes in 50 ms steps for 3 s; its (start, end) of each."""
    spans, t_end = [], time.time() + 3.0
    (out / "busy-started").touch()
    while time.time() < t_end:
        with step("tick"):
            t0 = time.time()
            time.sleep(0.05)
            spans.append((t0, time.time()))
    return Section("busy", [Claim("spans", "", repr(spans), True)])


def timing(out, *, quick, quiet, tiny=False):
    """A part that asks for the machine alone, 0.5 s after the busy part started, for 0.5 s;
    its window."""
    while not (out / "busy-started").exists():
        time.sleep(0.01)
    time.sleep(0.5)
    with quiet_window():
        q0 = time.time()
        time.sleep(0.5)
        q1 = time.time()
    return Section("timing", [Claim("window", "", repr((q0, q1)), True)])


quiet_window = quiet  # the part's keyword argument ``quiet`` shadows the name inside


@pytest.mark.spawns
def test_a_quiet_window_has_no_other_part_computing(tmp_path):
    """steps.quiet: while one worker times, the other waits at its next step."""
    (busy_part, _), (timing_part, _) = run_parts(
        [busy, timing], PartRun(tmp_path, quick=True, quiet=True), jobs=2
    )
    spans = ast.literal_eval(busy_part.claims[0].ours)
    q0, q1 = ast.literal_eval(timing_part.claims[0].ours)
    assert q1 - q0 >= 0.5
    before = [s for s in spans if s[1] <= q0]
    after = [s for s in spans if s[0] >= q1]
    assert before and after  # the busy part computed on both sides of the window
    assert len(before) + len(after) == len(spans), "a step computed inside the window"
    assert not list(tmp_path.glob(".*.lock"))  # the locks are cleaned up


@pytest.mark.spawns
def test_parts_run_in_workers_with_this_processes_devices(tmp_path):
    how = PartRun(tmp_path, quick=True, quiet=True, tiny=True)
    done = run_parts([where_am_i, where_am_i], how, jobs=2)
    assert len(done) == 2
    for section, seconds in done:
        pid, devices, dtype = section.claims[0].ours.split()
        assert int(pid) != os.getpid() and seconds >= 0
        assert int(devices) == len(jax.devices("cpu")) and dtype == "float64"
        assert section.timings == {"tiny": 1.0}


@pytest.mark.slow
@pytest.mark.spawns
def test_a_part_in_a_worker_writes_the_datasets_of_one_process(tmp_path):
    alone = run_parts([frontal.section], PartRun(tmp_path / "alone", True, True, True), jobs=1)
    pooled = run_parts(
        [frontal.section, where_am_i], PartRun(tmp_path / "pooled", True, True, True), jobs=2
    )
    assert pooled[1][0].title == "where"  # the report's order, not the finishing order
    a, b = (load(tmp_path / k / "data" / frontal.NAME) for k in ("alone", "pooled"))
    assert len(a) == len(b) > 0
    for col in a.columns:
        x, y = a[col].to_numpy(), b[col].to_numpy()
        if x.dtype.kind == "f":
            np.testing.assert_array_equal(x, y, err_msg=col)  # bit for bit, NaN included
        else:
            assert (x == y).all(), col
    claims = [(c.figure, c.agrees, c.ours) for c in alone[0][0].claims]
    assert claims == [(c.figure, c.agrees, c.ours) for c in pooled[0][0].claims]


def test_reproduce_help_names_every_part(capsys):
    """Issue 31 item 9: ``reproduce --help`` described chapter 2 only; the ``--part`` help is
    written by hand (the parser must not import the report: fast start, issue 26), so it
    must name exactly the parts of :data:`PARTS`, and the description both chapters."""
    import re

    from zmpjax import cli
    from zmpjax.analysis.report.reproduce import PARTS

    with pytest.raises(SystemExit) as exit_:
        cli.main(["reproduce", "--help"])
    assert exit_.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    listed = re.search(r"run only this part \(repeatable\): ([\w, ]+)", text).group(1)
    assert [s.strip() for s in listed.split(",")] == list(PARTS)
    assert "every thesis claim (chapters 2 and 3) beside ours" in text
    beyond = re.search(r"the parts beyond it \(([\w, ]+)\)", text).group(1)
    assert [s.strip() for s in beyond.split(",")] == [
        p for p in PARTS if not p.startswith("chapter")
    ]


def test_every_part_has_a_place_in_the_workers_order():
    """--jobs hands parts to workers longest first (reproduce.COST); a part missing there
    would go first whatever its cost (stepping and generator_comparison did, 2026-12-25)."""
    from zmpjax.analysis.report.reproduce import COST, PARTS

    assert sorted(COST) == sorted(PARTS)
