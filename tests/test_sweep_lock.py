"""One writer per dataset: a second run into a folder another live process writes
refuses with one line naming the holder; the lock dies with its holder (issue 13)."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pandas as pd
import pytest

from zmpjax import cli
from zmpjax.config import ConfigError
from zmpjax.sweep import engine
from zmpjax.sweep.storage import load
from zmpjax.testing import toy_scenario  # noqa: F401  (registers toy_oscillator)
from zmpjax.testing.toy_scenario import SLOW_SWEEP, TOY_CLI, TOY_SWEEP, write_sweep

HOLD = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from zmpjax.sweep.storage import writer_lock
    with writer_lock(Path(sys.argv[1])):
        print("held", flush=True)
        time.sleep(120)
    """
)


@pytest.fixture
def holder(tmp_path):
    """Another process holding the writer lock of tmp_path / 'out'."""
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(out)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "held"
    yield out, proc
    proc.kill()
    proc.wait()
    proc.stdout.close()


@pytest.mark.spawns
def test_second_writer_refuses_naming_the_holder(tmp_path, holder):
    out, proc = holder
    path = write_sweep(tmp_path, TOY_SWEEP)
    with pytest.raises(ConfigError, match=rf"another zmpjax run \(pid {proc.pid}\) is writing"):
        engine.run_sweep(path, out, quiet=True)
    assert not list(out.glob("part-*.parquet"))  # it wrote nothing


@pytest.mark.spawns
def test_cli_second_writer_is_one_line_exit_2(tmp_path, holder, capsys):
    out, proc = holder
    path = write_sweep(tmp_path, TOY_SWEEP)
    rc = cli.main(["sweep", str(path), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"pid {proc.pid}" in err[0]


@pytest.mark.spawns
def test_lock_is_released_when_its_holder_is_killed(tmp_path, holder):
    out, proc = holder
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    path = write_sweep(tmp_path, TOY_SWEEP)
    folder = engine.run_sweep(path, out, quiet=True)
    assert len(load(folder)) > 0
    # a finished run releases it too: a rerun in this process resumes
    engine.run_sweep(path, out, quiet=True)


@pytest.mark.spawns
@pytest.mark.parametrize("second", [[], ["--no-resume"], ["--force"]])
def test_two_concurrent_cli_runs_on_one_folder(tmp_path, second):
    """A second CLI run into a folder a first one is writing (stopped mid-run with
    SIGSTOP meanwhile, so that it cannot finish first) refuses with one line
    naming it, deletes nothing (not with --no-resume or --force either), and the
    first run finishes with exactly the uninterrupted dataset."""
    path = write_sweep(tmp_path, SLOW_SWEEP)
    reference = load(engine.run_sweep(path, tmp_path / "reference"))
    out = tmp_path / "out"
    argv = [sys.executable, "-c", TOY_CLI, "sweep", str(path), "--out", str(out), "--quiet"]
    first = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while len(list(out.glob("part-*.parquet"))) < 2:
        assert first.poll() is None and time.monotonic() < deadline, first.communicate()
        time.sleep(0.002)
    os.kill(first.pid, signal.SIGSTOP)  # hold it mid-run while the second one tries
    try:
        before = set(out.glob("part-*.parquet"))
        other = subprocess.run([*argv, *second], capture_output=True, text=True, timeout=120)
    finally:
        os.kill(first.pid, signal.SIGCONT)
    lines = other.stderr.strip().splitlines()
    assert other.returncode == 2 and len(lines) == 1, other.stderr
    assert f"another zmpjax run (pid {first.pid}) is writing" in lines[0]
    assert before <= set(out.glob("part-*.parquet"))  # the second run deleted nothing
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err.decode()
    pd.testing.assert_frame_equal(load(out), reference)
