"""Four-link MPC run time (issue 6, thesis Table 3.2): one 2 s scenario, batched, QP share.

Scenario: the robot at y_c = 0.7 m pushed on the centre of body (impulses
spread over 5–30 kg m/s across the batch), MPC (N = 15, T_s = 0.02 s, DARE
terminal weight; QP backend ``dual`` (zmpjax.control.qp, warm-started) and ``qpax``
side by side) for 2 s with RK4 at 1 ms
(:func:`zmpjax.sim.four_link.rollout` with the MPC of the controller registry and
the moving-reference windows of :func:`zmpjax.sim.four_link.mpc_window`), jit(vmap) per batch;
compile and execution timed apart. Baseline: the thesis's MATLAB 10.3 s
(tracking) / 14.6 s (disturbance rejection) per scenario, and MFC on the same
scenario in the same process.

Push test (batch 1 only): the same 2 s scenario as the sweeps run it
(:func:`zmpjax.sim.four_link_push.survives`: standing reference, no trace recorded, the
verdict), compile and execution apart.

QP share: the 100 condensed QPs of one run are built and solved apart
(``vmap(build_qp)`` and ``vmap(qp.solve)`` on the batch's states along its
trajectory), so that execution = linearisation/condensing + QP + plant.

Backend ``native`` (``--backends native``): the compiled QP kernel and the compiled
condensing (src/zmpjax/control/mpc_native.cc); batch 1 is its one-problem path. It runs
the build for this CPU (AVX-512 or not, zmpjax.control.qp.native._flags); the builds of
both kinds and of an older commit side by side: benchmarks/bench_native_isa.py.

Batch 1 runs one scenario without vmap (as a user would), once per
``--single-impulses`` value; there qpax's unconstrained-first shortcut
(:func:`zmpjax.control.qp.solve`) skips the interior point whenever the ZMP
limits are inactive (the dual backend does that by itself).

QP table (``--qp-table``): time per solve of sampled MPC QPs (60 variables, 30 rows) and
generator QPs (30 variables, 60 rows) at batch 1 (a ``lax.map`` over the problems, one
at a time, in one call) and 1024 (tiles of 32), for the dual and native backends (cold and warm
started from the previous sample's multipliers), qpax, and quadprog / DAQP called per QP
from Python (what a user would write).

Batches of more than one run are split over ``--devices`` CPU devices (one per core, as
the CLI does) by ``shard_map`` (zmpjax.batching), each device mapping over its tiles.

Usage: python benchmarks/bench_mpc.py [--batches 1 8 64] [--repeats 2] [--single-impulses 5 30]
       [--backends dual qpax] [--qp-table] [--devices 2] [--smoke]
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import os
import time

import jax
import jax.numpy as jnp
import numpy as np

import zmpjax  # noqa: F401  (float64)
from zmpjax.batching import tiled_vmap
from zmpjax.control import mfc, mpc, qp
from zmpjax.models import four_link as fl
from zmpjax.models.poses import reference_pose
from zmpjax.sim.four_link import CONTROLLERS, mpc_window, rollout, sampled
from zmpjax.sim.four_link_push import survives

DT, N_SUB, N = 1e-3, 20, 2000
CTRL = mpc.MPCController(params=fl.DEFAULT)
TILE = 32


def _inputs(batch: int, single_impulse: float = 5.0):
    q_pose = reference_pose(0.7, params=fl.DEFAULT)
    imp = jnp.linspace(5.0, 30.0, batch) if batch > 1 else jnp.array([single_impulse])
    v0 = jax.vmap(lambda p: fl.impulse_velocity(q_pose, p, params=fl.DEFAULT))(imp)
    refs = (jnp.broadcast_to(q_pose, (N, 4)), jnp.zeros((N, 4)), jnp.zeros((N, 4)))
    return q_pose, v0, refs


def _mpc_run(ctrl, x0, refs):
    """The MPC's recorded rollout from ``x0`` over ``refs``: (q, q_dot) at the control
    samples, converged."""
    reference, n_samples = mpc_window(refs, N_SUB, ctrl.horizon, params=fl.DEFAULT)
    run = rollout(
        CONTROLLERS["mpc"],
        ctrl,
        x0,
        reference,
        n_samples,
        N_SUB,
        DT,
        record=True,
        params=fl.DEFAULT,
    )
    return run.trace.q[::N_SUB], run.trace.q_dot[::N_SUB], run.converged


def _time(f, args, repeats):
    t0 = time.perf_counter()
    c = jax.jit(f).lower(*args).compile()
    compile_s = time.perf_counter() - t0
    out = jax.block_until_ready(c(*args))
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(c(*args))
        ts.append(time.perf_counter() - t0)
    return out, compile_s, float(np.median(ts)), float(np.min(ts))  # median, fastest


def run(
    batch: int,
    repeats: int,
    single_impulse: float = 5.0,
    shares: bool = True,
    backend: str = "dual",
    n: int = N,
    relinearise: int = 1,
) -> dict:
    q_pose, v0, refs = _inputs(batch, single_impulse)
    refs = tuple(r[:n] for r in refs)
    shortcut = batch == 1 and backend == "qpax"
    ctrl = dataclasses.replace(
        CTRL,
        tuning=dataclasses.replace(
            CTRL.tuning,
            qp_shortcut=shortcut,
            qp_backend=backend,
            relinearise_every=relinearise,
        ),
    )

    def one_mpc(v):
        return _mpc_run(ctrl, (q_pose, v), refs)

    def one_mfc(v):
        run = rollout(
            CONTROLLERS["mfc"],
            mfc.MFCController(gains=mfc.MFCGains(), params=fl.DEFAULT),
            (q_pose, v),
            sampled(refs),
            n,
            1,
            DT,
            record=True,
            params=fl.DEFAULT,
        )
        return run.q_end

    # batch 1 is one scenario as a user runs it: no vmap, so the QP's unconstrained-first
    # shortcut (zmpjax.control.qp.solve) is a real branch; under vmap both branches run
    # batches run as tiles of TILE lanes (zmpjax.batching): a plain vmap of the MPC rollout
    # over 1024 lanes hung at 0 % CPU (XLA:CPU, jax 0.10.2); 64 lanes ran
    shards = jax.local_device_count()  # --devices: the batch split over them (shard_map)
    lanes = (lambda f: f) if batch == 1 else functools.partial(tiled_vmap, tile=TILE, shards=shards)
    args = (v0[0],) if batch == 1 else (v0,)
    (qs, vs, ok), c_mpc, t_mpc, t_mpc_min = _time(lanes(one_mpc), args, repeats)
    _, c_mfc, t_mfc, _ = _time(lanes(one_mfc), args, repeats)  # the baseline
    t_push = t_push_min = float("nan")
    if batch == 1:  # the push test as the sweeps run it: standing reference, no trace
        push = functools.partial(
            survives, "mpc", ctrl, q_pose, n_steps=n, n_hold=N_SUB, dt=DT, params=fl.DEFAULT
        )
        _, _, t_push, t_push_min = _time(
            lambda p: push(p, joint_tolerance=0.5), (jnp.asarray(single_impulse),), repeats
        )
    if batch == 1:
        qs, vs, ok = qs[None], vs[None], ok[None]
    if not shares:
        nan = float("nan")
        return dict(
            batch=batch,
            compile_mpc=c_mpc,
            mpc_s=t_mpc,
            mpc_per_run=t_mpc / batch,
            compile_mfc=c_mfc,
            mfc_per_run=t_mfc / batch,
            push_s=t_push,
            push_min=t_push_min,
            mpc_min=t_mpc_min / batch,
            build_share=nan,
            qp_share=nan,
            converged=nan,
            all_ok=bool(np.all(ok)),
            shortcut=nan,
        )
    # the run's QPs apart, with the rollout's structure: 100 sequential samples, each a
    # vmapped call over the batch (every lane iterates until the batch's slowest converges)
    qf, vf = jnp.swapaxes(qs, 0, 1), jnp.swapaxes(vs, 0, 1)  # (100, batch, 4)
    if batch == 1:
        qf, vf = qf[:, 0], vf[:, 0]
    # tiled_vmap maps a one-argument function: each lane's arguments travel as one tuple
    one = lanes(lambda ab: mpc.build_qp(CTRL, *ab, q_pose))

    def build(a, b):
        return jax.lax.map(one, (a, b))

    def solve(P, q, G, h):
        solve_one = lanes(lambda d: qp.solve(*d, backend=backend, unconstrained_first=shortcut))
        return jax.lax.map(solve_one, (P, q, G, h))

    data, _, t_build, _ = _time(build, (qf, vf), repeats)
    res, _, t_qp, _ = _time(solve, tuple(data), repeats)
    return dict(
        batch=batch,
        compile_mpc=c_mpc,
        mpc_s=t_mpc,
        mpc_per_run=t_mpc / batch,
        compile_mfc=c_mfc,
        mfc_per_run=t_mfc / batch,
        push_s=t_push,
        push_min=t_push_min,
        mpc_min=t_mpc_min / batch,
        build_share=t_build / t_mpc,
        qp_share=t_qp / t_mpc,
        converged=float(np.mean(res.converged)),
        all_ok=bool(np.all(ok)),
        shortcut=float(np.mean(np.asarray(res.iterations) == 0)),
    )


def sampled_qps(n_runs: int):
    """(60-variable MPC QPs, 30-variable generator QPs), each a tuple (P, q, G, h) with a
    leading axis of n_runs · samples, in the samples' order within each run."""
    q_pose = reference_pose(0.7, params=fl.DEFAULT)
    refs = (jnp.broadcast_to(q_pose, (N, 4)), jnp.zeros((N, 4)), jnp.zeros((N, 4)))
    imp = jnp.linspace(0.0, 40.0, n_runs) * jnp.resize(jnp.array([1.0, -1.0]), n_runs)

    def one(p):
        x0 = (q_pose, fl.impulse_velocity(q_pose, p, params=fl.DEFAULT))
        q, v, _ = _mpc_run(CTRL, x0, refs)
        return jax.vmap(lambda a, b: mpc.build_qp(CTRL, a, b, q_pose))(q, v)

    m = jax.jit(jax.vmap(one))(imp)
    m = tuple(np.asarray(x).reshape(-1, *x.shape[2:]) for x in m)
    from zmpjax.control import predictive as pr

    Ng, n = 30, 100

    def gen(step):
        prob = pr.predictive_problem(0.8, 0.05, 1.0, 1e-3, Ng, None, 9.81)
        k = jnp.arange(n)
        p_ref = step * jnp.floor(jnp.clip(k - 10, 0, None) / 16)
        states, *_ = pr.constrained_reference(prob, p_ref, p_ref - 0.1, p_ref + 0.1, 0.02)
        free = states @ prob.F.T
        Yr = pr.horizon_window(p_ref, Ng)
        Yh, Yl = pr.horizon_window(p_ref + 0.08, Ng), pr.horizon_window(p_ref - 0.08, Ng)
        G = jnp.concatenate([prob.Phi, -prob.Phi])
        return (
            jnp.broadcast_to(prob.H, (n, Ng, Ng)),
            (free - Yr) @ prob.Phi,
            jnp.broadcast_to(G, (n, 2 * Ng, Ng)),
            jnp.concatenate([Yh - free, free - Yl], axis=1),
        )

    g = jax.jit(jax.vmap(gen))(jnp.linspace(0.1, 0.4, n_runs))
    g = tuple(np.asarray(x).reshape(-1, *x.shape[2:]) for x in g)
    return m, g


def _per_solve(f, args, count, repeats=3):
    c = jax.jit(f).lower(*args).compile()
    jax.block_until_ready(c(*args))
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(c(*args))
        ts.append(time.perf_counter() - t0)
    return min(ts) / count


def qp_table(smoke: bool = False) -> None:
    """Time per solve [µs]: dual and native cold / warm, qpax, quadprog and DAQP per QP
    from Python."""
    quadprog = _optional("quadprog", "quadprog (Python loop)")
    daqp = _optional("daqp", "DAQP (Python loop)")
    n_runs = 2 if smoke else 11
    if smoke:  # random problems of the two shapes: no rollout to compile
        rng = np.random.default_rng(0)

        def rand(n, p, k=32):
            A = rng.standard_normal((k, n, n))
            P = A @ A.transpose(0, 2, 1) + np.eye(n)
            return (
                P,
                rng.standard_normal((k, n)),
                rng.standard_normal((k, p, n)),
                rng.random((k, p)),
            )

        mpc_qps, gen_qps = rand(60, 30), rand(30, 60)
    else:
        mpc_qps, gen_qps = sampled_qps(n_runs)
    big = 16 if smoke else 1024
    single = 10 if smoke else 200
    print(
        "QPs | vars x rows | batch | dual cold [us] | dual warm [us] | native cold [us] | "
        "native warm [us] | qpax [us] | quadprog (Python loop) [us] | DAQP (Python loop) [us] | "
        "qpax / dual warm | qpax / native warm | dual factorisations median/p99 cold, warm | "
        "factor(P, G) alone [us]"
    )
    for name, qps in (("MPC", mpc_qps), ("generator", gen_qps)):
        P, q, G, h = (jnp.asarray(x) for x in qps)
        # the factorisation counts of every sample, cold and warm-started from the previous
        # sample's λ (--smoke: one problem after the other, a lax.map, which compiles in
        # half the time of the batch's tiles; a count can differ by one from the tiles',
        # whose batched arithmetic rounds differently: generator cold p99 10 instead of 11)
        each = (lambda f: lambda a: jax.lax.map(f, a)) if smoke else (lambda f: tiled_vmap(f, TILE))
        cold = jax.jit(each(lambda a: qp.solve(*a)))((P, q, G, h))
        prev = jnp.concatenate([jnp.zeros((1, G.shape[1])), cold.lam[:-1]])
        shift = name == "generator"
        if shift:  # its rows move one sample per QP: shift as the generator does
            half = prev.shape[1] // 2
            hi, lo = prev[:, :half], prev[:, half:]
            prev = jnp.concatenate([hi[:, 1:], hi[:, -1:], lo[:, 1:], lo[:, -1:]], axis=1)
        warm = jax.jit(each(lambda a: qp.solve(*a)))((P, q, G, h, prev))
        it_c, it_w = np.asarray(cold.iterations), np.asarray(warm.iterations)
        for batch in (1,) if smoke else (1, big):
            sl = slice(0, single if batch == 1 else batch)
            args = tuple(x[sl] for x in (P, q, G, h))
            k = args[0].shape[0]
            t = {}
            for be in ("dual", "native"):
                t[be] = _cold_warm(be, args, prev[sl], k, batch, shift)
            if batch == 1:
                t_q = _per_solve(
                    lambda *a: jax.lax.map(lambda d: qp.solve(*d, backend="qpax").x, a), args, k
                )
                t_f = _per_solve(
                    lambda *a: jax.lax.map(lambda d: qp.factor(d[0], d[2]).D, a), args, k
                )
            else:
                lanes = functools.partial(tiled_vmap, tile=TILE)
                t_q = _per_solve(lanes(lambda d: qp.solve(*d, backend="qpax").x), (args,), k)
                t_f = _per_solve(lanes(lambda d: qp.factor(d[0], d[2]).D), (args,), k)
            npa = [np.array(x) for x in args]
            t_qp = _python_loop(quadprog and _quadprog_solve(quadprog), npa)
            t_da = _python_loop(daqp and (lambda d: daqp.solve(*d)), npa)
            nv, nr = G.shape[2], G.shape[1]
            (d_c, d_w), (n_c, n_w) = t["dual"], t["native"]
            print(
                f"{name} | {nv} x {nr} | {batch} | {d_c * 1e6:.1f} | {d_w * 1e6:.1f} | "
                f"{n_c * 1e6:.1f} | {n_w * 1e6:.1f} | {t_q * 1e6:.0f} | {_us(t_qp)} | "
                f"{_us(t_da)} | {t_q / d_w:.0f}x | {t_q / n_w:.0f}x | "
                f"{np.median(it_c):.0f}/{np.percentile(it_c, 99):.0f}, "
                f"{np.median(it_w):.0f}/{np.percentile(it_w, 99):.0f} | {t_f * 1e6:.1f}",
                flush=True,
            )


def _optional(module: str, column: str):
    """An optional baseline's module, or None after one line saying its column is empty."""
    try:
        return __import__(module)
    except ImportError:
        print(f"# {column}: not measured, {module} is not installed (pip install {module})")
        return None


def _quadprog_solve(quadprog):
    """quadprog's form of a QP (P, q, G, h): min ½xᵀPx − aᵀx s.t. Cᵀx ≥ b, a = −q, C = −Gᵀ."""
    return lambda d: quadprog.solve_qp(d[0], -d[1], -d[2].T, -d[3], 0)


def _python_loop(solve, qps) -> float | None:
    """Seconds per call of ``solve((P, q, G, h))`` over the stacked ``qps`` (None where the
    solver is missing)."""
    if not solve:
        return None
    k = qps[0].shape[0]
    t0 = time.perf_counter()
    for i in range(k):
        solve(tuple(a[i] for a in qps))
    return (time.perf_counter() - t0) / k


def _us(seconds: float | None) -> str:
    return "n/a" if seconds is None else f"{seconds * 1e6:.1f}"


def _cold_warm(backend: str, args, prev, k: int, batch: int, shift: bool):
    """(cold, warm) seconds per solve of ``backend``: at batch 1 a ``lax.map`` (cold) and
    a ``scan`` carrying the previous multipliers (warm, as in a rollout); batched, tiles
    of :data:`TILE` lanes warm-started from ``prev`` (the previous sample's λ)."""

    def solve(*d):
        return qp.solve(*d, backend=backend)

    if batch > 1:
        lanes = functools.partial(tiled_vmap, tile=TILE)
        cold = _per_solve(lanes(lambda d: solve(*d).x), (args,), k)
        return cold, _per_solve(lanes(lambda d: solve(*d).x), ((*args, prev),), k)

    def warm(*a):
        def step(lam, d):
            r = solve(*d, lam)
            lam = jnp.where(r.converged, r.lam, lam)
            if shift:
                h2 = lam.shape[0] // 2
                lam = jnp.concatenate([lam[1:h2], lam[h2 - 1 : h2], lam[h2 + 1 :], lam[-1:]])
            return lam, r.x

        return jax.lax.scan(step, jnp.zeros(a[3].shape[1]), a)[1]

    cold = _per_solve(lambda *a: jax.lax.map(lambda d: solve(*d).x, a), args, k)
    return cold, _per_solve(warm, args, k)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 8, 64])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument(
        "--large-repeats", type=int, default=1, help="repeats of batches over 64 (~10 s each)"
    )
    ap.add_argument(
        "--single-impulses",
        type=float,
        nargs="+",
        default=[5.0, 30.0],
        help="impulses [kg m/s] of the batch-1 rows (one scenario each)",
    )
    ap.add_argument(
        "--share-max-batch", type=int, default=64, help="measure the QP share up to this batch"
    )
    ap.add_argument("--backends", nargs="+", default=["dual", "qpax"], choices=qp.BACKENDS)
    ap.add_argument(
        "--relinearise",
        type=int,
        nargs="+",
        default=[1],
        help="mpc relinearise_every values (dual backend; 1: every sample, the default)",
    )
    ap.add_argument("--qp-table", action="store_true", help="also the per-solve QP table")
    ap.add_argument("--no-scenario", action="store_true", help="only the QP table")
    ap.add_argument("--smoke", action="store_true", help="tiny sizes (a check that it runs)")
    ap.add_argument(
        "--devices", type=int, default=1, help="CPU devices the batches are sharded over"
    )
    a = ap.parse_args()
    jax.config.update("jax_num_cpu_devices", a.devices)
    n = N
    if a.smoke:
        a.batches, a.repeats, a.single_impulses, a.backends = [1], 1, [5.0], ["dual"]
        a.share_max_batch, n = 0, 2 * N_SUB
    print(
        f"jax {jax.__version__}, {os.cpu_count()} CPUs, {jax.local_device_count()} devices, "
        f"load {open('/proc/loadavg').read().split()[:3]}"
    )
    if a.qp_table or a.smoke:
        qp_table(smoke=a.smoke)
    if not a.no_scenario:
        print(
            "backend | batch | compile MPC [s] | MPC batch [s] | MPC per run [s] (fastest) | "
            "vs 10.3 s | MFC per run [ms] | push test [s] (fastest) | condensing share | QP share | QPs converged | "
            "all runs' QPs ok"
        )
    cases = [(b, imp) for b in a.batches for imp in (a.single_impulses if b == 1 else [None])]
    runs = [(be, k) for be in a.backends for k in (a.relinearise if be == "dual" else [1])]
    for backend, k in [] if a.no_scenario else runs:
        for b, imp in cases:
            r = run(
                b,
                a.repeats if b <= 64 else a.large_repeats,
                imp if imp is not None else 5.0,
                b <= a.share_max_batch and k == 1,
                backend,
                n,
                k,
            )
            label = f"1 ({imp:g} kg m/s)" if b == 1 else f"{b} (5-30 kg m/s)"
            name = backend if k == 1 else f"{backend}, relinearise every {k}"
            print(
                f"{name} | {label} | {r['compile_mpc']:.1f} | {r['mpc_s']:.3f} | "
                f"{r['mpc_per_run']:.4f} ({r['mpc_min']:.4f}) | {10.3 / r['mpc_per_run']:.0f}x | "
                f"{r['mfc_per_run'] * 1e3:.2f} | {r['push_s']:.4f} ({r['push_min']:.4f}) | "
                f"{r['build_share']:.0%} | "
                f"{r['qp_share']:.0%} | "
                f"{r['converged']:.3f} | {r['all_ok']}",
                flush=True,
            )
    print(f"load after {open('/proc/loadavg').read().split()[:3]}")


if __name__ == "__main__":
    main()
