"""Table 2.2 in the thesis's layout (Markdown and CSV) from :class:`~zmpjax.analysis.bounds.Bounds`.

One row per walking variable of the table (:data:`~zmpjax.analysis.bounds.ROWS`),
our bound beside the thesis's (:data:`~zmpjax.analysis.bounds.THESIS`), each with
the grid resolution behind it and the configuration that limits it.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from zmpjax.analysis.bounds import MARGIN, ROWS, THESIS, Bound, Bounds


def _fmt(x: float | None, scale: float = 1.0) -> str:
    return "-" if x is None else f"{x * scale:.4g}"


def to_frame(bounds: Bounds, thesis: bool = True) -> pd.DataFrame:
    """Table 2.2 as a DataFrame in display units (m, km/h, m, s, %), one row per parameter.

    Columns: parameter, lower, upper, unit, (thesis_lower, thesis_upper),
    lower_resolution, upper_resolution (grid spacing beyond the bound; NaN at
    the grid edge), grid_min, grid_max, fixed, lower_limit/upper_limit
    (config_id of the least-margin unstable row just beyond the bound).
    """
    rows = []
    for key, label, unit, scale in ROWS:
        b = bounds.bounds.get(key)
        row: dict[str, Any] = {"parameter": label, "key": key, "unit": unit}
        get = lambda v, scale=scale: np.nan if v is None else v * scale  # noqa: E731
        row["lower"] = get(b.lower) if b else np.nan
        row["upper"] = get(b.upper) if b else np.nan
        if thesis:
            row["thesis_lower"], row["thesis_upper"] = (
                np.nan if v is None else v for v in THESIS[key]
            )
        for side in ("lower", "upper"):
            row[f"{side}_resolution"] = get(getattr(b, f"{side}_resolution")) if b else np.nan
        row["grid_min"] = b.grid_min * scale if b else np.nan
        row["grid_max"] = b.grid_max * scale if b else np.nan
        row["fixed"] = b.fixed if b else False
        for side in ("lower", "upper"):
            row[f"{side}_unstable_beyond"] = getattr(b, f"{side}_unstable") if b else 0
            lim = getattr(b, f"{side}_limit") if b else None
            row[f"{side}_limit"] = pd.NA if lim is None else lim
        rows.append(row)
    out = pd.DataFrame(rows)
    numeric = ["lower", "upper", "lower_resolution", "upper_resolution", "grid_min", "grid_max"]
    out[numeric] = out[numeric].astype(float).round(9)  # drop float noise of s/t and unit scaling
    for side in ("lower", "upper"):
        out[f"{side}_limit"] = out[f"{side}_limit"].astype("Int64")
    return out


def write_csv(bounds: Bounds, path: str | Path, thesis: bool = True) -> Path:
    """Write :func:`to_frame` as CSV to ``path``; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    to_frame(bounds, thesis).to_csv(path, index=False)
    return path


def _cell(b: Bound | None, side: str, scale: float) -> str:
    if b is None:
        return "none"
    value = getattr(b, side)
    if value is None:
        return "-"
    text = _fmt(value, scale)
    if b.fixed:
        return f"{text} (fixed)"
    res = getattr(b, f"{side}_resolution")
    sign = "−" if side == "lower" else "+"
    return f"{text} (grid edge)" if res is None else f"{text} ({sign}{_fmt(res, scale)})"


def format_table(bounds: Bounds, thesis: bool = True) -> str:
    """Markdown in the layout of Table 2.2 (Parameter | Lower Bound | Upper Bound | Unit).

    Each bound shows, in parentheses, the grid spacing to the next swept value
    beyond it (how far the true bound may lie) or "grid edge"; with
    ``thesis=True`` the thesis's Table 2.2 values stand alongside. Below the
    table: the rows inside the box, the least-margin configuration, and the
    unstable configuration that limits each bound.
    """
    head = ["Parameter", "Lower Bound", "Upper Bound", "Unit"]
    if thesis:
        head += ["Thesis lower", "Thesis upper"]
    head += ["Swept"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key, label, unit, scale in ROWS:
        b = bounds.bounds.get(key)
        cells = [label, _cell(b, "lower", scale), _cell(b, "upper", scale), unit]
        if thesis:
            cells += [_fmt(v) for v in THESIS[key]]
        cells.append("" if b is None else f"{_fmt(b.grid_min, scale)}–{_fmt(b.grid_max, scale)}")
        lines.append("| " + " | ".join(cells) + " |")
    out = io.StringIO()
    out.write("\n".join(lines) + "\n\n")
    if bounds.empty:
        out.write(
            f"No all-stable box: every grid point has an unstable row ({bounds.n_rows} rows, {bounds.n_stable} stable).\n"
        )
        return out.getvalue()
    out.write(
        f"Inside the box: {bounds.n_inside} of {bounds.n_rows} configurations "
        f"({bounds.n_points} grid points; {bounds.n_stable} stable in all); "
        f"{bounds.n_tied} all-stable box(es) of that size. "
        f"(+x / −x): distance to the next swept value beyond the bound, where the true bound lies.\n"
    )
    if bounds.other_axes:
        held = ", ".join(
            f"{k} ∈ {{{', '.join(map(str, v))}}}" for k, v in bounds.other_axes.items()
        )
        out.write(f"Holds for every value of the other swept axes: {held}.\n")
    if bounds.least_margin:
        lm = bounds.least_margin
        out.write(
            f"Least-margin configuration inside: config_id {lm['config_id']} (z_c {lm['com_height']:.4g} m, "
            f"d_S {lm['step_size']:.4g} m, T_S {lm['step_time']:.4g} s, f_DS {lm['double_support'] * 100:.4g} %), "
            f"worst ZMP margin {lm[MARGIN]:.4g} m.\n"
        )
    for key, label, _unit, _scale in ROWS:
        b = bounds.bounds[key]
        for side in ("lower", "upper"):
            n, lim = getattr(b, f"{side}_unstable"), getattr(b, f"{side}_limit")
            if n:
                out.write(
                    f"- {label} {side} bound: one grid step beyond admits {n} unstable "
                    f"configuration(s), least margin: config_id {lim}.\n"
                )
    return out.getvalue()


def format_csv(bounds: Bounds, thesis: bool = True) -> str:
    """:func:`to_frame` as CSV text."""
    buf = io.StringIO()
    to_frame(bounds, thesis).to_csv(buf, index=False)
    return buf.getvalue()
