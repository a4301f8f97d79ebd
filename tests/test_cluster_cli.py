"""The README's cluster commands, run as written on localhost.

The three command lines under ``<!-- cluster-commands`` in README.md are read
from the README itself and started as separate processes, as a user would in
three terminals: a ``dask scheduler``, a ``dask worker`` with two worker
processes, and ``zmpjax sweep ... --scheduler tcp://...``. Only the host
(``HEAD`` -> 127.0.0.1), the port (a free one) and the sweep file and output
folder (a small cart_walking grid with a category axis, 6 chunks) are
substituted. The dataset must equal the in-process run of the same file:
verdicts, categories and integers exactly, floats to 1e-12 (batch layouts
differ: NOTES.md), computed by both workers, and the workers must have
written the shared compilation cache. ``dask`` and ``zmpjax`` are the test
environment's console scripts (its ``bin/``), so the test passes with the
virtualenv not activated (CI runs its python by path).
"""

from __future__ import annotations

import json
import os
import re
import shlex
import signal
import socket
import subprocess
import sysconfig
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from zmpjax.sweep import engine
from zmpjax.sweep.storage import load

ROOT = Path(__file__).resolve().parents[1]
SWEEP = {
    "name": "cluster_cli",
    "scenario": "cart_walking",
    "config": str(ROOT / "configs" / "atlas_cart.yaml"),
    "fixed": dict(
        n_steps=1, accel_step_time=0.0, stop_step_time=0.0, settle_time=1.0, impulse_every=0.1
    ),
    "grid": {
        "com_height": {"values": [0.6, 0.8]},
        "step_size": {"values": [0.2, 0.3]},
        "double_support": {"values": [0.3, 0.5]},
        "zmp_limit_region": {"values": ["support", "stance"]},
    },
    "chunk": 3,
}


def readme_commands() -> list[list[str]]:
    """The command lines of the README's cluster block (comments dropped)."""
    text = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- cluster-commands.*?-->\n```bash\n(.*?)```", text, re.S)
    assert block, "README.md has no cluster-commands block"
    return [shlex.split(line, comments=True) for line in block.group(1).splitlines() if line]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def substitute(argv: list[str], port: int, sweep: Path, out: Path) -> list[str]:
    argv = [a.replace("HEAD", "127.0.0.1").replace("8786", str(port)) for a in argv]
    if argv[:2] == ["zmpjax", "sweep"]:
        argv[2] = str(sweep)
        argv[argv.index("--out") + 1] = str(out)
    return [console_script(argv[0]), *argv[1:]]


def console_script(name: str) -> str:
    """The console script ``name`` of the environment running the tests (its ``bin/``,
    next to ``sys.executable`` in a virtualenv): the one a user with that environment
    activated runs, found without the environment's ``bin/`` on PATH."""
    exe = Path(sysconfig.get_path("scripts")) / name
    assert exe.is_file(), f"{exe} is missing (pip install -e '.[dev]')"
    return str(exe)


def wait_for_workers(address: str, n: int, timeout: float = 90) -> None:
    from distributed import Client

    t0 = time.monotonic()
    while True:
        try:
            with Client(address, timeout=5) as c:
                c.wait_for_workers(n, timeout=max(timeout - (time.monotonic() - t0), 1))
                return
        except OSError:
            if time.monotonic() - t0 > timeout:
                raise
            time.sleep(0.5)


def stop(proc: subprocess.Popen) -> None:
    """End a process group this test started (by its id), then reap it."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.mark.spawns
def test_readme_cluster_commands_on_localhost(tmp_path):
    scheduler, worker, sweep_cmd = readme_commands()
    assert scheduler[:2] == ["dask", "scheduler"] and worker[:2] == ["dask", "worker"]
    assert sweep_cmd[:2] == ["zmpjax", "sweep"] and "--scheduler" in sweep_cmd
    sweep = tmp_path / "cluster_cli.yaml"
    sweep.write_text(yaml.safe_dump(SWEEP))
    port, out, cache = free_port(), tmp_path / "dask", tmp_path / "cache"
    env = {**os.environ, "ZMPJAX_COMPILATION_CACHE": str(cache)}
    procs, logs = [], []
    try:
        for argv in (scheduler, worker):
            logs.append((tmp_path / f"{argv[1]}.log").open("w"))
            procs.append(
                subprocess.Popen(
                    substitute(argv, port, sweep, out),
                    env=env,
                    stdout=subprocess.DEVNULL,
                    stderr=logs[-1],
                    start_new_session=True,
                )
            )
            if argv is scheduler:
                time.sleep(1.0)
        wait_for_workers(f"tcp://127.0.0.1:{port}", 2)
        run = subprocess.run(
            substitute(sweep_cmd, port, sweep, out),
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
    finally:
        for p in reversed(procs):
            stop(p)
        for f in logs:
            f.close()
    assert run.returncode == 0, run.stderr[-2000:]
    assert "16/16 configurations (6/6 chunks), complete" in run.stdout
    m = json.loads((out / "manifest.json").read_text())
    assert m["runs"][-1]["backend"] == "dask"
    assert len({c["worker"] for c in m["chunks"]}) == 2  # both worker processes computed
    assert any(cache.rglob("*-cache")), "the workers wrote no compilation cache entries"

    local = load(engine.run_sweep(sweep, tmp_path / "local"))
    got = load(out)
    assert len(got) == 16 and list(got.columns) == list(local.columns)
    floats = [c for c in local.columns if local[c].dtype.kind == "f"]
    for c in floats:
        np.testing.assert_allclose(got[c], local[c], rtol=0, atol=1e-12, err_msg=c)
    pd.testing.assert_frame_equal(got.drop(columns=floats), local.drop(columns=floats))
