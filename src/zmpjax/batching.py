"""Batching a per-configuration function: ``vmap`` over cache-sized tiles, sharded by device.

A vmapped time loop carries its whole batch through every step; once that
state no longer fits in the core's cache (cart_walking: above ~64
configurations × 363 runs per core) each step streams it from memory, and
the per-configuration cost grows with the batch (benchmarks/RESULTS.md).
:func:`tiled_vmap` keeps the batch semantics of ``jax.vmap`` but runs the
batch as a ``lax.map`` over tiles of ``tile`` configurations, each tile a
``vmap``, so every batch size runs at the small-batch rate.

With ``shards`` > 1 the batch is split over that many local devices by
``jax.shard_map``: each device runs the tiled function on its own block, as
its own program. (A ``vmap`` over a sharded axis, the earlier layout, leaves the
split to XLA's partitioner; a loop over lanes inside the function — the
per-lane LAPACK calls of :mod:`zmpjax.control.qp.linalg` — would then run over
the sharded axis and be gathered onto every device.)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import PartitionSpec


def _pad(params: Any, n: int, padded: int) -> Any:
    """Each leaf (n, ...) padded to (padded, ...) by repeating its last row."""
    if padded == n:
        return params
    return jax.tree.map(
        lambda x: jnp.concatenate([x, jnp.repeat(x[-1:], padded - n, axis=0)]), params
    )


CONFIGS = "configs"  # the name of the engine's vmap axis over configurations


def batch_max(x: Any) -> Any:
    """The largest ``x`` over the configurations of the engine's batch (its vmap axis
    :data:`CONFIGS`, unbatched: the same for every configuration), or ``x`` itself
    outside such a batch. A per-configuration time loop bounded by it has an unbatched
    trip count: vmapped, a loop whose bound differs per configuration selects its
    whole carry at every step (measured: the robustness search ~1.4× slower).
    Only for loop bounds: what the loop computes must not depend on the batch."""
    try:
        return jax.lax.pmax(x, CONFIGS)
    except NameError:  # not under the engine's vmap (a single run, a test's own vmap)
        return x


def _vmap(fn: Callable[[Any], Any]) -> Callable[[Any], Any]:
    return jax.vmap(fn, axis_name=CONFIGS)


def _tiles(fn: Callable[[Any], Any], tile: int | None) -> Callable[[Any], Any]:
    """``vmap(fn)`` as a ``lax.map`` over tiles of ``tile`` lanes (None: plain vmap)."""
    if tile is None or tile < 1:
        return _vmap(fn)

    def run(params: Any) -> Any:
        n = jax.tree.leaves(params)[0].shape[0]
        if n <= tile:
            return _vmap(fn)(params)
        per = math.ceil(n / tile)
        split = jax.tree.map(
            lambda x: x.reshape(per, tile, *x.shape[1:]), _pad(params, n, per * tile)
        )
        out = jax.lax.map(_vmap(fn), split)
        return jax.tree.map(lambda y: y.reshape(per * tile, *y.shape[2:])[:n], out)

    return run


def shard_mesh(shards: int) -> jax.sharding.Mesh:
    """The one-axis (``"batch"``) mesh of the first ``shards`` local devices."""
    devices = jax.local_devices()
    if shards > len(devices):
        raise ValueError(f"shards={shards} but only {len(devices)} local devices")
    return jax.sharding.Mesh(np.array(devices[:shards]), ("batch",))


def tiled_vmap(fn: Callable[[Any], Any], tile: int | None, shards: int = 1) -> Callable[[Any], Any]:
    """``jax.vmap(fn)`` evaluated tile by tile and device by device (module docstring).

    tile: lanes per ``vmap`` (None: the whole block at once); shards: local devices to
    split the batch over (1: none). The batch is padded (by repeating its last
    configuration) to a multiple of ``shards`` and, per device, of ``tile``; the
    padding is dropped from the result.
    """
    if shards < 1:
        raise ValueError(f"shards must be >= 1, got {shards}")
    local = _tiles(fn, tile)
    if shards == 1:
        return local
    mesh = shard_mesh(shards)
    spec = PartitionSpec("batch")
    sharded = jax.shard_map(local, mesh=mesh, in_specs=spec, out_specs=spec, check_vma=False)

    def run(params: Any) -> Any:
        n = jax.tree.leaves(params)[0].shape[0]
        padded = math.ceil(n / shards) * shards
        out = sharded(_pad(params, n, padded))
        return jax.tree.map(lambda y: y[:n], out)

    return run
