"""Gait design (issue 15): the fastest gaits that survive a required push.

For a robot (a cart config YAML: mass, foot, controller and preview tuning, the
push test) and a required push — a level ρ (× the worst single-support push
P = m ω r, eq. 2.25, so the thesis's test is ρ = 0.99) or an impulse [kg m/s] —
search (com_height, step_size, step_time, double_support) for the fastest gaits
whose ``robustness`` (:mod:`zmpjax.scenarios.cart_robustness`: the largest push
every slot and sign survives) meets it, and the Pareto front of walking speed
vs robustness over every evaluated gait.

Search: nested grids. A coarse grid over the box, then rounds of a pattern
search about the fastest feasible gaits and the Pareto front: each point's
axis neighbours at half the previous spacing. Why not a sequential search
library (Optuna's TPE proposes one point at a time): a vmapped batch of 32
gaits costs about as much wall time as a few single ones on 2 cores
(benchmarks/RESULTS.md, "Robustness maps"), and every batch here has one fixed
size and one set of static sizes (padded with the box's slowest corner gait),
so the whole design compiles once. Every reported gait is then checked with the
exact binary push test (``cart_walking`` at impulse_scale = the required level
for its CoM height): ``verified``.

Several pattern generators (issue 28): :func:`design_generators` runs the design
once per generator (a static parameter: one compile each) on the same box, and
:func:`from_sweep` reads a robustness sweep file (``sweeps/generator_comparison.yaml``)
as the request's robot: its config and fixed values, its ``generator`` axis and the
ranges of its walking axes as the box, so one sweep file gives both the maps and the
design; its ``controller`` axis (the stabilisers, :func:`controllers_from_sweep`) gives
one design per stabiliser too.

With step adjustment (issue 32: ``max_steps`` > 0 in ``config``;
:mod:`zmpjax.optimize.design_stepping` runs one design per step-length limit) the gaits
are evaluated with their capture steps, and ``verified`` is the binary test at the level
with them too: ``cart_walking_robustness`` at impulse_scale = the level (its scan pushes
exactly that size at every slot and sign), since ``cart_walking`` has fixed footholds.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from zmpjax.config import ConfigError, load_config, read_yaml
from zmpjax.scenarios import get_scenario
from zmpjax.sweep.execute import run_batch

AXES = ("com_height", "step_size", "step_time", "double_support")
BOX = {  # Table 2.2's swept ranges (sweeps/table_2_2.yaml)
    "com_height": (0.5, 0.9),
    "step_size": (0.1, 0.5),
    "step_time": (0.4, 2.0),
    "double_support": (0.1, 0.9),
}
COARSE = {"com_height": 3, "step_size": 4, "step_time": 4, "double_support": 3}
BATCH = 32
KMH = 3.6
# the evaluated gaits' columns beside AXES (then "feasible" and the design "round")
_COLUMNS = (
    "robustness", "robustness_push", "ss_impulse", "weakest_time", "weakest_phase", "speed",
    "round",
)  # fmt: skip


@dataclass
class Design:
    """Result of :func:`design`: ``gaits`` every evaluated gait (walking variables,
    speed [km/h], robustness, robustness_push [kg m/s], weakest_time/phase,
    feasible, round), ``best`` the fastest feasible gaits (verified), ``pareto``
    the speed-robustness front (``verified`` for its gaits that meet the requirement,
    NA for the others), ``requirement`` in words, ``message`` the answer when no gait
    survives."""

    gaits: pd.DataFrame
    best: pd.DataFrame
    pareto: pd.DataFrame
    requirement: str
    message: str | None = None
    info: dict = field(default_factory=dict)


def check_request(level, push, speed, box) -> None:
    """One-line ValueError for a level or push ≤ 0, both or neither, an empty speed
    range, a box outside the allowed parameter ranges."""
    if (level is None) == (push is None):
        raise ValueError("give exactly one of --level RHO and --push P [kg m/s]")
    value, name = (level, "--level") if level is not None else (push, "--push")
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} {value:g}: must be a number > 0")
    lo, hi = speed
    if not (0 <= lo < hi):
        raise ValueError(f"--speed {lo:g},{hi:g}: need 0 <= min < max [km/h]")
    for k, (a, b) in box.items():
        if not a <= b:
            raise ValueError(f"--{k.replace('_', '-')} {a:g},{b:g}: need min <= max")


def speed_reach(box: dict) -> tuple[float, float]:
    """(slowest, fastest) walking speed [km/h] of the gaits in ``box``: 3.6 d_S/T_S at
    its corners (monotone in each of step_size and step_time > 0)."""
    speeds = [KMH * d / t for d in box["step_size"] for t in box["step_time"]]
    return min(speeds), max(speeds)


def _evaluate(config: dict, gaits: np.ndarray, corner: dict, extra=None, keys=None) -> pd.DataFrame:
    """Robustness of the (n, 4) gaits in fixed-size batches padded with ``corner``;
    ``extra``: per-gait columns (n,) (the padding takes the first gait's), ``keys``: the
    metrics returned (default the robustness columns of :data:`_COLUMNS`)."""
    sc = get_scenario("cart_walking_robustness")
    keys = _COLUMNS[:-2] if keys is None else keys
    extra = extra or {}
    rows = []
    for start in range(0, len(gaits), BATCH - 1):
        part = gaits[start : start + BATCH - 1]
        pad = np.array([[corner[a] for a in AXES]] * (BATCH - len(part)))
        batch = np.concatenate([part, pad])
        cols = {**{k: np.full(BATCH, v) for k, v in config.items()}}
        cols.update({a: batch[:, i] for i, a in enumerate(AXES)})
        for k, v in extra.items():
            v = np.asarray(v, float)[start : start + BATCH - 1]
            cols[k] = np.concatenate([v, np.full(BATCH - len(part), v[0])])
        out = run_batch(sc, cols, record=False)
        df = pd.DataFrame({a: part[:, i] for i, a in enumerate(AXES)})
        for k in keys:
            df[k] = np.asarray(out[k])[: len(part)]
        rows.append(df)
    df = pd.concat(rows, ignore_index=True)
    df["speed"] = KMH * df.step_size / df.step_time
    return df


def pareto_front(df: pd.DataFrame) -> pd.DataFrame:
    """Rows not dominated in (speed ↑, robustness ↑), by speed."""
    d = df.sort_values(["speed", "robustness"], ascending=[False, False])
    best, keep = -np.inf, []
    for i, r in zip(d.index, d.robustness):
        if r > best:
            keep.append(i)
            best = r
    return d.loc[keep].sort_values("speed")


def _grid(box: dict, n: dict) -> np.ndarray:
    axes = [np.linspace(*box[a], n[a]) if box[a][0] < box[a][1] else [box[a][0]] for a in AXES]
    return np.round(np.array(list(itertools.product(*axes)), float), 9)


def _neighbours(points: np.ndarray, spacing: np.ndarray, box: dict) -> np.ndarray:
    out = []
    lo = np.array([box[a][0] for a in AXES])
    hi = np.array([box[a][1] for a in AXES])
    for p in points:
        for i in range(len(AXES)):
            for sgn in (-1, 1):
                q = p.copy()
                q[i] = np.clip(q[i] + sgn * spacing[i], lo[i], hi[i])
                out.append(q)
    # on the lattice lo + k·spacing: a point reached from two neighbours is one point
    step = np.where(spacing > 0, spacing, 1.0)
    out = np.clip(lo + np.round((np.array(out) - lo) / step) * step, lo, hi)
    return np.unique(np.round(out, 9), axis=0)


def design(
    config: dict,
    *,
    level: float | None = None,
    push: float | None = None,
    speed: tuple[float, float] = (0.0, np.inf),
    box: dict | None = None,
    rounds: int = 3,
    top: int = 4,
    coarse: dict | None = None,
    log=None,
) -> Design:
    """Nested-grid gait design (module docstring). ``config``: flat parameter values
    (:func:`zmpjax.config.load_config`); ``level`` or ``push`` the requirement;
    ``speed`` (min, max) [km/h]; ``box``: axis ranges (default :data:`BOX`); ``coarse``:
    points per axis of the first grid (default :data:`COARSE`)."""
    box = {**BOX, **(box or {})}
    check_request(level, push, speed, box)
    config = {k: v for k, v in config.items() if k not in AXES}
    sc = get_scenario("cart_walking_robustness")
    cols = sc.columns({**config, **{a: np.array(box[a]) for a in AXES}}, n=2)
    sc.check(cols)  # the box's corners are valid gaits (one-line ValueError otherwise)
    req = f"robustness >= {level:g}" if level is not None else f"push >= {push:g} kg m/s"
    slow, fast = speed_reach(box)
    if speed[1] < slow or speed[0] > fast:  # answered before any gait is evaluated
        (s0, s1), (t0, t1) = box["step_size"], box["step_time"]
        message = (
            f"no gait survives {req} in the speed range {speed[0]:g}-{speed[1]:g} km/h: no "
            f"gait of the search box reaches that speed (its gaits walk {slow:.3g}-{fast:.3g} "
            f"km/h: step_size {s0:g}-{s1:g} m over step_time {t0:g}-{t1:g} s; widen "
            "--step-size or --step-time)"
        )
        none = pd.DataFrame({k: pd.Series(dtype=float) for k in (*AXES, *_COLUMNS)})
        none["feasible"] = pd.Series(dtype=bool)
        return Design(none, none.copy(), none.copy(), req, message, dict(n_evaluated=0))
    corner = {a: box[a][0] for a in AXES} | {"step_time": box["step_time"][1]}
    coarse = {**COARSE, **(coarse or {})}
    spacing = np.array([(box[a][1] - box[a][0]) / max(coarse[a] - 1, 1) for a in AXES])
    seen = _evaluate(config, _grid(box, coarse), corner).assign(round=0)

    def feasible(df):
        need = df.robustness >= level if level is not None else df.robustness_push >= push
        return need & (df.speed >= speed[0]) & (df.speed <= speed[1])

    for k in range(1, rounds + 1):
        spacing = spacing / 2
        ok = seen[feasible(seen)]
        in_range = seen[(seen.speed >= speed[0]) & (seen.speed <= speed[1])]
        seeds = pd.concat([ok.nlargest(top, "speed"), pareto_front(in_range).tail(top)])
        cand = _neighbours(seeds[list(AXES)].to_numpy(float), spacing, box)
        known = {tuple(np.round(r, 9)) for r in seen[list(AXES)].to_numpy(float)}
        cand = np.array([c for c in cand if tuple(c) not in known])
        if len(cand) == 0:
            break
        seen = pd.concat([seen, _evaluate(config, cand, corner).assign(round=k)], ignore_index=True)
        if log:
            log(
                f"round {k}: {len(cand)} new gaits ({len(seen)} evaluated), "
                f"{int(feasible(seen).sum())} feasible so far"
            )
    seen["feasible"] = feasible(seen)
    in_range = seen[(seen.speed >= speed[0]) & (seen.speed <= speed[1])]
    front = pareto_front(in_range) if len(in_range) else in_range
    best = seen[seen.feasible].nlargest(top, "speed").copy()
    message = None
    if best.empty and not len(in_range):
        message = (
            f"no evaluated gait walks {speed[0]:g}-{speed[1]:g} km/h ({len(seen)} gaits "
            f"evaluated, at {seen.speed.min():.3g}-{seen.speed.max():.3g} km/h); widen the "
            "speed range or refine with more --rounds"
        )
    elif best.empty:
        strongest = in_range.robustness_push.max()
        message = (
            f"no gait survives {req} in the speed range {speed[0]:g}-{speed[1]:g} km/h "
            f"({len(seen)} gaits evaluated; the strongest takes {strongest:.3g} kg m/s)"
        )
    else:
        # the fastest gaits and the front's feasible ones, each re-tested once
        ask = pd.concat([best, front[front.index.isin(seen.index[seen.feasible])]])
        ask = ask[~ask.index.duplicated()]
        verdict = pd.Series(_verify(config, ask, level, push, corner), index=ask.index)
        best["verified"] = verdict[best.index].to_numpy(bool)
        front = front.assign(verified=verdict.reindex(front.index).astype("boolean"))
    return Design(seen, best, front, req, message, dict(n_evaluated=len(seen)))


def design_generators(config: dict, generators, **kwargs) -> dict[str, Design]:
    """:func:`design` once per pattern generator name (``config`` with ``generator`` set
    to it; ``kwargs`` as :func:`design`), in the given order."""
    names = list(dict.fromkeys(str(g) for g in generators))
    if not names:
        raise ValueError("--generator: give at least one generator name")
    return {g: design({**config, "generator": g}, **kwargs) for g in names}


def from_sweep(path) -> tuple[dict, list[str], dict]:
    """A sweep file as a design request's robot: (config, generators, box).

    config: the flat values of its ``config:`` file (relative to the sweep file's folder)
    updated by its ``fixed:``; generators: its ``grid.generator`` values (or its fixed
    ``generator``, default preview); box: (min, max) of each walking axis of its grid
    (``values`` or ``linspace``), (v, v) for a fixed one. ConfigError (one line) for a
    file that is not a sweep of ``cart_walking_robustness``.
    """
    spec = read_yaml(path)
    if not isinstance(spec, dict) or "scenario" not in spec:
        raise ConfigError(f"{path}: not a sweep file (no 'scenario:')")
    if spec["scenario"] != "cart_walking_robustness":
        raise ConfigError(
            f"{path}: scenario {spec['scenario']!r}; the design needs a "
            "cart_walking_robustness sweep"
        )
    config = load_config(Path(path).parent / spec["config"]) if spec.get("config") else {}
    fixed = dict(spec.get("fixed") or {})
    config.update(fixed)
    grid = dict(spec.get("grid") or {})
    rule = grid.get("generator")
    if rule is not None:
        generators = [str(g) for g in rule.get("values", [])]
    else:
        generators = [str(config.get("generator", "preview"))]
    box = {}
    for a in AXES:
        if a in grid:
            r = grid[a]
            vals = r["values"] if "values" in r else r.get("linspace", [None, None])[:2]
            if None in vals:
                raise ConfigError(f"{path}: grid.{a}: the design reads values: or linspace:")
            box[a] = (float(min(vals)), float(max(vals)))
        elif a in fixed:
            box[a] = (float(fixed[a]), float(fixed[a]))
    config.pop("generator", None)
    return config, generators, box


def controllers_from_sweep(path) -> list[str]:
    """The stabilisers of a sweep file's ``grid.controller`` axis (issue 28: the generator
    comparison sweeps ``controller: [combined, lqr]``); [] without that axis (its fixed
    ``controller``, if any, is in :func:`from_sweep`'s config)."""
    grid = dict((read_yaml(path) or {}).get("grid") or {})
    rule = grid.get("controller")
    return [str(c) for c in rule.get("values", [])] if isinstance(rule, dict) else []


def _verify(config, best, level, push, corner) -> np.ndarray:
    """The binary push test of each gait at the required level: ``cart_walking`` (fixed
    footholds), or with step adjustment (``max_steps`` > 0, which ``cart_walking`` does
    not take) ``cart_walking_robustness`` at impulse_scale = the level, whose scan pushes
    exactly that size at every slot and sign (and the scan's sizes below it): its
    ``stable`` verdict, in the design's own batch (no new compile)."""
    n = len(best)
    if level is not None:
        scale = np.full(n, level)
    else:  # push / P(z_c), P = m ω r (eq. 2.25)
        scale = push / best.ss_impulse.to_numpy(float)
    if int(config.get("max_steps", 0)) > 0:
        gaits = best[list(AXES)].to_numpy(float)
        out = _evaluate(config, gaits, corner, dict(impulse_scale=scale), keys=("stable",))
        return out.stable.to_numpy(bool)
    sc = get_scenario("cart_walking")
    cols = {k: np.full(n, v) for k, v in config.items() if k in sc.param_names}
    cols.update({a: best[a].to_numpy(float) for a in AXES})
    cols["impulse_scale"] = scale
    return np.asarray(run_batch(sc, cols, record=False)["stable"], bool)
