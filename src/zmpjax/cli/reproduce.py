"""``zmpjax reproduce``: every thesis sweep, figure and table into a report
(a thin shell over :func:`zmpjax.analysis.report.reproduce.reproduce`)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` verb."""
    about = (
        "every thesis claim (chapters 2 and 3) beside ours, and the parts beyond it (pose, "
        "predictive, generator_comparison, frontal, robustness, stepping), into report.md "
        "and report.html"
    )
    r = sub.add_parser("reproduce", help=about, description=about)
    r.add_argument(
        "--quick",
        action="store_true",
        help="coarser grids (sweeps/quick/), a few minutes on 2 cores",
    )
    r.add_argument(
        "--out", type=Path, default=None, help="output folder (default results/reproduce[_quick])"
    )
    r.add_argument("--quiet", action="store_true", help="no progress (step lines on stderr, bars)")
    r.add_argument(
        "--sweeps",
        type=Path,
        default=None,
        metavar="DIR",
        help="read the sweep files from DIR, a copy of the packaged sweeps/ (quick ones in "
        "DIR/quick; default: the files shipped with zmpjax)",
    )
    r.add_argument(
        "--tiny",
        action="store_true",
        help="every part on tiny grids (about a minute a part): checks that an installation "
        "runs the whole pipeline; its verdicts mean nothing",
    )
    r.add_argument(
        "--part",
        action="append",
        default=None,
        metavar="NAME",
        help="run only this part (repeatable): chapter2, chapter3, pose, predictive, "
        "generator_comparison, frontal, robustness, stepping",
    )
    r.add_argument(
        "--jobs",
        type=int,
        default=None,
        metavar="N",
        help="parts run at once, one process each (default: the CPU cores, at most 2; 1: "
        "one after the other)",
    )
    cluster = r.add_mutually_exclusive_group()
    cluster.add_argument(
        "--local-cluster",
        type=int,
        default=None,
        metavar="N",
        help="run the chunks of the planned sweeps (the parts declared as data) on N local Dask "
        "workers",
    )
    cluster.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDR",
        help="run the chunks of the planned sweeps on the Dask scheduler at ADDR",
    )
    r.set_defaults(func=_reproduce)


def default_jobs() -> int:
    """Parts of ``zmpjax reproduce`` run at once: the usable cores, at most 2 (each part's
    sweeps already shard over every core; a second part compiles while the first runs)."""
    import os

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(2, cores or 1))


def _reproduce(args: argparse.Namespace) -> int:
    import sys

    from zmpjax.analysis.report.reproduce import reproduce

    tier = "_tiny" if args.tiny else "_quick" if args.quick else ""
    out = args.out or Path(f"results/reproduce{tier}")
    quiet = args.quiet or not sys.stderr.isatty()
    report = reproduce(
        out,
        quick=args.quick or args.tiny,
        quiet=quiet,
        progress=not args.quiet,
        sweep_root=args.sweeps,
        tiny=args.tiny,
        parts=tuple(args.part) if args.part else None,
        jobs=args.jobs if args.jobs is not None else default_jobs(),
        scheduler=args.scheduler,
        local_cluster=args.local_cluster,
    )
    print(f"report: {report} (and {report.with_suffix('.html')})")
    return 0
