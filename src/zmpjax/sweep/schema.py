"""Sweep YAML files -> a validated, fully resolved :class:`Sweep`.

A sweep file names a scenario, a base config, fixed overrides and grid axes::

    name: table_2_2
    scenario: cart_walking
    config: ../configs/atlas_cart.yaml     # relative to the sweep file
    fixed: {n_steps: 4}
    grid:                                   # Cartesian product, first axis slowest
      com_height: {linspace: [0.5, 0.9, 5]}
      step_size: {values: [0.2, 0.3]}
      step_time: {range: [0.5, 2.0, 0.25]}  # inclusive of the end when it is hit
    zip:                                    # axes varied together (one grid axis each group)
      - {accel_step_time: [2.5, 0.0], stop_step_time: [2.5, 0.0]}
    chunk: 512
    plugins: [my_pd.py]                     # optional: plug-ins (zmpjax.sweep.plugins)

``--set KEY=VALUE`` on the command line (:func:`parse_sets`) adds to or replaces
``fixed`` entries (``overrides``): the resolved sweep is the one whose file says
those values under ``fixed``, and the overrides are part of its identity.

Everything is checked here, before anything is traced or written: pydantic
checks the structure (:mod:`zmpjax.sweep.spec`: unknown keys, types of
``name``/``chunk`` ...), then each value is checked against the scenario's
:class:`~zmpjax.scenarios.Param` (kind, range, choices). Every failure is a
:class:`~zmpjax.config.ConfigError` whose message is one line:
``<file>: <key path>: <problem>; <what is allowed>``.
"""

from __future__ import annotations

import difflib
import hashlib
import importlib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from zmpjax.config import ConfigError, load_config, parse_yaml, read_yaml
from zmpjax.scenarios import get_scenario, scenario_names
from zmpjax.scenarios.base import Param, Scenario
from zmpjax.sweep import plugins
from zmpjax.sweep.axes import MAX_CONFIGS, axis_values, coerce_values, no_repeats
from zmpjax.sweep.plugins import Plugin
from zmpjax.sweep.spec import MAX_CHUNK, AxisSpec, SweepSpec, pydantic_message

__all__ = [
    "MAX_CHUNK",
    "AxisGroup",
    "AxisSpec",
    "Sweep",
    "SweepSpec",
    "load_sweep",
    "parse_sets",
    "resolve",
]


@dataclass(frozen=True)
class AxisGroup:
    """Axes varied together: ``columns[name]`` all have length ``n``."""

    names: tuple[str, ...]
    columns: dict[str, np.ndarray]
    source: str  # key path in the sweep file, for messages

    @property
    def n(self) -> int:
        """Length of the group's axis (values per parameter)."""
        return len(next(iter(self.columns.values())))


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: scenario, constant parameters and grid axes.

    ``scenario`` is the registered :class:`Scenario` object. A pickled sweep
    (a Dask task's argument) carries the scenario's name and defining module
    instead, and unpickling imports that module and looks the name up in the
    registry, so a scenario registered outside ``zmpjax.scenarios`` (a test's)
    works on a worker that can import its module.
    ``constants`` holds every scenario parameter that is not swept (scenario
    default < base config < ``fixed`` < ``--set``); ``groups`` are the grid axes in
    file order (``grid`` axes, then ``zip`` groups). ``fixed`` holds the file's
    ``fixed`` values with the command line's ``overrides`` (``--set``, validated)
    merged in. ``sha256`` hashes the sweep file text; ``identity`` hashes
    everything that decides the dataset rows and columns (text, resolved
    constants, chunk, overrides, the plug-ins' sources), so a changed config file,
    ``--set`` or plug-in also counts. ``plugins``: the loaded plug-ins
    (:mod:`zmpjax.sweep.plugins`; their text travels with a pickled sweep, and unpickling
    installs them before the scenario is looked up).
    """

    path: str
    text: str
    sha256: str
    name: str
    scenario: Scenario
    config_path: str | None
    fixed: dict[str, Any]
    constants: dict[str, Any]
    groups: tuple[AxisGroup, ...]
    chunk: int
    overrides: dict[str, Any] = field(default_factory=dict)
    plugins: tuple[Plugin, ...] = ()

    @property
    def plugin_hashes(self) -> list[list[str]]:
        """[[module, sha256], ...] of its plug-ins (manifest; empty without)."""
        return [[p.module, p.sha256] for p in self.plugins]

    @property
    def scenario_name(self) -> str:
        """The scenario's registered name (manifest, part metadata)."""
        return self.scenario.name

    @property
    def scenario_module(self) -> str:
        """The module defining the scenario; importing it registers the scenario."""
        return self.scenario.run.__module__

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        state = {k: v for k, v in self.__dict__.items() if k != "scenario"}
        return _unpickle_sweep, (self.scenario_name, self.scenario_module, state)

    @property
    def size(self) -> int:
        """Configurations in the grid (product of the axis lengths)."""
        return math.prod(g.n for g in self.groups)

    @property
    def swept(self) -> tuple[str, ...]:
        """Names of the swept parameters, in axis order."""
        return tuple(n for g in self.groups for n in g.names)

    def _ranked_order(self, by_length: bool) -> tuple[int, ...]:
        static = {p.name for p in self.scenario.params if p.static}
        length = {p.name for p in self.scenario.params if p.length} if by_length else set()

        def rank(i: int) -> int:
            names = set(self.groups[i].names)
            return 0 if static & names else 1 if length & names else 2

        return tuple(sorted(range(len(self.groups)), key=lambda i: (rank(i), i)))

    @property
    def execution_order(self) -> tuple[int, ...]:
        """The axis groups in execution order (:class:`zmpjax.sweep.grid.Grid`): those
        holding a static parameter (one compile per combination), then those holding a
        ``length`` parameter (a batch's runs end together: the loops stop at the batch's
        latest end), then the rest; file order within each."""
        return self._ranked_order(by_length=True)

    @property
    def identity(self) -> str:
        """sha256 (hex) of sweep text, resolved constants, chunk, ``--set`` overrides and
        (where the length ordering moved an axis) the execution order: what decides the
        rows and which chunk holds them. Without overrides the payload is the one datasets were
        written under before ``--set`` existed, so they resume under the same identity;
        with them, a ``--set`` that repeats a constant's value still differs (its
        parameter becomes a fixed column)."""
        payload: tuple[Any, ...] = (
            self.sha256,
            sorted((k, repr(v)) for k, v in self.constants.items()),
            self.chunk,
        )
        if self.overrides:
            payload += (sorted((k, repr(v)) for k, v in self.overrides.items()),)
        if self.execution_order != self._ranked_order(by_length=False):
            # the chunks hold other configurations than before the length ordering
            payload += (("execution_order", self.execution_order),)
        if self.plugins:  # a changed plug-in's rows are other rows
            payload += (("plugins", sorted(p.sha256 for p in self.plugins)),)
        return hashlib.sha256(repr(payload).encode()).hexdigest()

    def with_chunk(self, chunk: int | None) -> Sweep:
        """The same sweep with a different chunk size (``--chunk``)."""
        if chunk is None or chunk == self.chunk:
            return self
        if not 1 <= chunk <= MAX_CHUNK:
            raise ConfigError(
                f"{self.path}: --chunk {chunk}: must be an integer in [1, {MAX_CHUNK}]"
            )
        return Sweep(**{**self.__dict__, "chunk": int(chunk)})

    def with_overrides(self, overrides: Mapping[str, Any] | None) -> Sweep:
        """The sweep resolved again from its text with ``overrides`` (``--set``) added to
        its own; ConfigError (one line) for an unknown, swept or invalid one."""
        if not overrides:
            return self
        base = Path(self.path).parent
        return resolve(
            parse_yaml(self.text, self.path),
            self.path,
            self.text,
            base_dir=base,
            chunk=self.chunk,
            overrides={**self.overrides, **overrides},
        )


def _unpickle_sweep(scenario: str, module: str, state: dict[str, Any]) -> Sweep:
    """Rebuild a pickled :class:`Sweep`: install its plug-ins, import the scenario's
    module, look it up by name."""
    plugins.install(state.get("plugins", ()))
    importlib.import_module(module)
    return Sweep(scenario=get_scenario(scenario), **state)


def _param(scenario: Scenario, name: str, where: str) -> Param:
    try:
        return scenario.param(name)
    except KeyError as err:
        raise ConfigError(f"{where}: {err.args[0]}") from None


def parse_sets(items: Iterable[str]) -> dict[str, Any]:
    """``--set KEY=VALUE`` items -> ``{KEY: value}``, each value parsed as YAML with the
    project's loader (as ``zmpjax simulate --set``); a later item wins. Keys and values
    are checked against the scenario by :func:`resolve`."""
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE")
        key, raw = item.split("=", 1)
        out[key.strip()] = parse_yaml(raw, f"--set {item!r}")
    return out


def load_sweep(
    path: str | Path, chunk: int | None = None, overrides: Mapping[str, Any] | None = None
) -> Sweep:
    """Read and validate a sweep file, with ``overrides`` ({parameter: value}, from
    ``--set``) merged into its ``fixed``; raise :class:`ConfigError` (one line) on any
    problem."""
    path = Path(path)
    data = read_yaml(path)
    text = path.read_text()
    return resolve(data, str(path), text, base_dir=path.parent, chunk=chunk, overrides=overrides)


def _known_parameters() -> set[str]:
    """Parameter names of every registered scenario (keys a base config may hold)."""
    return {p.name for name in scenario_names() for p in get_scenario(name).params}


def resolve(
    data: Any,
    path: str,
    text: str,
    base_dir: Path | None = None,
    chunk: int | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> Sweep:
    """Validate parsed sweep ``data`` (from file ``path``, text ``text``) into a :class:`Sweep`.

    ``overrides`` ({parameter: value}, ``--set``) replace or extend the file's ``fixed``
    before its values are checked, with the same checks and messages (located at
    ``--set NAME`` instead of ``fixed.NAME``); a swept parameter cannot be overridden.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping with name, scenario, grid ...")
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as err:
        raise ConfigError(pydantic_message(path, err)) from None
    loaded = plugins.load_all(spec.plugins, base_dir, path)
    try:
        scenario = get_scenario(spec.scenario)
    except KeyError as err:
        raise ConfigError(f"{path}: scenario: {err.args[0]}") from None
    except ValueError as err:  # a plug-in's declarations clash with the scenario's
        raise ConfigError(f"{path}: plugins: {err}") from None

    values: dict[str, Any] = scenario.defaults()
    config_path = None
    if spec.config is not None:
        cfg = Path(spec.config)
        cfg = cfg if cfg.is_absolute() else (base_dir or Path(".")) / cfg
        if not cfg.is_file():
            raise ConfigError(f"{path}: config: file not found: {cfg}")
        config_path = str(cfg)
        known = _known_parameters()
        for k, v in load_config(cfg).items():
            if k in values:
                p = scenario.param(k)
                values[k] = coerce_values(p, [v], f"{cfg}: {k}")[0].item()
            elif k not in known:  # a base config may serve several scenarios, but not typos
                close = difflib.get_close_matches(k, sorted(known), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise ConfigError(f"{cfg}: {k}: unknown parameter of every scenario{hint}")

    swept: dict[str, str] = {}
    groups: list[AxisGroup] = []
    for name, axis in spec.grid.items():
        where = f"{path}: grid.{name}"
        p = _param(scenario, name, where)
        column = axis_values(p, axis, where)
        kind = "values" if axis.values is not None else "linspace" if axis.linspace else "range"
        no_repeats({name: column}, f"{where}.{kind}")
        groups.append(AxisGroup((name,), {name: column}, f"grid.{name}"))
        swept[name] = f"grid.{name}"
    for i, group in enumerate(spec.zip):
        if not group:
            raise ConfigError(f"{path}: zip[{i}]: empty group; give at least one parameter")
        cols = {}
        for name, vals in group.items():
            where = f"{path}: zip[{i}].{name}"
            p = _param(scenario, name, where)
            if name in swept:
                raise ConfigError(
                    f"{where}: {name} is already swept in {swept[name]}; sweep it once"
                )
            if not vals:
                raise ConfigError(f"{where}: empty axis; give at least one value ({p.allowed()})")
            cols[name] = coerce_values(p, vals, where)
            swept[name] = f"zip[{i}].{name}"
        lengths = {n: len(c) for n, c in cols.items()}
        if len(set(lengths.values())) > 1:
            got = ", ".join(f"{n}: {m}" for n, m in lengths.items())
            raise ConfigError(f"{path}: zip[{i}]: lists must have equal lengths (got {got})")
        no_repeats(cols, f"{path}: zip[{i}]")
        groups.append(AxisGroup(tuple(cols), cols, f"zip[{i}]"))
    if not groups:
        raise ConfigError(f"{path}: grid: no axes; give at least one grid axis or zip group")

    overrides = dict(overrides or {})
    given = {**spec.fixed, **overrides}  # an override keeps a fixed key's place in the file
    fixed: dict[str, Any] = {}
    for name, v in given.items():
        where = f"{path}: --set {name}" if name in overrides else f"{path}: fixed.{name}"
        p = _param(scenario, name, where)
        if name in swept and name in overrides:
            raise ConfigError(
                f"{where}: {name} is swept in {swept[name]}; --set fixes only a parameter "
                "the sweep does not sweep (change its axis in the file instead)"
            )
        if name in swept:
            raise ConfigError(
                f"{where}: {name} is also swept in {swept[name]}; keep one of the two"
            )
        if isinstance(v, (list, dict)):
            raise ConfigError(f"{where}: a fixed value must be a single value ({p.allowed()})")
        fixed[name] = coerce_values(p, [v], where)[0].item()
    values.update(fixed)

    size = math.prod(g.n for g in groups)
    if size > MAX_CONFIGS:
        dims = " x ".join(str(g.n) for g in groups)
        raise ConfigError(
            f"{path}: grid: {size:,} configurations ({dims}) exceed the limit of "
            f"{MAX_CONFIGS:,}; split the sweep or coarsen an axis"
        )
    constants = {k: v for k, v in values.items() if k not in swept}
    sweep = Sweep(
        path=path,
        text=text,
        sha256=hashlib.sha256(text.encode()).hexdigest(),
        name=spec.name,
        scenario=scenario,
        config_path=config_path,
        fixed=fixed,
        constants=constants,
        groups=tuple(groups),
        chunk=spec.chunk,
        overrides={name: fixed[name] for name in overrides},
        plugins=loaded,
    )
    return sweep.with_chunk(chunk)
