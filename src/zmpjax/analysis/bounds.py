"""Table 2.2 from a result table: the largest all-stable box of walking variables.

A *box* is a set of bounds on the walking variables of the thesis's Table 2.2,
each bound a value of the swept grid::

    z_lo <= com_height <= z_hi            CoM height z_c          [m]
    step_size / step_time <= v_max        walking speed           [m/s]
    step_size <= s_max                    step size d_S           [m]
    step_time >= t_min                    step time T_S           [s]
    f_lo <= double_support <= f_hi        double-support fraction f_DS

(``z_*``, ``s_max``, ``t_min`` and ``f_*`` are values of their grid axes;
``v_max`` is one of the speeds ``s/t`` of the grid's (step size, step time)
pairs.) A configuration (row) is *inside* a box when its walking variables
satisfy all seven inequalities. Rows that differ only in other swept axes
(``zmp_limit_region``, ``impulse_scale``, ...) all count: a box is *all-stable*
when every row inside it is stable, whatever those other axes are (select a
subset of the table first to condition on them).

**Largest box.** Among all-stable boxes, the one with the most rows inside.
Boxes that select the same rows are one box, reported *tight*: every bound is
attained by a row inside (``v_max`` is the largest speed inside, ``s_max`` the
largest step size inside, ...). **Ties** (different row sets of equal size)
are broken, in this order, by

1. the larger least ``worst_zmp_margin`` inside the box (the safest box;
   skipped when the table has no margin column, NaN counts as -inf);
2. the larger ``v_max``; 3. the larger ``s_max``; 4. the smaller ``t_min``;
5. the wider CoM-height range, then the wider double-support range (in grid
   steps); 6. the lower ``z_lo``, then the lower ``f_lo``.

Speed comes first because it is the bound the thesis states for gait design
(Table 2.2, §2.3.2 "the limit is set on the walking speed").

**Algorithm.** Exhaustive and exact over the grid. The rows are binned into a
4-d count array ``N[z, s, t, f]`` (and ``U`` for unstable rows). For each
candidate ``v_max`` the (s, t) cells faster than it are zeroed, and prefix sums
(ascending in z, s, f; descending in t) turn every box count into four look-ups
(inclusion-exclusion on the two ranged axes). Tightness is one comparison with
the box moved one grid step inwards on each bound. Cost per ``v_max``:
``O(nz² ns nt nf²)`` array operations.

Per bound, :class:`Bound` reports the grid resolution behind it (the distance
to the next grid value beyond it: the true bound lies somewhere in that gap;
``None`` at the edge of the swept range) and the unstable rows that moving the
bound one step outwards would admit (the configuration that limits it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

WALKING = ("com_height", "step_size", "step_time", "double_support")
MARGIN = "worst_zmp_margin"
KMH = 3.6
_ROUND = 12  # decimals: speeds s/t equal up to float noise are one grid speed

# Table 2.2 of the thesis (km/h, not the printed "km/s"; double support in %).
THESIS = {
    "com_height": (0.5, 0.9),
    "speed": (None, 2.5),
    "step_size": (None, 0.45),
    "step_time": (0.5, None),
    "double_support": (40.0, 80.0),
}
ROWS = (  # key, Table 2.2 label, display unit, scale from SI to display
    ("com_height", "Center of mass height z_CoM", "m", 1.0),
    ("speed", "Walking speed", "km/h", KMH),
    ("step_size", "Step width (size) d_S", "m", 1.0),
    ("step_time", "Step time T_S", "s", 1.0),
    ("double_support", "Double support time f_DS", "%", 100.0),
)
TIE_RULE = (
    "most rows inside; ties: larger least worst_zmp_margin, larger v_max, larger s_max, "
    "smaller t_min, wider z range, wider f_DS range, lower z_lo, lower f_lo"
)


@dataclass(frozen=True)
class Bound:
    """One row of Table 2.2, in SI units (speed m/s, double support a fraction).

    ``lower``/``upper`` are None where the table has no such bound (speed, step
    size: upper only; step time: lower only). ``*_resolution`` is the spacing
    to the next grid value beyond the bound (None: the bound is at the edge of
    the swept values). ``*_unstable`` counts the unstable rows that moving the
    bound one grid step outwards would admit, ``*_limit`` is the ``config_id``
    of the least-margin one of them. ``fixed``: the axis was not swept.
    """

    key: str
    lower: float | None
    upper: float | None
    grid_min: float
    grid_max: float
    fixed: bool = False
    lower_resolution: float | None = None
    upper_resolution: float | None = None
    lower_unstable: int = 0
    upper_unstable: int = 0
    lower_limit: int | None = None
    upper_limit: int | None = None


@dataclass(frozen=True)
class Bounds:
    """Result of :func:`derive_bounds`.

    ``box``: the seven bounds by name (``z_lo z_hi v_max s_max t_min f_lo
    f_hi``, SI); empty when no configuration is stable. ``n_inside`` rows
    (``n_points`` distinct walking-variable points) lie inside, out of
    ``n_rows`` (``n_stable`` stable). ``n_tied``: number of distinct all-stable
    boxes of the same size. ``least_margin``: the row inside with the least
    ``worst_zmp_margin`` (config_id, walking variables, margin) or None.
    ``other_axes``: swept non-walking axes the box holds for all values of.
    """

    box: dict[str, float]
    bounds: dict[str, Bound]
    n_inside: int
    n_points: int
    n_rows: int
    n_stable: int
    n_tied: int
    least_margin: dict[str, Any] | None
    other_axes: dict[str, list[Any]] = field(default_factory=dict)
    tie_rule: str = TIE_RULE

    @property
    def empty(self) -> bool:
        return self.n_inside == 0


def _other_axes(df: pd.DataFrame) -> dict[str, list[Any]]:
    from zmpjax.sim.push_test import METRICS

    columns = df.attrs.get("columns")
    if isinstance(columns, dict):
        names = [n for n, spec in columns.items() if spec.get("role") == "swept"]
    else:
        names = [n for n in df.columns if n not in METRICS and n != "config_id"]
    out = {}
    for n in names:
        if n in WALKING or n not in df.columns:
            continue
        values = pd.unique(df[n].astype(object) if df[n].dtype == "category" else df[n])
        if len(values) > 1:
            out[n] = sorted(values.tolist(), key=str)
    return out


def _speeds(s: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.round(s / t, _ROUND)


def _rows_in(cols: dict[str, np.ndarray], box: dict[str, float]) -> np.ndarray:
    """Boolean mask of the rows inside ``box`` (cols: z, s, t, f, v arrays)."""
    return (
        (cols["z"] >= box["z_lo"])
        & (cols["z"] <= box["z_hi"])
        & (cols["v"] <= box["v_max"])
        & (cols["s"] <= box["s_max"])
        & (cols["t"] >= box["t_min"])
        & (cols["f"] >= box["f_lo"])
        & (cols["f"] <= box["f_hi"])
    )


def _box_counts(P: np.ndarray) -> np.ndarray:
    """Counts of every (z_lo, z_hi, s_max, t_min, f_lo, f_hi) box from prefix sums.

    P: (nz+1, ns, nt, nf+1) zero-padded cumulative counts (z, s, f ascending,
    t descending). Returns (nz, nz, ns, nt, nf, nf); boxes with z_lo > z_hi or
    f_lo > f_hi are 0.
    """
    hi, lo = P[1:], P[:-1]
    C = (
        hi[:, :, :, 1:][None, :, :, :, None, :]
        - lo[:, :, :, 1:][:, None, :, :, None, :]
        - hi[:, :, :, :-1][None, :, :, :, :, None]
        + lo[:, :, :, :-1][:, None, :, :, :, None]
    )
    nz, nf = P.shape[0] - 1, P.shape[3] - 1
    valid = (
        np.triu(np.ones((nz, nz), bool))[:, :, None, None, None, None]
        & np.triu(np.ones((nf, nf), bool))[None, None, None, None, :, :]
    )
    return np.where(valid, C, 0)


def _prefix(N: np.ndarray) -> np.ndarray:
    P = N.cumsum(0).cumsum(1)[:, :, ::-1].cumsum(2)[:, :, ::-1].cumsum(3)
    return np.pad(P, ((1, 0), (0, 0), (0, 0), (1, 0)))


def _shift(C: np.ndarray, axis: int, step: int) -> np.ndarray:
    """C moved one index along axis (``out[i] = C[i + step]``), zero beyond the end."""
    out = np.zeros_like(C)
    src = [slice(None)] * C.ndim
    dst = [slice(None)] * C.ndim
    if step > 0:
        src[axis], dst[axis] = slice(1, None), slice(None, -1)
    else:
        src[axis], dst[axis] = slice(None, -1), slice(1, None)
    out[tuple(dst)] = C[tuple(src)]
    return out


def _tight(C: np.ndarray) -> np.ndarray:
    """Boxes whose every bound (except v_max) is attained: moving it inwards loses rows."""
    return (
        (C > _shift(C, 0, +1))  # z_lo raised
        & (C > _shift(C, 1, -1))  # z_hi lowered
        & (C > _shift(C, 2, -1))  # s_max lowered
        & (C > _shift(C, 3, +1))  # t_min raised
        & (C > _shift(C, 4, +1))  # f_lo raised
        & (C > _shift(C, 5, -1))  # f_hi lowered
    )


def _candidates(v_grid, iv_st, N, U):
    """All tight all-stable boxes of maximal count, as index tuples (k, zlo, zhi, s, t, flo, fhi)."""
    best, found = 0, []
    prev = None
    for k in range(len(v_grid)):
        M = (iv_st <= k)[None, :, :, None]
        C = _box_counts(_prefix(N * M))
        B = _box_counts(_prefix(U * M))
        tight_v = C > (prev if prev is not None else 0)
        prev = C
        ok = (B == 0) & (C > 0) & tight_v & _tight(C)
        if not ok.any():
            continue
        top = int(C[ok].max())
        if top < best:
            continue
        if top > best:
            best, found = top, []
        idx = np.nonzero(ok & (C == top))
        found.extend((k, *map(int, row)) for row in zip(*idx))
    return best, found


def _step(values: np.ndarray, at: float, direction: int) -> float | None:
    """Distance from ``at`` to the next value of ``values`` beyond it (None: none)."""
    beyond = values[values > at] if direction > 0 else values[values < at]
    if beyond.size == 0:
        return None
    return float(abs((beyond.min() if direction > 0 else beyond.max()) - at))


def derive_bounds(df: pd.DataFrame) -> Bounds:
    """Largest box of walking variables inside which every row of ``df`` is stable.

    df: a sweep table (:func:`zmpjax.load`) with columns ``com_height`` [m],
    ``step_size`` [m], ``step_time`` [s], ``double_support`` (fraction),
    ``stable`` (bool) and optionally ``worst_zmp_margin`` [m] and
    ``config_id``. See the module docstring for the definition of "largest"
    and the tie rule. Raises ValueError on a table without these columns.
    """
    missing = [c for c in (*WALKING, "stable") if c not in df.columns]
    if missing:
        raise ValueError(
            f"dataset lacks column(s) {', '.join(missing)}; derive_bounds needs {', '.join((*WALKING, 'stable'))}"
        )
    if len(df) == 0:
        raise ValueError("dataset has no rows")
    z, s, t, f = (df[c].to_numpy(np.float64) for c in WALKING)
    if not all(np.isfinite(a).all() for a in (z, s, t, f)) or (t <= 0).any():
        raise ValueError("walking variables must be finite and step_time > 0")
    cols = {"z": z, "s": s, "t": t, "f": f, "v": _speeds(s, t)}
    stable = df["stable"].to_numpy(bool)
    margin = df[MARGIN].to_numpy(np.float64) if MARGIN in df.columns else None
    ids = df["config_id"].to_numpy() if "config_id" in df.columns else np.arange(len(df))

    axes = {k: np.unique(cols[k]) for k in "zstf"}
    index = {k: np.searchsorted(axes[k], cols[k]) for k in "zstf"}
    v_pairs = _speeds(axes["s"][:, None], axes["t"][None, :])
    v_grid = np.unique(v_pairs)
    iv_st = np.searchsorted(v_grid, v_pairs)
    shape = tuple(len(axes[k]) for k in "zstf")
    N = np.zeros(shape, np.int32)  # int32: counts stay far below 2**31, halves memory traffic
    U = np.zeros(shape, np.int32)
    at = tuple(index[k] for k in "zstf")
    np.add.at(N, at, 1)
    np.add.at(U, at, (~stable).astype(np.int32))

    best, found = _candidates(v_grid, iv_st, N, U)
    n_stable = int(stable.sum())
    other = _other_axes(df)
    if best == 0:
        return Bounds({}, {}, 0, 0, len(df), n_stable, 0, None, other)

    def as_box(c):
        k, zlo, zhi, si, ti, flo, fhi = c
        return {
            "z_lo": float(axes["z"][zlo]),
            "z_hi": float(axes["z"][zhi]),
            "v_max": float(v_grid[k]),
            "s_max": float(axes["s"][si]),
            "t_min": float(axes["t"][ti]),
            "f_lo": float(axes["f"][flo]),
            "f_hi": float(axes["f"][fhi]),
        }

    def least(mask):
        if margin is None or not mask.any():
            return -np.inf
        m = margin[mask]
        m = np.where(np.isnan(m), -np.inf, m)
        return float(m.min())

    def key(c):
        k, zlo, zhi, si, ti, flo, fhi = c
        return (
            -least(_rows_in(cols, as_box(c))),
            -k,
            -si,
            ti,
            -(zhi - zlo),
            -(fhi - flo),
            zlo,
            flo,
        )

    chosen = min(found, key=key)
    box = as_box(chosen)
    inside = _rows_in(cols, box)

    def beyond(name: str, value: float) -> tuple[int, int | None]:
        wider = _rows_in(cols, {**box, name: value}) & ~inside & ~stable
        if not wider.any():
            return 0, None
        order = (
            np.where(np.isnan(margin[wider]), -np.inf, margin[wider])
            if margin is not None
            else np.zeros(wider.sum())
        )
        return int(wider.sum()), int(ids[wider][int(np.argmin(order))])

    def side(name: str, values: np.ndarray, direction: int):
        step = _step(values, box[name], direction)
        if step is None:
            return None, 0, None
        n, limit = beyond(name, box[name] + direction * step)
        return step, n, limit

    reach = v_pairs[(axes["s"] <= box["s_max"])[:, None] & (axes["t"] >= box["t_min"])[None, :]]
    spec = {  # key: (lower name, upper name, axis values, speed-style one-sided)
        "com_height": ("z_lo", "z_hi", axes["z"]),
        "speed": (None, "v_max", np.unique(reach)),
        "step_size": (None, "s_max", axes["s"]),
        "step_time": ("t_min", None, axes["t"]),
        "double_support": ("f_lo", "f_hi", axes["f"]),
    }
    grid_values = {
        "com_height": axes["z"],
        "speed": v_grid,
        "step_size": axes["s"],
        "step_time": axes["t"],
        "double_support": axes["f"],
    }
    bounds = {}
    for name, (lo, hi, values) in spec.items():
        lo_res, lo_n, lo_lim = side(lo, values, -1) if lo else (None, 0, None)
        hi_res, hi_n, hi_lim = side(hi, values, +1) if hi else (None, 0, None)
        g = grid_values[name]
        bounds[name] = Bound(
            key=name,
            lower=box[lo] if lo else None,
            upper=box[hi] if hi else None,
            grid_min=float(g.min()),
            grid_max=float(g.max()),
            fixed=len(g) == 1,
            lower_resolution=lo_res,
            upper_resolution=hi_res,
            lower_unstable=lo_n,
            upper_unstable=hi_n,
            lower_limit=lo_lim,
            upper_limit=hi_lim,
        )

    least_row = None
    if margin is not None:
        m = np.where(np.isnan(margin), -np.inf, margin)
        i = np.flatnonzero(inside)[int(np.argmin(m[inside]))]
        least_row = {
            "config_id": int(ids[i]),
            **{c: float(df[c].iloc[i]) for c in WALKING},
            MARGIN: float(margin[i]),
        }
    n_points = len(np.unique(np.stack([index[k][inside] for k in "zstf"]), axis=1).T)
    return Bounds(
        box, bounds, int(inside.sum()), n_points, len(df), n_stable, len(found), least_row, other
    )
