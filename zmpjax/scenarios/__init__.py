"""The registered sweepable scenarios: one module per scenario, found here by name.

Every module of this package except :mod:`~zmpjax.scenarios.base` is a scenario
file that registers itself (``SCENARIO = register(Scenario(...))``); importing
the package imports them all, so adding a scenario is adding one file.
"""

from __future__ import annotations

import difflib
import importlib
import pkgutil

from zmpjax.scenarios.base import _REGISTRY, Param, Scenario, register

__all__ = ["Param", "Scenario", "get_scenario", "register", "scenario_names"]

for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module != "base":
        importlib.import_module(f"{__name__}.{_module}")


def get_scenario(name: str) -> Scenario:
    """The registered scenario ``name``; KeyError naming the known ones (and a close match)."""
    if name not in _REGISTRY:
        close = difflib.get_close_matches(name, list(_REGISTRY), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise KeyError(f"unknown scenario {name!r}{hint}; known: {', '.join(sorted(_REGISTRY))}")
    return _REGISTRY[name]


def scenario_names() -> list[str]:
    """Names of every registered scenario, sorted."""
    return sorted(_REGISTRY)
