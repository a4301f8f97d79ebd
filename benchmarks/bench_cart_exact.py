"""The event-exact push-test rollout (src/zmpjax/sim/cart_exact.py, issue 27 point 1).

Three measurements, each one sub-command:

* ``grid``: binary verdicts of the quick Table 2.2 grid (sweeps/quick/table_2_2.yaml,
  420 gaits) with the exact rollout for preview_R 1e-6 and 3e-3, written to
  ``--out``/exact_R<R>.parquet with the event counts; compared with plain-rollout
  datasets given by ``--plain LABEL=DIR`` (``zmpjax sweep sweeps/quick/table_2_2.yaml
  --set sim_substeps=N --set preview_R=R --out DIR``): agreement counts and the gaits
  that differ.
* ``cost``: exact at 5 ms against plain at 5 ms and 1 ms on the same ``--gaits``
  configurations, side by side in one process: compile and run apart.
* ``converge``: the plain rollout at 1, 0.5, 0.25, 0.125 ms against the exact one on
  pushed runs of several gaits (x_end, min margin, limit time), with the Richardson
  extrapolation of the O(h) sequence.

    python benchmarks/bench_cart_exact.py grid --out /tmp/exact --plain 0.25ms=/tmp/p20
    python benchmarks/bench_cart_exact.py cost --gaits 32
    python benchmarks/bench_cart_exact.py converge
    python benchmarks/bench_cart_exact.py --smoke      # tiny, seconds (tests)
"""

from __future__ import annotations

import argparse
import itertools
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
import yaml

jax.config.update("jax_enable_x64", True)

from zmpjax.scenarios.cart_walking import SCENARIO  # noqa: E402
from zmpjax.sim.cart_exact import exact_metrics  # noqa: E402
from zmpjax.sim.planes import sagittal_metrics  # noqa: E402
from zmpjax.sim.push_test import push_static_sizes  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
AXES = ("com_height", "step_size", "step_time", "double_support")


def grid_frame() -> pd.DataFrame:
    """The quick Table 2.2 grid's 420 gaits (its four axes, the rest at the defaults)."""
    spec = yaml.safe_load((ROOT / "sweeps/quick/table_2_2.yaml").read_text())["grid"]
    rows = list(itertools.product(*(spec[a]["values"] for a in AXES)))
    return pd.DataFrame(rows, columns=list(AXES))


def batch_params(frame: pd.DataFrame, **fixed):
    """Batched params of the frame's gaits (static sizes of the whole batch)."""
    over = {a: frame[a].to_numpy(float) for a in AXES}
    cols = SCENARIO.columns({**over, **fixed}, n=len(frame))
    return SCENARIO.make_params(cols, push_static_sizes(cols))


def tiled(fn, tile: int):
    """jit(lax.map over tiles of ``tile`` configurations of vmap(fn))."""

    def run(params):
        n = jax.tree.leaves(params)[0].shape[0]
        pad = -n % tile
        padded = jax.tree.map(
            lambda x: jnp.concatenate([x, jnp.repeat(x[-1:], pad, 0)]) if pad else x, params
        )
        blocks = jax.tree.map(lambda x: x.reshape(-1, tile, *x.shape[1:]), padded)
        out = jax.lax.map(jax.vmap(fn), blocks)
        return jax.tree.map(lambda x: x.reshape(-1, *x.shape[2:])[:n], out)

    return jax.jit(run)


def exact_fn(p):
    metrics, stats = exact_metrics(p)
    return dict(
        stable=metrics["stable"],
        n_failed=metrics["n_failed"],
        worst_zmp_margin=metrics["worst_zmp_margin"],
        zmp_limit_time=metrics["zmp_limit_time"],
        events=jnp.sum(stats.events),
        max_events=jnp.max(stats.events),
        overflow=jnp.sum(stats.overflow),
    )


def plain_fn(p):
    m = sagittal_metrics(p)
    return dict(stable=m["stable"], n_failed=m["n_failed"])


def _verdicts(fn, frame, tile, **fixed):
    res = jax.device_get(tiled(fn, tile)(batch_params(frame, **fixed)))
    return {k: np.asarray(v) for k, v in res.items()}


def cmd_grid(args) -> None:
    """Exact vs plain 0.25 ms (``--plain`` dataset) and plain 0.125 ms (computed here) on
    the gaits where plain 5 ms and 0.25 ms disagree plus ``--others`` seeded ones (all 420
    with ``--others -1``); plain 5 ms on the whole grid, in this process."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    frame = grid_frame()
    for R, folder in zip(args.R, args.plain, strict=True):
        parts = sorted(Path(folder).glob("part-*.parquet"))
        p25 = pd.concat([pd.read_parquet(f, columns=[*AXES, "stable"]) for f in parts])
        p25 = p25.rename(columns={"stable": "p0.25"})
        df = frame.merge(p25, on=list(AXES))
        df["p5"] = _verdicts(plain_fn, df, args.tile, preview_R=R)["stable"]
        moved = df[df.p5 != df["p0.25"]]
        rest = df.drop(moved.index)
        n_other = len(rest) if args.others < 0 else args.others
        sub = pd.concat([moved, rest.sample(n_other, random_state=0)])
        sub = sub.sort_values(["step_time", "double_support"]).reset_index(drop=True)
        t0, c0 = time.perf_counter(), time.process_time()
        ex = _verdicts(exact_fn, sub, args.tile, preview_R=R)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        for k, v in ex.items():
            sub[f"exact_{k}" if k == "stable" else k] = v
        sub["p0.125"] = _verdicts(plain_fn, sub, args.tile, preview_R=R, sim_substeps=40)["stable"]
        sub.to_parquet(out / f"exact_R{R:g}.parquet")
        print(f"R {R:g}: plain 5 ms = 0.25 ms on {int((df.p5 == df['p0.25']).sum())}/{len(df)}")
        print(
            f"  exact on {len(sub)} gaits ({len(moved)} where 5 ms != 0.25 ms, {n_other} others): "
            f"{wall:.0f} s wall, {cpu:.0f} s CPU with compile"
        )
        for ref in ("p0.25", "p0.125", "p5"):
            same = sub.exact_stable == sub[ref]
            on_moved = int(same[sub.p5 != sub["p0.25"]].sum())
            print(
                f"  exact = plain {ref} ms: {int(same.sum())}/{len(sub)} ({on_moved}/{len(moved)} moved)"
            )
        print(f"  plain 0.25 = 0.125 ms: {int((sub['p0.25'] == sub['p0.125']).sum())}/{len(sub)}")
        print(
            f"  events per gait median {sub.events.median():.0f}, max per run "
            f"{int(sub.max_events.max())}; overflowing intervals {int(sub.overflow.sum())} "
            f"in {int((sub.overflow > 0).sum())} gaits"
        )
        cols = [*AXES, "p5", "p0.25", "p0.125", "exact_stable", "overflow"]
        print(sub.loc[(sub.exact_stable != sub["p0.25"]) | (sub.p5 != sub["p0.25"]), cols])


def _timed(fn, params):
    lowered = jax.jit(fn).lower(params)
    t0 = time.perf_counter()
    compiled = lowered.compile()
    t_compile = time.perf_counter() - t0
    best = np.inf
    for _ in range(2):
        t0 = time.perf_counter()
        jax.block_until_ready(compiled(params))
        best = min(best, time.perf_counter() - t0)
    return t_compile, best


def cmd_cost(args) -> None:
    frame = grid_frame().sample(args.gaits, random_state=0).reset_index(drop=True)
    for label, fn, sub in (
        ("plain 5 ms", plain_fn, 1),
        ("plain 1 ms", plain_fn, 5),
        ("exact 5 ms", exact_fn, 1),
    ):
        params = batch_params(frame, sim_substeps=sub)
        tc, tr = _timed(jax.vmap(fn), params)
        print(f"{label}: compile {tc:.1f} s, run {tr:.2f} s ({args.gaits} gaits, vmap)")


def cmd_converge(args) -> None:
    """Plain at h = 1, 0.5, 0.25, 0.125 ms vs exact, ``--runs`` pushed runs per gait."""
    from zmpjax.testing.exact_check import GAITS, compare_runs

    for kw in GAITS:
        rows = compare_runs(kw, n_runs=args.runs, subs=(5, 10, 20, 40))
        print(kw)
        print(rows.to_string(float_format=lambda v: f"{v:.3e}"))


def cmd_smoke(args) -> None:
    """The test suite's tiny mode (tests/test_benchmarks_smoke.py): ``converge`` on the first
    gait with tests/test_cart_exact.py's runs and steps (the same programs, so the
    persistent compilation cache serves both)."""
    from zmpjax.testing.exact_check import GAITS, compare_runs

    rows = compare_runs(GAITS[0], n_runs=6, subs=(10, 20, 40), seed=0)
    print(GAITS[0])
    print(rows.to_string(float_format=lambda v: f"{v:.3e}"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="tiny: one gait's converge (tests)")
    sub = ap.add_subparsers(dest="cmd", required=False)
    g = sub.add_parser("grid")
    g.add_argument("--out", default="/tmp/bench_cart_exact")
    g.add_argument("--R", type=float, nargs="+", default=[1e-6, 3e-3])
    g.add_argument("--plain", nargs="+", required=True, help="plain 0.25 ms dataset per R")
    g.add_argument("--others", type=int, default=16)
    g.add_argument("--tile", type=int, default=8)
    c = sub.add_parser("cost")
    c.add_argument("--gaits", type=int, default=32)
    v = sub.add_parser("converge")
    v.add_argument("--runs", type=int, default=6)
    args = ap.parse_args()
    if args.smoke:
        return cmd_smoke(args)
    if args.cmd is None:
        ap.error("a sub-command: grid, cost or converge (or --smoke)")
    dict(grid=cmd_grid, cost=cmd_cost, converge=cmd_converge)[args.cmd](args)


if __name__ == "__main__":
    main()
