"""CLI verbs of the analysis layer: ``zmpjax simulate`` and ``zmpjax figures``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the verbs ``simulate``, ``figures`` and ``reproduce`` to the CLI's subparsers."""
    s = sub.add_parser("simulate", help="one walking push test in the time domain, with its plot")
    s.add_argument("config", type=Path, help="config YAML (e.g. configs/atlas_cart.yaml)")
    s.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a parameter"
    )
    s.add_argument("--out", type=Path, default=Path("results/simulate"), help="output folder")
    s.set_defaults(func=_simulate)

    f = sub.add_parser(
        "figures",
        help="thesis figures: ch. 2 (2.2-2.6a, 2.9: cart table) and ch. 3 (3.3a/b, 3.5a, "
        "3.6a/b: four-link mapping and MFC tracking)",
    )
    f.add_argument("--out", type=Path, default=Path("results/figures"), help="output folder")
    f.add_argument(
        "--chapter",
        choices=("2", "3", "all"),
        default="all",
        help="which thesis chapter's figures to draw (default all)",
    )
    f.set_defaults(func=_figures)

    r = sub.add_parser(
        "reproduce", help="every chapter-2 sweep, figure and Table 2.2 into a report"
    )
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
        help="run only this part (repeatable): chapter2, chapter3, pose, predictive, frontal, "
        "robustness",
    )
    r.add_argument(
        "--jobs",
        type=int,
        default=None,
        metavar="N",
        help="parts run at once, one process each (default: the CPU cores, at most 2; 1: "
        "one after the other)",
    )
    r.set_defaults(func=_reproduce)

    from zmpjax.optimize.design_commands import register as register_design

    register_design(sub)  # zmpjax design (issue 15)


def _overrides(config: Path, sets: list[str]) -> dict:
    from zmpjax.config import load_config, parse_yaml
    from zmpjax.scenarios import get_scenario

    scenario = get_scenario("cart_walking")
    values = load_config(config)
    for item in sets:
        if "=" not in item:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE")
        key, raw = item.split("=", 1)
        value = parse_yaml(raw, f"--set {item!r}")
        if isinstance(value, list | dict):
            raise ValueError(
                f"--set {item!r}: one value expected (simulate runs one configuration; "
                "sweep several values with a sweep file)"
            )
        values[key.strip()] = value
    for key in values:
        try:
            scenario.param(key)
        except KeyError as err:
            raise ValueError(f"{config}: {err.args[0]}") from None
    return values


def _simulate(args: argparse.Namespace) -> int:
    from zmpjax.analysis.walking_figures import plot_walking

    values = _overrides(args.config, args.set)
    paths, metrics = plot_walking(args.out, args.config.stem, **values)
    (args.out / f"{args.config.stem}_metrics.json").write_text(
        json.dumps(metrics, indent=2, default=float)
    )
    for key, value in metrics.items():
        print(f"{key:>22}: {value}")
    print(f"figure: {paths[0]}")
    return 0


def _figures(args: argparse.Namespace) -> int:
    paths = []
    if args.chapter in ("2", "all"):
        from zmpjax.analysis.cart_figures import single_support_figures
        from zmpjax.analysis.walking_figures import walking_figures

        paths += single_support_figures(args.out) + walking_figures(args.out)
    if args.chapter in ("3", "all"):
        from zmpjax.analysis.four_link_figures import all_figures

        paths += all_figures(args.out)
    for p in paths:
        if p.suffix == ".png":
            print(p)
    return 0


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
    )
    print(f"report: {report} (and {report.with_suffix('.html')})")
    return 0
