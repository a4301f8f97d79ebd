"""Regression and stress tests of the XLA:CPU hang (issue 14, NOTES "XLA:CPU hang").

Batched LAPACK custom calls (``jnp.linalg.cholesky`` …) inside a ``lax.scan``, vmapped
and sharded over 2 CPU devices, never returned (0 % CPU) with jax/jaxlib 0.10.2
(``../shared/repro/batched_cholesky_two_cpu_devices.py``). The QP solver's linear
algebra (zmpjax.control.qp.linalg) calls LAPACK on one matrix at a time (a
``lax.map`` over the lanes), which jaxlib runs inline, never on its thread pool. Each case runs in a subprocess with 2
CPU devices under a watchdog timeout, so a hang fails the test instead of stalling CI.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
WATCHDOG_S = 420  # a run takes ~1-2 min on 2 idle cores (compiles included)


def run_two_devices(code: str, tmp_path: Path | None = None) -> str:
    env = dict(os.environ)
    env["XLA_FLAGS"] = env.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=2"
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    try:
        out = subprocess.run(
            [sys.executable, "-c", textwrap.dedent(code)],
            env=env,
            cwd=tmp_path or ROOT,
            capture_output=True,
            text=True,
            timeout=WATCHDOG_S,
        )
    except subprocess.TimeoutExpired as e:
        raise AssertionError(f"hung: no result within {WATCHDOG_S} s on 2 CPU devices") from e
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


@pytest.mark.spawns
def test_batched_cholesky_in_scan_on_two_devices():
    """The 25-line reproduction with the solver's Cholesky in place of jnp.linalg's, and
    the whole QP solve in the same loop."""
    out = run_two_devices(
        """
        import jax
        jax.config.update("jax_enable_x64", True)
        import jax.numpy as jnp, numpy as np
        from jax.sharding import NamedSharding, PartitionSpec as P
        from zmpjax.control import qp
        assert jax.device_count() == 2
        B, n, steps = 64, 60, 200
        mesh = jax.sharding.Mesh(np.array(jax.devices()), ("b",))
        rng = np.random.default_rng(0)
        L = rng.standard_normal((B, n, n)); K = L @ L.transpose(0, 2, 1) / n + np.eye(n)
        K = jax.device_put(jnp.asarray(K), NamedSharding(mesh, P("b")))
        chol = jax.vmap(lambda A: qp.linalg.cholesky(A)[0])
        def body(c, _):
            x = chol(c + 1e-3 * jnp.eye(n))
            return c + 1e-6 * (x @ x.transpose(0, 2, 1)), None
        f = jax.jit(lambda K: jax.lax.scan(body, K, None, length=steps)[0])
        out = np.asarray(f(K))
        ref = np.linalg.cholesky(np.asarray(K) + 1e-3 * np.eye(n))
        one = np.asarray(chol(jnp.asarray(np.asarray(K)) + 1e-3 * jnp.eye(n)))
        assert np.all(np.isfinite(out)) and np.allclose(one, ref, atol=1e-10)
        G = jnp.asarray(rng.standard_normal((B, 30, n)))
        def qps(c, _):
            r = jax.vmap(lambda P, G: qp.solve(P, jnp.ones(n), G, -0.1 * jnp.ones(30)))(c, G)
            return c, r.converged
        _, ok = jax.jit(lambda K: jax.lax.scan(qps, K, None, length=20))(K)
        assert bool(np.all(np.asarray(ok)))
        print("ok")
        """
    )
    assert "ok" in out


@pytest.mark.spawns
def test_native_qp_kernel_in_scan_sharded_over_two_devices():
    """The compiled backend (one FFI kernel per batch, no thread pool) in the same loop,
    each device running its half of the batch (shard_map as zmpjax.batching calls it), three
    times; its answers equal the dual backend's."""
    out = run_two_devices(
        """
        import jax
        jax.config.update("jax_enable_x64", True)
        import jax.numpy as jnp, numpy as np
        from jax.sharding import PartitionSpec as P
        from zmpjax.control import qp
        assert jax.device_count() == 2
        B, n, p, steps = 64, 60, 30, 200
        mesh = jax.sharding.Mesh(np.array(jax.devices()), ("b",))
        rng = np.random.default_rng(0)
        A = rng.standard_normal((B, n, n))
        K = jnp.asarray(A @ A.transpose(0, 2, 1) / n + np.eye(n))
        G = jnp.asarray(rng.standard_normal((B, p, n)))
        def run(backend):
            def lanes(K, G):
                def body(lam, i):
                    q = jnp.ones(n) * jnp.sin(0.05 * i)
                    r = jax.vmap(lambda P, G, l: qp.solve(P, q, G, -0.1 * jnp.ones(p), l,
                                                          backend=backend))(K, G, lam)
                    return jnp.where(r.converged[:, None], r.lam, lam), (r.x, r.converged)
                return jax.lax.scan(body, jnp.zeros((K.shape[0], p)), jnp.arange(steps))[1]
            f = jax.jit(jax.shard_map(lanes, mesh=mesh, in_specs=(P("b"), P("b")),
                                      out_specs=(P(None, "b"), P(None, "b")), check_vma=False))
            return [np.asarray(a) for a in f(K, G)]
        for _ in range(3):
            x, ok = run("native")
        xd, okd = run("dual")
        assert ok.all() and okd.all()
        assert np.max(np.abs(x - xd)) <= 1e-9 * (1 + np.max(np.abs(xd)))
        print("ok")
        """
    )
    assert "ok" in out


@pytest.mark.spawns
def test_mpc_and_generator_sweeps_sharded_over_two_devices_repeatedly(tmp_path):
    """The four-link MPC basin and the QP-generator walking sweep, sharded over both
    devices, three times each. (A chunk of 16 QP-generator configurations hung in the
    batched LAPACK QR of predictive_problem until it became plain XLA; 4 did not.)"""
    (tmp_path / "mpc.yaml").write_text(
        "name: hang_mpc\nscenario: four_link_basin\n"
        "fixed: {controller: mpc, com_height: 0.7, sim_time: 0.4}\n"
        "grid:\n  x0: {linspace: [-0.1, 0.1, 8]}\n  v0: {linspace: [-0.5, 0.5, 8]}\nchunk: 64\n"
    )
    (tmp_path / "gen.yaml").write_text(
        "name: hang_gen\nscenario: cart_walking\n"
        f"config: {ROOT / 'configs' / 'atlas_cart.yaml'}\n"
        "fixed: {preview_T: 0.05, sim_substeps: 10, step_time: 1.0, predictive_horizon: 1.6,\n"
        "        zmp_bound_margin: 0.02, generator: predictive_constrained, n_steps: 2,\n"
        "        accel_step_time: 1.5, stop_step_time: 1.5, settle_time: 2.0}\n"
        "grid:\n  step_size: {values: [0.1, 0.2, 0.3, 0.4]}\n"
        "  double_support: {values: [0.2, 0.4, 0.6, 0.8]}\nchunk: 16\n"
    )
    out = run_two_devices(
        """
        import jax
        from zmpjax.cli import main
        assert jax.device_count() == 2
        for i in range(3):  # compiled once per sweep (the engine's cache), run three times
            for name in ("mpc", "gen"):
                rc = main(["sweep", f"{name}.yaml", "--out", f"out_{name}_{i}", "--quiet"])
                assert rc in (0, None), rc
        print("ok")
        """,
        tmp_path,
    )
    assert "ok" in out
    import pyarrow.dataset as ds

    for name, rows in (("mpc", 64), ("gen", 16)):
        tables = [
            ds.dataset(sorted((tmp_path / f"out_{name}_{i}").rglob("*.parquet"))).to_table()
            for i in range(3)
        ]
        assert all(t.num_rows == rows for t in tables)
