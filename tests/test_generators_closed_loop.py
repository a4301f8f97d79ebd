"""Every built-in generator in the push test's closed loop without a push, on the gaits of
sweeps/quick/table_2_2.yaml where the generator is feasible (CASES): the combined
controller tracking the reference keeps the ZMP inside the RoT and the CoM ends at rest
over the last foothold after the 3 s settle phase. ``linear_mpc`` comes to rest by its
CoM-velocity term (zmpjax.control.predictive; with the jerk alone it kept bouncing
between the final foot's bounds at up to 0.085 m/s); the QP generators run with
``zmp_bound_margin`` 2 cm (with 0 the plan's ZMP between its samples leaves the RoT).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.control.generators import GeneratorTuning
from zmpjax.scenarios.cart_walking import SCENARIO, make_params
from zmpjax.sim.cart import Pushes
from zmpjax.sim.planes import sagittal_plane
from zmpjax.sim.push_test import MIN_DS_SAMPLES, ZMP_TOLERANCE, push_plan

ROT_HALF_WIDTH = 0.105  # m, the default foot's (0.125 − 0.02)

QUICK = dict(  # sweeps/quick/table_2_2.yaml's grid
    com_height=[0.5, 0.7, 0.9],
    step_size=[0.2, 0.3, 0.45, 0.5],
    step_time=[0.4, 0.5, 0.75, 1.0, 1.5],
    double_support=[0.1, 0.2, 0.3, 0.4, 0.5, 0.8, 0.9],
)


def table_2_2_quick(extra: dict) -> dict:
    """The quick grid's gaits whose double support lasts MIN_DS_SAMPLES samples of the
    generator grid (the push test's own feasibility rule), as scenario columns."""
    grid = np.meshgrid(*QUICK.values(), indexing="ij")
    gaits = {k: g.ravel() for k, g in zip(QUICK, grid, strict=True)}
    T = extra.get("preview_T", 0.005)
    ok = gaits["double_support"] * gaits["step_time"] >= MIN_DS_SAMPLES * T - 1e-12
    gaits = {k: v[ok] for k, v in gaits.items()}
    return SCENARIO.columns({**gaits, **extra}, n=int(ok.sum()))


def nominal_runs(cols):
    """The unpushed closed loop per configuration: (min ZMP margin inside the RoT [m],
    CoM at the end [m], CoM speed at the end [m/s], final foothold [m], failed QPs)."""

    def one(p):
        pattern_on, r, _ = sagittal_plane(p)
        plan = push_plan(p, pattern_on, r)
        none = Pushes(jnp.zeros(1), jnp.full(1, -1, jnp.int32), plan.end_index)
        out = plan.run(p.model, none)
        return (
            out.min_margin[0],
            out.x_end[0],
            out.x_dot_end[0],
            plan.pattern.final_foothold,
            plan.generator_failures,
        )

    return jax.device_get(jax.jit(jax.vmap(one))(make_params(cols)))


GRIDS = {  # generator grid T [s] -> (preview_T, sim_substeps): the push test at 5 ms
    0.005: {},
    0.05: {"preview_T": 0.05, "sim_substeps": 10},
    0.025: {"preview_T": 0.025, "sim_substeps": 5},
}
QP = {"zmp_bound_margin": 0.02}
# generator -> its runs (grid, extra columns, gaits): the QP generators solve one QP of
# N = 1.6 s / T jerks per sample with N <= MAX_QP_HORIZON = 64, so T >= 25 ms; the push
# test's rule (double support of MIN_DS_SAMPLES = 4 samples) then admits 372 of the 420
# gaits (288 at 50 ms, the other 84 at 25 ms); the 48 left have double_support *
# step_time < 0.1 s and would need T <= 12.5 ms, N >= 128.
CASES = {
    "preview": [(0.005, {}, 420)],
    "predictive": [(0.005, {}, 420)],
    "dcm": [(0.005, {}, 420)],
    "predictive_constrained": [(0.05, QP, 288), (0.025, QP, 84)],
    "linear_mpc": [(0.05, QP, 288), (0.025, QP, 84)],
}
# At rest: the capture-point offset |ẋ_end| / ω of the CoM at the end of the settle
# phase (how far it would still roll before stopping) under 1 mm, 1 % of the RoT
# half-width. Measured max |ẋ_end| (capture-point offset): preview 3.6e-6 m/s (1.1e-6 m),
# predictive 1.1e-5 (3.3e-6), predictive_constrained 1.8e-5 (5.4e-6), dcm 3.6e-6
# (1.1e-6), linear_mpc 1.9e-3 (4.2e-4 m). Over the last foothold: the tracking
# generators end within 1.3e-5 m of its centre, linear_mpc (no reference: it stops
# where the supports let it) within 6.8e-2 m, inside its RoT (half-width 0.105 m).
REST_TOL = 1e-3  # m


def case_columns(grid, extra, name, exclude_grid=None):
    cols = table_2_2_quick({**GRIDS[grid], **extra, "generator": name})
    if exclude_grid is None:
        return cols
    T = GRIDS[exclude_grid]["preview_T"]
    keep = cols["double_support"] * cols["step_time"] < MIN_DS_SAMPLES * T - 1e-12
    n = int(np.sum(keep))
    return SCENARIO.columns({k: np.asarray(v)[keep] for k, v in cols.items()}, n=n)


def test_cases_cover_every_builtin_generator():
    assert set(CASES) == set(GeneratorTuning.REGISTRY.builtin_names())


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_unpushed_walk_inside_rot_ends_at_rest(name):
    """Every gait where the generator is feasible: no failed QP, the closed loop's ZMP
    inside the RoT, the CoM at rest (REST_TOL) over the last foothold (inside its RoT)."""
    runs = CASES[name]
    for k, (grid, extra, n_expected) in enumerate(runs):
        cols = case_columns(grid, extra, name, runs[0][0] if k else None)
        margin, x_end, v_end, final, failures = nominal_runs(cols)
        assert margin.size == n_expected
        assert np.all(failures == 0)
        assert np.min(margin) >= -ZMP_TOLERANCE, np.min(margin)
        omega = np.sqrt(9.81 / np.asarray(cols["com_height"], float))
        assert np.max(np.abs(v_end) / omega) < REST_TOL, np.max(np.abs(v_end))
        assert np.max(np.abs(x_end - final)) < ROT_HALF_WIDTH, np.max(np.abs(x_end - final))
