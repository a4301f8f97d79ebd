"""Every public function of ``zmpjax`` and ``zmpjax.four_link`` is driven with hostile and
valid arguments (issue 31, "what must hold"): :data:`TABLE` names, for every public name,
the tests that do it, and :func:`test_every_public_name_has_an_entry` fails for a public
name without one (or for a named test that does not exist).

Hostile values (random shapes, NaN/±inf, negative and zero values, wrong types) end in
one ValueError/TypeError naming the function and the argument: ``tests/test_api_hostile.py``
and ``tests/test_api_four_link.py``. Valid values give a finite value equal to an
independent reference: the NumPy four-link model (``tests/test_api_four_link.py``) and,
here, ``scipy.linalg.solve_discrete_are`` for ``dare``, the SPEC §2.2 NumPy gait of
:mod:`zmpjax.testing.numpy_preview` for ``walking_pattern``, the NumPy closed-loop peak
of :mod:`zmpjax.testing.numpy_cart` for ``in_lqr_basin_explicit``, eq. 2.25 for
``cart_single_support``, the toy oscillator's exact solution for ``load``. The functions
item 7 covered (:data:`ELSEWHERE`) have their valid values in
``tests/test_api_validation.py`` (SciPy, the closed forms). The calls that compile a loop
on every eager call (dare, cart_single_support) run valid input a few times only.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_api_hostile import A3, B3, G, M, _gains, _single_support_params, raises_naming

import zmpjax as zj
from zmpjax.testing import numpy_cart, numpy_preview

fl = zj.four_link
SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])

# ----------------------------------------------------------------------------- the table
# public name -> the test here that drives it (or where it is driven, and why not here)
FOUR_LINK_FUNCTIONS = (
    "absolute_angles ankle_angular_momentum bias centroidal_angular_momentum com "
    "com_acceleration com_jacobian com_velocity energy forward_dynamics gravity_torque "
    "ground_reaction impulse_velocity joint_positions lagrangian lagrangian_dynamics "
    "link_coms mass_matrix mass_matrix_times rk4_step torso_jacobian total_mass zmp"
).split()
ELSEWHERE = {  # item 7: tests/test_api_validation.py drives the valid values
    "capture_point": "test_capture_point_and_basin_check_or_closed_form",
    "cart_walking": "test_cart_walking_wants_its_params",
    "cart_walking_params": "test_cart_walking_params_one_value_in_range",
    "in_lqr_basin": "test_lqr_peak_and_basin_check_or_match_simulation",
    "in_zmp_limit_basin": "test_capture_point_and_basin_check_or_closed_form",
    "lqr_gains": "test_lqr_gains_check_or_match_scipy",
    "lqr_zmp_peak": "test_lqr_peak_and_basin_check_or_match_simulation",
    "max_single_support_impulse": "test_max_single_support_impulse_check_or_closed_form",
    "preview_gains": "test_preview_gains_check_or_match_scipy",
    "preview_reference": "test_preview_reference_checks_its_arguments",
    "four_link.reference_pose": "test_reference_pose_reaches_its_height_or_says_which_it_can",
}
TABLE = {
    **{
        f"four_link.{n}": "test_four_link_hostile, test_four_link_matches_numpy"
        for n in FOUR_LINK_FUNCTIONS
    },
    "four_link.rk4_step": "test_four_link_hostile, test_rk4_step_matches_numpy",
    "four_link.lagrangian_dynamics": "test_four_link_hostile, "
    "test_four_link_is_the_model_with_the_same_jaxprs",
    "four_link.reference_pose": "test_api_validation.py (item 7), test_hostile_everywhere",
    "four_link.FourLinkParams": "data class: checked where used (test_four_link_hostile's params)",
    "four_link.DEFAULT": "data (Table 3.1)",
    "four_link.N_LINKS": "data",
    "four_link.ROT": "data",
    "four_link.ROT_CENTRE": "data",
    "__version__": "data",
    "four_link": "the module: its names above",
    "CartWalkingParams": "data class: checked by cart_walking (test_api_validation.py)",
    "PreviewGains": "data class: checked by preview_reference (test_preview_gains_object)",
    "dare": "test_hostile_everywhere, test_dare_matches_scipy",
    "walking_pattern": "test_hostile_everywhere, test_walking_pattern_matches_numpy",
    "in_lqr_basin_explicit": "test_hostile_everywhere, test_explicit_basin_matches_numpy",
    "cart_single_support": "test_hostile_everywhere, test_cart_single_support_closed_form",
    "load": "test_load",
    "get_scenario": "test_scenarios",
    "scenario_names": "test_scenarios",
    **{n: f"test_hostile_everywhere; test_api_validation.py::{t}" for n, t in ELSEWHERE.items()},
}


def test_every_public_name_has_an_entry():
    """A new public name fails here until it has a test (and the table names no ghost)."""
    public = {*zj.__all__, *(f"four_link.{n}" for n in fl.__all__)}
    assert public - set(TABLE) == set(), "public names without a test entry"
    assert set(TABLE) - public == set(), "table entries that are no public name"
    known = {n for n in globals() if n.startswith("test_")} | _tests_of(*SIBLINGS)
    for name, where in TABLE.items():
        obj = (
            getattr(fl, name.split(".")[1]) if name.startswith("four_link.") else getattr(zj, name)
        )
        if callable(obj) and not isinstance(obj, type):  # a function: a test that exists
            tests = [w.strip().split("::")[-1] for w in where.replace(";", ",").split(",")]
            named = [t for t in tests if t.startswith("test_")]
            assert named, (name, where)
            for t in named:
                assert t in known, (name, t)
    assert set(FOUR_LINK_FUNCTIONS) | {"reference_pose"} == {
        n for n in fl.__all__ if callable(getattr(fl, n)) and not isinstance(getattr(fl, n), type)
    }


SIBLINGS = ("test_api_four_link.py", "test_api_hostile.py", "test_api_validation.py")


def _tests_of(*files: str) -> set[str]:
    """The test functions defined in these files of this folder (read, not imported)."""
    import ast
    from pathlib import Path

    trees = [ast.parse((Path(__file__).parent / f).read_text()) for f in files]
    return {n.name for t in trees for n in t.body if isinstance(n, ast.FunctionDef)}


# ----------------------------------------------------------------------------- references
@settings(max_examples=4, **SETTINGS)
@given(
    n_m=st.sampled_from([(3, 1), (2, 2)]),
    seed=st.integers(0, 2**31),
    q=st.floats(1e-3, 1e3),
    r=st.floats(1e-3, 1e3),
)
def test_dare_matches_scipy(n_m, seed, q, r):
    n, m = n_m
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n)) * 0.6 + np.eye(n)
    B = rng.normal(size=(n, m))
    B += 0.5 * np.sign(B)  # away from zero: (A, B) controllable
    Q, R = q * np.eye(n), r * np.eye(m)
    want = scipy.linalg.solve_discrete_are(A, B, Q, R)
    got = np.asarray(zj.dare(A, B, Q, R if m > 1 else r))
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-8 * np.max(np.abs(want)))


def test_dare_without_a_stabilising_solution_is_an_error():
    """(A, B) = (2I, 0): P grows without bound; (I, 0) with Q = 0: P = 0 solves the
    equation but leaves A − BK = I unstable (both a number before issue 31)."""
    for A, Q in [(2 * np.eye(2), np.eye(2)), (np.eye(2), np.zeros((2, 2)))]:
        raises_naming(lambda a=A, q=Q: zj.dare(a, np.zeros((2, 1)), q, 1.0), "dare", "stabilising")
    raises_naming(lambda: zj.dare(A3, B3, np.eye(3), 1.0, 1), "dare", "n_doublings")  # unconverged


def _irrational(x, scale):  # off the sample grid: phase boundaries never fall on a sample
    return x + scale * math.sqrt(2)


@settings(max_examples=8, **SETTINGS)
@given(
    step_time=st.floats(0.4, 1.2),
    f=st.floats(0.1, 0.9),
    n_steps=st.integers(0, 4),
    accel=st.sampled_from([0.0, 1.0]),
    stop=st.sampled_from([0.0, 1.7]),
    settle=st.floats(0.0, 3.0),
    step_size=st.floats(-0.5, 0.5),
    r=st.floats(0.03, 0.15),
    region=st.sampled_from(["support", "desired", "stance"]),
)
def test_walking_pattern_matches_numpy(
    step_time, f, n_steps, accel, stop, settle, step_size, r, region
):
    cfg = dict(
        step_time=_irrational(step_time, 1e-3),
        double_support=_irrational(f, 3e-4),
        n_steps=n_steps,
        accel_step_time=_irrational(accel, 1e-3) if accel else 0.0,
        accel_double_support=0.5 + 1e-4 * math.sqrt(3),
        stop_step_time=_irrational(stop, 2e-3) if stop else 0.0,
        stop_double_support=0.7 + 1e-4 * math.sqrt(5),
        settle_time=settle,
        step_size=step_size,
    )
    dt, n = 0.01, 1200
    pat = zj.walking_pattern(dt, n, region=region, rot_half_width=r, max_steps=4, **cfg)
    want = numpy_preview.gait(
        dict(cfg, support_polygon=2 * r, safety_margin=0.0, zmp_limit_region=region), dt, n
    )
    for key in ("zmp", "lower", "upper"):
        np.testing.assert_allclose(np.asarray(getattr(pat, key)), want[key], atol=1e-12)
    assert float(pat.walk_end) == pytest.approx(want["walk_end"], abs=1e-12)
    assert float(pat.end) == pytest.approx(want["end"], abs=1e-12)


@settings(max_examples=8, **SETTINGS)
@given(
    z=st.floats(0.5, 1.2),
    xi=st.floats(0.02, 0.2),
    weights=st.tuples(st.floats(0.1, 10.0), st.floats(0.0, 1e-3), st.floats(1e-7, 1e-5)),
    seed=st.integers(0, 2**31),
)
def test_explicit_basin_matches_numpy(z, xi, weights, seed):
    """The polar construction (A.48–A.50) against the NumPy closed loop's peak ZMP error."""
    Kp, Kd = numpy_cart.lqr_gains(M, *weights)
    rng = np.random.default_rng(seed)
    e, ed = rng.uniform(-2 * xi, 2 * xi, 64), rng.uniform(-1.0, 1.0, 64)
    peak = np.array(
        [numpy_cart.lqr_peak(a, b, Kp, Kd, M, z, G) for a, b in zip(e, ed, strict=True)]
    )
    got = np.asarray(zj.in_lqr_basin_explicit(e, ed, z, xi, M, G, Kp, Kd))
    clear = np.abs(peak - xi) > 1e-9 * xi  # not on the boundary to rounding
    assert np.array_equal(got[clear], (peak <= xi)[clear])


def test_cart_single_support_closed_form():
    """One valid call (the eager path checks, then compiles its bisection once): the
    closed form of eq. 2.25 and a simulation that agrees with it to its resolution."""
    p = _single_support_params()
    out = {k: float(v) for k, v in zj.cart_single_support(p).items()}
    r = float(p.foot.rot_half_width(p.model.safety_margin))
    w = math.sqrt(float(p.model.gravity) / float(p.model.com_height))
    x0, m = float(p.x0), float(p.model.mass)
    assert out["max_impulse_pos"] == pytest.approx(m * w * (r - x0), rel=1e-12)
    assert out["max_impulse_neg"] == pytest.approx(m * w * (r + x0), rel=1e-12)
    assert all(math.isfinite(v) for v in out.values())
    rel = max(
        abs(out["sim_max_impulse_pos"] / out["max_impulse_pos"] - 1),
        abs(out["sim_max_impulse_neg"] / out["max_impulse_neg"] - 1),
    )
    assert out["sim_rel_error"] == pytest.approx(rel, rel=1e-12) and rel < 0.1, out


def test_preview_gains_object():
    g = _gains()
    for field, bad in [("Gi", math.nan), ("Gx", np.zeros(2)), ("Gp", np.zeros(0)), ("Gp", None)]:
        spoilt = dataclasses.replace(g, **{field: bad})
        raises_naming(
            lambda s=spoilt: zj.preview_reference(s, np.zeros(20), 0.8, 0.005, G), "gains"
        )


def test_load(tmp_path):
    from zmpjax.sweep import engine
    from zmpjax.testing import toy_scenario

    raises_naming(lambda: zj.load(tmp_path), "not a zmpjax dataset")
    with pytest.raises(FileNotFoundError, match="no such dataset folder"):
        zj.load(tmp_path / "missing")
    out = engine.run_sweep(toy_scenario.write_sweep(tmp_path), tmp_path / "out", quiet=True)
    df = zj.load(str(out))
    assert len(df) == 84 and df.attrs["complete"] and not df.config_id.duplicated().any()
    x, v = toy_scenario.exact(df.omega, df.zeta, df.x0, 1.0, df.direction.astype(str), df.absolute)
    np.testing.assert_allclose(df.x_end, x, atol=1e-4)
    np.testing.assert_allclose(df.v_end, v, atol=1e-3)


def test_scenarios():
    from zmpjax.scenarios import MODULES

    names = zj.scenario_names()
    assert names == sorted(names) and set(MODULES) <= set(names)
    for name in MODULES:
        assert zj.get_scenario(name).name == name
    with pytest.raises(KeyError, match="did you mean 'cart_walking'"):
        zj.get_scenario("cart_walkin")
