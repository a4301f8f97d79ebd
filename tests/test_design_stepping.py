"""``zmpjax design`` with stepping (issue 32 point 4): the settings, the sweep file's
stepping axes (against its YAML read with PyYAML), bad input. The designs themselves
(fixed vs stepping on the same gaits, the verification with stepping, the fronts'
figure) are in tests/test_design.py, beside its fixed-foothold design (one module: the
fixed program compiled once for both)."""

from pathlib import Path

import pytest
import yaml

from zmpjax.cli import main
from zmpjax.config import SWEEPS
from zmpjax.optimize.design_stepping import stepping_config, stepping_from_sweep

ROOT = Path(__file__).parents[1]


def test_length_zero_and_no_steps_are_the_fixed_walk():
    cfg = {"mass": 150.0, "max_steps": 2, "max_step_length": 0.3, "min_step_time": 0.4}
    fixed = {"mass": 150.0}
    assert stepping_config(cfg, 0.0, 1, None) == fixed
    assert stepping_config(cfg, 0.3, 0, None) == fixed
    assert stepping_config(cfg, 0.2, 1, None) == {
        "mass": 150.0, "max_steps": 1, "max_step_length": 0.2, "min_step_time": 0.4,
    }  # fmt: skip
    assert stepping_config(cfg, 0.2, 3, 0.5)["min_step_time"] == 0.5


def test_stepping_axes_of_the_packaged_sweep_file():
    path = SWEEPS / "quick" / "table_2_2_stepping.yaml"
    spec = yaml.safe_load(path.read_text())
    lengths, n = stepping_from_sweep(path)
    steps = spec["grid"]["max_steps"]["values"]
    assert n == max(steps) and lengths == [0.0, spec["fixed"]["max_step_length"]]
    assert stepping_from_sweep(SWEEPS / "quick" / "generator_comparison.yaml") is None


def test_a_swept_step_length_axis_is_read(tmp_path):
    spec = yaml.safe_load((SWEEPS / "quick" / "table_2_2_stepping.yaml").read_text())
    spec["grid"]["max_step_length"] = {"values": [0.2, 0.3]}
    spec["grid"]["max_steps"] = {"values": [2]}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(spec))
    assert stepping_from_sweep(path) == ([0.2, 0.3], 2)
    spec["grid"]["max_steps"] = {"values": [0, 1, 2]}
    path.write_text(yaml.safe_dump(spec))
    argv = ["design", str(path), "--level", "0.5", "--out", str(tmp_path)]
    assert main(argv) == 2  # several max_steps > 0: one line, before any work


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (["--max-step-length", "-0.1"], "--max-step-length -0.1: need 0 <= value <= 2 m"),
        (["--max-step-length", "0,3"], "--max-step-length 3: need 0 <= value <= 2 m"),
        (["--max-step-length", "long"], "expected L[,L...]"),
        (["--max-step-length", ","], "give at least one value"),
        (["--max-step-length", "0.4", "--max-steps", "5"], "--max-steps 5: need an integer 0..4"),
        (["--max-steps", "-1"], "--max-steps -1: need an integer 0..4"),
        (["--min-step-time", "0"], "--min-step-time 0: need 0.01 <= value <= 5 s"),
    ],
)
def test_bad_stepping_input_is_one_line(extra, fragment, capsys, tmp_path):
    argv = ["design", str(ROOT / "configs" / "atlas_cart.yaml"), "--level", "0.9"]
    assert main([*argv, "--out", str(tmp_path), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err, err
    assert not (tmp_path / "gaits.parquet").exists()
