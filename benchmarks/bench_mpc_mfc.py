"""Four-link MPC vs MFC per run in a batch (issue 30 point 4), and where the MPC's time goes.

Scenario: the push test as the sweeps run it (:func:`zmpjax.sim.four_link.rollout`,
standing reference at y_c = 0.7 m, no trace, 2 s at 1 ms RK4), ``--batch`` impulses
spread over 5–30 kg m/s on the torso, split over ``--devices`` CPU devices and tiles of
32 lanes (:func:`zmpjax.batching.tiled_vmap`, as the engine does). Every variant is
compiled first (compile timed apart), then the variants run in alternated rounds
(``--repeats``), medians per run. The MPC variants that take a part away bound what
that part costs:

* ``mfc``: the baseline (eq. 3.8, its torque every RK4 step);
* ``mpc`` / ``mpc-native`` / ``mpc-relinN``: the controller as a sweep runs it, with
  the ``dual`` or ``native`` QP backend or ``relinearise_every`` = N;
* ``mpc-unconstrained``: the same condensed QP, solved as if unconstrained (−P⁻¹q, one
  Cholesky): linearisation + condensing + the QP's factorisation floor;
* ``mpc-factor``: the same, solved from the dual backend's factorisation of P and G
  (:func:`zmpjax.control.qp.factor`: the QP's fixed cost before its active-set steps);
* ``mpc-build``: the QP built (linearisation, ZOH, DARE Q_N, condensing), not solved,
  the torque u_ref: QP = ``mpc`` − this;
* ``mpc-linearise``: only :func:`zmpjax.control.mpc_qp.linearise` (the ``jacfwd`` of the
  dynamics), the torque u_ref: the linearisation's share;
* ``hold``: the torque u_ref held, no controller at all: the plant's 2,000 RK4 steps.

Also each variant's XLA cost analysis (flops of the compiled batch program; XLA counts
a loop's body once, not per trip).

Usage: python benchmarks/bench_mpc_mfc.py [--batch 256] [--devices 2] [--repeats 3]
       [--variants mfc mpc ...] [--smoke]
"""

from __future__ import annotations

import argparse
import dataclasses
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
from zmpjax.sim.four_link import CONTROLLERS, Controller, constant, rollout, standing

DT, N_SUB, N = 1e-3, 20, 2000
TILE = 32
VARIANTS = (
    "mfc",
    "mpc",
    "mpc-native",
    "mpc-relin4",
    "mpc-factor",
    "mpc-unconstrained",
    "mpc-build",
    "mpc-linearise",
    "hold",
)


def _unconstrained_step(ctrl, state, x, ref):
    """The MPC's QP built as usual, solved without its constraints (−P⁻¹q)."""
    data = mpc.build_qp_tracking(ctrl, *x, *ref)
    L, _ = qp.linalg.cholesky(data.P)
    u = -qp.linalg.cho_solve(L, data.q)
    return u[:4], state, None


def _factor_step(ctrl, state, x, ref):
    """The MPC's QP built and its dual factorised (:func:`zmpjax.control.qp.factor`: P's
    Cholesky, L⁻¹Gᵀ, D = MᵀM), the unconstrained minimiser from that factor applied."""
    data = mpc.build_qp_tracking(ctrl, *x, *ref)
    f = qp.factor(data.P, data.G)
    w = qp.linalg.solve_lower(f.L, data.q * f.p_scale)
    u = -qp.linalg.solve_upper_t(f.L, w) + 0.0 * (jnp.sum(f.D) + jnp.sum(f.M))
    return u[:4], state, None


def _build_step(ctrl, state, x, ref):
    """The MPC's QP built as usual, not solved; u_ref applied (the QP kept alive)."""
    d = mpc.build_qp_tracking(ctrl, *x, *ref)
    zero = 0.0 * (jnp.sum(d.P) + jnp.sum(d.q) + jnp.sum(d.G) + jnp.sum(d.h))
    return ref[1][0] + zero, state, None


def _linearise_step(ctrl, state, x, ref):
    """Only the linearisation; u_ref applied (its result kept alive through a zero)."""
    A, B, h, S, T, c = mpc.linearise(*x, ctrl.params)
    zero = 0.0 * (jnp.sum(A) + jnp.sum(B) + jnp.sum(h) + jnp.sum(S) + jnp.sum(T) + c)
    return ref[1][0] + zero, state, None


def _hold_step(ctrl, state, x, ref):
    return ref[1][0], state, None


def _case(name: str, q_pose, n: int):
    """(controller, ctrl, reference, n_samples, n_hold) of variant ``name``."""
    base = mpc.MPCController(params=fl.DEFAULT)
    if name == "mfc":
        c = mfc.MFCController(gains=mfc.MFCGains(), params=fl.DEFAULT)
        zero = jnp.zeros(4)
        return CONTROLLERS["mfc"], c, constant((q_pose, zero, zero)), n, 1
    tuning = base.tuning
    if name == "mpc-native":
        tuning = dataclasses.replace(tuning, qp_backend="native")
    elif name.startswith("mpc-relin"):
        tuning = dataclasses.replace(tuning, relinearise_every=int(name[len("mpc-relin") :]))
    ctrl = dataclasses.replace(base, tuning=tuning)
    controller = {
        "mpc-unconstrained": Controller(mpc.init, _unconstrained_step),
        "mpc-factor": Controller(mpc.init, _factor_step),
        "mpc-build": Controller(mpc.init, _build_step),
        "mpc-linearise": Controller(mpc.init, _linearise_step),
        "hold": Controller(mpc.init, _hold_step),
    }.get(name, CONTROLLERS["mpc"])
    return controller, ctrl, standing("mpc", ctrl, q_pose), n // N_SUB, N_SUB


def program(name: str, batch: int, n: int = N):
    """(jitted batch function, its argument): the push-test rollouts of ``batch`` impulses."""
    q_pose = reference_pose(0.7, params=fl.DEFAULT)
    controller, ctrl, ref, n_samples, n_hold = _case(name, q_pose, n)
    imp = jnp.linspace(5.0, 30.0, batch)
    v0 = jax.vmap(lambda p: fl.impulse_velocity(q_pose, p, params=fl.DEFAULT))(imp)

    def one(v):
        r = rollout(controller, ctrl, (q_pose, v), ref, n_samples, n_hold, DT, params=fl.DEFAULT)
        return r.q_end, r.converged & (jnp.max(r.zmp) < fl.ROT[1])

    shards = jax.local_device_count()
    return jax.jit(tiled_vmap(one, tile=TILE, shards=shards)), v0


def _flops(compiled) -> float:
    cost = compiled.cost_analysis()
    cost = cost[0] if isinstance(cost, list) else cost
    return float(cost.get("flops", float("nan"))) if cost else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--devices", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    ap.add_argument("--smoke", action="store_true", help="tiny sizes (a check that it runs)")
    a = ap.parse_args()
    jax.config.update("jax_num_cpu_devices", a.devices)
    n = N
    if a.smoke:
        a.batch, a.repeats, n = 2, 1, 2 * N_SUB
        a.variants = ["mfc", "hold"]  # seconds: the MPC variants compile for 10-20 s each
    print(
        f"jax {jax.__version__}, {os.cpu_count()} CPUs, {jax.local_device_count()} devices, "
        f"batch {a.batch}, load {open('/proc/loadavg').read().split()[:3]}",
        flush=True,
    )
    compiled, compile_s, flops, ok = {}, {}, {}, {}
    for name in a.variants:
        f, v0 = program(name, a.batch, n)
        t0 = time.perf_counter()
        compiled[name] = f.lower(v0).compile()
        compile_s[name] = time.perf_counter() - t0
        flops[name] = _flops(compiled[name])
        ok[name] = int(np.sum(jax.block_until_ready(compiled[name](v0))[1]))
    times = {name: [] for name in a.variants}
    for _ in range(a.repeats):  # rounds alternate the variants
        for name in a.variants:
            t0 = time.perf_counter()
            jax.block_until_ready(compiled[name](v0))
            times[name].append(time.perf_counter() - t0)
    base = float(np.median(times["mfc"])) if "mfc" in times else float("nan")
    print(
        "variant | compile [s] | per run [ms] median (fastest) | / mfc | XLA flops per run [M] (loop bodies once) | ok"
    )
    for name in a.variants:
        t = float(np.median(times[name]))
        print(
            f"{name} | {compile_s[name]:.1f} | {t / a.batch * 1e3:.3f} "
            f"({min(times[name]) / a.batch * 1e3:.3f}) | {t / base:.2f} | "
            f"{flops[name] / a.batch / 1e6:.4g} | {ok[name]}/{a.batch}",
            flush=True,
        )
    print(f"load after {open('/proc/loadavg').read().split()[:3]}")


if __name__ == "__main__":
    main()
