"""One protocol and one registry for pattern generators, controllers and stabilisers (issue 28).

A **generator** turns a desired-ZMP pattern into a reference CoM on the generator
grid of sampling time T (the cart scenarios' ``generator`` parameter):

    plan(inp: GeneratorInput) -> (states (n, 3) [x, ẋ, ẍ], jerk (n,) [m/s³], failed (n,) bool | None)

A **controller** of a plant kind (today ``four_link``) is the ``init``/``step`` pair of
:mod:`zmpjax.sim.protocol` and ``make(inp: ControllerInput) -> ctrl``, its parameters
from the sweep's columns (the four-link scenarios' ``controller`` parameter).

Each is one :class:`GeneratorSpec` / :class:`ControllerSpec` registered once
(:func:`register_generator`, :func:`register_controller`): its name (a value of the
scenarios' category column, which derive their choices from the registry), its
parameter group (``tuning``: a params dataclass of :mod:`zmpjax.params` whose fields,
prefixed by ``prefix``, become sweep columns acting with ``generator``/``controller``
== name), its static checks (``check``) and what the scenarios need to know of it.
A **stabiliser** is a cart-table controller (thesis §2.2: LQR tracking eq. 2.5, the
ZMP-limit force eq. 2.18, their combination of Fig. 2.4): the ``init``/``step`` pair of
the protocol on the cart (``step`` returns the force [N] and ``info = {"zmp", "limit"}``),
``make(inp: StabiliserInput) -> ctrl`` and optionally ``band``, per-sample data of the
reference computed ahead of the time loop (the combined controller's allowed ZMP-error
band). The cart scenarios' ``controller`` parameter chooses among them
(:class:`zmpjax.sim.cart.StabiliserChoice`).

A new generator, controller or stabiliser is one file that defines its functions and
calls the register function; plug-ins from outside the package do the same
(:mod:`zmpjax.sweep.plugins`).
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, replace
from typing import Any, Generic, NamedTuple, TypeVar

import numpy as np
from jax import Array

from zmpjax.params import declared


class GeneratorInput(NamedTuple):
    """What a generator's ``plan`` sees for one configuration.

    model: :class:`zmpjax.models.cart_table.CartModel` (com_height [m], gravity);
    preview: :class:`zmpjax.control.preview.PreviewTuning` (T [s] the generator grid);
    gen: :class:`zmpjax.control.generators.GeneratorTuning` (the built-in tuning, the
    static ``n_horizon``); own: the spec's own ``tuning`` group (None without one);
    n_preview: static preview gain slots; zmp, lower, upper: (n,) desired ZMP and RoT
    bounds [m] on the generator grid."""

    model: Any
    preview: Any
    gen: Any
    own: Any
    n_preview: int
    zmp: Array
    lower: Array
    upper: Array


class ControllerInput(NamedTuple):
    """What a controller's ``make`` sees for one configuration.

    tuning: the scenario's whole controller group
    (:class:`zmpjax.sim.four_link.ControlTuning`); own: the spec's own group (its
    ``group`` attribute of ``tuning``, or a plug-in's ``tuning``; None without one);
    dt: the plant's integration step [s]; substeps (static): plant steps per control
    sample where the spec holds its input over several (``substeps``); params: the plant
    (:class:`zmpjax.models.four_link.FourLinkParams`)."""

    tuning: Any
    own: Any
    dt: Array
    substeps: int
    params: Any


class StabiliserInput(NamedTuple):
    """What a stabiliser's ``make`` sees for one configuration.

    model: :class:`zmpjax.models.cart_table.CartModel` (mass [kg], com_height [m],
    gravity [m/s²]); lqr: :class:`zmpjax.control.combined.LQRTuning` (the built-in
    tuning: weights of eq. 2.9, margin, basin); rot_half_width: () r [m] of the foot's
    RoT; own: the spec's own ``tuning`` group (None without one)."""

    model: Any
    lqr: Any
    rot_half_width: Array
    own: Any


@dataclass(frozen=True)
class GeneratorSpec:
    """A pattern generator (module docstring).

    horizon: it plans over ``predictive_horizon`` (the static ``n_horizon`` slots are
    fitted to a sweep); qp: one QP per generator sample (its horizon is bounded by
    ``MAX_QP_HORIZON``, its ZMP bounds must not be empty); check(columns, rot_half_width)
    raises ValueError for columns it cannot run (the rows whose ``generator`` is its own); source: set on registration (the
    defining module)."""

    name: str
    plan: Callable[[GeneratorInput], tuple[Array, Array, Array | None]]
    tuning: type | None = None
    prefix: str = ""
    horizon: bool = False
    qp: bool = False
    check: Callable[[Mapping[str, np.ndarray], np.ndarray], None] | None = None
    doc: str = ""
    source: str = ""


@dataclass(frozen=True)
class ControllerSpec:
    """A controller of plant kind ``plant`` (module docstring).

    group: the attribute of the scenario's controller group holding its built-in tuning
    (None: ``tuning`` is its own, a plug-in's); moving: it tracks a moving joint
    reference (the basin and tracking scenarios), else standing pushes only;
    reference: ``"joint"`` (it takes (q, q̇, q̈) at each sample) or ``"window"`` (MPC's
    horizon window); substeps: it holds its input over ``substeps`` plant steps;
    static(columns, dt) -> dict: its static fields and checks (ValueError)."""

    name: str
    init: Callable[[Any, Any], Any]
    step: Callable[[Any, Any, Any, Any], tuple[Array, Any, Any]]
    make: Callable[[ControllerInput], Any]
    plant: str = "four_link"
    tuning: type | None = None
    prefix: str = ""
    group: str | None = None
    moving: bool = True
    reference: str = "joint"
    substeps: bool = False
    static: Callable[[Mapping[str, np.ndarray], np.ndarray], dict] | None = None
    doc: str = ""
    source: str = ""


@dataclass(frozen=True)
class StabiliserSpec:
    """A cart stabiliser (module docstring).

    band(ctrl, x_ref (n,) [m], x_ddot_ref (n,) [m/s²], lower (n,), upper (n,) [m]) ->
    per-sample data the step reads as ``ref.band`` (None: the reference has none);
    check(columns, rot_half_width) raises ValueError for columns it cannot run (the rows
    whose ``controller`` is its own); source: set on registration (the defining module)."""

    name: str
    init: Callable[[Any, Any], Any]
    step: Callable[[Any, Any, Any, Any], tuple[Array, Any, Any]]
    make: Callable[[StabiliserInput], Any]
    band: Callable[[Any, Array, Array, Array, Array], Any] | None = None
    tuning: type | None = None
    prefix: str = ""
    check: Callable[[Mapping[str, np.ndarray], np.ndarray], None] | None = None
    doc: str = ""
    source: str = ""


S = TypeVar("S", GeneratorSpec, ControllerSpec, StabiliserSpec)


class Registry(Generic[S]):
    """Specs by name, in registration order; ``version`` counts changes (scenarios
    rebuild their declarations when it moves)."""

    def __init__(self, kind: str, column: str) -> None:
        self.kind, self.column = kind, column
        self._specs: dict[str, S] = {}
        self._builtin: set[str] = set()
        self.version = 0

    def register(self, spec: S, builtin: bool = False) -> S:
        """Add ``spec`` (replacing a plug-in's of the same name; a built-in one cannot
        be replaced: ValueError)."""
        if not spec.name.isidentifier():
            raise ValueError(f"{self.kind} name must be an identifier, got {spec.name!r}")
        if spec.name in self._builtin and not builtin:
            raise ValueError(f"{self.kind} {spec.name!r} is built in; choose another name")
        if spec.tuning is not None and spec.name not in self._builtin and not builtin:
            columns = [p.name for p in declared(spec.tuning, spec.prefix)]
            for other in self._specs.values():
                if other.name == spec.name or other.tuning is None:
                    continue
                clash = set(columns) & {p.name for p in declared(other.tuning, other.prefix)}
                if clash:
                    raise ValueError(
                        f"{self.kind} {spec.name!r}: column {sorted(clash)[0]!r} is also "
                        f"{other.name!r}'s; give its tuning a prefix"
                    )
        self._specs[spec.name] = spec
        if builtin:
            self._builtin.add(spec.name)
        self.version += 1
        return spec

    def unregister(self, name: str) -> None:
        """Remove a plug-in's spec (tests); built-in ones stay."""
        if name in self._builtin:
            raise ValueError(f"{self.kind} {name!r} is built in")
        if self._specs.pop(name, None) is not None:
            self.version += 1

    def __getitem__(self, name: str) -> S:
        try:
            return self._specs[name]
        except KeyError:
            close = difflib.get_close_matches(str(name), list(self._specs), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(
                f"unknown {self.kind} {name!r}{hint}; allowed: {', '.join(self._specs)}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._specs

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self._specs)

    def specs(self, where: Callable[[S], bool] | None = None) -> tuple[S, ...]:
        """The specs (those ``where`` accepts): the built-in ones, then the plug-ins', each
        in registration order."""
        ordered = sorted(self._specs.values(), key=lambda s: s.name not in self._builtin)
        return tuple(s for s in ordered if where is None or where(s))

    def names(self, where: Callable[[S], bool] | None = None) -> tuple[str, ...]:
        """The names (of the specs ``where`` accepts), in :meth:`specs` order."""
        return tuple(s.name for s in self.specs(where))

    def builtin_names(self, where: Callable[[S], bool] | None = None) -> tuple[str, ...]:
        """The built-in names (those ``where`` accepts): a parameter's declared choices,
        whatever was registered before its module was imported (plug-ins join them in
        :meth:`zmpjax.scenarios.base.Scenario.extended`)."""
        return tuple(n for n in self.names(where) if n in self._builtin)

    def is_builtin(self, name: str) -> bool:
        return name in self._builtin

    def plugins(self, where: Callable[[S], bool] | None = None) -> tuple[S, ...]:
        """The specs registered from outside the package (``where`` accepts)."""
        return tuple(s for s in self.specs(where) if s.name not in self._builtin)


GENERATORS: Registry[GeneratorSpec] = Registry("generator", "generator")
"""The cart scenarios' pattern generators (:mod:`zmpjax.control.generators`)."""

CONTROLLERS: Registry[ControllerSpec] = Registry("controller", "controller")
"""The four-link controllers: MFC, ATR, MPC (:mod:`zmpjax.sim.four_link_controllers`)."""


STABILISERS: Registry[StabiliserSpec] = Registry("stabiliser", "controller")
"""The cart stabilisers (LQR, ZMP limit, combined: specs in :mod:`zmpjax.control.lqr`,
:mod:`~zmpjax.control.zmp_limit`, :mod:`~zmpjax.control.combined`, registered in
:mod:`zmpjax.sim.cart`)."""


def register_generator(spec: GeneratorSpec, builtin: bool = False) -> GeneratorSpec:
    """Register a pattern generator; ``source`` defaults to the module of its ``plan``."""
    spec = spec if spec.source else replace(spec, source=_module_of(spec.plan))
    return GENERATORS.register(spec, builtin)


def register_controller(spec: ControllerSpec, builtin: bool = False) -> ControllerSpec:
    """Register a controller; ``source`` defaults to the module of its ``step``."""
    spec = spec if spec.source else replace(spec, source=_module_of(spec.step))
    return CONTROLLERS.register(spec, builtin)


def register_stabiliser(spec: StabiliserSpec, builtin: bool = False) -> StabiliserSpec:
    """Register a cart stabiliser; ``source`` defaults to the module of its ``step``."""
    spec = spec if spec.source else replace(spec, source=_module_of(spec.step))
    return STABILISERS.register(spec, builtin)


def _module_of(fn: Any) -> str:
    return str(getattr(fn, "__module__", "") or "")
