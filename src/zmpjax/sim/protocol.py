"""The controller and plant protocols every rollout composes (MJX ``step(m, d) -> d``,
Optax ``init``/``update``).

A **controller** is a pair of pure functions, written for one configuration:

    init(ctrl, x0) -> cstate
    step(ctrl, cstate, x, ref) -> (u, cstate, info)

``ctrl`` is the controller's parameter pytree (gains, tuning; a frozen dataclass),
``cstate`` its internal state (mode, timers, warm starts; ``()`` when stateless),
``x`` the plant state, ``ref`` the reference at this control sample (whatever
the controller needs: a pytree with the reference's leading time axis sliced
off), ``u`` the plant input held until the next control sample and ``info`` a
pytree of per-step diagnostics (e.g. ``converged`` of a QP).

A **plant** step is ``step(params, state, u, dt) -> state`` (the cart's exact
zero-order hold, :func:`zmpjax.models.cart_table.step`; the four-link RK4,
:func:`zmpjax.models.four_link.rk4_step`).

A new four-link controller is one module with ``init`` and ``step`` that registers its
:class:`~zmpjax.control.registry.ControllerSpec` (its parameter group, how it is made
from the sweep's columns, its static checks) with
:func:`zmpjax.control.registry.register_controller`; the cart's controllers are
listed in :data:`zmpjax.sim.cart.CONTROLLERS`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

from jax import Array


class Controller(NamedTuple):
    """A controller as its ``init``/``step`` pair (module docstring)."""

    init: Callable[[Any, Any], Any]
    step: Callable[[Any, Any, Any, Any], tuple[Array, Any, Any]]
