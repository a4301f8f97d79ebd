"""What the dataset verbs (``plot``, ``bounds``) share: ``--where KEY=VALUE`` row selection
over a loaded dataset (:func:`zmpjax.load`)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd


def add_where(parser: argparse.ArgumentParser) -> None:
    """Add the repeatable ``--where KEY=VALUE`` option to a dataset verb."""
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


def load_rows(args: argparse.Namespace) -> pd.DataFrame:
    """The dataset ``args.dataset``, its rows selected by ``args.where`` (ValueError when
    it has none)."""
    from zmpjax.sweep.storage import load

    df = load(args.dataset)
    if len(df) == 0:
        raise ValueError(f"{args.dataset}: dataset has no finished rows")
    return select(df, args.where)
