"""Batching a per-configuration function: ``vmap`` over cache-sized tiles.

A vmapped time loop carries its whole batch through every step; once that
state no longer fits in the core's cache (cart_walking: above ~64
configurations × 363 runs per core) each step streams it from memory, and
the per-configuration cost grows with the batch (benchmarks/RESULTS.md).
:func:`tiled_vmap` keeps the batch semantics of ``jax.vmap`` but runs the
batch as a ``lax.map`` over tiles of ``tile`` configurations, each tile a
``vmap``, so every batch size runs at the small-batch rate. With ``shards``
> 1 (the batch sharded over that many devices along its leading axis) the
tiles are laid out as (shards, tiles per shard, tile) so that each device
maps over its own tiles.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp


def tiled_vmap(fn: Callable[[Any], Any], tile: int | None, shards: int = 1) -> Callable[[Any], Any]:
    """``jax.vmap(fn)`` evaluated tile by tile (module docstring); ``tile`` None: plain vmap.

    The batch is padded (by repeating its last configuration) to a multiple of
    ``shards × tile`` and the padding dropped from the result.
    """
    if tile is None or tile < 1:
        return jax.vmap(fn)
    if shards < 1:
        raise ValueError(f"shards must be >= 1, got {shards}")

    def run(params: Any) -> Any:
        n = jax.tree.leaves(params)[0].shape[0]
        if n <= tile * shards:
            return jax.vmap(fn)(params)
        per_shard = math.ceil(n / (tile * shards))
        padded = shards * per_shard * tile

        def split(x: Any) -> Any:
            if padded > n:
                x = jnp.concatenate([x, jnp.repeat(x[-1:], padded - n, axis=0)])
            return x.reshape(shards, per_shard, tile, *x.shape[1:])

        def over_tiles(shard: Any) -> Any:
            return jax.lax.map(jax.vmap(fn), shard)

        out = jax.vmap(over_tiles)(jax.tree.map(split, params))
        return jax.tree.map(lambda y: y.reshape(padded, *y.shape[3:])[:n], out)

    return run
