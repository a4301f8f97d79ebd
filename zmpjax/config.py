"""Base configuration files (``configs/*.yaml``) -> flat parameter defaults.

A config file groups parameters in sections for the reader (``model:``,
``gait:`` ...); the sections carry no meaning, every key is a scenario
parameter name. Errors name the file and the key path.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

DATA = Path(__file__).parent / "data"
DEFAULT_CART_CONFIG = DATA / "atlas_cart.yaml"


class ConfigError(ValueError):
    """A config or sweep file is malformed; the message is one line naming file and key."""


def read_yaml(path: str | Path) -> Any:
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: file not found")
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{path}:{where}: malformed YAML: {problem}") from None


def load_config(path: str | Path) -> dict[str, Any]:
    """Flatten a sectioned config file into ``{parameter: value}``."""
    data = read_yaml(path)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(
            f"{path}: top level must be a mapping of sections, got {type(data).__name__}"
        )
    flat: dict[str, Any] = {}
    for section, body in data.items():
        if isinstance(body, dict):
            for key, value in body.items():
                if key in flat:
                    raise ConfigError(f"{path}: {section}.{key}: parameter given twice")
                flat[key] = value
        else:
            flat[section] = body
    return flat


def cart_defaults() -> dict[str, Any]:
    """Parameter defaults of the cart scenarios (thesis Table 2.1)."""
    return load_config(DEFAULT_CART_CONFIG)
