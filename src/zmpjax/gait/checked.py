"""The public :func:`walking_pattern`: the sagittal pattern (thesis §2.3.2, SPEC §2.2) with
its concrete arguments checked (issue 31).

Called outside jit/vmap, every gait argument must be one number in the range its
parameter declares (:class:`~zmpjax.gait.timing.GaitTiming`,
:class:`~zmpjax.gait.timing.SagittalGait`: the sweep's ranges; ``n_steps`` an integer),
``dt`` and ``rot_half_width`` one number > 0, ``region`` a name of
:data:`~zmpjax.gait.sagittal.REGIONS` or its code, ``n_samples`` None or an integer >= 1,
``max_steps`` None or an integer >= ``n_steps`` (fewer slots would drop steps silently);
otherwise one ValueError or TypeError names the argument and what is allowed. A traced
argument is not checked, so the engine's programs are the pattern's own. The checks live
here, above both :mod:`~zmpjax.gait.sagittal` and :mod:`~zmpjax.gait.timing` (which
imports the region names from the pattern), so the ranges are declared once.
"""

from __future__ import annotations

import functools
import inspect
import math

import numpy as np

from zmpjax.gait.sagittal import REGIONS, WalkingPattern
from zmpjax.gait.sagittal import walking_pattern as _pattern
from zmpjax.gait.timing import GaitTiming, SagittalGait
from zmpjax.params import check_arg, check_count, declared, traced

_WHERE = "walking_pattern"
_DECLARED = {  # the numeric gait arguments (the region is a category: _region)
    p.name: p for p in (*declared(GaitTiming), *declared(SagittalGait)) if p.kind != "category"
}
_SIGNATURE = inspect.signature(_pattern)
_POS = dict(low=0.0, low_open=True, scalar=True)


def _region(value) -> None:
    if isinstance(value, str):
        if value not in REGIONS:
            raise ValueError(f"{_WHERE}: region = {value!r}; allowed: one of {REGIONS}")
        return
    code = check_arg(_WHERE, "region", value, scalar=True)
    if code is not None and not (
        np.issubdtype(code.dtype, np.integer) and 0 <= code < len(REGIONS)
    ):
        raise ValueError(
            f"{_WHERE}: region = {value!r}; allowed: one of {REGIONS} or its code "
            f"0 ... {len(REGIONS) - 1}"
        )


def check_arguments(arguments: dict) -> None:
    """The concrete arguments of :func:`walking_pattern` (bound by name; module docstring)."""
    check_arg(_WHERE, "dt", arguments["dt"], unit="s", **_POS)
    check_arg(_WHERE, "rot_half_width", arguments["rot_half_width"], unit="m", **_POS)
    for name, spec in _DECLARED.items():
        limits = {k: getattr(spec, k) for k in ("low", "high", "low_open", "high_open")}
        value = check_arg(_WHERE, name, arguments[name], unit=spec.unit, scalar=True, **limits)
        if value is not None:
            spec.check_values(value, _WHERE)  # the integer ones (n_steps) too
    if not traced(arguments["region"]):
        _region(arguments["region"])
    if arguments["n_samples"] is not None:
        check_count(_WHERE, "n_samples", arguments["n_samples"])
    slots, n = arguments["max_steps"], arguments["n_steps"]
    if slots is not None:
        check_count(_WHERE, "max_steps", slots, low=0)
        if not traced(n) and float(n) > slots:
            raise ValueError(
                f"{_WHERE}: n_steps = {float(n):g} needs max_steps >= {math.ceil(float(n))} "
                f"step slots, got max_steps = {slots} (the steps past it would be dropped)"
            )
    elif traced(n):
        raise TypeError(
            f"{_WHERE}: max_steps must be given (an integer >= n_steps) when n_steps is "
            "traced: it sets the static number of step slots"
        )


@functools.wraps(_pattern)
def walking_pattern(*args, **kwargs) -> WalkingPattern:
    try:
        bound = _SIGNATURE.bind(*args, **kwargs)
    except TypeError as err:
        raise TypeError(f"{_WHERE}: {err}") from None
    bound.apply_defaults()
    check_arguments(bound.arguments)
    out = _pattern(*args, **kwargs)
    if not traced(out):
        for name in ("zmp", "lower", "upper", "walk_end", "end"):
            if not np.all(np.isfinite(np.asarray(getattr(out, name)))):
                raise ValueError(f"{_WHERE}: the pattern's {name} is not finite")
    return out
