"""``zmpjax sweep SWEEP.yaml``: run (or resume) a sweep into a parquet dataset.

A thin shell over :func:`zmpjax.sweep.engine.run_sweep`; user errors propagate as
``ValueError`` and are printed as one line by :func:`zmpjax.cli.main`.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` verb to the ``zmpjax`` parser."""
    p = sub.add_parser("sweep", help="run (or resume) a sweep YAML into a parquet dataset")
    p.add_argument("sweep", type=Path, help="sweep file, e.g. sweeps/table_2_2.yaml")
    p.add_argument("--out", type=Path, default=None, help="dataset folder (default results/<name>)")
    p.add_argument("--chunk", type=int, default=None, help="configurations per call and per part")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="fix a parameter the sweep does not sweep, as if the file said it under fixed: "
        "(repeatable; part of the dataset's identity)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, metavar="ADDR", help="Dask scheduler address")
    where.add_argument(
        "--local-cluster", type=int, default=None, metavar="N", help="N local Dask workers"
    )
    p.add_argument(
        "--compilation-cache",
        default=None,
        metavar="DIR",
        help="JAX persistent compilation cache shared by Dask workers (default "
        "$ZMPJAX_COMPILATION_CACHE or ~/.cache/zmpjax/jax; 'off': none)",
    )
    p.add_argument(
        "--force", action="store_true", help="delete a different sweep's results in --out"
    )
    p.add_argument(
        "--resume",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="skip chunks already in --out (default); --no-resume recomputes them",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_sweep)


def _sweep(args: argparse.Namespace) -> int:
    from zmpjax.sweep.engine import run_sweep
    from zmpjax.sweep.schema import parse_sets
    from zmpjax.sweep.storage import read_manifest

    overrides = parse_sets(args.set)
    if args.local_cluster is not None and args.local_cluster < 1:
        raise ValueError(f"--local-cluster {args.local_cluster}: must be >= 1 workers")
    folder = run_sweep(
        args.sweep,
        args.out,
        chunk=args.chunk,
        overrides=overrides,
        force=args.force,
        resume=args.resume,
        quiet=args.quiet,
        scheduler=args.scheduler,
        local_cluster=args.local_cluster,
        compilation_cache=args.compilation_cache,
    )
    m = read_manifest(folder) or {}
    run = (m.get("runs") or [{}])[-1]
    if m.get("status") == "complete" and run.get("chunks_at_start") == m.get("n_chunks"):
        print(f"{folder}: already complete ({m.get('grid_size')} configurations); nothing to do")
        return 0
    print(
        f"{folder}: {m.get('rows_done')}/{m.get('grid_size')} configurations "
        f"({m.get('chunks_done')}/{m.get('n_chunks')} chunks), {m.get('status')}; "
        f"compiled {run.get('compile_count')}x in {run.get('compile_seconds', 0):.2f} s, "
        f"{run.get('configs_per_second', 0):,.0f} cfg/s"
    )
    return 0 if m.get("status") == "complete" else 1
