"""Planning a sweep: every configuration checked, static sizes fixed per static block.

:func:`plan` is the step between the validated :class:`~zmpjax.sweep.schema.Sweep`
and execution: it builds the :class:`~zmpjax.sweep.grid.Grid`, runs the
scenario's ``check`` over every configuration (in blocks of ``_CHECK_BLOCK``
rows, so memory stays bounded) and asks the scenario for the static sizes
(time-grid length, number of impulses, ...) that fit every configuration of
each static block. Nothing is traced, compiled or written here; the
:class:`Plan` is what the executor (:mod:`zmpjax.sweep.execute`), the dataset
writer (:mod:`zmpjax.sweep.dataset`) and the Dask backend share.

:func:`slice_rows` decides how many rows one in-process call computes: a sweep
of fewer than :data:`MIN_STEPS` chunks computes each chunk in slices (still
one part per chunk, one compile per static block), so that its progress bar
moves before the whole grid is done.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from zmpjax.config import ConfigError
from zmpjax.sweep.grid import Grid
from zmpjax.sweep.schema import Sweep

_CHECK_BLOCK = 65_536
MIN_STEPS = 8  # progress steps an in-process run shows at least (when slices allow)
MIN_SLICE = 64  # fewest configurations per slice: smaller slices cost speed (RESULTS.md)


@dataclass(frozen=True)
class Plan:
    """A sweep ready to run: its grid and the static sizes of each static block.

    ``statics[b]`` is ``scenario.static_sizes`` of block ``b``'s columns (hashable,
    see :func:`freeze`); it keys the compilation cache.
    """

    sweep: Sweep
    grid: Grid
    statics: tuple[Any, ...]


def plan(sweep: Sweep) -> Plan:
    """Check every configuration (``scenario.check``) and fix the static sizes per block.

    Raises :class:`ConfigError` naming the sweep file for invalid combinations.
    Nothing is traced.
    """
    grid = Grid(sweep)
    scenario = sweep.scenario
    statics = []
    for b in range(grid.n_blocks):
        ids = grid.block_ids(b)
        for s in range(0, len(ids), _CHECK_BLOCK):
            try:
                scenario.check(grid.param_columns(ids[s : s + _CHECK_BLOCK]))
            except ValueError as err:
                raise ConfigError(f"{sweep.path}: grid: {err}") from None
        static = scenario.static_sizes(grid.param_columns(ids))
        hash(freeze(static))  # it keys the compilation cache
        statics.append(static)
    return Plan(sweep, grid, tuple(statics))


def freeze(x: Any) -> Any:
    """Hashable form of a static-sizes value (dicts and lists are accepted too)."""
    if isinstance(x, dict):
        return tuple(sorted((k, freeze(v)) for k, v in x.items()))
    if isinstance(x, (list, tuple)):
        return tuple(freeze(v) for v in x)
    return x


def slice_rows(grid: Grid) -> int:
    """Rows per in-process call: ``grid.chunk``, or for a grid of fewer than
    :data:`MIN_STEPS` chunks the chunk cut into up to ``ceil(MIN_STEPS / chunks)``
    even slices of at least :data:`MIN_SLICE` rows."""
    k = min(math.ceil(MIN_STEPS / len(grid.chunks)), grid.chunk // MIN_SLICE)
    return grid.chunk if k <= 1 else math.ceil(grid.chunk / k)
