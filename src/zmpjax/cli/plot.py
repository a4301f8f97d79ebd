"""``zmpjax plot DATASET --kind KIND``: stability maps of a dataset (Fig. 2.7, 2.8) as PNG
and PDF, read from the dataset (never re-simulated)."""

from __future__ import annotations

import argparse
from pathlib import Path

from zmpjax.cli._dataset import add_where, load_rows


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``plot`` verb (stability maps, Fig. 2.7/2.8)."""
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
    add_where(p)
    p.set_defaults(func=_plot)


def _plot(args: argparse.Namespace) -> int:
    from zmpjax.analysis.maps import ALL_KINDS, plot_kind

    df = load_rows(args)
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
