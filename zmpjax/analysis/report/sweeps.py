"""Where the report's sweep files live and how a part runs one into its dataset.

Every part reads its data from sweep datasets under ``OUT/data/<name>``
(resumable: a re-run skips finished chunks).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml

from zmpjax.analysis.report.steps import step
from zmpjax.config import read_yaml
from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load

ROOT = Path(__file__).resolve().parents[3]  # the repository checkout
THESIS_MATCH = ROOT / "configs" / "thesis_match.yaml"
THESIS_MATCH_FOUR_LINK = ROOT / "configs" / "thesis_match_four_link.yaml"


def sweep_dir(quick: bool) -> Path:
    """The folder of the sweep files: ``sweeps/`` or ``sweeps/quick/`` with ``quick``."""
    root = ROOT / "sweeps"
    return root / "quick" if quick else root


def run_dataset(sweep: Path, folder: Path, quiet: bool) -> tuple[Path, pd.DataFrame]:
    """Run (or resume) the sweep file ``sweep`` into ``folder``; its folder and rows."""
    with step(f"sweep {Path(sweep).stem}"):
        folder = run_sweep(sweep, folder, quiet=quiet)
    return Path(folder), load(folder)


def variant_sweep(source: Path, config: Path, folder: Path, suffix: str = "_thesis_match") -> Path:
    """A copy of a sweep file with another base config (and name), written into folder."""
    spec = read_yaml(source)
    spec["config"] = str(config.resolve())
    spec["name"] = spec["name"] + suffix
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / source.name
    target.write_text(
        f"# {source.name} with base config {config.name} (written by zmpjax reproduce)\n"
        + yaml.safe_dump(spec, sort_keys=False)
    )
    return target


def tiny_sweep(name: str, out: Path, fixed: dict, grid: dict) -> Path:
    """A small version of ``sweeps/quick/<name>.yaml`` for tests, written under ``out/sweeps``.

    ``fixed`` values are added to the file's ``fixed``; ``grid`` axes replace the file's.
    """
    quick = sweep_dir(True)
    spec = read_yaml(quick / f"{name}.yaml")
    spec["name"] = f"{name}_tiny"
    spec["config"] = str((quick / spec["config"]).resolve())
    spec["fixed"] = dict(spec.get("fixed") or {}, **fixed)
    spec["grid"].update(grid)
    path = out / "sweeps" / f"{name}_tiny.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(spec))
    return path
