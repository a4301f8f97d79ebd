"""CLI verbs over result datasets: ``zmpjax plot`` and ``zmpjax bounds``.

Both read a sweep dataset folder (:func:`zmpjax.load`), optionally keep the
rows matching ``--where KEY=VALUE`` (e.g. ``double_support=0.5`` for Fig. 2.7,
``impulse_scale=0.99``), and never re-simulate.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``plot`` (stability maps, Fig. 2.7/2.8) and ``bounds`` (Table 2.2)."""
    from zmpjax.analysis.map_kinds import ALL_KINDS

    p = sub.add_parser("plot", help="stability maps of a dataset (Fig. 2.7, 2.8) as PNG + PDF")
    p.add_argument("dataset", type=Path, help="sweep dataset folder")
    p.add_argument(
        "--kind",
        choices=[*ALL_KINDS, "all"],
        default="step_map",
        help="which map (default step_map)",
    )
    p.add_argument(
        "--out", type=Path, default=None, help="output folder (default results/maps/<dataset>)"
    )
    p.add_argument(
        "--panel",
        default="com_height",
        help="one panel per value of this column ('none': one panel)",
    )
    _where(p)
    p.set_defaults(func=_plot)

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
    _where(b)
    b.set_defaults(func=_bounds)


def _where(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--where",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="keep only rows with this value (repeatable)",
    )


def select(df: pd.DataFrame, where: list[str]) -> pd.DataFrame:
    """Rows of ``df`` matching every ``KEY=VALUE`` (numbers compared with np.isclose)."""
    import numpy as np
    import pandas as pd

    for item in where:
        if "=" not in item:
            raise ValueError(f"--where {item!r}: expected KEY=VALUE")
        key, raw = (part.strip() for part in item.split("=", 1))
        if key not in df.columns:
            raise ValueError(f"--where {item!r}: no column {key!r}")
        col = df[key]
        if pd.api.types.is_bool_dtype(col):
            if raw.lower() not in {"true", "false"}:
                raise ValueError(f"--where {item!r}: {key} is true/false")
            mask = col == (raw.lower() == "true")
        elif pd.api.types.is_numeric_dtype(col):
            try:
                value = float(raw)
            except ValueError:
                raise ValueError(f"--where {item!r}: {key} is numeric") from None
            mask = np.isclose(col.to_numpy(float), value, rtol=1e-9, atol=1e-12)
        else:
            mask = col.astype(str) == raw
        if not mask.any():
            values = ", ".join(map(str, sorted(pd.unique(col.astype(object)), key=str)[:20]))
            raise ValueError(f"--where {item!r}: no row has {key} = {raw}; values: {values}")
        df = df[mask]
    return df


def _load(args: argparse.Namespace) -> pd.DataFrame:
    from zmpjax.sweep.storage import load

    df = load(args.dataset)
    if len(df) == 0:
        raise ValueError(f"{args.dataset}: dataset has no finished rows")
    return select(df, args.where)


def _plot(args: argparse.Namespace) -> int:
    from zmpjax.analysis.maps import ALL_KINDS, plot_kind

    df = _load(args)
    out = args.out or Path("results/maps") / args.dataset.resolve().name
    panel = None if args.panel.lower() == "none" else args.panel
    # all: every kind whose value column the dataset has (robustness maps: robustness datasets)
    kinds = (
        [k for k, v in ALL_KINDS.items() if v.get("value", "stable") in df.columns]
        if args.kind == "all"
        else [args.kind]
    )
    for kind in kinds:
        note = f"rows with {', '.join(args.where)}" if args.where else None
        for path in plot_kind(df, kind, out, panel=panel, note=note):
            print(path)
    return 0


def _bounds(args: argparse.Namespace) -> int:
    from zmpjax.analysis.bounds import derive_bounds
    from zmpjax.analysis.bounds_table import format_table, write_csv

    df = _load(args)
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
