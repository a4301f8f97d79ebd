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
import yaml

from zmpjax.analysis.report.steps import step
from zmpjax.config import CONFIGS, SWEEPS, read_yaml
from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load

THESIS_MATCH = CONFIGS / "thesis_match.yaml"
THESIS_MATCH_FOUR_LINK = CONFIGS / "thesis_match_four_link.yaml"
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


TINY_WALK = dict(n_steps=1, settle_time=1.5, impulse_every=0.25)  # short walks of tiny sweeps


def tiny_sweeps(names: tuple[str, ...], folder: Path) -> Path:
    """Tiny copies of ``sweeps/quick/<name>.yaml`` in ``folder``: every axis cut to two
    values, one-step walks pushed every 0.25 s (a check that the pipeline runs, seconds a
    sweep; its verdicts mean nothing)."""
    folder.mkdir(parents=True, exist_ok=True)
    quick = sweep_dir(True)
    for name in names:
        spec = read_yaml(quick / f"{name}.yaml")
        spec["config"] = str((quick / spec["config"]).resolve())
        for axis, rule in spec.get("grid", {}).items():
            if "values" in rule:
                rule["values"] = rule["values"][:2] if axis != "double_support" else [0.3, 0.5]
            elif "linspace" in rule:
                a, b, _ = rule["linspace"]
                rule["linspace"] = [a, b, 2]
        if spec["scenario"] == "cart_walking":
            spec["fixed"] = {**(spec.get("fixed") or {}), **TINY_WALK}
            if name != "fig_2_9":
                spec["fixed"]["accel_step_time"] = 1.5
        spec["chunk"] = 8
        (folder / f"{name}.yaml").write_text(yaml.safe_dump(spec))
    return folder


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
