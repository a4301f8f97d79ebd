"""``zmpjax init``: the packaged sweep files and base configs, copied for a user.

An installed wheel holds ``sweeps/`` and ``configs/`` as package data
(``zmpjax/data``; :data:`zmpjax.config.SWEEPS`, :data:`~zmpjax.config.CONFIGS`);
``zmpjax init DIR`` copies them into ``DIR`` with the checkout's layout, so the
README's commands (``zmpjax sweep sweeps/engine_check.yaml``, ``zmpjax simulate
configs/atlas_cart.yaml``) run there and the copies can be edited
(``zmpjax reproduce --sweeps DIR/sweeps`` reads them). Nothing is overwritten: a file
already there ends the verb in one line before anything is copied.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

SUBFOLDERS = ("sweeps", "sweeps/quick", "configs")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``init`` verb to the ``zmpjax`` parser."""
    p = sub.add_parser(
        "init", help="copy the packaged sweeps/ and configs/ into a folder (default: here)"
    )
    p.add_argument("folder", type=Path, nargs="?", default=Path("."), help="target folder")
    p.set_defaults(func=_init)


def packaged_files() -> list[tuple[Path, Path]]:
    """(source, path relative to the target) of every packaged sweep file and config."""
    from zmpjax.config import DATA

    return [
        (src, Path(sub) / src.name)
        for sub in SUBFOLDERS
        for src in sorted((DATA / sub).glob("*.yaml"))
    ]


def copy_files(folder: Path) -> list[Path]:
    """Copy :func:`packaged_files` into ``folder``; the paths written. ValueError (one line,
    nothing copied) where a target exists."""
    files = packaged_files()
    for _, rel in files:
        if (folder / rel).exists() or (folder / rel).is_symlink():
            raise ValueError(
                f"{folder / rel}: exists; zmpjax init writes into a folder without sweeps/ "
                "and configs/ files of the same names"
            )
    written = []
    for src, rel in files:
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, folder / rel)
        written.append(folder / rel)
    return written


def _init(args: argparse.Namespace) -> int:
    written = copy_files(args.folder)
    n_sweeps = sum(p.parent.name != "configs" for p in written)
    print(
        f"{args.folder}: {n_sweeps} sweep files in sweeps/ (quick ones in sweeps/quick/) and "
        f"{len(written) - n_sweeps} configs in configs/; try: zmpjax sweep "
        f"{Path('sweeps') / 'engine_check.yaml'}"
    )
    return 0
