"""How much stepping buys (issue 32): robustness with and without step adjustment, per gait.

Reads a ``cart_walking_robustness`` dataset swept over ``max_steps`` (0: fixed
footholds, today's walk; N > 0: up to N capture steps, :mod:`zmpjax.control.stepping`;
``sweeps/quick/table_2_2_stepping.yaml``). ``robustness`` is in units of the worst
single-support push P = m ω r (thesis eq. 2.25) in both; with fixed footholds it is
capped near 1 (the capture-point bound of one foot), with stepping the standing
robot's is d_N / r (Koolen et al. 2012's recursion, :mod:`zmpjax.control.capturability`).

* :func:`stepping_ratio`: per gait, robustness without and with stepping and their
  ratio (the ratio map);
* :func:`stepping_boxes` / :func:`format_boxes`: the Table 2.2 box at each robustness
  level ρ with and without stepping (:func:`zmpjax.analysis.bounds_table.level_frame`:
  a gait is in when every push up to ρ P survives);
* :func:`ratio_map`: the ratio as a map over step time × step size per CoM height
  (least over f_DS), :func:`zmpjax.analysis.maps.plot_map`.

Nothing here simulates.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from zmpjax.analysis.bounds import WALKING
from zmpjax.analysis.bounds_table import level_frame
from zmpjax.analysis.maps import plot_map

STEPS = "max_steps"
LEVELS = (0.5, 0.9, 0.99, 1.5, 2.0)  # issue 32's boxes, and two only stepping reaches


def _split(df: pd.DataFrame, steps: int | None) -> tuple[pd.DataFrame, pd.DataFrame, int]:
    """(fixed rows, stepping rows, N): max_steps 0 and N (default the largest swept)."""
    missing = [c for c in (*WALKING, "robustness", STEPS) if c not in df.columns]
    if missing:
        raise ValueError(f"a stepping dataset needs column(s) {', '.join(missing)}")
    values = sorted(int(v) for v in df[STEPS].unique())
    n = max(values) if steps is None else int(steps)
    if 0 not in values or n not in values or n == 0:
        raise ValueError(f"need rows at max_steps 0 and {n} > 0; the dataset has {values}")
    fixed, stepped = (df[df[STEPS] == k] for k in (0, n))
    for part in (fixed, stepped):
        if part.duplicated(list(WALKING)).any():
            raise ValueError("several rows per gait at one max_steps: select one (--where)")
    return fixed, stepped, n


def stepping_ratio(df: pd.DataFrame, steps: int | None = None) -> pd.DataFrame:
    """One row per gait present at both max_steps 0 and N (default the largest swept):
    the walking variables, ``fixed`` and ``stepping`` (robustness × P), ``ratio``
    (stepping / fixed), ``gain`` (stepping − fixed, × P), each map's weakest phase
    and whether its search was capped (a lower bound), and ``max_steps`` N."""
    fixed, stepped, n = _split(df, steps)
    cols = ["robustness", "weakest_phase", "robustness_capped"]
    keep = [c for c in cols if c in df.columns]
    a = fixed[[*WALKING, *keep]].rename(columns={c: f"{c}_fixed" for c in keep})
    b = stepped[[*WALKING, *keep]].rename(columns={c: f"{c}_stepping" for c in keep})
    out = a.merge(b, on=list(WALKING), how="inner", validate="one_to_one")
    out = out.rename(columns={"robustness_fixed": "fixed", "robustness_stepping": "stepping"})
    out["ratio"] = out.stepping / out.fixed.where(out.fixed > 0)
    out["gain"] = out.stepping - out.fixed
    out[STEPS] = n
    return out.sort_values(list(WALKING)).reset_index(drop=True)


def stepping_boxes(df: pd.DataFrame, levels=LEVELS, steps: int | None = None) -> pd.DataFrame:
    """The Table 2.2 box per level (rows of :func:`~zmpjax.analysis.bounds_table.level_frame`)
    for the fixed-foothold rows and for the rows at max_steps N, column ``max_steps``."""
    fixed, stepped, n = _split(df, steps)
    cols = [c for c in (*WALKING, "robustness", "worst_zmp_margin", "config_id") if c in df]
    parts = [
        level_frame(part[cols], levels).assign(max_steps=k)
        for k, part in ((0, fixed), (n, stepped))
    ]
    return pd.concat(parts, ignore_index=True)


def format_boxes(boxes: pd.DataFrame) -> str:
    """Markdown of :func:`stepping_boxes`: per level, the box without and with stepping."""
    head = (
        "| level ρ | max_steps | z_c [m] | v_max [km/h] | d_S max [m] | T_S min [s] | "
        "f_DS [%] | inside |"
    )
    lines = [head, "|" + "---|" * 8]
    for r in boxes.sort_values(["level", "max_steps"]).itertuples():
        if np.isnan(r.z_lo):
            lines.append(
                f"| {r.level:g} | {r.max_steps} | no all-stable box ({r.n_stable} of "
                f"{r.n_rows} gaits reach ρ) ||||| "
            )
            continue
        lines.append(
            f"| {r.level:g} | {r.max_steps} | {r.z_lo:.4g}–{r.z_hi:.4g} | {r.v_max_kmh:.4g} | "
            f"{r.s_max:.4g} | {r.t_min:.4g} | {r.f_lo_pct:.4g}–{r.f_hi_pct:.4g} | "
            f"{r.n_inside} of {r.n_rows} |"
        )
    return "\n".join(lines) + "\n"


def ratio_map(ratio: pd.DataFrame, out_dir: str | Path, name: str = "stepping_ratio") -> list[Path]:
    """The ratio of :func:`stepping_ratio` over step time × step size, one panel per CoM
    height, least over f_DS (PNG + PDF paths)."""
    n = int(ratio[STEPS].iloc[0])
    return plot_map(
        ratio[[*WALKING, "ratio"]],  # only the gait axes: plot_map names the others' spread
        x="step_time",
        y="step_size",
        value="ratio",
        agg="min",
        out_dir=out_dir,
        name=name,
        title=(
            f"How much stepping buys: robustness with ≤ {n} capture step(s) / with fixed "
            "footholds (least over f_DS)"
        ),
        levels=(1.1, 1.5, 2.0),
    )
