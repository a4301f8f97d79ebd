"""Built-in sweepable scenarios; importing this package registers them."""

from zmpjax.scenarios.base import Param, Scenario, get_scenario, register, scenario_names

__all__ = ["Param", "Scenario", "get_scenario", "register", "scenario_names"]

from zmpjax.scenarios import cart_frontal as _cart_frontal  # noqa: F401  (registers)
from zmpjax.scenarios import cart_single_support as _cart_single_support  # noqa: F401
from zmpjax.scenarios import cart_walking as _cart_walking  # noqa: F401  (registers)
from zmpjax.scenarios import cart_walking_3d as _cart_walking_3d  # noqa: F401  (registers)
from zmpjax.scenarios import four_link_basin as _four_link_basin  # noqa: F401  (registers)
from zmpjax.scenarios import four_link_impulse as _four_link_impulse  # noqa: F401  (registers)
from zmpjax.scenarios import four_link_max_impulse as _four_link_max_impulse  # noqa: F401  (registers)
from zmpjax.scenarios import four_link_tracking as _four_link_tracking  # noqa: F401  (registers)
