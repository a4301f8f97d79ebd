"""The four-link robot's public names (``zj.four_link``, thesis ch. 3): the model of
:mod:`zmpjax.models.four_link` and the energy-optimised reference pose of
:mod:`zmpjax.models.poses`, gathered so that neither model module imports the other's.

The functions here are the model's, with their concrete arguments checked (issue 31):
called outside jit/vmap, each joint vector (``q``, ``q_dot``, ``q_ddot``, ``tau``,
``v``) must be a real (4,) array of finite numbers (a list, a batch or three angles is
a TypeError or ValueError, not a silently broadcast or truncated result: vmap for
several configurations), ``params`` a :class:`FourLinkParams` of Table 3.1's shapes with
mass, inertia, length > 0, com (lc) >= 0 and gravity > 0, ``p`` one finite impulse
[kg m/s], ``dt`` one step > 0 [s], ``point`` ``"torso"``/``"com"`` or its code 0/1; and
the result must be finite (an overflow is an error, not ±inf or NaN), the ZMP's ground
reaction positive (eq. 3.3 divides by it; a foot pulled off the ground has no ZMP). One
error names the function, the argument and what is allowed. A tracer skips every check,
so jitted and vmapped programs are the model's own (same jaxprs). :func:`reference_pose`
checks its own arguments (:mod:`zmpjax.models.poses`).
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any

import jax
import numpy as np

from zmpjax.models import four_link as _model
from zmpjax.models import four_link_lagrangian as _lagr
from zmpjax.models.four_link import (
    DEFAULT,
    IMPULSE_POINTS,
    N_LINKS,
    ROT,
    ROT_CENTRE,
    FourLinkParams,
)
from zmpjax.models.poses import reference_pose
from zmpjax.params import check_arg, traced

__all__ = [
    "DEFAULT",
    "N_LINKS",
    "ROT",
    "ROT_CENTRE",
    "FourLinkParams",
    "absolute_angles",
    "ankle_angular_momentum",
    "bias",
    "centroidal_angular_momentum",
    "com",
    "com_acceleration",
    "com_jacobian",
    "com_velocity",
    "energy",
    "forward_dynamics",
    "gravity_torque",
    "ground_reaction",
    "impulse_velocity",
    "joint_positions",
    "lagrangian",
    "lagrangian_dynamics",
    "link_coms",
    "mass_matrix",
    "mass_matrix_times",
    "reference_pose",
    "rk4_step",
    "torso_jacobian",
    "total_mass",
    "zmp",
]

_POS = dict(low=0.0, low_open=True)
# FourLinkParams field -> (unit, range) (Table 3.1: every link has mass, inertia, length;
# its CoM lies at lc >= 0 from its lower joint)
_PARAM_FIELDS = {
    "mass": ("kg", _POS),
    "inertia": ("kg m²", _POS),
    "length": ("m", _POS),
    "com": ("m", dict(low=0.0)),
}
# joint-vector arguments of the model functions: name -> what it holds
_JOINT = {
    "q": "relative joint angles θ1..θ4 [rad]",
    "q_dot": "joint rates [rad/s]",
    "q_ddot": "joint accelerations [rad/s²]",
    "tau": "joint torques [N m]",
    "v": "a joint-space vector",
}


def _joint_vector(where: str, name: str, value: Any) -> None:
    arr = check_arg(where, name, value)
    if arr is not None and arr.shape != (N_LINKS,):
        raise ValueError(
            f"{where}: {name} must be a ({N_LINKS},) array of {_JOINT[name]}, got shape "
            f"{arr.shape} (vmap for several configurations)"
        )


def check_params(where: str, params: Any) -> None:
    """A concrete :class:`FourLinkParams` as Table 3.1 shapes it (module docstring)."""
    if not isinstance(params, FourLinkParams):
        raise TypeError(
            f"{where}: params must be a FourLinkParams (zj.four_link.DEFAULT), "
            f"got {type(params).__name__}"
        )
    for field, (unit, limits) in _PARAM_FIELDS.items():
        arr = check_arg(where, f"params.{field}", getattr(params, field), unit=unit, **limits)
        if arr is not None and arr.shape != (N_LINKS,):
            raise ValueError(
                f"{where}: params.{field} must be a ({N_LINKS},) array (one per link), "
                f"got shape {arr.shape}"
            )
    check_arg(where, "params.gravity", params.gravity, unit="m/s²", scalar=True, **_POS)


def _point(where: str, point: Any) -> None:
    allowed = f"one of {IMPULSE_POINTS} or its code 0 ... {len(IMPULSE_POINTS) - 1}"
    if isinstance(point, str):
        if point not in IMPULSE_POINTS:
            raise ValueError(f"{where}: point = {point!r}; allowed: {allowed}")
        return
    arr = check_arg(where, "point", point, scalar=True)
    if arr is not None and not (
        np.issubdtype(arr.dtype, np.integer) and 0 <= arr < len(IMPULSE_POINTS)
    ):
        raise ValueError(f"{where}: point = {point!r}; allowed: {allowed}")


def _check_argument(where: str, name: str, value: Any) -> None:
    if name in _JOINT:
        _joint_vector(where, name, value)
    elif name == "params":
        check_params(where, value)
    elif name == "p":
        check_arg(where, "p", value, unit="kg m/s", scalar=True)
    elif name == "dt":
        check_arg(where, "dt", value, unit="s", scalar=True, **_POS)
    elif name == "point":
        _point(where, value)
    else:  # a new argument of the model: add its check above
        raise AssertionError(f"{where}: no check for argument {name!r}")


def _finite(where: str, result: Any, names: list[str]) -> None:
    for leaf in jax.tree_util.tree_leaves(result):
        if not np.all(np.isfinite(np.asarray(leaf))):
            raise ValueError(
                f"{where}: the result overflows float (not finite): "
                f"{', '.join(names)} are too large in magnitude"
            )


def _checked(fn: Callable, after: Callable | None = None) -> Callable:
    """``fn`` with its concrete arguments and result checked (module docstring); ``after``
    (where, bound arguments, result) adds a check of the result."""
    where = fn.__name__
    signature = inspect.signature(fn)

    @functools.wraps(fn)
    def call(*args, **kwargs):
        try:
            bound = signature.bind(*args, **kwargs)
        except TypeError as err:
            raise TypeError(f"{where}: {err}") from None
        bound.apply_defaults()
        values = bound.arguments
        for name, value in values.items():
            optional = value is None and signature.parameters[name].default is None
            if not (optional or traced(value)):
                _check_argument(where, name, value)
        result = fn(*args, **kwargs)
        if not traced(values, result):
            if after is not None:
                after(where, values, result)
            shown = [n for n, v in values.items() if n != "params" and v is not None]
            _finite(where, result, shown or ["params"])
        return result

    return call


def _ground_reaction_positive(where: str, values: dict, result: Any) -> None:
    args = (values["q"], values["q_dot"], values["tau"], values["params"])
    f = float(_model.ground_reaction(*args))
    if not f > 0.0:
        raise ValueError(
            f"{where}: the ground reaction F_GRF = {f:.4g} N is not positive for these q, "
            "q_dot, tau: the foot leaves the ground and has no ZMP (eq. 3.3 divides by it)"
        )


absolute_angles = _checked(_model.absolute_angles)
ankle_angular_momentum = _checked(_model.ankle_angular_momentum)
bias = _checked(_model.bias)
centroidal_angular_momentum = _checked(_model.centroidal_angular_momentum)
com = _checked(_model.com)
com_acceleration = _checked(_model.com_acceleration)
com_jacobian = _checked(_model.com_jacobian)
com_velocity = _checked(_model.com_velocity)
energy = _checked(_model.energy)
forward_dynamics = _checked(_model.forward_dynamics)
gravity_torque = _checked(_model.gravity_torque)
ground_reaction = _checked(_model.ground_reaction)
impulse_velocity = _checked(_model.impulse_velocity)
joint_positions = _checked(_model.joint_positions)
lagrangian = _checked(_lagr.lagrangian)
lagrangian_dynamics = _checked(_lagr.lagrangian_dynamics)
link_coms = _checked(_model.link_coms)
mass_matrix = _checked(_model.mass_matrix)
mass_matrix_times = _checked(_model.mass_matrix_times)
rk4_step = _checked(_model.rk4_step)
torso_jacobian = _checked(_model.torso_jacobian)
total_mass = _checked(_model.total_mass)
zmp = _checked(_model.zmp, after=_ground_reaction_positive)
