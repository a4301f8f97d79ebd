"""Grid of a sweep -> static groups -> fixed-size chunks of configurations.

The grid is the Cartesian product of the axis groups in file order (a zip
group is one axis); configuration ``config_id`` is the C-order (row-major,
first axis slowest) index into that product. It is the same whatever the
chunk size, the number of devices or workers.

Parameters marked ``static`` (they change shapes or code paths) are grouped:
the *execution order* puts the axis groups holding a static parameter first,
so each combination of static values is one contiguous block of execution
indices and gets one compilation. The axis groups holding a ``length``
parameter (a walk's step times) come next, so that the configurations of one
chunk last about as long: a batch's time loops stop at its latest end
(:func:`zmpjax.sim.cart.rollout`), and a chunk that mixes 0.4 s and 1.5 s steps
would run every walk as long as the longest. A block is cut into chunks of ``chunk``
rows; the last chunk of a block is padded (by repeating its last row) to the
full batch and the padding is masked out when written. Columns are computed
per chunk from the axes (``np.unravel_index``), so memory scales with the
chunk, not the grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from zmpjax.sweep.schema import Sweep


@dataclass(frozen=True)
class Chunk:
    """Rows ``[start, stop)`` of the execution order, all in static block ``block``."""

    index: int
    block: int
    start: int
    stop: int

    @property
    def rows(self) -> int:
        """Valid (unpadded) rows of the chunk."""
        return self.stop - self.start


class Grid:
    """Index arithmetic over a :class:`Sweep`'s axes (see module docstring)."""

    def __init__(self, sweep: Sweep) -> None:
        self.sweep = sweep
        scenario = sweep.scenario
        static = {p.name for p in scenario.params if p.static}
        self.params = scenario.params
        self.groups = sweep.groups
        self.shape = tuple(g.n for g in self.groups)
        self.size = math.prod(self.shape)
        lead = [i for i, g in enumerate(self.groups) if static & set(g.names)]
        self.order = list(sweep.execution_order)
        self.exec_shape = tuple(self.shape[i] for i in self.order)
        self.n_blocks = math.prod(self.shape[i] for i in lead)
        self.block_size = self.size // self.n_blocks
        # the fewest chunks of at most sweep.chunk rows, evened out so the padding of a
        # block's last chunk stays below the number of chunks (a 20-row grid with chunk
        # 512 runs as one 20-row call, not 512)
        per_block = math.ceil(self.block_size / sweep.chunk)
        self.chunk = math.ceil(self.block_size / per_block)
        self.chunks = tuple(
            Chunk(
                index=b * per_block + j,
                block=b,
                start=b * self.block_size + j * self.chunk,
                stop=min(b * self.block_size + (j + 1) * self.chunk, (b + 1) * self.block_size),
            )
            for b in range(self.n_blocks)
            for j in range(per_block)
        )

    def config_ids(self, exec_idx: np.ndarray) -> np.ndarray:
        """Execution indices -> grid indices (``config_id``), int64."""
        multi = np.unravel_index(np.asarray(exec_idx, dtype=np.int64), self.exec_shape)
        orig: list[np.ndarray] = [np.empty(0)] * len(self.groups)
        for k, i in enumerate(self.order):
            orig[i] = multi[k]
        return np.ravel_multi_index(orig, self.shape).astype(np.int64)

    def param_columns(self, config_ids: np.ndarray) -> dict[str, np.ndarray]:
        """Parameter columns of the configurations ``config_ids`` ((n,) int).

        Returns one (n,) array per scenario parameter: swept values picked from
        the axes, constants broadcast (read-only views). Not to be confused with
        :meth:`Scenario.columns`, which builds columns from defaults + overrides.
        """
        config_ids = np.asarray(config_ids, dtype=np.int64)
        multi = np.unravel_index(config_ids, self.shape)
        cols: dict[str, np.ndarray] = {}
        for i, g in enumerate(self.groups):
            for name in g.names:
                cols[name] = g.columns[name][multi[i]]
        n = len(config_ids)
        for p in self.params:
            if p.name not in cols:
                cols[p.name] = np.broadcast_to(np.asarray(self.sweep.constants[p.name]), (n,))
        return cols

    def chunk_ids(self, chunk: Chunk, batch: int | None = None) -> tuple[np.ndarray, int]:
        """``config_id`` of the chunk's rows padded to ``batch`` rows, and the valid row count."""
        batch = batch or self.chunk
        exec_idx = np.minimum(np.arange(chunk.start, chunk.start + batch), chunk.stop - 1)
        return self.config_ids(exec_idx), chunk.rows

    def block_ids(self, block: int) -> np.ndarray:
        """All ``config_id`` of a static block (used once, to plan static sizes)."""
        start = block * self.block_size
        return self.config_ids(np.arange(start, start + self.block_size))
