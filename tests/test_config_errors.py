"""A typo in a base config is an error, not a silently ignored key."""

from pathlib import Path

import pytest

from zmpjax.config import ConfigError
from zmpjax.sweep.schema import load_sweep

REPO = Path(__file__).resolve().parents[1]


def test_unknown_key_in_base_config_names_file_key_and_suggestion(tmp_path):
    text = (
        (REPO / "configs" / "atlas_cart.yaml").read_text().replace("  mass: 88.02", "  mas: 88.02")
    )
    (tmp_path / "base.yaml").write_text(text)
    (tmp_path / "s.yaml").write_text(
        "name: s\nscenario: cart_walking\nconfig: base.yaml\ngrid:\n  com_height: {values: [0.5]}\n"
    )
    with pytest.raises(ConfigError) as info:
        load_sweep(tmp_path / "s.yaml")
    message = str(info.value)
    assert "base.yaml" in message and "mas" in message and "'mass'" in message
    assert "\n" not in message


def test_keys_of_another_scenario_are_allowed():
    # atlas_cart.yaml holds gait keys that cart_single_support does not have
    sweep = load_sweep(REPO / "sweeps" / "fig_2_5.yaml")
    assert sweep.size == 63
