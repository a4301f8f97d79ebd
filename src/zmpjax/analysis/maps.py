"""Stability maps from a result table (thesis Fig. 2.7 and 2.8), never re-simulating.

A map is a heat map of one metric aggregated per (x, y) grid cell over every
row sharing those values (the axes not on the plot are averaged over: the
stable fraction is the share of them that survive), one panel per value of
``panel`` (CoM height by default), with

- the outline of the fully stable cells (value ``stable`` only: the edges
  between cells whose every row is stable and the others),
- iso-speed lines v = d_S / T_S at 2.5 and 3.25 km/h (Table 2.2's speed bound
  and the faster one the thesis allows at high CoM heights) where the axes
  are step time and step size, or straight lines where one axis is speed.

Walking speed is the derived column ``speed`` [km/h] = 3.6 step_size/step_time.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.collections import LineCollection

from zmpjax.analysis.map_kinds import ALL_KINDS, KINDS, ROBUSTNESS_KINDS  # noqa: F401  (API)
from zmpjax.analysis.plotting import save_figure

KMH = 3.6
ISO_SPEEDS = (2.5, 3.25)  # km/h (thesis §2.3.2, Fig. 2.7)

# column: (axis label, scale from stored to displayed value)
LABELS = {
    "com_height": ("CoM height $z_c$ [m]", 1.0),
    "step_size": ("step size $d_S$ [m]", 1.0),
    "step_width": ("lateral step width $w$ [m]", 1.0),
    "step_time": ("step time $T_S$ [s]", 1.0),
    "double_support": ("double support $f_{DS}$ [%]", 100.0),
    "speed": ("walking speed $v$ [km/h]", 1.0),
    "impulse_scale": ("impulse scale [-]", 1.0),
    "stable": ("stable fraction", 1.0),
    "worst_zmp_margin": ("worst ZMP margin [m]", 1.0),
    "n_failed": ("failed pushes", 1.0),
    "robustness": ("robustness (largest push / worst single-support push)", 1.0),
    "robustness_push": ("largest survivable push [kg m/s]", 1.0),
}
ROBUSTNESS_LEVELS = (0.5, 0.8, 0.9, 0.99)  # contour lines of robustness maps (issue 15)


def with_speed(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` plus the column ``speed`` [km/h] (rounded so equal speeds group together)."""
    if "speed" in df.columns or not {"step_size", "step_time"} <= set(df.columns):
        return df
    out = df.copy()
    out["speed"] = np.round(KMH * out["step_size"] / out["step_time"], 9)
    return out


def _label(col: str) -> tuple[str, float]:
    return LABELS.get(col, (col, 1.0))


def _edges(values: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres: midpoints, half a spacing beyond the ends."""
    if len(values) == 1:
        half = 0.5 * (abs(values[0]) * 0.1 or 0.5)
        return np.array([values[0] - half, values[0] + half])
    mid = 0.5 * (values[1:] + values[:-1])
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def _outline(full: np.ndarray, xe: np.ndarray, ye: np.ndarray) -> list:
    """Edges between fully stable cells (``full[j, i]``) and the rest (or the grid edge)."""
    ny, nx = full.shape
    pad = np.pad(full, 1, constant_values=False)
    segs = []
    for j in range(ny):
        for i in range(nx):
            if not full[j, i]:
                continue
            if not pad[j + 1, i]:  # left
                segs.append([(xe[i], ye[j]), (xe[i], ye[j + 1])])
            if not pad[j + 1, i + 2]:  # right
                segs.append([(xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])])
            if not pad[j, i + 1]:  # below
                segs.append([(xe[i], ye[j]), (xe[i + 1], ye[j])])
            if not pad[j + 2, i + 1]:  # above
                segs.append([(xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])])
    return segs


def _iso_speed(ax, x: str, y: str, xs: float, ys: float, speeds: Sequence[float]) -> list:
    """Draw the iso-speed lines in display units; return their legend handles."""
    styles = (("--", "tab:blue"), (":", "darkviolet"), ("-.", "tab:cyan"))
    handles = []
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    for k, v in enumerate(speeds):
        ls, color = styles[k % 3]
        style = dict(color=color, lw=2.2, ls=ls, label=f"{v:g} km/h")
        if {x, y} == {"step_time", "step_size"}:
            if x == "step_time":
                tt = np.linspace(x0, x1, 200)
                xx, yy = tt, v / KMH * tt / xs * ys
            else:
                tt = np.linspace(y0, y1, 200)
                xx, yy = v / KMH * tt / ys * xs, tt
            visible = ((xx >= x0) & (xx <= x1) & (yy >= y0) & (yy <= y1)).any()
            (h,) = ax.plot(xx, yy, **style)
        elif x == "speed":
            visible = x0 <= v * xs <= x1
            h = ax.axvline(v * xs, **style)
        elif y == "speed":
            visible = y0 <= v * ys <= y1
            h = ax.axhline(v * ys, **style)
        else:
            return []
        if visible:  # a legend entry only for lines inside the swept range
            handles.append(h)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    return handles


def _aggregated(df: pd.DataFrame, used: set[str]) -> list[str]:
    """Swept columns (other than those plotted) that vary: the map averages over them."""
    from zmpjax.scenarios.cart_robustness import PLANE_METRICS
    from zmpjax.sim.push_test import METRICS

    skip = set(METRICS) | set(PLANE_METRICS) | {"config_id", "speed"} | used
    out = []
    for c in df.columns:
        if c in skip:
            continue
        n = df[c].nunique()
        if n > 1:
            out.append(f"{c} ({n})")
    return out


def map_table(
    df: pd.DataFrame, x: str, y: str, value: str = "stable", agg: str = "mean"
) -> pd.DataFrame:
    """``agg(value)`` per (y, x) cell: index = sorted y values, columns = sorted x values.

    ``stable`` is averaged as a float (the stable fraction). Cells without rows are NaN.
    """
    df = with_speed(df)
    data = df.assign(**{value: df[value].astype(float)}) if value == "stable" else df
    return (
        data.groupby([y, x], observed=True)[value]
        .agg(agg)
        .unstack(x)
        .sort_index()
        .sort_index(axis=1)
    )


def plot_map(
    df: pd.DataFrame,
    x: str,
    y: str,
    panel: str | None = "com_height",
    value: str = "stable",
    out_dir: str | Path = "results/maps",
    name: str = "map",
    agg: str = "mean",
    iso_speeds: Sequence[float] = ISO_SPEEDS,
    title: str | None = None,
    note: str | None = None,
    levels: Sequence[float] | None = None,
) -> list[Path]:
    """Heat map of ``agg(value)`` over (x, y), one panel per ``panel`` value; PNG + PDF.

    df: a sweep table (:func:`zmpjax.load`); x, y: numeric columns or
    ``speed`` [km/h]; panel: a column (None: one panel); value: a metric
    column (``stable`` is shown as the stable fraction on a fixed 0-1 scale
    with the outline of the fully stable cells); agg: a pandas aggregation
    (``mean``, ``min``, ``max``); title / note: replace the heading / add a
    line to it (e.g. the row selection); levels: contour lines of a continuous
    value at these levels (default :data:`ROBUSTNESS_LEVELS` for ``robustness``,
    drawn through the cell centres). Returns the written paths (png, pdf).
    """
    if levels is None and value == "robustness":
        levels = ROBUSTNESS_LEVELS
    df = with_speed(df)
    for col in (x, y, value, *([panel] if panel else [])):
        if col not in df.columns:
            raise ValueError(
                f"no column {col!r} in the dataset; columns: {', '.join(map(str, df.columns))}"
            )
    if len(df) == 0:
        raise ValueError("no rows to plot (check --where)")
    for col in (x, y):
        if not pd.api.types.is_numeric_dtype(df[col]):
            raise ValueError(f"map axis {col!r} must be numeric")
    is_stable = value == "stable"
    xs, ys = _label(x)[1], _label(y)[1]
    panels = sorted(df[panel].unique().tolist()) if panel else [None]
    xv, yv = np.sort(df[x].unique()), np.sort(df[y].unique())
    xe, ye = _edges(xv * xs), _edges(yv * ys)
    n = len(panels)
    ncols = min(n, 3)
    nrows = -(-n // ncols)
    fig, axes = plt.subplots(
        nrows,
        ncols,
        figsize=(4.6 * ncols + 1.2, 3.9 * nrows),
        squeeze=False,
        constrained_layout=True,
    )
    grids = [
        map_table(df if p is None else df[df[panel] == p], x, y, value, agg)
        .reindex(index=yv, columns=xv)
        .to_numpy(float)
        for p in panels
    ]
    if is_stable:
        vmin, vmax, cmap = 0.0, 1.0, "RdYlGn"
    else:
        finite = np.concatenate([g[np.isfinite(g)] for g in grids]) if grids else np.array([0.0])
        vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        cmap = "viridis"
    handles = []
    for k, (p, Z) in enumerate(zip(panels, grids)):
        ax = axes[k // ncols][k % ncols]
        mesh = ax.pcolormesh(
            xe, ye, np.ma.masked_invalid(Z), cmap=cmap, vmin=vmin, vmax=vmax, shading="flat"
        )
        ax.set_xlim(xe[0], xe[-1])
        ax.set_ylim(ye[0], ye[-1])
        if is_stable:
            segs = _outline(np.isclose(np.nan_to_num(Z, nan=0.0), 1.0), xe, ye)
            if segs:
                ax.add_collection(LineCollection(segs, colors="black", linewidths=2.4))
        if levels and not is_stable and len(xv) > 1 and len(yv) > 1 and np.isfinite(Z).any():
            inside = [lv for lv in levels if vmin < lv < vmax]
            if inside:
                cs = ax.contour(
                    xv * xs, yv * ys, np.ma.masked_invalid(Z), levels=sorted(inside),
                    colors="white", linewidths=1.4,
                )  # fmt: skip
                ax.clabel(cs, fmt=lambda v: f"{v:g}", fontsize=8)
        drawn = _iso_speed(ax, x, y, xs, ys, iso_speeds)
        handles += [h for h in drawn if h.get_label() not in {g.get_label() for g in handles}]
        if len(xv) <= 12 and x != "speed":  # ticks on the swept values (speeds are irregular)
            ax.set_xticks(xv * xs)
        if len(yv) <= 12 and y != "speed":
            ax.set_yticks(yv * ys)
        ax.set_xlabel(_label(x)[0])
        ax.set_ylabel(_label(y)[0])
        if p is not None:
            scale = _label(panel)[1]
            unit = (
                _label(panel)[0].rsplit("[", 1)[-1].rstrip("]") if "[" in _label(panel)[0] else ""
            )
            shown = f"{p * scale:g} {unit}".strip() if isinstance(p, (int, float)) else str(p)
            ax.set_title(f"{_label(panel)[0].split(' [')[0]} = {shown}")
    for k in range(n, nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    bar = fig.colorbar(mesh, ax=[axes[k // ncols][k % ncols] for k in range(n)], shrink=0.9)
    label = _label(value)[0] if is_stable else f"{agg} {_label(value)[0]}"
    bar.set_label(label)
    if is_stable:
        handles = [
            plt.Line2D([], [], color="black", lw=2.4, label="all stable (outline)"),
            *handles,
        ]
    if handles:
        fig.legend(
            handles=handles,
            loc="outside lower center",
            ncols=len(handles),
            fontsize=9,
            frameon=False,
        )
    notes = _aggregated(df, {x, y, value, *([panel] if panel else [])})
    heading = title or f"{label} over {_label(y)[0].split(' [')[0]} × {_label(x)[0].split(' [')[0]}"
    if notes:
        heading += f"\n{agg} over: " + ", ".join(notes)
    if note:
        heading += f"\n{note}"
    fig.suptitle(heading, fontsize=10)
    return save_figure(fig, out_dir, name)


def plot_kind(
    df: pd.DataFrame, kind: str, out_dir: str | Path, name: str | None = None, **kw
) -> list[Path]:
    """One of :data:`ALL_KINDS` (``step_map`` Fig. 2.7, ``ds_map`` / ``ds_speed_map`` Fig. 2.8,
    ``margin_map``; ``robustness_map`` / ``robustness_ds_map`` of robustness datasets)."""
    if kind not in ALL_KINDS:
        raise ValueError(f"unknown map kind {kind!r}; allowed: {', '.join(ALL_KINDS)}")
    return plot_map(df, out_dir=out_dir, name=name or kind, **{**ALL_KINDS[kind], **kw})
