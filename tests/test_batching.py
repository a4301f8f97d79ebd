"""tiled_vmap: the batch semantics of vmap, whatever the tile, padding and shard layout."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.batching import tiled_vmap


def damped(p):
    """A per-configuration time loop with a pytree input and a dict output."""

    def step(x, _):
        return x * p["decay"] + p["kick"], x

    final, path = jax.lax.scan(step, p["x0"], None, length=50)
    return {"final": final, "peak": jnp.max(jnp.abs(path), axis=0), "n": jnp.sum(path > 0)}


@pytest.mark.parametrize(
    "n, tile, shards", [(37, 8, 1), (37, 8, 2), (64, 16, 2), (5, 8, 1), (9, 4, 3)]
)
def test_equals_vmap(n, tile, shards):
    rng = np.random.default_rng(n)
    params = {
        "decay": jnp.asarray(rng.uniform(0.5, 0.99, n)),
        "kick": jnp.asarray(rng.normal(size=n)),
        "x0": jnp.asarray(rng.normal(size=(n, 3))),
    }
    want = jax.jit(jax.vmap(damped))(params)
    got = jax.jit(tiled_vmap(damped, tile, shards))(params)
    for k in want:
        assert got[k].shape == want[k].shape
        np.testing.assert_allclose(np.asarray(got[k]), np.asarray(want[k]), rtol=1e-13, atol=0)


def test_no_tile_is_plain_vmap_and_bad_shards_raise():
    assert tiled_vmap(damped, None).__name__ == jax.vmap(damped).__name__
    with pytest.raises(ValueError, match="shards"):
        tiled_vmap(damped, 4, 0)
