"""Shared matplotlib helpers: headless backend, saving PNG + PDF."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt


def save_figure(fig, out_dir: str | Path, name: str) -> list[Path]:
    """Write ``name.png`` (150 dpi) and ``name.pdf`` into out_dir; close the figure.

    Also a checkpoint of the report's parts (:data:`zmpjax.analysis.report.steps.TURNS`):
    a part in a worker process steps aside here while another part times its runs."""
    from zmpjax.analysis.report.steps import TURNS

    TURNS.checkpoint()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / f"{name}.png", out_dir / f"{name}.pdf"]
    fig.savefig(paths[0], dpi=150, bbox_inches="tight")
    fig.savefig(paths[1], bbox_inches="tight")
    plt.close(fig)
    return paths
