"""CLI verbs over result datasets: ``zmpjax plot`` and ``zmpjax bounds``."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    """Dataset verbs (stability maps, Table 2.2 bounds); filled in with issue 4."""
