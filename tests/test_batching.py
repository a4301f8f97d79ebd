"""tiled_vmap: the batch semantics of vmap, whatever the tile, padding and shard layout."""

import os
import subprocess
import sys
import textwrap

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


def _check(n, tile, shards):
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


@pytest.mark.parametrize("n, tile", [(37, 8), (5, 8), (64, 64), (9, None)])
def test_equals_vmap(n, tile):
    _check(n, tile, 1)


@pytest.mark.spawns
def test_sharded_equals_vmap():
    """Over 2 and 3 CPU devices (shard_map), batches that do not divide evenly; in a
    subprocess, which can choose its device count."""
    code = textwrap.dedent(
        """
        import jax
        jax.config.update("jax_num_cpu_devices", 3)
        import zmpjax
        from tests.test_batching import _check
        for n, tile, shards in [(37, 8, 2), (64, 16, 2), (9, 4, 3), (7, None, 3), (2, 4, 2)]:
            _check(n, tile, shards)
        print("ok")
        """
    )
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = {**os.environ, "PYTHONPATH": root}
    r = subprocess.run(
        [sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr[-3000:]


def test_no_tile_is_plain_vmap_and_bad_shards_raise():
    assert tiled_vmap(damped, None).__name__ == jax.vmap(damped).__name__
    with pytest.raises(ValueError, match="shards"):
        tiled_vmap(damped, 4, 0)
    with pytest.raises(ValueError, match="local devices"):
        tiled_vmap(damped, 4, jax.local_device_count() + 1)
