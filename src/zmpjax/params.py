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
from enum import IntEnum
from typing import Any, Literal

import jax
import jax.numpy as jnp
import numpy as np

ParamKind = Literal["float", "int", "bool", "category"]
_DTYPE_WORDS = {"U": "text", "S": "bytes", "O": "a Python object", "c": "a complex number"}


@dataclass(frozen=True)
class Param:
    """One sweepable parameter of a scenario.

    ``low``/``high`` are inclusive unless ``low_open``/``high_open``.
    ``choices`` lists the allowed values of a category parameter; in the
    traced pytree a category is its integer code (index into ``choices``).

    Every parameter changes a scenario's metrics or its recorded trace
    (``tests/test_parameter_reach.py`` checks it), except as declared here:
    ``acts_with`` the other columns' values under which it acts, e.g.
    ``(("controller", "mpc"),)`` for an MPC weight (elsewhere a change does
    nothing, by design); ``inert`` the reason it changes nothing at all in a
    scenario's rows and traces (empty: it does).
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
    # sets how long a run lasts: the engine orders the grid by it (after the static
    # parameters), so that the configurations of one batch end close together
    length: bool = False
    acts_with: tuple[tuple[str, Any], ...] = ()
    inert: str = ""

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
        if values.dtype.kind not in "iuf":  # not a real number (text, bool, complex, ...)
            got = _DTYPE_WORDS.get(values.dtype.kind, str(values.dtype))
            raise ValueError(f"{where}: {self.name} must be {self.allowed()}, got {got}")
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
            v = values.flat[np.argmin(values)] if lo_bad else values.flat[np.argmax(values)]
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


# ----------------------------------------------------------------------------- declarations
# A params dataclass declares each sweepable parameter once, as a field:
#
#     @jax.tree_util.register_dataclass
#     @dataclass(frozen=True)
#     class LQRTuning:
#         margin: Array = param(0.2, "", "LQR RoT reduction", low=0.0, high=1.0, high_open=True)
#
# and groups are fields holding another params dataclass, shared by scenarios and
# passed whole (``lqr: LQRTuning = group(LQRTuning, prefix="lqr_")``). The sweep column
# of a field is its group prefixes + its name (``lqr_margin``); :func:`declared` lists
# the :class:`Param` of every column, :func:`build` makes the (batched) pytree from
# columns. Static fields (sizes, code paths) are pytree metadata and come from the
# ``static`` mapping, keyed by column name.

_PARAM, _GROUP, _STATIC = "param", "group", "static"


def category_names(codes: type[IntEnum]) -> tuple[str, ...]:
    """The names of a category in code order (its ``choices`` and dataset categories),
    lower case: the members of ``codes`` must be 0, 1, … in order. Traced code compares
    a category's code with the members (an IntEnum is an int, so ``jnp`` takes it)."""
    members = list(codes)
    if [int(m) for m in members] != list(range(len(members))):
        raise ValueError(f"{codes.__name__}: codes must be 0, 1, ... in order")
    return tuple(m.name.lower() for m in members)


def _kind_of(default: Any, choices: tuple[str, ...] | None) -> ParamKind:
    if choices is not None:
        return "category"
    if isinstance(default, bool | np.bool_):
        return "bool"
    if isinstance(default, int | np.integer):
        return "int"
    return "float"


def param(
    default: Any,
    unit: str = "",
    doc: str = "",
    *,
    kind: ParamKind | None = None,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    choices: tuple[str, ...] | None = None,
    static: bool = False,
    length: bool = False,
    acts_with: Mapping[str, Any] | None = None,
    inert: str = "",
) -> Any:
    """A dataclass field declaring one sweepable parameter (its metadata is a :class:`Param`).

    ``default`` is the field's default and the sweep's; a category's default is its
    name (the traced field holds its code, the index into ``choices``). ``static``
    parameters change shapes or code paths: the field is pytree metadata and the
    engine groups a grid by it. ``length`` parameters set how long a run lasts
    (a walk's step times): the engine orders a grid's execution by them
    (:class:`zmpjax.sweep.grid.Grid`), so that a batch's runs end together.
    ``acts_with`` and ``inert``: where the parameter acts (:class:`Param`); use them
    sparingly, each with its reason in the declaration.
    """
    spec = Param(
        name="",
        kind=kind or _kind_of(default, choices),
        default=default,
        unit=unit,
        doc=doc,
        low=low,
        high=high,
        low_open=low_open,
        high_open=high_open,
        choices=choices,
        static=static,
        length=length,
        acts_with=tuple((acts_with or {}).items()),
        inert=inert,
    )
    return dataclasses.field(default=default, metadata={_PARAM: spec, _STATIC: static})


def with_default(cls: type, name: str, default: Any) -> Any:
    """The parameter field ``name`` of the params dataclass ``cls`` as declared there
    (unit, doc, range), with another default: a subclass's own default."""
    f = {f.name: f for f in dataclasses.fields(cls)}[name]
    spec = dataclasses.replace(f.metadata[_PARAM], default=default)
    return dataclasses.field(default=default, metadata={**f.metadata, _PARAM: spec})


def static_field(default: Any = None) -> Any:
    """A static (pytree metadata) field that is not a sweep column: a size fitted to a sweep."""
    return dataclasses.field(default=default, metadata={_STATIC: True})


def group(cls: type, prefix: str = "") -> Any:
    """A field holding the params dataclass ``cls`` whole; its columns are ``prefix + name``."""
    return dataclasses.field(default_factory=cls, metadata={_GROUP: (cls, prefix)})


def declared(cls: type, prefix: str = "") -> tuple[Param, ...]:
    """Every sweepable parameter of a params dataclass, groups flattened, in field order."""
    out: list[Param] = []
    for f in dataclasses.fields(cls):
        if _GROUP in f.metadata:
            sub, sub_prefix = f.metadata[_GROUP]
            out.extend(declared(sub, prefix + sub_prefix))
        elif _PARAM in f.metadata:
            out.append(dataclasses.replace(f.metadata[_PARAM], name=prefix + f.name))
    return tuple(out)


def static_names(cls: type, prefix: str = "") -> tuple[str, ...]:
    """Column names of every static field (swept static parameters and fitted sizes)."""
    out: list[str] = []
    for f in dataclasses.fields(cls):
        if _GROUP in f.metadata:
            sub, sub_prefix = f.metadata[_GROUP]
            out.extend(static_names(sub, prefix + sub_prefix))
        elif f.metadata.get(_STATIC):
            out.append(prefix + f.name)
    return tuple(out)


def build(
    cls: type,
    columns: Mapping[str, Any],
    static: Mapping[str, Any] | None = None,
    prefix: str = "",
) -> Any:
    """A params dataclass from columns (scalars or (n,) arrays; defaults fill the rest).

    Traced parameters go through their :meth:`Param.to_array` (categories -> codes);
    static fields take ``static[column]`` where given (else their default); fields
    that are neither keep their defaults.
    """
    static = static or {}
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        name = prefix + f.name
        if _GROUP in f.metadata:
            sub, sub_prefix = f.metadata[_GROUP]
            kwargs[f.name] = build(sub, columns, static, prefix + sub_prefix)
        elif f.metadata.get(_STATIC):
            if name in static:
                kwargs[f.name] = static[name]
        elif _PARAM in f.metadata:
            spec = f.metadata[_PARAM]
            v = np.asarray(columns.get(name, spec.default))
            kwargs[f.name] = jnp.asarray(spec.to_array(np.atleast_1d(v)).reshape(np.shape(v)))
    return cls(**kwargs)


# ----------------------------------------------------------------------------- API arguments
# The public functions are jitted and vmapped inside the engine; there their arguments are
# tracers and nothing is checked (the sweep schema validated the columns before tracing).
# Called with concrete values (Python or NumPy numbers, concrete JAX arrays: the eager path
# of a user's script), they check them here: one ValueError or TypeError naming the function
# and the argument, and what is allowed. A check never changes a value it passes.


def traced(*values: Any) -> bool:
    """True if any leaf of ``values`` is a JAX tracer (inside jit, vmap, grad)."""
    return any(isinstance(leaf, jax.core.Tracer) for leaf in jax.tree_util.tree_leaves(values))


def check_arg(
    where: str,
    name: str,
    value: Any,
    *,
    unit: str = "",
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    scalar: bool = False,
) -> np.ndarray | None:
    """Check one concrete real argument of the public function ``where``: a number or an
    array of numbers (``scalar``: one number; a Python list is refused, as JAX refuses
    it), finite, in the range (as :class:`Param`).
    Returns it as a NumPy array for further checks, or None where it is traced."""
    if isinstance(value, jax.core.Tracer):
        return None
    spec = Param(
        name=name,
        kind="float",
        default=None,
        unit=unit,
        low=low,
        high=high,
        low_open=low_open,
        high_open=high_open,
    )
    if value is None or isinstance(value, str | bytes | Mapping | list | tuple | set):
        hint = (
            " (an array: np.asarray(...), as JAX wants)" if isinstance(value, list | tuple) else ""
        )
        raise TypeError(
            f"{where}: {name} must be {spec.allowed()}, got {type(value).__name__}{hint}"
        )
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError):
        raise TypeError(
            f"{where}: {name} must be {spec.allowed()}, got {type(value).__name__}"
        ) from None
    if arr.dtype == np.bool_ or not (
        np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)
    ):
        got = type(value).__name__ if arr.ndim == 0 else f"an array of {arr.dtype}"
        raise TypeError(f"{where}: {name} must be {spec.allowed()}, got {got}")
    if scalar and arr.ndim != 0:
        raise ValueError(
            f"{where}: {name} must be one number ({spec.allowed()}; vmap for several), "
            f"got shape {arr.shape}"
        )
    spec.check_values(arr, where)
    return arr


def check_count(where: str, name: str, value: Any, low: int = 1) -> int:
    """A static integer argument (a size, a horizon in samples): an int >= low, not a float
    or a bool (no silent truncation). Returns it."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise TypeError(
            f"{where}: {name} must be an integer >= {low}, got {type(value).__name__} {value!r}"
        )
    if value < low:
        raise ValueError(f"{where}: {name} = {value} is out of range; allowed: integer >= {low}")
    return int(value)


def columns_of(obj: Any, prefix: str = "") -> dict[str, np.ndarray]:
    """The sweep columns of a concrete params dataclass (the inverse of :func:`build`):
    column name -> NumPy value, category codes back to their names (a code outside the
    choices stays a number, which :meth:`Param.check_values` then rejects)."""
    out: dict[str, np.ndarray] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if _GROUP in f.metadata:
            out.update(columns_of(value, prefix + f.metadata[_GROUP][1]))
        elif _PARAM in f.metadata:
            spec = f.metadata[_PARAM]
            v = np.asarray(value)
            if spec.kind == "category" and not spec.static and np.issubdtype(v.dtype, np.integer):
                names = np.asarray(spec.choices or (), dtype=object)
                ok = (v >= 0) & (v < len(names))
                v = names[v] if np.all(ok) else v
            out[prefix + f.name] = v
    return out
