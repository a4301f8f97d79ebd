"""Four-link MPC run time (issue 6, thesis Table 3.2): one 2 s scenario, batched, QP share.

Scenario: the robot at y_c = 0.7 m pushed on the centre of body (impulses
spread over 5–30 kg m/s across the batch), MPC (N = 15, T_s = 0.02 s, DARE
terminal weight, qpax) for 2 s with RK4 at 1 ms
(:func:`zmpjax.scenarios.four_link_common.simulate_mpc`), jit(vmap) per batch;
compile and execution timed apart. Baseline: the thesis's MATLAB 10.3 s
(tracking) / 14.6 s (disturbance rejection) per scenario, and MFC on the same
scenario in the same process.

QP share: the 100 condensed QPs of one run are built and solved apart
(``vmap(build_qp)`` and ``vmap(qp.solve)`` on the batch's states along its
trajectory), so that execution = linearisation/condensing + QP + plant.

Usage: python benchmarks/bench_mpc.py [--batches 1 8 64] [--repeats 2]
"""

from __future__ import annotations

import argparse
import os
import time

import jax
import jax.numpy as jnp
import numpy as np

import zmpjax  # noqa: F401  (float64)
from zmpjax.control import mpc, qp
from zmpjax.control.mfc import KD, KP
from zmpjax.models import four_link as fl
from zmpjax.models.poses import reference_pose
from zmpjax.scenarios.four_link_common import simulate_mfc, simulate_mpc

DT, N_SUB, N = 1e-3, 20, 2000
CTRL = mpc.MPCController()


def _inputs(batch: int):
    q_pose = reference_pose(0.7)
    imp = jnp.linspace(5.0, 30.0, batch)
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


def run(batch: int, repeats: int) -> dict:
    q_pose, v0, refs = _inputs(batch)

    def one_mpc(v):
        tr, _q, _, ok = simulate_mpc(q_pose, v, refs, CTRL, N_SUB, DT, fl.DEFAULT)
        return tr.q[::N_SUB], tr.q_dot[::N_SUB], ok

    def one_mfc(v):
        _tr, q, _ = simulate_mfc(q_pose, v, refs, KP, KD, DT, fl.DEFAULT)
        return q

    (qs, vs, ok), c_mpc, t_mpc = _time(jax.vmap(one_mpc), (v0,), repeats)
    _, c_mfc, t_mfc = _time(jax.vmap(one_mfc), (v0,), repeats)
    # the run's QPs apart, with the rollout's structure: 100 sequential samples, each a
    # vmapped call over the batch (every lane iterates until the batch's slowest converges)
    qf, vf = jnp.swapaxes(qs, 0, 1), jnp.swapaxes(vs, 0, 1)  # (100, batch, 4)
    one = jax.vmap(lambda a, b: mpc.build_qp(CTRL, a, b, q_pose))

    def build(a, b):
        return jax.lax.map(lambda ab: one(*ab), (a, b))

    def solve(P, q, G, h):
        return jax.lax.map(lambda d: jax.vmap(qp.solve)(*d), (P, q, G, h))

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
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 8, 64])
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args()
    print(
        f"jax {jax.__version__}, {os.cpu_count()} CPUs, load {open('/proc/loadavg').read().split()[:3]}"
    )
    print(
        "batch | compile MPC [s] | MPC batch [s] | MPC per run [s] | vs 10.3 s | MFC per run [ms] | "
        "condensing share | QP share | QPs converged | all runs' QPs ok"
    )
    for b in a.batches:
        r = run(b, a.repeats)
        print(
            f"{b} | {r['compile_mpc']:.1f} | {r['mpc_s']:.2f} | {r['mpc_per_run']:.3f} | "
            f"{10.3 / r['mpc_per_run']:.0f}x | {r['mfc_per_run'] * 1e3:.2f} | {r['build_share']:.0%} | "
            f"{r['qp_share']:.0%} | {r['converged']:.3f} | {r['all_ok']}",
            flush=True,
        )
    print(f"load after {open('/proc/loadavg').read().split()[:3]}")


if __name__ == "__main__":
    main()
