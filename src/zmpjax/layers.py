"""The import layers of zmpjax, lowest first: the one place the order is written.

A module may import modules of its own layer or of a lower one, never of a
higher one, and no two modules may import each other (directly or through a
longer cycle). ``tests/test_layers.py`` checks every module of the package
against this order with ``ast`` (absolute and relative imports, imports inside
functions and under ``TYPE_CHECKING``, ``importlib.import_module("zmpjax...")``
with a literal name).

A module's layer is its first name below ``zmpjax`` (``zmpjax.sweep.engine``
-> ``sweep``; the command line, ``zmpjax/cli/``, one module per verb, is the
``cli`` layer and may wire any floor). A module named ``commands`` or
``*_commands`` anywhere counts as ``cli`` too (the old layout of verbs beside
their room; the package has none left). :data:`TOP` modules (the package root
and the ``four_link`` facade) may import anything; nothing in the package may
import them.
"""

from __future__ import annotations

LAYERS: tuple[tuple[str, ...], ...] = (
    ("constants", "_version", "_signals", "params", "config", "batching", "layers"),
    ("models",),
    ("gait",),
    ("control",),
    ("sim",),
    ("scenarios",),
    ("sweep",),
    ("optimize",),
    ("analysis",),
    ("cli",),
    ("testing",),
)
"""Layers, lowest first; each a tuple of first names below ``zmpjax``."""

TOP: tuple[str, ...] = ("zmpjax", "zmpjax.four_link")
"""Modules above every layer (they re-export the public API)."""


def is_command_module(module: str) -> bool:
    """Whether ``module`` (dotted name) is a CLI verb registration (``cli`` layer)."""
    last = module.rsplit(".", 1)[-1]
    return last == "commands" or last.endswith("_commands")


def layer_of(
    module: str,
    package: str = "zmpjax",
    layers: tuple[tuple[str, ...], ...] = LAYERS,
    top: tuple[str, ...] = TOP,
) -> int:
    """Index into ``layers`` of a dotted module name of ``package``; ``len(layers)`` for
    :data:`TOP` modules. KeyError for a module no layer names."""
    if module in top:
        return len(layers)
    names = {name: i for i, layer in enumerate(layers) for name in layer}
    if is_command_module(module) and "cli" in names:
        return names["cli"]
    first = module.removeprefix(package + ".").split(".", 1)[0]
    if first not in names:
        raise KeyError(f"{module}: in no layer of {package}.layers.LAYERS; add its name there")
    return names[first]
