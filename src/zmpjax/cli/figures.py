"""``zmpjax figures``: the thesis figures of chapters 2 and 3 (cart table, four-link)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``figures`` verb."""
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
