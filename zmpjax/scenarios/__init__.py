"""Built-in sweepable scenarios; importing this package registers them."""

from zmpjax.scenarios.base import Param, Scenario, get_scenario, register, scenario_names

__all__ = ["Param", "Scenario", "get_scenario", "register", "scenario_names"]
