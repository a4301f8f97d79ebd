"""Base configuration files (``configs/*.yaml``) -> flat parameter defaults.

A config file groups parameters in sections for the reader (``model:``,
``gait:`` ...); the sections carry no meaning, every key is a scenario
parameter name. Errors name the file and the key path.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

DATA = Path(__file__).parent / "data"  # package data: shipped in the wheel (pyproject.toml)
CONFIGS = DATA / "configs"  # the base configs; the checkout's configs/ links here
SWEEPS = DATA / "sweeps"  # the sweep files; the checkout's sweeps/ links here
DEFAULT_CART_CONFIG = CONFIGS / "atlas_cart.yaml"


class ConfigError(ValueError):
    """A config or sweep file is malformed; the message is one line naming file and key."""


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader with two YAML 1.2 fixes: numbers in exponent notation
    without a dot (``1e-6``, ``1E+3``, what Python's ``repr`` writes) are floats, not
    strings, and a key given twice in one mapping is an error instead of the last
    value silently winning."""


_FLOAT_TAG = "tag:yaml.org,2002:float"
_FLOAT = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)
_Loader.yaml_implicit_resolvers = {
    first: [r for r in resolvers if r[0] != _FLOAT_TAG]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(_FLOAT_TAG, _FLOAT, list("-+0123456789."))


def _unique_mapping(loader: _Loader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"key {key!r} given twice (first on line {seen[key] + 1})",
                key_node.start_mark,
            )
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


MAX_NODES = 200_000
"""The most values a YAML document may hold once its aliases are expanded (the largest
sweep file shipped holds ~200): an alias nest (a 544-byte file of nine levels, 387 M
values, issue 31) is refused before anything expands it."""
MAX_ITEMS = 100_000
"""The longest list or mapping a YAML document may hold."""


def _bounded(node: yaml.Node, where: str) -> None:
    """ConfigError naming ``where`` and the key path where the document, aliases expanded,
    holds more than :data:`MAX_NODES` values or a list longer than :data:`MAX_ITEMS`.
    Sizes are counted on the node graph (each shared node once), so the check itself is
    linear in the file."""
    size: dict[int, int] = {}

    def expanded(n: yaml.Node) -> int:
        if id(n) in size:
            return size[id(n)]
        size[id(n)] = MAX_NODES + 1  # a cycle (a recursive alias) is unbounded
        if isinstance(n, yaml.SequenceNode):
            children = n.value
        elif isinstance(n, yaml.MappingNode):
            children = [c for pair in n.value for c in pair]
        else:
            children = []
        if len(children) > MAX_ITEMS:
            raise ConfigError(
                f"{where}: line {n.start_mark.line + 1}: {len(children)} items in one "
                f"{'list' if isinstance(n, yaml.SequenceNode) else 'mapping'}; at most "
                f"{MAX_ITEMS} are allowed"
            )
        total = 1
        for c in children:
            total = min(total + expanded(c), 10 * MAX_NODES)
        size[id(n)] = total
        return total

    if expanded(node) <= MAX_NODES:
        return
    path, n = [], node
    while isinstance(n, yaml.MappingNode):  # down the keys to where the expansion is
        big = [(k, v) for k, v in n.value if expanded(v) > MAX_NODES]
        if not big:
            break
        key, n = big[0]
        path.append(str(getattr(key, "value", "?"))[:40])
    at = ".".join(path) or "the document"
    raise ConfigError(
        f"{where}: {at}: more than {MAX_NODES} values once its aliases are expanded "
        "(an alias nest?); write the values out or use a range"
    )


def parse_yaml(text: str, where: str = "<string>") -> Any:
    """Parse YAML text with the project's loader (:class:`_Loader`); ConfigError naming
    ``where`` (a file, or a command-line option) and the line on malformed input, or the
    key whose aliases expand past :data:`MAX_NODES` values (:func:`_bounded`)."""
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _bounded(node, where)
        return loader.construct_document(node)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" line {mark.line + 1}, column {mark.column + 1}:" if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{where}:{at} malformed YAML: {problem}") from None
    finally:
        loader.dispose()


def read_yaml(path: str | Path) -> Any:
    """The YAML document of a file (every file the CLI reads goes through here)."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{path}: is a directory; expected a YAML file")
    if not path.is_file():
        raise ConfigError(f"{path}: file not found")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(f"{path}: not UTF-8 text (byte {err.start})") from None
    except OSError as err:
        raise ConfigError(f"{path}: cannot read: {err.strerror}") from None
    return parse_yaml(text, str(path))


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
