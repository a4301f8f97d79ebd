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

from zmpjax.analysis.bounds import KMH, MARGIN, ROWS, THESIS, Bound, Bounds, derive_bounds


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


# --- Table 2.2 at any robustness level (issue 15) --------------------------------------

ROBUSTNESS = "robustness"
LEVELS = (0.5, 0.8, 0.9, 0.95, 0.99)  # the level table of the report


def at_level(df: pd.DataFrame, level: float) -> pd.DataFrame:
    """``df`` with ``stable`` := ``robustness >= level``: a robustness dataset
    (``cart_walking_robustness``: the largest push every slot survives, × the worst
    single-support push) read as the binary test at impulse_scale = level. At the
    sweep's own impulse_scale (0.99) this is the binary test's verdict exactly.
    ValueError (one line) for a dataset without ``robustness`` or a level ≤ 0."""
    if ROBUSTNESS not in df.columns:
        raise ValueError(
            "--level needs a robustness dataset (a 'robustness' column, e.g. scenario "
            "cart_walking_robustness); this dataset has none"
        )
    if not np.isfinite(level) or level <= 0:
        raise ValueError(f"--level {level:g}: a level must be a number > 0 (x the worst push)")
    out = df.copy()
    out["stable"] = df[ROBUSTNESS].to_numpy(float) >= level  # NaN: not stable
    return out


def level_frame(df: pd.DataFrame, levels=LEVELS) -> pd.DataFrame:
    """The Table 2.2 box at each level (rows), display units: z [m], v_max [km/h],
    s_max [m], t_min [s], f_DS [%]; NaN where no box is all-stable at that level."""
    rows = []
    for level in levels:
        b = derive_bounds(at_level(df, float(level)))
        box = b.box
        get = lambda k, s=1.0, box=box: box[k] * s if k in box else np.nan  # noqa: E731
        rows.append(
            dict(
                level=float(level),
                z_lo=get("z_lo"),
                z_hi=get("z_hi"),
                v_max_kmh=get("v_max", KMH),
                s_max=get("s_max"),
                t_min=get("t_min"),
                f_lo_pct=get("f_lo", 100.0),
                f_hi_pct=get("f_hi", 100.0),
                n_inside=b.n_inside,
                n_stable=b.n_stable,
                n_rows=b.n_rows,
            )
        )
    return pd.DataFrame(rows).round(9)


def format_levels(df: pd.DataFrame, levels=LEVELS) -> str:
    """Markdown of :func:`level_frame`: one Table 2.2 box per robustness level."""
    f = level_frame(df, levels)
    head = "| level ρ | z_c [m] | v_max [km/h] | d_S max [m] | T_S min [s] | f_DS [%] | inside |"
    lines = [head, "|" + "---|" * 7]
    for r in f.itertuples():
        if np.isnan(r.z_lo):
            lines.append(
                f"| {r.level:g} | no all-stable box ({r.n_stable} of {r.n_rows} stable) |||||"
            )
            continue
        lines.append(
            f"| {r.level:g} | {r.z_lo:.4g}–{r.z_hi:.4g} | {r.v_max_kmh:.4g} | {r.s_max:.4g} | "
            f"{r.t_min:.4g} | {r.f_lo_pct:.4g}–{r.f_hi_pct:.4g} | {r.n_inside} of {r.n_rows} |"
        )
    return "\n".join(lines) + "\n"


def parse_levels(text: str) -> list[float]:
    """``"0.5,0.9"`` -> [0.5, 0.9]; ValueError (one line) for anything but numbers > 0."""
    out = []
    for part in str(text).split(","):
        try:
            value = float(part)
        except ValueError:
            raise ValueError(
                f"--level {text!r}: expected numbers > 0, e.g. 0.99 or 0.5,0.9"
            ) from None
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"--level {text!r}: a level must be a number > 0, got {part.strip()}")
        out.append(value)
    return out
