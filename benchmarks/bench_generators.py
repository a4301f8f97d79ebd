"""Cost per configuration of the pattern generators, side by side in one process.

Generators (zmpjax.control.generators): Kajita's preview control (baseline),
the second paper's analytic predictive generator (eq. 10) and its ZMP-limited
QP version (eq. 12, one QP per generator sample; the dual active-set backend of
zmpjax.control.qp; rows of the reference with the "native" backend, one solve per QP, and
with qpax, the baseline), and the field's generators of issue 28: ``dcm`` (DCM planning
and tracking, closed form, no QP) and ``linear_mpc`` (Wieber's trajectory-free MPC, one
QP of the same size per sample). Two workloads, each
``jit(vmap(...))`` over a batch of gaits, compile (``lower().compile()``) timed
apart from execution; every program is compiled first, then run in ``--reps`` rounds
that each run every program once (interleaved, so that a shared host's load drift
reaches every row alike), and the median of its rounds reported:

* ``generator``: the reference alone (pattern -> CoM reference) on the 50 ms
  grid of sweeps/predictive_generators.yaml (horizon 1.6 s = 32 samples);
* ``push test``: the whole ``cart_walking`` configuration (generator + 363
  pushed runs at 5 ms), the sweep's cost per configuration.

    python benchmarks/bench_generators.py [--batch 16] [--reps 3] [--no-qpax] [--grid 0.05]
        [--generators preview dcm linear_mpc] [--qp-grids] [--smoke]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import jax
import jax.numpy as jnp
import numpy as np

import zmpjax  # noqa: F401  (float64)
from zmpjax.control import predictive as pr
from zmpjax.control.generators import GENERATORS, QP_GENERATORS, generate_reference
from zmpjax.scenarios.cart_walking import SCENARIO, cart_walking, make_params
from zmpjax.sim.planes import sagittal_plane

SWEEP = dict(preview_T=0.05, sim_substeps=10, predictive_horizon=1.6, zmp_bound_margin=0.02)


def columns(generator: str, batch: int, grid: float = 0.05) -> dict:
    rng = np.random.default_rng(0)
    gait = dict(
        double_support=rng.uniform(0.2, 0.8, batch),
        step_size=rng.uniform(0.1, 0.5, batch),
        preview_R=np.full(batch, 1e-3),
        predictive_R=np.full(batch, 1e-3),
    )
    # the generator grid T (--grid); the push test keeps its 5 ms simulation step
    sweep = dict(SWEEP, preview_T=grid, sim_substeps=max(1, round(grid / 0.005)))
    return SCENARIO.columns({**sweep, **gait, "generator": generator}, n=batch)


def _pattern(p):
    """The configuration's sagittal walking pattern on the generator grid: the scenario's
    own (every gait parameter of the configuration, acceleration, stopping and settle
    phases and the RoT definition included)."""
    pattern_on, _, _ = sagittal_plane(p)
    return pattern_on(p.preview.T, p.n_samples)


def reference_only(p):
    pat = _pattern(p)
    g = generate_reference(p.model, p.preview, p.gen, p.n_preview, pat.zmp, pat.lower, pat.upper)
    return g.planned_zmp, g.qp_failed


def reference_qpax(p, backend: str = "qpax"):
    """The ZMP-limited generator's reference with the qpax backend (the baseline), or
    another QP backend (``"native"``: one solve per QP, no shared factorisation)."""
    gen, T = p.gen, p.preview.T
    pat = _pattern(p)
    z, g = p.model.com_height, p.model.gravity
    prob = pr.predictive_problem(
        z, T, gen.predictive_Q, gen.predictive_R, gen.n_horizon,
        jnp.round(gen.predictive_horizon / T), g,
    )  # fmt: skip
    states, _, conv, _ = pr.constrained_reference(
        prob, pat.zmp, pat.lower, pat.upper, gen.zmp_bound_margin, backend=backend
    )
    return states[:, 0], ~conv


def reference_native(p):
    return reference_qpax(p, "native")


def compiled_program(fn, params):
    """``jit(vmap(fn))`` compiled for ``params`` and its compile time [s]."""
    t0 = time.perf_counter()
    compiled = jax.jit(jax.vmap(fn)).lower(params).compile()
    return compiled, time.perf_counter() - t0


def interleaved_medians(programs: list, reps: int) -> list[float]:
    """Median run time [s] of each (compiled, params) over ``reps`` rounds, every round
    running every program once in turn: on a shared, loaded host the load's drift then
    reaches all rows alike (the rows' ratios are what the target judges)."""
    runs = [[] for _ in programs]
    for _ in range(reps):
        for k, (compiled, params) in enumerate(programs):
            t0 = time.perf_counter()
            jax.block_until_ready(compiled(params))
            runs[k].append(time.perf_counter() - t0)
    return [float(np.median(r)) for r in runs]


def qp_grids(grids=(0.05, 0.02, 0.01, 0.005), walk_s: float = 6.0) -> None:
    """Cost of the ZMP-limited generator alone on finer grids: one ``walk_s`` walk (steps
    of 0.3 m every 1 s), horizon 1.6 s, one QP per sample (dual backend, factorised once,
    warm-started), unbatched; compile and run timed apart."""
    print(
        "| T [ms] | QP (variables × rows) | QPs | compile [s] | run [s] | per QP [ms] | converged | max bound violation [m] |"
    )
    print("|---:|---|---:|---:|---:|---:|---|---:|")
    for T in grids:
        N, n = round(1.6 / T), round(walk_s / T)
        prob = pr.predictive_problem(0.8, T, 1.0, 1e-3, N, None, 9.81)
        p_ref = 0.3 * jnp.floor(jnp.clip(jnp.arange(n) * T - 0.5, 0, None) / 1.0)
        t0 = time.perf_counter()
        f = jax.jit(lambda p, prob=prob: pr.constrained_reference(prob, p, p - 0.1, p + 0.1, 0.02))
        f = f.lower(p_ref).compile()
        c = time.perf_counter() - t0
        t0 = time.perf_counter()
        _, _, conv, viol = jax.block_until_ready(f(p_ref))
        r = time.perf_counter() - t0
        print(
            f"| {T * 1e3:g} | {N} × {2 * N} | {n} | {c:.1f} | {r:.2f} | {r / n * 1e3:.3f} | "
            f"{bool(np.all(conv))} | {float(np.max(viol)):.1e} |",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--no-qpax", action="store_true", help="leave out the qpax baseline row")
    ap.add_argument("--smoke", action="store_true", help="tiny sizes (a check that it runs)")
    ap.add_argument("--grid", type=float, default=0.05, help="generator sample time T [s]")
    ap.add_argument(
        "--qp-grids", action="store_true", help="only the QP generator alone on 50/20/10/5 ms grids"
    )
    ap.add_argument(
        "--generators", nargs="+", default=list(GENERATORS), choices=GENERATORS, metavar="NAME"
    )
    args = ap.parse_args()
    if args.qp_grids:
        qp_grids((0.05,) if args.smoke else (0.05, 0.02, 0.01, 0.005))
        return
    if args.smoke:
        args.batch, args.reps, args.no_qpax = 2, 1, True
    load0 = os.getloadavg()
    rows, programs = [], []  # rows: name, samples, compile ref, compile push test
    for gen in args.generators:
        params = make_params(columns(gen, args.batch, args.grid))
        ref, c_ref = compiled_program(reference_only, params)
        programs.append((ref, params))
        if args.smoke:
            run, c_run = None, float("nan")
        else:
            run, c_run = compiled_program(cart_walking, params)
            programs.append((run, params))
        rows.append([gen, params.n_samples, c_ref, c_run, run is not None])
        if gen == "predictive_constrained":
            for name, fn in (("native", reference_native), ("qpax", reference_qpax)):
                if name == "qpax" and args.no_qpax:
                    continue
                prog, c_q = compiled_program(fn, params)
                programs.append((prog, params))
                rows.append([f"{gen} ({name})", params.n_samples, c_q, float("nan"), False])
    medians = iter(interleaved_medians(programs, args.reps))
    nan = float("nan")
    rows = [
        (g, n, c_ref, next(medians) / args.batch, c_run, next(medians) / args.batch if has else nan)
        for g, n, c_ref, c_run, has in rows
    ]
    load1 = os.getloadavg()
    base_ref, base_run = rows[0][3], rows[0][5]
    print(
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, JAX {jax.__version__} "
        f"{jax.default_backend()}, {jax.local_device_count()} devices, grid {args.grid * 1e3:g} ms, "
        f"batch {args.batch}, median of "
        f"{args.reps} interleaved rounds; load average {load0[0]:.1f} at the start, {load1[0]:.1f} at the end"
    )
    print(
        "| generator | generator samples | compile ref [s] | reference [ms/cfg] | × preview "
        "| compile push test [s] | push test [ms/cfg] | × preview |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for gen, n, c_ref, t_ref, c_run, t_run in rows:
        print(
            f"| {gen} | {n} | {c_ref:.1f} | {t_ref * 1e3:.2f} | {t_ref / base_ref:.1f}× "
            f"| {c_run:.1f} | {t_run * 1e3:.1f} | {t_run / base_run:.1f}× |"
        )
    for r in rows:
        if r[0].startswith(QP_GENERATORS):
            print(f"{r[0]}: {r[3] / r[1] * 1e3:.3f} ms per QP ({r[1]} generator samples)")


if __name__ == "__main__":
    main()
