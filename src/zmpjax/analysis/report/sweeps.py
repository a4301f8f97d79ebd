"""Where the report's sweep files live and how a part runs one into its dataset.

The sweep files and base configs are package data (``zmpjax/data/sweeps``,
``zmpjax/data/configs``; the checkout's ``sweeps/`` and ``configs/`` link there),
so ``zmpjax reproduce`` runs from an installed wheel in any folder;
:func:`use_sweeps` points the report at a user's own copy (``--sweeps DIR``).
Every part reads its data from sweep datasets under ``OUT/data/<name>``
(resumable: a re-run skips finished chunks).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path

import pandas as pd

from zmpjax.analysis.report.steps import step
from zmpjax.config import CONFIGS, SWEEPS
from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load

THESIS_MATCH = CONFIGS / "thesis_match.yaml"
_ROOT = [SWEEPS]  # the sweep folder in use: the packaged one unless use_sweeps() says otherwise


@contextlib.contextmanager
def use_sweeps(root: str | Path | None) -> Iterator[None]:
    """Within the block, read the report's sweep files from ``root`` (None: the packaged ones).

    ``root`` has the layout of ``zmpjax/data/sweeps``: the full grids at its top, the
    quick ones under ``root/quick``; ValueError (one line) where that folder is missing.
    """
    if root is None:
        yield
        return
    root = Path(root)
    if not root.is_dir():
        raise ValueError(f"--sweeps {root}: not a folder (expected a copy of sweeps/)")
    _ROOT.append(root)
    try:
        yield
    finally:
        _ROOT.pop()


def sweep_dir(quick: bool) -> Path:
    """The folder of the sweep files: ``sweeps/`` or ``sweeps/quick/`` with ``quick``."""
    return tier_dir("quick" if quick else "full")


def tier_dir(tier: str) -> Path:
    """The folder of a grid tier's sweep files: ``sweeps/`` (``full``), ``sweeps/quick/``
    or ``sweeps/tiny/`` (two values an axis and short walks: an installation check)."""
    if tier not in ("full", "quick", "tiny"):
        raise ValueError(f"grid tier {tier!r}: expected full, quick or tiny")
    root = _ROOT[-1]
    return root if tier == "full" else root / tier


def run_dataset(sweep: Path, folder: Path, quiet: bool) -> tuple[Path, pd.DataFrame]:
    """Run (or resume) the sweep file ``sweep`` into ``folder``; its folder and rows."""
    with step(f"sweep {Path(sweep).stem}"):
        folder = run_sweep(sweep, folder, quiet=quiet)
    return Path(folder), load(folder)
