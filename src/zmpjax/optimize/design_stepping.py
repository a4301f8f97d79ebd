"""Gait design with stepping (issue 32 point 4): the step-length limit as an axis.

:func:`design_stepping` runs :func:`zmpjax.optimize.design.design` once per step-length
limit ℓ_max (Koolen et al. 2012's maximum step length; :mod:`zmpjax.control.stepping`):
ℓ_max = 0 is the fixed-foothold walk (``max_steps`` 0, the config's stepping keys
dropped, so that design is the one without stepping, unchanged), every ℓ_max > 0 the
walk with step adjustment (``max_steps`` N ≥ 1 capture steps of at most ℓ_max, at least
``min_step_time`` apart). Each returns its fastest feasible gaits and its Pareto front of
speed vs robustness; robustness is in the same unit P = m ω r (eq. 2.25) with and
without stepping, so the fronts compare directly (with stepping it may exceed 1: the
standing robot's is d_N / r, d_N = (d_{N−1} − r + ℓ_max) e^{−ω Δt_s} + r).

Compiles: ``max_steps`` is static and ℓ_max, Δt_s are traced, so the stepping designs
share one program (the 32-gait batch; their verification reuses it, padded to the same
batch) and the fixed design has its own two (the batch and the binary test's
verification), as :func:`design` without stepping.

:func:`stepping_from_sweep` reads a robustness sweep file's stepping axes
(``sweeps/table_2_2_stepping.yaml``: ``max_steps`` {0, 1}, ``max_step_length`` fixed or
swept) as the design's ℓ_max values.
"""

from __future__ import annotations

import numpy as np

from zmpjax.config import ConfigError, read_yaml
from zmpjax.control.stepping import Stepping
from zmpjax.optimize.design import design
from zmpjax.params import declared

STEPPING_KEYS = ("max_steps", "max_step_length", "min_step_time")
MAX_STEPS = 1  # the report's and sweeps/table_2_2_stepping.yaml's capture steps
_DECLARED = {p.name: p for p in declared(Stepping)}  # the ranges the checks below name


def check_stepping(lengths, max_steps: int, min_step_time: float | None) -> list[float]:
    """The ℓ_max values [m] (duplicates dropped, in order), one-line ValueError for an
    empty list, a negative, non-finite or > 2 m value, ``max_steps`` outside 0…4 or a
    ``min_step_time`` outside 0.01…5 s (the declared ranges of :class:`Stepping`).
    ``max_steps`` 0 gives [0.0]: the one fixed-foothold design."""
    values = list(dict.fromkeys(float(v) for v in lengths))
    length, steps, dt = (_DECLARED[k] for k in ("max_step_length", "max_steps", "min_step_time"))
    if not values:
        raise ValueError("--max-step-length: give at least one value [m] (0: fixed footholds)")
    for v in values:  # 0 is allowed here: the fixed-foothold design
        if not np.isfinite(v) or not 0 <= v <= length.high:
            raise ValueError(
                f"--max-step-length {v:g}: need 0 <= value <= {length.high:g} m "
                "(0: fixed footholds)"
            )
    if int(max_steps) != max_steps or not steps.low <= max_steps <= steps.high:
        raise ValueError(
            f"--max-steps {max_steps}: need an integer {steps.low:g}..{steps.high:g} "
            "(0: fixed footholds)"
        )
    if min_step_time is not None and not (
        np.isfinite(min_step_time) and dt.low <= min_step_time <= dt.high
    ):
        raise ValueError(
            f"--min-step-time {min_step_time:g}: need {dt.low:g} <= value <= {dt.high:g} s"
        )
    return [0.0] if max_steps == 0 else values  # N = 0: every limit is the fixed walk


def stepping_config(config: dict, length: float, max_steps: int, min_step_time) -> dict:
    """``config`` for one ℓ_max: without its stepping keys for ℓ_max = 0 or ``max_steps``
    0 (the fixed-foothold walk), else with ``max_steps``, ``max_step_length`` = ℓ_max and
    ``min_step_time`` (the config's own, or the declared default, when None)."""
    base = {k: v for k, v in config.items() if k not in STEPPING_KEYS}
    if length == 0 or max_steps == 0:
        return base
    steps = dict(max_steps=int(max_steps), max_step_length=float(length))
    if min_step_time is not None:
        steps["min_step_time"] = float(min_step_time)
    elif "min_step_time" in config:
        steps["min_step_time"] = float(config["min_step_time"])
    return {**base, **steps}


def design_stepping(
    config: dict, lengths, *, max_steps: int = MAX_STEPS, min_step_time=None, **kwargs
) -> dict[float, object]:
    """:func:`design` once per ℓ_max in ``lengths`` [m] (0: fixed footholds), in order;
    ``kwargs`` as :func:`design`. Returns {ℓ_max: Design}; each Design's ``info`` has
    ``max_steps`` (0 for the fixed design) and ``max_step_length``."""
    values = check_stepping(lengths, max_steps, min_step_time)
    out = {}
    for v in values:
        cfg = stepping_config(config, v, max_steps, min_step_time)
        result = design(cfg, **kwargs)
        result.info.update(
            max_steps=int(cfg.get("max_steps", 0)), max_step_length=v if "max_steps" in cfg else 0.0
        )
        out[v] = result
    return out


def stepping_label(length: float, result) -> str:
    """'fixed footholds' or 'stepping: ℓ_max 0.4 m, N ≤ 1' for tables and legends."""
    n = result.info.get("max_steps", 0)
    return "fixed footholds" if not n else f"stepping: ℓ_max {length:g} m, N ≤ {n}"


def stepping_from_sweep(path) -> tuple[list[float], int] | None:
    """A robustness sweep file's stepping axes as (ℓ_max values, max_steps), None when it
    has none (no ``max_steps`` > 0 in its grid or fixed values). ``max_steps`` 0 in its
    grid is ℓ_max = 0 (fixed footholds); ``max_step_length`` from its grid (``values:``)
    or fixed values (default 0.4 m). ConfigError (one line) for several ``max_steps`` > 0
    (the design's axis is ℓ_max; give ``--max-steps``)."""
    spec = read_yaml(path)
    grid, fixed = dict(spec.get("grid") or {}), dict(spec.get("fixed") or {})

    def values(key, default):
        if key in grid:
            rule = grid[key]
            if "values" not in rule:
                raise ConfigError(f"{path}: grid.{key}: the design reads values:")
            return [rule["values"]] if np.ndim(rule["values"]) == 0 else list(rule["values"])
        return [fixed.get(key, default)]

    steps = sorted({int(n) for n in values("max_steps", 0)})
    positive = [n for n in steps if n > 0]
    if not positive:
        return None
    if len(positive) > 1:
        raise ConfigError(
            f"{path}: max_steps {positive}: the design takes one max_steps > 0 (its axis is "
            "max_step_length); give --max-steps N"
        )
    lengths = [float(v) for v in values("max_step_length", 0.4)]
    return ([0.0] if 0 in steps else []) + lengths, positive[0]
