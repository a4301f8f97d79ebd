"""``zmpjax bounds DATASET``: Table 2.2, the largest all-stable box of walking variables,
derived from the dataset (:func:`zmpjax.analysis.bounds.derive_bounds`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from zmpjax.cli._dataset import add_where, load_rows


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``bounds`` verb (Table 2.2)."""
    b = sub.add_parser("bounds", help="Table 2.2: largest all-stable box of walking variables")
    b.add_argument("dataset", type=Path, help="sweep dataset folder")
    b.add_argument("--csv", type=Path, default=None, help="also write the table as CSV here")
    b.add_argument("--no-thesis", action="store_true", help="omit the thesis's Table 2.2 columns")
    b.add_argument(
        "--level",
        default=None,
        metavar="RHO[,RHO...]",
        help="robustness datasets: stable = robustness >= RHO (several: one box per level)",
    )
    add_where(b)
    b.set_defaults(func=_bounds)


def _bounds(args: argparse.Namespace) -> int:
    from zmpjax.analysis.bounds import derive_bounds
    from zmpjax.analysis.bounds_table import format_table, write_csv

    df = load_rows(args)
    if args.level is not None:
        from zmpjax.analysis.bounds_table import at_level, format_levels, parse_levels

        levels = parse_levels(args.level)
        if len(levels) > 1:
            print(format_levels(df, levels), end="")
            return 0
        df = at_level(df, levels[0])
    bounds = derive_bounds(df)
    print(format_table(bounds, thesis=not args.no_thesis), end="")
    if args.csv:
        print(f"csv: {write_csv(bounds, args.csv, thesis=not args.no_thesis)}")
    return 0
