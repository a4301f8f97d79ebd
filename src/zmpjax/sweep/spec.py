"""The structure of a sweep file, checked by pydantic, and its one-line messages.

:class:`SweepSpec` holds the keys a sweep file may have (:mod:`zmpjax.sweep.schema`
documents them) and their types, :class:`AxisSpec` one ``grid`` axis; both forbid
unknown keys. :func:`pydantic_message` turns the first pydantic error into the one
line of a :class:`~zmpjax.config.ConfigError`: ``<file>: <key path>: <problem>``,
with the allowed keys (and the closest one) for an unknown key. The values are
checked against the scenario afterwards (:func:`zmpjax.sweep.schema.resolve`).
"""

from __future__ import annotations

import difflib
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, StrictInt, StrictStr, ValidationError

MAX_CHUNK = 1_000_000


class AxisSpec(BaseModel):
    """One grid axis: exactly one of ``values``, ``linspace``, ``range``."""

    model_config = ConfigDict(extra="forbid")
    values: list[Any] | None = None
    linspace: tuple[Any, Any, Any] | None = None
    range: tuple[Any, Any, Any] | None = None


class SweepSpec(BaseModel):
    """The structure of a sweep file (values are checked against the scenario later)."""

    model_config = ConfigDict(extra="forbid")
    name: StrictStr = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
    scenario: StrictStr
    config: StrictStr | None = None
    description: StrictStr | None = None
    fixed: dict[StrictStr, Any] = Field(default_factory=dict)
    grid: dict[StrictStr, AxisSpec] = Field(default_factory=dict)
    zip: list[dict[StrictStr, list[Any]]] = Field(default_factory=list)
    chunk: StrictInt = Field(default=512, ge=1, le=MAX_CHUNK)
    plugins: list[StrictStr] = Field(default_factory=list)


_MODEL_AT = {(): SweepSpec, ("grid", "*"): AxisSpec}


def _fmt_loc(loc: tuple[Any, ...]) -> str:
    out = ""
    for k in loc:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out


def pydantic_message(path: str, err: ValidationError) -> str:
    """The one-line message of the first error of ``err`` (sweep file ``path``)."""
    e = err.errors()[0]
    loc = tuple(e["loc"])
    where = _fmt_loc(loc) or "(top level)"
    if e["type"] == "extra_forbidden":
        parent = tuple("*" if i == 1 and loc[0] == "grid" else k for i, k in enumerate(loc[:-1]))
        model = _MODEL_AT.get(parent)
        allowed = list(model.model_fields) if model else []
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return f"{path}: {where}: unknown key{hint}; allowed: {', '.join(allowed)}"
    msg = e["msg"]
    got = "" if e["type"] == "missing" else f" (got {e.get('input')!r})"
    return f"{path}: {where}: {msg[0].lower() + msg[1:]}{got}"
