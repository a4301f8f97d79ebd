"""Scenario registry: the contract between physics and the sweep engine.

A *scenario* is one sweepable experiment. It declares

* its parameters (:class:`Param`: name, kind, unit, allowed range or choices,
  default taken from a base config), so a sweep YAML can be validated before
  anything is traced;
* its metrics (name -> kind), so the dataset columns are typed;
* ``make_params(columns, static)``: build the (batched) parameter pytree from
  NumPy columns, one entry per configuration;
* ``static_sizes(columns)``: the static sizes (time-grid length, number of
  impulses, ...) that fit *every* configuration of the given columns; the
  engine calls it once on the whole grid so that one compilation serves the
  whole sweep (SPEC §1 "Shapes are static per sweep");
* ``run(params)``: the pure function of *one* configuration returning a dict
  of scalar metrics. The engine vmaps and jits it; the scenario never does.
* ``check(columns)``: raises :class:`ValueError` naming the parameter and its
  allowed range for physically invalid combinations (checked before tracing).
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import jax.numpy as jnp
import numpy as np

ParamKind = Literal["float", "int", "bool", "category"]
MetricKind = Literal["float", "int", "bool", "category"]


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


@dataclass(frozen=True)
class Scenario:
    """A registered, sweepable experiment (see module docstring)."""

    name: str
    doc: str
    params: tuple[Param, ...]
    metrics: Mapping[str, MetricKind]
    run: Callable[[Any], dict[str, Any]]
    make_params: Callable[[Mapping[str, np.ndarray], Any], Any]
    static_sizes: Callable[[Mapping[str, np.ndarray]], Any]
    check: Callable[[Mapping[str, np.ndarray]], None] = field(default=lambda cols: None)
    metric_choices: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    # batch tile of the engine's vmap (zmpjax.batching.tiled_vmap); None: the whole chunk at once
    tile: int | None = None
    # most local devices a batch is sharded over (None: all), or a function of the static
    # sizes giving it. 1 where a qpax QP runs inside the loop: sharded over 2 CPU devices
    # those while loops hung at 0 % CPU (XLA:CPU, jax 0.10.2)
    max_devices: int | Callable[[Any], int | None] | None = None

    def devices_for(self, static: Any) -> int | None:
        """:attr:`max_devices` for one static group."""
        return self.max_devices(static) if callable(self.max_devices) else self.max_devices

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        close = difflib.get_close_matches(name, [p.name for p in self.params], n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise KeyError(f"unknown parameter {name!r} for scenario {self.name!r}{hint}")

    @property
    def param_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def columns(
        self, overrides: Mapping[str, Any] | None = None, n: int = 1
    ) -> dict[str, np.ndarray]:
        """Full columns (defaults + overrides broadcast to n rows), validated."""
        values = self.defaults()
        for k, v in (overrides or {}).items():
            self.param(k)
            values[k] = v
        cols = {}
        for p in self.params:
            v = np.asarray(values[p.name])
            cols[p.name] = np.broadcast_to(v, (n,)) if v.ndim == 0 else v
        for p in self.params:
            p.check_values(cols[p.name], f"{self.name}.{p.name}")
        self.check(cols)
        return cols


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


_REGISTRY: dict[str, Scenario] = {}


def register(scenario: Scenario) -> Scenario:
    _REGISTRY[scenario.name] = scenario
    return scenario


def get_scenario(name: str) -> Scenario:
    from zmpjax import scenarios  # noqa: F401  (registers the built-in scenarios)

    if name not in _REGISTRY:
        close = difflib.get_close_matches(name, list(_REGISTRY), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise KeyError(f"unknown scenario {name!r}{hint}; known: {', '.join(sorted(_REGISTRY))}")
    return _REGISTRY[name]


def scenario_names() -> list[str]:
    from zmpjax import scenarios  # noqa: F401

    return sorted(_REGISTRY)
