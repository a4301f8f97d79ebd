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


def test_batch_max_is_the_batch_largest_only_under_the_engine_vmap():
    from zmpjax.batching import batch_max

    x = jnp.array([1.0, 5.0, 3.0, 2.0, 4.0])
    for tile, shards in ((None, 1), (2, 1)):
        got = jax.jit(tiled_vmap(batch_max, tile, shards))(x)
        # the largest over the vmapped configurations (a tile's, with tiles: its own)
        want = [5.0] * 5 if tile is None else [5.0, 5.0, 3.0, 3.0, 4.0]
        np.testing.assert_array_equal(np.asarray(got), want)
    np.testing.assert_array_equal(np.asarray(jax.vmap(batch_max)(x)), np.asarray(x))
    assert float(batch_max(jnp.float64(2.5))) == 2.5


@pytest.mark.slow
def test_cart_loop_ending_at_the_batch_latest_equals_the_full_scan():
    # runs whose checked samples end at different samples (end_index per configuration):
    # the loop that stops after the batch's latest end gives, bit for bit, the summaries
    # of the recorded scan over every sample (zmpjax.sim.cart.rollout), on the walking
    # test's own plan (its law and reference)
    from zmpjax.scenarios import get_scenario
    from zmpjax.sim.cart import CONTROLLERS, Pushes, rollout
    from zmpjax.sim.planes import sagittal_plane
    from zmpjax.sim.push_test import push_plan, push_static_sizes

    sc = get_scenario("cart_walking")
    cols = sc.columns({"n_steps": 1}, n=1)
    p = sc.make_params({k: v[0] for k, v in cols.items()}, push_static_sizes(cols))
    pattern_on, r, _ = sagittal_plane(p)
    plan = push_plan(p, pattern_on, r)
    x0 = (plan.ref[0, 0], plan.ref[0, 1])
    dv = plan.impulse / p.model.mass

    def run(end, record):
        kicks = Pushes(jnp.array([0.0, dv, -dv]), jnp.array([-1, 300, 700]), end)
        law = CONTROLLERS["combined"]
        out = rollout(law, plan.law, p.model, plan.h, x0, plan.reference, kicks, record)
        return out.min_margin, out.limit_time, out.x_end, out.x_dot_end

    ends = jnp.array([650, plan.end_index, 1200, 200])
    fast = jax.jit(tiled_vmap(lambda e: run(e, False), None))(ends)
    full = jax.jit(jax.vmap(lambda e: run(e, True)))(ends)
    for a, b in zip(fast, full):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    assert np.any(np.asarray(full[1]) > 0)  # the ZMP-limit force acted: a real test
