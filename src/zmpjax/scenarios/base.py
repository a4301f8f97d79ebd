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

A scenario whose parameters hold a group with a ``REGISTRY`` (a
:class:`zmpjax.control.registry.Registry`, e.g.
:class:`~zmpjax.control.generators.GeneratorTuning`,
:class:`~zmpjax.sim.four_link.ControlTuning`) takes every generator or controller
registered there: :meth:`Scenario.extended` (what :func:`zmpjax.scenarios.get_scenario`
returns) gives the registry's column (``generator``, ``controller``) the registered
names (those ``accepts`` takes) as choices, declares each plug-in's own parameter group
as columns acting with that name, and builds those groups into the group's ``plugins``
field. Without plug-ins it is the scenario itself.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from zmpjax.params import Param, build, declared, traced_params  # noqa: F401  (re-exported)

MetricKind = Literal["float", "int", "bool", "category"]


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
    # sizes giving it. Every scenario uses all today: the QP loops that hung sharded over 2
    # CPU devices (batched LAPACK calls, XLA:CPU, jax 0.10.2) keep every LAPACK call small
    # enough for jaxlib to run inline since issue 14 (zmpjax.control.qp.linalg)
    max_devices: int | Callable[[Any], int | None] | None = None
    # record(params) -> dict of arrays: one configuration's time series (figures read these
    # through zmpjax.sweep.engine.run_one, never re-simulating in analysis/)
    record: Callable[[Any], dict[str, Any]] | None = None
    # the params dataclass the parameters are declared on (None: declared as a Param tuple)
    params_type: type | None = None
    # which registered generators/controllers it takes (None: all; module docstring)
    accepts: Callable[[Any], bool] | None = None
    # sha256 of the plug-ins it was extended with ("" without): part of compile-cache keys
    plugins: str = ""
    # the scenario it was extended from (None: it is not an extension)
    origin: Scenario | None = None

    @classmethod
    def from_params(
        cls,
        params_type: type,
        static_sizes: Callable[[Mapping[str, np.ndarray]], Any],
        **kwargs: Any,
    ) -> Scenario:
        """A scenario whose parameters are the fields of ``params_type`` (:mod:`zmpjax.params`):
        ``params`` and ``make_params`` follow from the dataclass, declared once."""

        def make_params(columns: Mapping[str, np.ndarray], static: Any = None) -> Any:
            return build(
                params_type, columns, static if static is not None else static_sizes(columns)
            )

        return cls(
            params=declared(params_type),
            make_params=make_params,
            static_sizes=static_sizes,
            params_type=params_type,
            **kwargs,
        )

    def extended(self) -> Scenario:
        """This scenario with the plug-ins of its groups' registries (module docstring);
        itself when none applies. ValueError when a plug-in's column is already one."""
        if self.origin is not None:
            return self.origin.extended()
        holders = _registry_groups(self.params_type) if self.params_type else ()
        if not holders:
            return self
        key = (id(self), tuple(reg.version for _, reg in holders))
        cached = _EXTENDED.get(self.name)
        if cached is not None and cached[0] == key:
            return cached[1]
        params, extra, groups, seen = list(self.params), [], [], []
        for path, reg in holders:
            names = reg.names(self.accepts)
            params = [
                dataclasses.replace(p, choices=names) if p.name == reg.column else p for p in params
            ]
            specs = reg.plugins(self.accepts)
            for spec in specs:
                module = sys.modules.get(spec.source)
                seen.append((reg.kind, spec.name, getattr(module, "__zmpjax_sha256__", "")))
                if spec.tuning is None:
                    continue
                for q in declared(spec.tuning, spec.prefix):
                    if q.static:
                        raise ValueError(
                            f"{reg.kind} {spec.name!r}: parameter {q.name!r} is static; "
                            "a plug-in's parameters are traced"
                        )
                    extra.append(dataclasses.replace(q, acts_with=((reg.column, spec.name),)))
            groups.append((path, tuple(s for s in specs if s.tuning is not None)))
        if not seen:
            _EXTENDED[self.name] = (key, self)
            return self
        have = {p.name for p in params}
        for q in extra:
            if q.name in have:
                raise ValueError(
                    f"plug-in column {q.name!r} is already a parameter of scenario "
                    f"{self.name!r}; give the plug-in's tuning a prefix"
                )
            have.add(q.name)
        base = self.make_params

        def make_params(columns: Mapping[str, np.ndarray], static: Any = None) -> Any:
            out = base(columns, static)
            for path, specs in groups:
                if specs:
                    own = {s.name: build(s.tuning, columns, {}, s.prefix) for s in specs}
                    out = _with_plugins(out, path, own)
            return out

        fingerprint = hashlib.sha256(repr(sorted(seen)).encode()).hexdigest()
        out = dataclasses.replace(
            self,
            params=(*params, *extra),
            make_params=make_params,
            plugins=fingerprint,
            origin=self,
        )
        _EXTENDED[self.name] = (key, out)  # the latest registry versions' only
        return out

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


_REGISTRY: dict[str, Scenario] = {}
_EXTENDED: dict[str, tuple[Any, Scenario]] = {}  # name -> (registry versions, extension)


def _registry_groups(cls: type, path: tuple[str, ...] = ()) -> tuple:
    """((attribute path, registry) of every group of params dataclass ``cls`` whose class
    has a ``REGISTRY`` and a ``plugins`` field, depth first."""
    out: list = []
    for f in dataclasses.fields(cls):
        sub = f.metadata.get("group")
        if sub is None:
            continue
        reg = getattr(sub[0], "REGISTRY", None)
        if reg is not None and "plugins" in {g.name for g in dataclasses.fields(sub[0])}:
            out.append(((*path, f.name), reg))
        out.extend(_registry_groups(sub[0], (*path, f.name)))
    return tuple(out)


def _with_plugins(params: Any, path: tuple[str, ...], groups: dict[str, Any]) -> Any:
    """``params`` with the group at attribute ``path`` holding ``plugins=groups``."""
    if not path:
        return dataclasses.replace(params, plugins=groups)
    inner = _with_plugins(getattr(params, path[0]), path[1:], groups)
    return dataclasses.replace(params, **{path[0]: inner})


def register(scenario: Scenario) -> Scenario:
    """Add a scenario to the registry that :func:`zmpjax.scenarios.get_scenario` reads."""
    _REGISTRY[scenario.name] = scenario
    return scenario
