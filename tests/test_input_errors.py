"""Input that would silently give a different study is a one-line error (issue 13)."""

import pytest

from zmpjax import cli
from zmpjax.config import ConfigError
from zmpjax.sweep.schema import load_sweep

HEAD = "name: t\nscenario: cart_walking\n"


@pytest.mark.parametrize(
    "body, message",
    [
        (
            "grid:\n  com_height: {values: [0.8, 0.8]}\n",
            r"grid\.com_height\.values: 0\.8 is given twice",
        ),
        (
            "grid:\n  n_steps: {values: [2, 3, 2]}\n",
            r"grid\.n_steps\.values: 2 is given twice \(entries 0 and 2\)",
        ),
        (
            "grid:\n  com_height: {values: [0.8]}\nzip:\n  - {step_size: [0.2, 0.3, 0.2], step_time: [1.0, 1.0, 1.0]}\n",
            r"zip\[0\]: \{'step_size': 0\.2, 'step_time': 1\.0\} is given twice",
        ),
        (
            "grid:\n  com_height: {values: [0.7]}\n  com_height: {values: [0.8]}\n",
            r"'com_height' given twice",
        ),
        ("grid:\n  preview_R: {values: [1e-6, 3e-3]}\n", None),  # exponent floats are numbers
    ],
)
def test_repeated_values_and_keys(tmp_path, body, message):
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + body)
    if message is None:
        sweep = load_sweep(path)
        assert sweep.scenario.name == "cart_walking"
        return
    with pytest.raises(ConfigError, match=message) as err:
        load_sweep(path)
    assert "\n" not in str(err.value) and str(path) in str(err.value)


def test_distinct_pairs_in_a_zip_are_fine(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        HEAD
        + "grid:\n  com_height: {values: [0.8]}\nzip:\n  - {step_size: [0.2, 0.2], step_time: [1.0, 0.8]}\n"
    )
    assert load_sweep(path).size == 2


@pytest.mark.parametrize(
    "setting, message",
    [
        ("com_height=[0.7,0.8]", "one value expected"),
        ("com_height=[0.8", "malformed YAML"),
        ("com_height: 0.8", "expected KEY=VALUE"),
    ],
)
def test_simulate_set_is_one_value_or_one_line(capsys, setting, message):
    rc = cli.main(["simulate", "configs/fig_2_9b.yaml", "--set", setting])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and message in err[0], err


@pytest.mark.parametrize(
    "body, message",
    [
        (
            "grid:\n  com_height: {range: [0.6, .inf, 0.1]}\n",
            r"range: start, stop and step must be finite",
        ),
        (
            "grid:\n  com_height: {linspace: [0.6, .nan, 3]}\n",
            r"linspace: start, stop and n must be finite",
        ),
        (
            "fixed:\n  n_steps: 12345678901234567890123\ngrid:\n  com_height: {values: [0.8]}\n",
            r"fixed\.n_steps: a value is too large; n_steps must be int in \[0, 50\]",
        ),
    ],
)
def test_non_finite_and_huge_numbers_are_one_line(tmp_path, body, message):
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + body)
    with pytest.raises(ConfigError, match=message) as err:
        load_sweep(path)
    assert "\n" not in str(err.value)
