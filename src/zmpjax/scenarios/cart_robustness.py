"""How much push each gait takes: the largest survivable push of the walking push test.

Three scenarios, one per plane of the binary push tests (``cart_walking``,
``cart_frontal``, ``cart_walking_3d``; their parameters plus ``robustness_tol``,
``robustness_rel_tol``, ``robustness_scan_step``), each computing with
:mod:`zmpjax.sim.robustness` the first failure from below of the pushes at every
impulse slot and sign under the binary test's own survival rule, in units of the
worst single-support push P = m ω r (eq. 2.25). Their simulation step defaults to
1 ms (``sim_substeps`` 5, :data:`ROBUSTNESS_SUBSTEPS`; the binary test's 5 ms
overstates it by up to 2 %, issue 27).

Metrics: ``robustness`` (the largest a with every push up to a·P surviving at
every slot and sign, to 0.5 % of the value or robustness_tol × P, whichever is
finer; the thesis's test is robustness ≥ 0.99), ``robustness_push`` [kg m/s],
``weakest_time`` [s], ``weakest_sign`` (±1), ``weakest_phase`` (single_support |
double_support | acceleration | stopping | settle), ``stable`` (robustness ≥
impulse_scale: every push up to the binary test's survives, which implies the
binary verdict at the same step, tests/test_robustness.py), ``robustness_capped``
(no push up to the capture-point bracket failed: a lower bound), ``ss_impulse``
[kg m/s], ``worst_zmp_margin`` [m] (the unpushed walk's, as ``cart_walking``'s),
``pockets`` (lanes where an evaluated push survived above an evaluated failing
one: non-monotone survival, as data), ``evaluations`` (push tests of all lanes).
Step adjustment (issue 32; :mod:`zmpjax.control.stepping`, :mod:`zmpjax.sim.stepping`):
``max_steps`` (static; 0, the default, is the fixed-foothold walk, its datasets
unchanged), ``max_step_length`` [m] and ``min_step_time`` [s]. With ``max_steps``
N > 0 a pushed run whose capture point leaves the fixed footholds' capture interval
gives up the planned walk and takes up to N capture steps (Koolen et al. 2012's
optimal strategy: ZMP on the support's edge, the foot on the capture point clipped to
max_step_length, at the earliest min_step_time after lift-off), then stands; it
survives iff its ZMP stays in its own support, its steps keep their limits and it
ends at rest (CoM and capture point) inside its final foot's RoT. ``robustness`` is
then in the same unit P and may exceed 1; the standing robot's is d_N / r.
The 3-D scenario has both planes' metrics prefixed ``sagittal_`` / ``frontal_`` and
``robustness`` = the smaller, ``stable`` = both. ``record(params)`` returns the
whole profile (push vs time) of one configuration.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.generators import devices_for_generator
from zmpjax.control.stepping import Stepping
from zmpjax.params import group, param, static_field, with_default
from zmpjax.scenarios.base import Scenario, register
from zmpjax.scenarios.cart_frontal import CartFrontalParams
from zmpjax.scenarios.cart_walking import CartWalkingParams
from zmpjax.scenarios.cart_walking_3d import Walking3DParams
from zmpjax.scenarios.cart_walking_3d import check as check_3d
from zmpjax.sim.planes import check_frontal, check_sagittal, frontal_plane, sagittal_plane
from zmpjax.sim.push_test import PushTest, push_static_sizes
from zmpjax.sim.robustness import PHASES, groups, robustness_metrics, robustness_profile

PLANE_METRICS = {
    "robustness": "float",
    "robustness_push": "float",
    "weakest_time": "float",
    "weakest_sign": "int",
    "weakest_phase": "category",
    "stable": "bool",
    "robustness_capped": "bool",
    "ss_impulse": "float",
    "worst_zmp_margin": "float",
    "pockets": "int",
    "evaluations": "int",
}


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class RobustnessTest:
    """The search for the first failure from below (:func:`zmpjax.sim.robustness_search.first_failure`);
    sweep columns ``robustness_<field>``. Resolution: ``rel_tol`` × the value or ``tol``,
    whichever is finer (issue 27)."""

    tol: Array = param(
        0.002, "", "absolute resolution, x worst single-support push P", low=1e-4, high=0.5
    )
    rel_tol: Array = param(
        0.005, "", "relative resolution, x the robustness found", low=1e-4, high=0.5
    )
    scan_step: Array = param(
        0.1, "", "step of the scan from 0 before bisection, x P", low=0.01, high=2.0
    )


# simulation steps per generator sample of the robustness scenarios: 1 ms at preview_T
# 5 ms, where the first failure is converged to the search's resolution (issue 27: at
# 5 ms it is up to 2 % high, benchmarks/RESULTS.md and docs/robustness.md)
ROBUSTNESS_SUBSTEPS = 5


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class RobustnessPush(PushTest):
    """:class:`~zmpjax.sim.push_test.PushTest` with the robustness scenarios' step."""

    sim_substeps: int = with_default(PushTest, "sim_substeps", ROBUSTNESS_SUBSTEPS)


def robustness_static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    """:func:`~zmpjax.sim.push_test.push_static_sizes` plus ``windows``: per slot group
    of :func:`zmpjax.sim.robustness.lane_failures`, the samples from its first push to
    the end of the longest configuration, and ``max_steps`` (static: the engine groups
    a grid by it; 0 runs the fixed-foothold code path unchanged)."""
    base = push_static_sizes(c)
    walk = c["accel_step_time"] + c["n_steps"] * c["step_time"] + c["stop_step_time"]
    end = walk + c["settle_time"]
    h = np.asarray(c["preview_T"], float) / np.asarray(c["sim_substeps"])
    every = np.asarray(c["impulse_every"], float)
    E = np.round(end / h)
    wins = tuple(
        int(np.max(E - np.round(g.start * every / h))) + 1 for g in groups(base["n_impulses"])
    )
    steps = int(np.max(c["max_steps"])) if "max_steps" in c else 0
    return dict(base, windows=wins, max_steps=steps)


def _sagittal(p) -> dict[str, Array]:
    return robustness_metrics(p, sagittal_plane(p))


def _frontal(p) -> dict[str, Array]:
    return robustness_metrics(p, frontal_plane(p))


def _metrics(m):
    # the verdict under its binary-test name; the sim layer calls it robust_stable
    m = dict(m)
    m["stable"] = m.pop("robust_stable")
    return m


def _register(name, base, plane_fn, check, metrics, choices, record_plane):
    @jax.tree_util.register_dataclass
    @dataclass(frozen=True)
    class Params(base):
        push: RobustnessPush = group(RobustnessPush)
        robust: RobustnessTest = group(RobustnessTest, prefix="robustness_")
        stepping: Stepping = group(Stepping)
        windows: tuple = static_field()

    Params.__name__ = Params.__qualname__ = f"{name.title().replace('_', '')}Params"

    def record(p):
        return {plane: robustness_profile(p, fn(p)) for plane, fn in record_plane}

    return register(
        Scenario.from_params(
            Params,
            robustness_static_sizes,
            name=name,
            doc=__doc__.splitlines()[0],
            metrics=metrics,
            run=plane_fn,
            record=record,
            check=check,
            metric_choices=choices,
            tile=16,
            max_devices=devices_for_generator,
        )
    )


def _plane_run(fn):
    def run(p):
        return _metrics(fn(p))

    return run


def _both_run(p):
    sag = _metrics(robustness_metrics(p, sagittal_plane(p)))
    fro = _metrics(robustness_metrics(p, frontal_plane(p)))
    return dict(
        robustness=jnp.minimum(sag["robustness"], fro["robustness"]),
        stable=sag["stable"] & fro["stable"],
        **{f"sagittal_{k}": v for k, v in sag.items()},
        **{f"frontal_{k}": v for k, v in fro.items()},
    )


SAGITTAL = _register(
    "cart_walking_robustness",
    CartWalkingParams,
    _plane_run(_sagittal),
    check_sagittal,
    PLANE_METRICS,
    {"weakest_phase": PHASES},
    (("sagittal", sagittal_plane),),
)
FRONTAL = _register(
    "cart_frontal_robustness",
    CartFrontalParams,
    _plane_run(_frontal),
    check_frontal,
    PLANE_METRICS,
    {"weakest_phase": PHASES},
    (("frontal", frontal_plane),),
)
WALKING_3D = _register(
    "cart_walking_3d_robustness",
    Walking3DParams,
    _both_run,
    check_3d,
    {
        "robustness": "float",
        "stable": "bool",
        **{f"{pl}_{k}": v for pl in ("sagittal", "frontal") for k, v in PLANE_METRICS.items()},
    },
    {f"{pl}_weakest_phase": PHASES for pl in ("sagittal", "frontal")},
    (("sagittal", sagittal_plane), ("frontal", frontal_plane)),
)
SCENARIOS = {s.name: s for s in (SAGITTAL, FRONTAL, WALKING_3D)}


def robustness_params(name: str = "cart_walking_robustness", **overrides):
    """One validated configuration of the scenario ``name`` (defaults + overrides)."""
    sc = SCENARIOS[name]
    cols = sc.columns(overrides, n=1)
    sc.check(cols)
    return sc.make_params({k: v[0] for k, v in cols.items()}, robustness_static_sizes(cols))
