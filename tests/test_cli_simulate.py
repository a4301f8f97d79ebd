"""``zmpjax simulate --scenario NAME`` (issue 29 point 4): any scenario with a record mode, one
configuration, its recorded arrays and scalars written and printed."""

from __future__ import annotations

import json

import numpy as np
import pytest

from zmpjax import cli


def _run(tmp_path, *args):
    return cli.main(["simulate", "--scenario", "four_link_impulse", "--out", str(tmp_path), *args])


def test_simulate_writes_the_record_of_a_four_link_push(tmp_path, capsys):
    out = {}
    for p in (5.0, 10.0):
        d = tmp_path / str(p)
        assert _run(d, "--set", "sim_time=0.2", "--set", f"impulse={p}") == 0
        rec = np.load(d / "four_link_impulse_record.npz")
        metrics = json.loads((d / "four_link_impulse_metrics.json").read_text())
        # the --set values reach the run: 0.2 s at the 1 ms RK4 step
        np.testing.assert_array_equal(rec["t"], np.arange(200) * 0.001)
        assert rec["q"].shape == (200, 4) and rec["com"].shape == (200, 2)
        # the scalars are the record's own, and agree with its time series
        assert metrics["zmp_min"] == rec["zmp"].min() and metrics["zmp_max"] == rec["zmp"].max()
        assert set(metrics) >= {"stable", "zmp_margin", "failure_time", "com_end_x"}
        out[p] = rec["zmp"]
    # a forward push on the torso CoM moves the ZMP forward, more for the larger push
    assert out[10.0].max() > out[5.0].max() > 0.07
    printed = capsys.readouterr().out
    assert "zmp_margin" in printed and "four_link_impulse_record.npz" in printed


@pytest.mark.parametrize(
    "args, message",
    [
        (["--scenario", "four_link_max_impulse"], "has no record mode; these have one: "),
        (["--scenario", "four_link_impulse", "--set", "impulse_size=3"], "unknown parameter"),
        (["--scenario", "cart_walking"], "needs a CONFIG file"),
        (["--scenario", "no_such_scenario"], "no_such_scenario"),
    ],
)
def test_simulate_errors_are_one_line(tmp_path, capsys, args, message):
    assert cli.main(["simulate", *args, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def test_a_bad_set_key_is_blamed_on_the_set_not_on_the_config(tmp_path, capsys):
    """Issue 31 item 9: ``simulate CONFIG --set com_heigth=0.5`` named CONFIG as the culprit;
    the one line names the ``--set`` that was given, and a bad key in the file names the file."""
    config = "configs/atlas_cart.yaml"
    argv = ["simulate", config, "--set", "com_heigth=0.5", "--out", str(tmp_path)]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--set com_heigth=0.5: unknown parameter 'com_heigth'" in err[0]
    assert "atlas_cart.yaml" not in err[0] and "did you mean 'com_height'" in err[0]
    bad = tmp_path / "mine.yaml"
    bad.write_text("com_heigth: 0.5\n")
    assert cli.main(["simulate", str(bad), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"zmpjax simulate: error: {bad}: unknown"), err


def test_a_category_metric_is_printed_by_its_name(tmp_path, capsys, monkeypatch):
    """Issue 31 item 9: ``simulate`` printed ``failure_mode: 2``; it prints the mode's name
    (the metrics file keeps the code, as datasets do)."""
    from zmpjax.cli import simulate
    from zmpjax.sim.push_test import FAILURE_MODES

    code = len(FAILURE_MODES) - 1
    monkeypatch.setattr(
        simulate, "simulate_record", lambda *a: {"stable": 0.0, "failure_mode": float(code)}
    )
    assert cli.main(["simulate", "--scenario", "cart_frontal", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert f"failure_mode: {FAILURE_MODES[code]}" in [s.strip() for s in lines], lines
