"""Four-link MPC run time (issue 6, thesis Table 3.2): one 2 s scenario, batched, QP share.

Scenario: the robot at y_c = 0.7 m pushed on the centre of body (impulses
spread over 5–30 kg m/s across the batch), MPC (N = 15, T_s = 0.02 s, DARE
terminal weight, qpax) for 2 s with RK4 at 1 ms
(:func:`zmpjax.sim.four_link.rollout` with the MPC of the controller registry and
the moving-reference windows of :func:`zmpjax.sim.four_link.mpc_window`), jit(vmap) per batch;
compile and execution timed apart. Baseline: the thesis's MATLAB 10.3 s
(tracking) / 14.6 s (disturbance rejection) per scenario, and MFC on the same
scenario in the same process.

QP share: the 100 condensed QPs of one run are built and solved apart
(``vmap(build_qp)`` and ``vmap(qp.solve)`` on the batch's states along its
trajectory), so that execution = linearisation/condensing + QP + plant.

Batch 1 runs one scenario without vmap (as a user would), once per
``--single-impulses`` value; there the QP's unconstrained-first shortcut
(:func:`zmpjax.control.qp.solve`) skips the interior point whenever the ZMP
limits are inactive. Under vmap both branches run.

Usage: python benchmarks/bench_mpc.py [--batches 1 8 64] [--repeats 2] [--single-impulses 5 30]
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

DT, N_SUB, N = 1e-3, 20, 2000
CTRL = mpc.MPCController()
TILE = 32


def _inputs(batch: int, single_impulse: float = 5.0):
    q_pose = reference_pose(0.7)
    imp = jnp.linspace(5.0, 30.0, batch) if batch > 1 else jnp.array([single_impulse])
    v0 = jax.vmap(lambda p: fl.impulse_velocity(q_pose, p))(imp)
    refs = (jnp.broadcast_to(q_pose, (N, 4)), jnp.zeros((N, 4)), jnp.zeros((N, 4)))
    return q_pose, v0, refs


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
    return out, compile_s, float(np.median(ts))


def run(batch: int, repeats: int, single_impulse: float = 5.0, shares: bool = True) -> dict:
    q_pose, v0, refs = _inputs(batch, single_impulse)

    ctrl = dataclasses.replace(
        CTRL, tuning=dataclasses.replace(CTRL.tuning, qp_shortcut=batch == 1)
    )

    def one_mpc(v):
        reference, n_samples = mpc_window(refs, N_SUB, ctrl.horizon)
        run = rollout(
            CONTROLLERS["mpc"], ctrl, (q_pose, v), reference, n_samples, N_SUB, DT, record=True
        )
        return run.trace.q[::N_SUB], run.trace.q_dot[::N_SUB], run.converged

    def one_mfc(v):
        run = rollout(
            CONTROLLERS["mfc"],
            mfc.MFCController(),
            (q_pose, v),
            sampled(refs),
            N,
            1,
            DT,
            record=True,
        )
        return run.q_end

    # batch 1 is one scenario as a user runs it: no vmap, so the QP's unconstrained-first
    # shortcut (zmpjax.control.qp.solve) is a real branch; under vmap both branches run
    # batches run as tiles of TILE lanes (zmpjax.batching): a plain vmap of the MPC rollout
    # over 1024 lanes hung at 0 % CPU (XLA:CPU, jax 0.10.2); 64 lanes ran
    lanes = (lambda f: f) if batch == 1 else functools.partial(tiled_vmap, tile=TILE)
    args = (v0[0],) if batch == 1 else (v0,)
    (qs, vs, ok), c_mpc, t_mpc = _time(lanes(one_mpc), args, repeats)
    _, c_mfc, t_mfc = _time(lanes(one_mfc), args, repeats)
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
        solve_one = lanes(lambda d: qp.solve(*d, unconstrained_first=batch == 1))
        return jax.lax.map(solve_one, (P, q, G, h))

    data, _, t_build = _time(build, (qf, vf), repeats)
    res, _, t_qp = _time(solve, tuple(data), repeats)
    return dict(
        batch=batch,
        compile_mpc=c_mpc,
        mpc_s=t_mpc,
        mpc_per_run=t_mpc / batch,
        compile_mfc=c_mfc,
        mfc_per_run=t_mfc / batch,
        build_share=t_build / t_mpc,
        qp_share=t_qp / t_mpc,
        converged=float(np.mean(res.converged)),
        all_ok=bool(np.all(ok)),
        shortcut=float(np.mean(np.asarray(res.iterations) == 0)),
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 8, 64])
    ap.add_argument("--repeats", type=int, default=2)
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
    a = ap.parse_args()
    print(
        f"jax {jax.__version__}, {os.cpu_count()} CPUs, load {open('/proc/loadavg').read().split()[:3]}"
    )
    print(
        "batch | compile MPC [s] | MPC batch [s] | MPC per run [s] | vs 10.3 s | MFC per run [ms] | "
        "condensing share | QP share | QPs converged | all runs' QPs ok | QPs by the shortcut"
    )
    cases = [(b, imp) for b in a.batches for imp in (a.single_impulses if b == 1 else [None])]
    for b, imp in cases:
        r = run(
            b, a.repeats if b <= 64 else 1, imp if imp is not None else 5.0, b <= a.share_max_batch
        )
        label = f"1 ({imp:g} kg m/s)" if b == 1 else f"{b} (5-30 kg m/s)"
        print(
            f"{label} | {r['compile_mpc']:.1f} | {r['mpc_s']:.2f} | {r['mpc_per_run']:.3f} | "
            f"{10.3 / r['mpc_per_run']:.0f}x | {r['mfc_per_run'] * 1e3:.2f} | {r['build_share']:.0%} | "
            f"{r['qp_share']:.0%} | {r['converged']:.3f} | {r['all_ok']} | {r['shortcut']:.0%}",
            flush=True,
        )
    print(f"load after {open('/proc/loadavg').read().split()[:3]}")


if __name__ == "__main__":
    main()
