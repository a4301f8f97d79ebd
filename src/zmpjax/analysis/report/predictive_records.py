"""The time series of the predictive part's paper figures (:mod:`.predictive`): the
generated references of ``cart_walking``'s record mode.

Seed 2's Fig. 2–3 (the analytic predictive generator, eq. 10–11, and Kajita's preview
control following the desired ZMP of two gaits) and Fig. 4 (the analytic plan against
the ZMP-limited QP of eq. 12) are records of the walking push test
(:func:`zmpjax.sim.push_test.push_record`) with ``generator`` predictive, preview or
predictive_constrained: ``setup.pattern`` (desired ZMP and RoT on the generator grid),
``setup.planned_zmp`` (the reference's own ZMP C x) and ``setup.reference`` (the
generated CoM on the simulation grid, the generator grid at ``sim_substeps`` 1). Run
through the engine (:func:`zmpjax.sweep.engine.run_batch` for the two gaits of one
generator, :func:`zmpjax.sweep.execute.run_one`); nothing is simulated here.
"""

from __future__ import annotations

import numpy as np

from zmpjax.scenarios import get_scenario
from zmpjax.sweep.engine import run_batch
from zmpjax.sweep.execute import run_one

SCENARIO = "cart_walking"  # its record mode gives the figures' time series
SCENARIOS = {  # paper Fig. 2 and 3: two walking scenarios (ours; the paper states none)
    "Fig. 2": dict(step_size=0.3, step_time=1.0, double_support=0.5),
    "Fig. 3": dict(step_size=0.4, step_time=0.8, double_support=0.3),
}
GAIT_KEYS = ("step_size", "step_time", "double_support")
# The record runs of the figures: the declared gait timing otherwise (thesis acceleration
# and stopping steps, 3 s settle: a 12 s pattern at T_S 1 s); the simulation grid is the
# generator grid; one impulse slot (impulse_every past the walk), the measures reading the
# generated reference (``setup.reference``, ``planned_zmp``), not the pushed runs.
RECORD = dict(com_height=0.8, sim_substeps=1, impulse_every=10.0)
HORIZON = dict(predictive_horizon=1.6, predictive_Q=1.0)  # [s], Q = 1
FINE = dict(  # Fig. 2–3: Kajita's sampling and tuning (T 5 ms, 1.6 s, R/Q 1e-6), both generators
    RECORD,
    **HORIZON,
    preview_T=0.005,
    predictive_R=1e-6,
    preview_horizon=1.6,
    preview_Qe=1.0,
    preview_Qx=0.0,
    preview_R=1e-6,
)
LIMITED = dict(  # Fig. 4 at the sweep's tuning: T 50 ms, R/Q 1e-3, QP bounds 2 cm inside the RoT
    RECORD,
    **HORIZON,
    preview_T=0.05,
    predictive_R=1e-3,
    zmp_bound_margin=0.02,
    step_size=0.4,
    step_time=1.0,
    double_support=0.2,
)


def following(data, build) -> dict:
    """Measure: paper Fig. 2/3's references (the analytic generator, Kajita's for
    reference) of every gait of :data:`SCENARIOS`, from ``cart_walking``'s record mode, and
    their errors (``following``: {label: run})."""
    cols = {k: np.array([gait[k] for gait in SCENARIOS.values()]) for k in GAIT_KEYS}
    pred, kaj = (
        run_batch(get_scenario(SCENARIO), dict(FINE, **cols, generator=g))["setup"]
        for g in ("predictive", "preview")
    )
    return dict(
        following={
            label: _following(gait, _generated(pred, i), _generated(kaj, i))
            for i, (label, gait) in enumerate(SCENARIOS.items())
        }
    )


def _generated(setup, i: int | None = None) -> dict:
    """One record's generator-grid series (``setup`` of ``cart_walking``'s record; ``i``:
    the configuration of a batched record): t, desired ZMP, RoT bounds, planned ZMP, CoM."""

    def pick(a):
        return np.asarray(a if i is None else a[i])

    n_gen = pick(setup.pattern.t).size
    sub = RECORD["sim_substeps"]  # the simulation grid at sim_substeps 1 is the generator grid
    return dict(
        t=pick(setup.pattern.t),
        ref=pick(setup.pattern.zmp),
        lower=pick(setup.pattern.lower),
        upper=pick(setup.pattern.upper),
        zmp=pick(setup.planned_zmp),
        com=pick(setup.reference)[::sub][:n_gen, 0],
        failures=int(pick(setup.generator_failures)),
    )


def _following(gait: dict, pred: dict, kaj: dict) -> dict:
    t, ref = pred["t"], pred["ref"]
    stats = dict(
        zmp_error=float(np.max(np.abs(pred["zmp"] - ref))),
        vs_kajita_com=float(np.max(np.abs(pred["com"] - kaj["com"]))),
        vs_kajita_zmp=float(np.max(np.abs(pred["zmp"] - kaj["zmp"]))),
        com_end=float(abs(pred["com"][-1] - ref[-1])),
    )
    return dict(
        gait=gait, t=t, ref=ref, zmp=pred["zmp"], com=pred["com"], kaj=kaj["com"], stats=stats
    )


def limitation(data, build) -> dict:
    """Measure: paper Fig. 4's plans, analytic and the eq.-12 QP, against the ZMP bounds,
    from ``cart_walking``'s record mode (``limitation``: the arrays and ``stats``)."""
    free, lim = (
        _generated(run_one(get_scenario(SCENARIO), dict(LIMITED, generator=g))["setup"])
        for g in ("predictive", "predictive_constrained")
    )
    margin = LIMITED["zmp_bound_margin"]
    lo, hi = lim["lower"] + margin, lim["upper"] - margin
    z_free, z_lim = free["zmp"], lim["zmp"]
    stats = dict(
        free_excess=float(np.max(np.maximum(lo - z_free, z_free - hi))),
        lim_excess=float(np.max(np.maximum(lo - z_lim, z_lim - hi))),
        converged=lim["failures"] == 0,  # the record counts non-converged QPs to the end
        n_qp=int(z_lim.size),  # one QP per generator sample
    )
    return dict(
        limitation=dict(
            t=lim["t"],
            lo=lo,
            hi=hi,
            ref=lim["ref"],
            z_free=z_free,
            z_lim=z_lim,
            com_lim=lim["com"],
            stats=stats,
        )
    )
