"""The registered sweepable scenarios: one module per scenario, found here by name.

Every module of this package except :mod:`~zmpjax.scenarios.base` is a scenario
file that registers itself (``SCENARIO = register(Scenario(...))``). :data:`MODULES`
names the module of each scenario, so a scenario's module (and JAX, the simulation
code under it) is imported on its first :func:`get_scenario`, not when the package is
(issue 26); adding a scenario is adding its file and its line there
(``tests/test_startup.py`` checks the table against what the files register).
Scenarios registered from elsewhere (``zmpjax.testing.toy_scenario``) are found too.
"""

from __future__ import annotations

import difflib
import importlib

from zmpjax.scenarios.base import _REGISTRY, Param, Scenario, register

__all__ = ["MODULES", "Param", "Scenario", "get_scenario", "register", "scenario_names"]

MODULES: dict[str, str] = {
    "cart_frontal": "cart_frontal",
    "cart_frontal_robustness": "cart_robustness",
    "cart_single_support": "cart_single_support",
    "cart_walking": "cart_walking",
    "cart_walking_3d": "cart_walking_3d",
    "cart_walking_3d_robustness": "cart_robustness",
    "cart_walking_robustness": "cart_robustness",
    "four_link_basin": "four_link_basin",
    "four_link_impulse": "four_link_impulse",
    "four_link_max_impulse": "four_link_max_impulse",
    "four_link_tracking": "four_link_tracking",
}
"""Scenario name -> the module of this package that registers it."""


def get_scenario(name: str) -> Scenario:
    """The registered scenario ``name`` (its module imported on first use) with the
    registered plug-ins (:meth:`Scenario.extended`); KeyError naming the known ones (and a
    close match); a TypeError for a name that is not a str."""
    if not isinstance(name, str):
        raise TypeError(f"get_scenario: name must be a scenario name (str), got {name!r:.80}")
    if name not in _REGISTRY and name in MODULES:
        importlib.import_module(f"{__name__}.{MODULES[name]}")
    if name not in _REGISTRY:
        known = scenario_names()
        close = difflib.get_close_matches(name, known, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise KeyError(f"unknown scenario {name!r}{hint}; known: {', '.join(known)}")
    return _REGISTRY[name].extended()


def scenario_names() -> list[str]:
    """Names of every scenario, sorted, without importing their modules."""
    return sorted({*MODULES, *_REGISTRY})
