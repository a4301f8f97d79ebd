"""Pattern generators of the cart scenarios: the reference CoM of a desired-ZMP pattern.

``generator`` (a static category parameter, so that each generator is its own
compiled code path and a sweep over it is grouped by the engine):

* ``preview``: Kajita's preview control (thesis eq. 1.14–1.20,
  :mod:`zmpjax.control.preview`), tuned by ``preview_*``;
* ``predictive``: the second paper's analytic finite-horizon predictive
  generator (its eq. 9–11, :func:`zmpjax.control.predictive.predictive_reference`),
  tuned by ``predictive_horizon``, ``predictive_Q``, ``predictive_R``;
* ``predictive_constrained``: the same with the ZMP limits of its eq. 12, a QP
  per generator sample (:func:`zmpjax.control.predictive.constrained_reference`)
  keeping the planned ZMP inside the pattern's region of trust shrunk by
  ``zmp_bound_margin`` on each side; non-converged QPs are counted;
* ``dcm``: DCM planning and tracking (Englsberger, Ott, Albu-Schäffer 2013, eq. 18,
  19, 24; :mod:`zmpjax.control.dcm`): the desired ZMP's samples as VRP waypoints,
  linear between them, the DCM by backward recursion from rest on the last foothold,
  the CoM from rest at the first under the VRP law of gain ``dcm_gain``; closed form,
  no horizon, no QP;
* ``linear_mpc``: Wieber's (2006) trajectory-free linear MPC
  (:func:`zmpjax.control.predictive.constrained_reference` with ``objective="jerk"``):
  the constraints of ``predictive_constrained`` (horizon ``predictive_horizon``,
  ``zmp_bound_margin``) and a terminal capture-point constraint, the jerk and a CoM
  velocity term of weight ``mpc_velocity_weight`` (Herdt et al. 2010, zero reference
  speed) as the cost, no ZMP reference: the CoM ends at rest.

Each is a :class:`~zmpjax.control.registry.GeneratorSpec` registered here (its ``plan``
and whether it has a horizon or a QP); the ``generator`` column's choices and the checks
below read the registry, so a generator added there (a plug-in's too,
:mod:`zmpjax.sweep.plugins`) is a value of every cart scenario's ``generator``.

All of them run on the generator grid of sampling time ``preview_T``. The QP one
costs ~2 ms per sample on this CPU at N = 32 (benchmarks/bench_generators.py),
so :data:`MAX_QP_HORIZON` bounds its horizon in samples: use a coarse
generator grid (``configs/predictive.yaml``: preview_T 0.05 s, sim_substeps 10,
i.e. the same 5 ms simulation step).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.dcm import dcm_reference
from zmpjax.control.predictive import (
    constrained_reference,
    predictive_problem,
    predictive_reference,
)
from zmpjax.control.preview import preview_gains, preview_reference
from zmpjax.control.registry import GENERATORS as REGISTRY
from zmpjax.control.registry import GeneratorInput, GeneratorSpec, register_generator
from zmpjax.models.cart_table import cart_table_matrices
from zmpjax.params import param, static_field

MAX_QP_HORIZON = 64  # samples: one QP of this many variables per generator sample
DEFAULTS = dict(
    generator="preview",
    predictive_horizon=1.6,  # s, as the preview horizon of SPEC §2.1
    predictive_Q=1.0,
    predictive_R=1e-6,
    zmp_bound_margin=0.0,  # m, inset of the QP's ZMP bounds inside the RoT
    dcm_gain=3.0,  # 1/s, k_ξ of the DCM generator's VRP law (2013 eq. 24)
    # 1/s⁴, linear_mpc's CoM-velocity weight α against the jerk's 1, per horizon sample:
    # on the 288 quick Table 2.2 gaits at 50 ms (reference alone) α = 10 ends at up to
    # 7.8e-3 m/s, 15: 3.8e-3, 20: 1.4e-3 with every QP converged in ≤ 14 active-set
    # steps, 30: 8.2e-4 but 23 QPs need the interior point, 50 and 100: QPs fail
    mpc_velocity_weight=20.0,
)


def _preview(i: GeneratorInput):
    """Kajita's preview control, its gains cut at this configuration's own horizon."""
    T, z, g = i.preview.T, i.model.com_height, i.model.gravity
    p = i.preview
    gains = preview_gains(z, T, p.Qe, p.Qx, p.R, i.n_preview, g)
    horizon = jnp.round(p.horizon / T)
    gains = type(gains)(
        Gi=gains.Gi,
        Gx=gains.Gx,
        Gp=jnp.where(jnp.arange(i.n_preview) < horizon, gains.Gp, 0.0),
    )
    states, jerk = preview_reference(gains, i.zmp, z, T, g)
    return states, jerk, None


def _problem(i: GeneratorInput):
    T, z, g = i.preview.T, i.model.com_height, i.model.gravity
    gen = i.gen
    n = jnp.round(gen.predictive_horizon / T)
    return predictive_problem(z, T, gen.predictive_Q, gen.predictive_R, gen.n_horizon, n, g)


def _predictive(i: GeneratorInput):
    states, jerk = predictive_reference(_problem(i), i.zmp)
    return states, jerk, None


def _constrained(objective: str):
    def plan(i: GeneratorInput):
        jerk_only = {}
        if objective == "jerk":
            omega = jnp.sqrt(i.model.gravity / i.model.com_height)
            jerk_only = dict(velocity_weight=i.gen.mpc_velocity_weight, omega=omega)
        states, jerk, converged, _ = constrained_reference(
            _problem(i),
            i.zmp,
            i.lower,
            i.upper,
            i.gen.zmp_bound_margin,
            objective=objective,
            **jerk_only,
        )
        return states, jerk, ~converged

    return plan


def _dcm(i: GeneratorInput):
    states, jerk, _ = dcm_reference(
        i.zmp, i.model.com_height, i.preview.T, i.gen.dcm_gain, i.model.gravity
    )
    return states, jerk, None


for _spec in (
    GeneratorSpec("preview", _preview, doc="Kajita preview control (thesis eq. 1.14-1.20)"),
    GeneratorSpec(
        "predictive", _predictive, horizon=True, doc="analytic predictive (paper eq. 9-11)"
    ),
    GeneratorSpec(
        "predictive_constrained",
        _constrained("tracking"),
        horizon=True,
        qp=True,
        doc="ZMP-limited predictive QP (paper eq. 12)",
    ),
    GeneratorSpec("dcm", _dcm, doc="DCM planning and tracking (Englsberger 2013)"),
    GeneratorSpec(
        "linear_mpc",
        _constrained("jerk"),
        horizon=True,
        qp=True,
        doc="linear MPC of the ZMP (Wieber 2006)",
    ),
):
    register_generator(_spec, builtin=True)


def __getattr__(name: str) -> tuple[str, ...]:
    """``GENERATORS``, ``HORIZON_GENERATORS``, ``QP_GENERATORS``: the registered names
    (plug-ins included) of every generator, of those with a horizon, of the QP ones."""
    where = {
        "GENERATORS": None,
        "HORIZON_GENERATORS": lambda s: s.horizon,
        "QP_GENERATORS": lambda s: s.qp,
    }
    if name in where:
        return REGISTRY.names(where[name])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


_PREDICTIVE = {"generator": "predictive"}  # the horizon generators' weights act there only


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class GeneratorTuning:
    """The generator choice and the generators' tuning (module docstring);
    sweep columns are the field names (``group(GeneratorTuning)``). ``generator`` is
    static (one compiled code path per generator); ``n_horizon`` the static horizon
    slots (≥ predictive_horizon / preview_T), fitted to a sweep."""

    generator: str = param(
        DEFAULTS["generator"],
        "",
        "pattern generator",
        choices=REGISTRY.builtin_names(),
        static=True,
    )
    predictive_horizon: Array = param(
        DEFAULTS["predictive_horizon"],
        "s",
        "predictive generator horizon N T",
        low=0.0,
        low_open=True,
        high=10.0,
        acts_with=_PREDICTIVE,
    )
    predictive_Q: Array = param(
        DEFAULTS["predictive_Q"],
        "1/m^2",
        "ZMP error weight Q",
        low=0.0,
        low_open=True,
        acts_with=_PREDICTIVE,
    )
    predictive_R: Array = param(
        DEFAULTS["predictive_R"],
        "s^6/m^2",
        "jerk weight R",
        low=0.0,
        low_open=True,
        acts_with=_PREDICTIVE,
    )
    zmp_bound_margin: Array = param(
        DEFAULTS["zmp_bound_margin"],
        "m",
        "QP ZMP bounds inset inside the RoT",
        low=0.0,
        high=0.5,
        acts_with={"generator": "predictive_constrained"},  # the QP generators' bounds only
    )
    dcm_gain: Array = param(
        DEFAULTS["dcm_gain"],
        "1/s",
        "DCM generator: VRP law gain k_xi (DCM error decays as exp(-k_xi t))",
        low=0.0,
        low_open=True,
        high=100.0,
        acts_with={"generator": "dcm"},
    )
    mpc_velocity_weight: Array = param(
        DEFAULTS["mpc_velocity_weight"],
        "1/s^4",
        "linear_mpc: CoM velocity weight against the jerk's (Herdt 2010, zero speed)",
        low=0.0,
        high=1e3,
        acts_with={"generator": "linear_mpc"},
    )
    n_horizon: int = static_field(0)
    REGISTRY: ClassVar = REGISTRY  # the generators the ``generator`` column chooses from
    # the plug-in generators' own groups by name (zmpjax.scenarios.base.Extension fills it)
    plugins: Mapping[str, Any] = field(default_factory=dict)


def horizon_samples(c: Mapping[str, np.ndarray]) -> np.ndarray:
    """Predictive horizon in generator samples, round(predictive_horizon / preview_T)."""
    return np.round(np.asarray(c["predictive_horizon"], float) / np.asarray(c["preview_T"], float))


def check_generator(c: Mapping[str, np.ndarray], rot_half_width: np.ndarray) -> None:
    """Raise ValueError for a horizon under one sample, an unaffordable QP or empty QP bounds."""
    gen = np.asarray(c.get("generator", DEFAULTS["generator"]))
    for name in np.unique(gen):
        own = REGISTRY[str(name)].check  # it judges the rows of its own generator
        if own is not None:
            own(c, rot_half_width)
    predictive = np.isin(gen, REGISTRY.names(lambda s: s.horizon))
    if not np.any(predictive):
        return
    n = horizon_samples(c)
    if np.any(predictive & (n < 1)):
        raise ValueError("predictive_horizon must be at least one sample of preview_T")
    uses_qp = np.isin(gen, REGISTRY.names(lambda s: s.qp))
    qp = uses_qp & (n > MAX_QP_HORIZON)
    if np.any(qp):
        name = np.ravel(np.broadcast_to(gen, np.shape(qp)))[int(np.argmax(np.ravel(qp)))]
        raise ValueError(
            f"predictive_horizon / preview_T = {int(np.max(n[qp]))} samples is too long for "
            f"generator '{name}' (one QP per sample): allowed 1..{MAX_QP_HORIZON} "
            "(e.g. preview_T 0.05 with sim_substeps 10)"
        )
    margin = np.broadcast_to(np.asarray(c["zmp_bound_margin"], float), np.shape(gen))
    empty = uses_qp & (margin >= np.broadcast_to(rot_half_width, np.shape(gen)))
    if np.any(empty):
        raise ValueError(
            "zmp_bound_margin must be smaller than the RoT half-width "
            "support_polygon/2 - safety_margin (the QP's ZMP bounds would be empty)"
        )


def devices_for_generator(static: Mapping) -> int | None:
    """Scenario.max_devices of a cart scenario: all devices for every generator. (Sharded
    over 2 CPU devices the predictive generators' sweeps hung at 0 % CPU in batched
    LAPACK calls — qpax's, then ``jax::QrFactorization`` of the gain row — until the QP
    solver's LAPACK calls became inline-sized (:mod:`zmpjax.control.qp.linalg`) and
    :func:`zmpjax.control.predictive.predictive_problem`'s QR plain XLA, issue 14.)"""
    return None


def generator_static(c: Mapping[str, np.ndarray]) -> dict:
    """Static fields: the generator of the block and the predictive horizon size N."""
    gen = np.unique(np.asarray(c.get("generator", DEFAULTS["generator"])))
    if gen.size != 1:
        raise ValueError("generator is static: one value per sweep group")
    gen = str(gen[0])
    n = int(np.max(horizon_samples(c))) if REGISTRY[gen].horizon else 0
    return dict(generator=gen, n_horizon=n)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class GeneratedReference:
    """states (n, 3) CoM [x, ẋ, ẍ] at the generator samples, jerk (n,) [m/s³] held
    over each sample; planned_zmp (n,) = C x; qp_failed (n,) bool (QP not converged)."""

    states: Array
    jerk: Array
    planned_zmp: Array
    qp_failed: Array


def generate_reference(
    model, preview, gen: GeneratorTuning, n_preview: int, zmp: Array, lower: Array, upper: Array
) -> GeneratedReference:
    """The reference of one configuration on the generator grid of ``preview.T``.

    Args:
      model: :class:`zmpjax.models.cart_table.CartModel` (com_height [m], gravity).
      preview: :class:`zmpjax.control.preview.PreviewTuning`.
      gen: :class:`GeneratorTuning` (the generator and its tuning).
      n_preview: static preview gain slots (≥ preview.horizon / preview.T).
      zmp, lower, upper: (n,) desired ZMP and RoT bounds [m] on that grid.
    """
    spec = REGISTRY[gen.generator]
    own = gen.plugins.get(spec.name) if spec.tuning is not None else None
    states, jerk, failed = spec.plan(
        GeneratorInput(model, preview, gen, own, n_preview, zmp, lower, upper)
    )
    if failed is None:
        failed = jnp.zeros(zmp.shape[0], bool)
    _, _, C = cart_table_matrices(model.com_height, preview.T, model.gravity)
    return GeneratedReference(states=states, jerk=jerk, planned_zmp=states @ C, qp_failed=failed)
