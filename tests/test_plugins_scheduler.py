"""Plug-ins on a real Dask cluster through ``zmpjax sweep --scheduler`` (issue 28, point 2).

Not a LocalCluster: the test starts a ``dask-scheduler`` and a ``dask-worker`` (two
worker processes) as separate processes (``python -m distributed.cli.dask_scheduler``
with this test's interpreter, as tests/test_cluster_cli.py starts the README's
commands), and sweeps the example plug-in folder (``examples/plugin``, copied outside
the repository) with the CLI as a user would: ``zmpjax sweep FILE --scheduler
tcp://...``. The workers know nothing of the plug-in (their working folder and
``PYTHONPATH`` do not hold it): the file plug-in's text travels with the sweep, and the
dataset equals the in-process run of the same file, every column exactly (the example
is one chunk per static group: the same batch layout on a worker as here). The example
swept is the generator plug-in (``sweep_follow.yaml``: the ZMP-following generator on
``cart_walking``); tests/test_plugins.py sweeps the controller one on a LocalCluster. A module
plug-in the CLI's process imports (on its ``PYTHONPATH``) but the workers cannot fails
in one line naming the module and the worker.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from test_cluster_cli import stop, wait_for_workers

from zmpjax.control.registry import CONTROLLERS, GENERATORS
from zmpjax.sweep import engine
from zmpjax.sweep.storage import load

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "plugin"
LAB_MODULE = (  # a module plug-in: a zero-torque controller registered on import
    "from zmpjax.control.registry import ControllerSpec, register_controller\n"
    "def step(ctrl, cs, x, ref):\n    return 0.0 * x[0], cs, ()\n"
    "register_controller(ControllerSpec('lab_pd', lambda c, x0: (), step, lambda i: 0))\n"
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.spawns
def test_plugins_on_dask_scheduler_and_workers_via_the_cli(tmp_path):
    folder = tmp_path / "elsewhere" / "plugin"
    shutil.copytree(EXAMPLE, folder)
    work = tmp_path / "workers"  # the workers' folder: no plug-in in it
    work.mkdir()
    lab = tmp_path / "lab"  # the module plug-in: on the CLI's path only
    lab.mkdir()
    (lab / "lab_only_here.py").write_text(LAB_MODULE)
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    cache = tmp_path / "cache"
    base = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    base["ZMPJAX_COMPILATION_CACHE"] = str(cache)
    py = sys.executable
    commands = (
        [py, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port",
         str(port), "--dashboard-address", ":0"],
        [py, "-m", "distributed.cli.dask_worker", address, "--nworkers", "2", "--nthreads",
         "1", "--dashboard-address", ":0", "--local-directory", str(work)],
    )  # fmt: skip
    sweep_file = folder / "sweep_follow.yaml"  # the generator plug-in (test_plugins: the PD)
    bad_file = folder / "lab.yaml"
    bad_file.write_text(
        "name: lab\nscenario: four_link_impulse\nplugins: [lab_only_here]\n"
        "fixed: {sim_time: 0.3, impulse: 5.0}\ngrid:\n  controller: {values: [lab_pd, mfc]}\n"
    )
    procs, logs = [], []
    try:
        for argv in commands:
            logs.append((tmp_path / f"{argv[2].rsplit('.', 1)[-1]}.log").open("w"))
            procs.append(
                subprocess.Popen(
                    argv, cwd=work, env=base, stdout=subprocess.DEVNULL, stderr=logs[-1],
                    start_new_session=True,
                )
            )  # fmt: skip
            if len(procs) == 1:
                time.sleep(1.0)
        wait_for_workers(address, 2)
        cli = [py, "-m", "zmpjax.cli", "sweep"]
        there = tmp_path / "there"
        run = subprocess.run(
            [*cli, str(sweep_file), "--out", str(there), "--scheduler", address, "--quiet"],
            cwd=tmp_path, env=base, capture_output=True, text=True, timeout=240,
        )  # fmt: skip
        assert run.returncode == 0, run.stderr[-2000:]
        bad = subprocess.run(
            [*cli, str(bad_file), "--out", str(tmp_path / "bad"), "--scheduler", address],
            cwd=tmp_path, env={**base, "PYTHONPATH": str(lab)}, capture_output=True,
            text=True, timeout=120,
        )  # fmt: skip
    finally:
        for p in reversed(procs):
            stop(p)
        for f in logs:
            f.close()

    m = json.loads((there / "manifest.json").read_text())
    assert m["runs"][-1]["backend"] == "dask"
    assert {c["worker"] for c in m["chunks"]} != {"local"}  # computed on the workers
    try:
        here = load(engine.run_sweep(sweep_file, tmp_path / "here")).sort_values("config_id")
    finally:
        for reg, name in ((CONTROLLERS, "joint_pd"), (GENERATORS, "zmp_follow")):
            if name in reg:
                reg.unregister(name)
    got = load(there).sort_values("config_id")
    assert len(got) == 4 and set(got.generator.astype(str)) == {"zmp_follow", "preview"}
    assert got[got.generator == "zmp_follow"].planned_zmp_error.nunique() == 2  # its rate acts
    pd.testing.assert_frame_equal(got.reset_index(drop=True), here.reset_index(drop=True))

    assert bad.returncode == 2, (bad.returncode, bad.stderr[-2000:])
    err = bad.stderr.strip()
    assert "\n" not in err, err
    assert "module 'lab_only_here' is not importable on worker" in err, err
