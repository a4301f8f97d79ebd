"""Parameter declarations: what a sweepable parameter is (kind, unit, range, default).

The lowest floor of the package beside :mod:`zmpjax.constants` and
:mod:`zmpjax.config`: models, gait, control and scenarios all declare their
parameters with :class:`Param`, and the sweep schema validates a YAML file
against them before anything is traced.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import jax.numpy as jnp
import numpy as np

ParamKind = Literal["float", "int", "bool", "category"]


@dataclass(frozen=True)
class Param:
    """One sweepable parameter of a scenario.

    ``low``/``high`` are inclusive unless ``low_open``/``high_open``.
    ``choices`` lists the allowed values of a category parameter; in the
    traced pytree a category is its integer code (index into ``choices``).
    """

    name: str
    kind: ParamKind
    default: Any
    unit: str = ""
    doc: str = ""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] | None = None
    static: bool = False  # changes shapes or code paths: the engine groups the grid by it

    def allowed(self) -> str:
        """Human-readable allowed set, used in every error message."""
        if self.kind == "category":
            return "one of " + ", ".join(repr(c) for c in (self.choices or ()))
        if self.kind == "bool":
            return "true or false"
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        lb = "(" if (self.low is None or self.low_open) else "["
        rb = ")" if (self.high is None or self.high_open) else "]"
        unit = f" {self.unit}" if self.unit else ""
        return f"{self.kind} in {lb}{lo}, {hi}{rb}{unit}"

    def check_values(self, values: np.ndarray, where: str) -> None:
        """Raise ValueError if any value is outside the allowed set."""
        values = np.asarray(values)
        if self.kind == "category":
            bad = [v for v in np.unique(values) if v not in (self.choices or ())]
            if bad:
                raise ValueError(
                    f"{where}: {bad[0]!r} is not allowed; {self.name} must be {self.allowed()}"
                )
            return
        if self.kind == "bool":
            if values.dtype != np.bool_:
                raise ValueError(f"{where}: {self.name} must be {self.allowed()}")
            return
        if not np.issubdtype(values.dtype, np.number) or np.issubdtype(values.dtype, np.bool_):
            raise ValueError(f"{where}: {self.name} must be {self.allowed()}, got {values.dtype}")
        if self.kind == "int" and not np.all(np.equal(np.mod(values, 1), 0)):
            raise ValueError(f"{where}: {self.name} must be an integer ({self.allowed()})")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{where}: {self.name} must be finite ({self.allowed()})")
        lo_bad = self.low is not None and (
            np.any(values <= self.low) if self.low_open else np.any(values < self.low)
        )
        hi_bad = self.high is not None and (
            np.any(values >= self.high) if self.high_open else np.any(values > self.high)
        )
        if lo_bad or hi_bad:
            v = values[np.argmin(values)] if lo_bad else values[np.argmax(values)]
            raise ValueError(
                f"{where}: {self.name} = {v:g} is out of range; allowed: {self.allowed()}"
            )

    def to_array(self, values: np.ndarray) -> np.ndarray:
        """NumPy column -> array for the traced pytree (categories -> codes)."""
        values = np.asarray(values)
        if self.kind == "category":
            lookup = {c: i for i, c in enumerate(self.choices or ())}
            return np.asarray([lookup[v] for v in values], dtype=np.int32)
        if self.kind == "bool":
            return values.astype(bool)
        if self.kind == "int":
            return values.astype(np.int32)
        return values.astype(np.float64)


def traced_params(
    cls: type, params: tuple[Param, ...], c: Mapping[str, Any], static: Mapping[str, Any]
) -> Any:
    """A params dataclass from columns (scalars or (n,) arrays; defaults fill the rest):
    every non-static field through its :class:`Param`'s ``to_array``, plus ``static``."""
    by_name = {p.name: p for p in params}
    traced = {}
    for f in dataclasses.fields(cls):
        if f.metadata.get("static"):
            continue
        v = np.asarray(c.get(f.name, by_name[f.name].default))
        traced[f.name] = jnp.asarray(
            by_name[f.name].to_array(np.atleast_1d(v)).reshape(np.shape(v))
        )
    return cls(**traced, **static)
