"""The four-link controllers' registry entries and their sweepable tuning (SPEC §3.4).

MFC, ATR and MPC register their :class:`~zmpjax.control.registry.ControllerSpec` here
(in that order, as built-ins), into :data:`zmpjax.control.registry.CONTROLLERS`:
adding one is one module with ``init``/``step``/``make`` that registers its spec (a
plug-in's too, :mod:`zmpjax.sweep.plugins`). :class:`ControlTuning` is the gains group
the scenarios sweep; :func:`choices`, :func:`control_static` and
:func:`make_controller` turn a sweep group's ``controller`` and tuning columns into the
static fields and the parameters of the chosen controller; :data:`CONTROLLERS` is the
``init``/``step`` view the rollout (:mod:`zmpjax.sim.four_link`) takes.
"""

from __future__ import annotations

from collections.abc import Mapping, MutableMapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import jax
import numpy as np
from jax import Array

from zmpjax.control import atr, mfc, mpc
from zmpjax.control.registry import CONTROLLERS as REGISTRY
from zmpjax.control.registry import ControllerInput, ControllerSpec, register_controller
from zmpjax.models.four_link import FourLinkParams
from zmpjax.params import group, static_names
from zmpjax.sim.protocol import Controller


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class ControlTuning:
    """The sweepable gains of the four-link controllers, one group passed whole: MFC
    (columns ``kp``, ``kd``), ATR (``kp1``, ``kd1``, ``t_crit``), MPC (``mpc_*``);
    ``plugins`` the plug-in controllers' own groups by name (filled by the scenarios'
    :class:`~zmpjax.scenarios.base.Extension`)."""

    mfc: mfc.MFCGains = group(mfc.MFCGains)
    atr: atr.ATRGains = group(atr.ATRGains)
    mpc: mpc.MPCTuning = group(mpc.MPCTuning, prefix="mpc_")
    plugins: Mapping[str, Any] = field(default_factory=dict)
    REGISTRY: ClassVar = REGISTRY  # the controllers the ``controller`` column chooses from


def _mpc_static(c: Mapping[str, np.ndarray], dt: np.ndarray) -> dict[str, Any]:
    """MPC's static checks: RK4 steps dividing T_s (``mpc_ts``), a QP backend that runs
    here, relinearisation only with the dual backend; ``mpc_substeps`` = T_s / dt."""
    ts = float(static_value(c, "mpc_ts"))
    backend = static_value(c, "mpc_qp_backend")
    subs = np.unique(np.round(ts / np.asarray(dt, float)).astype(int))
    if subs.size != 1 or subs[0] < 1 or not np.allclose(subs[0] * np.asarray(dt, float), ts):
        raise ValueError(
            "controller 'mpc' needs mpc_ts a multiple of the RK4 step sim_dt (one sim_dt "
            "per sweep group)"
        )
    if backend == "native":
        from zmpjax.control.qp import native

        try:  # builds the kernel now (once per machine), not inside the first compile
            native.load()
        except native.NativeUnavailable as e:
            raise ValueError(f"mpc_qp_backend 'native': {e}; or use 'dual'") from None
    if static_value(c, "mpc_relinearise_every") > 1 and backend != "dual":
        raise ValueError(
            "mpc_relinearise_every > 1 needs mpc_qp_backend 'dual' (it holds that backend's "
            f"factorisation), got {backend!r}"
        )
    return {"mpc_substeps": int(subs[0])}


for _spec in (
    ControllerSpec(
        "mfc",
        mfc.init,
        mfc.step,
        lambda i: mfc.MFCController(i.tuning.mfc, i.params),
        group="mfc",
        doc="model-based feedback control (thesis eq. 3.7-3.9)",
    ),
    ControllerSpec(
        "atr",
        atr.init,
        atr.step,
        lambda i: atr.ATRController(i.tuning.mfc, i.tuning.atr, dt=i.dt, params=i.params),
        group="atr",
        moving=False,  # its lumped-pendulum recovery holds a standing pose
        doc="ankle torque regulation (thesis eq. 3.10)",
    ),
    ControllerSpec(
        "mpc",
        mpc.init,
        mpc.step,
        lambda i: mpc.MPCController(i.tuning.mpc, params=i.params),
        group="mpc",
        reference="window",
        substeps=True,
        static=_mpc_static,
        doc="linearised MPC with ZMP constraints (thesis eq. 3.12-3.25)",
    ),
):
    register_controller(_spec, builtin=True)


class _Controllers(MutableMapping):
    """:data:`CONTROLLERS`: the registry's ``init``/``step`` pairs by name; setting one
    registers a controller with no tuning that takes a joint reference (tests)."""

    def __getitem__(self, name: str) -> Controller:
        if name not in REGISTRY:
            raise KeyError(name)
        spec = REGISTRY[name]
        return Controller(spec.init, spec.step)

    def __setitem__(self, name: str, value: Controller) -> None:
        REGISTRY.register(ControllerSpec(name, value.init, value.step, lambda i: None))

    def __delitem__(self, name: str) -> None:
        if name not in REGISTRY:
            raise KeyError(name)
        REGISTRY.unregister(name)

    def __iter__(self):
        return iter(REGISTRY)

    def __len__(self) -> int:
        return len(REGISTRY)


CONTROLLERS: MutableMapping[str, Controller] = _Controllers()
"""The four-link controllers' ``init``/``step`` pairs by name, a view of
:data:`zmpjax.control.registry.CONTROLLERS` (a new one is one file registering its
:class:`~zmpjax.control.registry.ControllerSpec`)."""


def static_value(c: Mapping[str, np.ndarray], name: str) -> Any:
    """The one value of static column ``name`` in a sweep group's columns c (a Python
    scalar; ValueError if the group holds several)."""
    values = np.unique(np.asarray(c[name]))
    if values.size != 1:
        raise ValueError(f"{name} is static: one value per sweep group")
    return values[0].item()


def choices(moving: bool = False, builtin: bool = False) -> tuple[str, ...]:
    """The registered four-link controllers a scenario takes: all of them, or (``moving``)
    those tracking a moving joint reference; ``builtin``: the built-in ones only (a
    ``controller`` parameter's declared choices; plug-ins join them in
    :meth:`zmpjax.scenarios.base.Scenario.extended`)."""
    where = lambda s: s.moving or not moving  # noqa: E731
    return REGISTRY.builtin_names(where) if builtin else REGISTRY.names(where)


def control_static(
    c: Mapping[str, np.ndarray], choices: tuple[str, ...], dt: np.ndarray
) -> dict[str, Any]:
    """Static fields of the controller columns of a sweep group: ``controller`` (one of
    ``choices``), every static column of :class:`ControlTuning` (``mpc_qp_shortcut``,
    ``mpc_horizon``, ``mpc_ts``, ``mpc_relinearise_every``, ``mpc_qp_backend``), and
    ``mpc_substeps`` (the RK4 steps a controller holds its torque over: the spec's
    ``static``, else 1) with the spec's static checks.

    dt: the group's RK4 steps [s], any shape. Raises ValueError if a static column
    has several values or the controller's checks fail (for MPC: the steps do not divide
    T_s with one substep count, or its QP backend cannot run here).
    """
    out: dict[str, Any] = {
        name: static_value(c, name) for name in ("controller", *static_names(ControlTuning))
    }
    if out["controller"] not in choices:
        raise ValueError(f"controller must be one of {choices}, got {out['controller']!r}")
    spec = REGISTRY[out["controller"]]
    # unused by the other controllers: fixed there, so that groups differing in sim_dt alone
    # share one compiled program
    out["mpc_substeps"] = 1
    if spec.static is not None:
        out.update(spec.static(c, dt))
    return out


def make_controller(
    name: str,
    tuning: ControlTuning,
    dt: Array,
    mpc_substeps: int,
    params: FourLinkParams,
) -> tuple[Any, int]:
    """(parameters of controller ``name``, RK4 steps per control sample) from ``tuning``.

    dt: RK4 step [s] (ATR's control step: its torque is held for one); mpc_substeps
    (static): RK4 steps per control sample of a controller that holds its torque
    (``ControllerSpec.substeps``: MPC's T_s).
    """
    spec = REGISTRY[name]
    own = getattr(tuning, spec.group) if spec.group else tuning.plugins.get(name)
    ctrl = spec.make(ControllerInput(tuning, own, dt, mpc_substeps, params))
    return ctrl, (mpc_substeps if spec.substeps else 1)
