"""Values of one sweep axis: ``values`` / ``linspace`` / ``range`` -> a typed, checked column.

Every failure is a one-line :class:`~zmpjax.config.ConfigError` naming the key
path (``<file>: grid.<name>.<kind>[i]``) and what the parameter allows.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from zmpjax.config import ConfigError
from zmpjax.scenarios.base import Param

MAX_CONFIGS = 5_000_000
"""Largest grid one sweep may hold. At ~100 bytes per row of parameters and
metrics that is ~0.5 GB of results, and the planning pass (static sizes over
the swept columns) stays well under a few GB of RAM; split larger studies."""


def _is_number(v: Any) -> bool:
    """A YAML number (bools are not)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def coerce_values(p: Param, raw: list[Any], where: str) -> np.ndarray:
    """Python values of parameter ``p`` -> typed NumPy column, range-checked."""
    for i, v in enumerate(raw):
        ok = {
            "float": _is_number,
            "int": lambda x: _is_number(x) and float(x).is_integer(),
            "bool": lambda x: isinstance(x, bool),
            "category": lambda x: isinstance(x, str),
        }[p.kind](v)
        if not ok:
            at = f"{where}[{i}]" if len(raw) > 1 or where.endswith("values") else where
            raise ConfigError(f"{at}: {v!r} is not allowed; {p.name} must be {p.allowed()}")
    dtype = {"float": np.float64, "int": np.int64, "bool": np.bool_, "category": np.str_}[p.kind]
    try:
        arr = np.asarray(raw, dtype=dtype)
    except OverflowError:
        raise ConfigError(
            f"{where}: a value is too large; {p.name} must be {p.allowed()}"
        ) from None
    try:
        p.check_values(arr, where)
    except ValueError as err:
        raise ConfigError(str(err)) from None
    return arr


def axis_values(p: Param, axis: Any, where: str) -> np.ndarray:
    """One grid axis (``values``, ``linspace`` or ``range`` of an ``AxisSpec``) -> its column."""
    given = [k for k in ("values", "linspace", "range") if getattr(axis, k) is not None]
    if len(given) != 1:
        raise ConfigError(
            f"{where}: give exactly one of values, linspace, range (got {len(given)})"
        )
    kind = given[0]
    at = f"{where}.{kind}"
    if kind == "values":
        if len(axis.values or []) == 0:
            raise ConfigError(
                f"{at}: empty axis; give at least one value ({p.name}: {p.allowed()})"
            )
        if len(axis.values or []) > MAX_CONFIGS:
            raise ConfigError(f"{at}: {len(axis.values or [])} values exceed {MAX_CONFIGS:,}")
        return coerce_values(p, list(axis.values or []), at)
    if p.kind not in ("float", "int"):
        raise ConfigError(
            f"{at}: {kind} needs a numeric parameter; use values: [...] ({p.allowed()})"
        )
    a, b, c = getattr(axis, kind)
    if not (_is_number(a) and _is_number(b) and _is_number(c)):
        raise ConfigError(
            f"{at}: expected [start, stop, {'n' if kind == 'linspace' else 'step'}] numbers, "
            f"got {[a, b, c]}"
        )
    if not all(math.isfinite(float(x)) for x in (a, b, c)):
        raise ConfigError(
            f"{at}: start, stop and {'n' if kind == 'linspace' else 'step'} must be finite, got {[a, b, c]}"
        )
    if kind == "linspace":
        if not float(c).is_integer() or c < 0:
            raise ConfigError(f"{at}: n = {c!r} must be a non-negative integer")
        n = int(c)
        if n == 0:
            raise ConfigError(f"{at}: empty axis (n = 0); give n >= 1 ({p.name}: {p.allowed()})")
        if n > MAX_CONFIGS:
            raise ConfigError(f"{at}: n = {n:,} exceeds {MAX_CONFIGS:,}")
        vals = np.linspace(float(a), float(b), n)
    else:
        if c == 0 or not math.isfinite(c) or (b - a) * c < 0:
            raise ConfigError(f"{at}: step {c!r} must be non-zero and point from {a!r} to {b!r}")
        n = math.floor((b - a) / c + 1e-9) + 1
        if n > MAX_CONFIGS:
            raise ConfigError(f"{at}: {n:,} values exceed {MAX_CONFIGS:,}")
        vals = a + c * np.arange(n, dtype=np.float64)
    if p.kind == "int":
        if not np.allclose(vals, np.round(vals)):
            raise ConfigError(f"{at}: gives non-integer values but {p.name} must be {p.allowed()}")
        vals = np.round(vals)
    return coerce_values(p, vals.tolist() if p.kind == "float" else [int(v) for v in vals], at)


def no_repeats(cols: dict[str, np.ndarray], where: str) -> None:
    """ConfigError if an axis (or a zip group's rows) lists one value twice: the grid
    would hold identical configurations, two rows of the same result."""
    rows = list(zip(*(c.tolist() for c in cols.values())))
    seen: dict[tuple, int] = {}
    for i, row in enumerate(rows):
        if row in seen:
            shown = row[0] if len(row) == 1 else dict(zip(cols, row))
            raise ConfigError(
                f"{where}: {shown!r} is given twice (entries {seen[row]} and {i}); "
                "each value of an axis must be distinct"
            )
        seen[row] = i
