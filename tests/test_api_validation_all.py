"""Every public function of ``zmpjax`` and ``zmpjax.four_link`` under hostile arguments
(issue 31, "what must hold"): random shapes, NaN/±inf, negative and zero values, wrong
types. Each call either raises ValueError/TypeError (one line naming the function and
the argument) or returns a finite value equal to an independent reference:

* ``zj.four_link``: a NumPy re-derivation of the model from Table 3.1 and the Lagrangian
  (eq. B.2–B.15): link CoMs by forward kinematics, their Jacobians written out,
  M = Σ m_i J_iᵀJ_i + I_i s_isᵀ_i, H = Ṁq̇ − ½∂(q̇ᵀMq̇)/∂q + ∂V/∂q by central differences of
  that M, the ZMP of eq. 3.2–3.3, RK4 on that dynamics;
* ``dare``: ``scipy.linalg.solve_discrete_are``; ``walking_pattern``: the SPEC §2.2
  NumPy gait of :mod:`zmpjax.testing.numpy_preview`; ``in_lqr_basin_explicit``: the
  NumPy closed-loop peak of :mod:`zmpjax.testing.numpy_cart`; ``cart_single_support``:
  the closed form of eq. 2.25; ``load``: the toy oscillator's exact solution;
* the functions item 7 covered (:data:`ELSEWHERE`) are driven by
  ``tests/test_api_validation.py`` against SciPy and the closed forms; here they get the
  hostile values only.

:data:`TABLE` names the test of every public name; :func:`test_every_public_name_has_an_entry`
fails for a public name without one. Shapes are fixed per function (the eager path
compiles a primitive once per shape); the calls that compile a loop each time (dare,
rk4_step, cart_single_support) run valid input a few times only.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import jax
import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import zmpjax as zj
from zmpjax.gait.timing import GaitTiming, SagittalGait
from zmpjax.models import four_link as model
from zmpjax.models.cart_table import CartModel, Foot
from zmpjax.testing import numpy_cart, numpy_preview

fl = zj.four_link
P = fl.DEFAULT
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
    here = globals()
    for name, where in TABLE.items():
        obj = (
            getattr(fl, name.split(".")[1]) if name.startswith("four_link.") else getattr(zj, name)
        )
        if callable(obj) and not isinstance(obj, type):  # a function: a test that exists
            tests = [w.strip().split("::")[-1] for w in where.replace(";", ",").split(",")]
            named = [t for t in tests if t.startswith("test_")]
            assert named, (name, where)
            for t in named:
                assert t in here or t in _ITEM7_TESTS, (name, t)
    assert set(FOUR_LINK_FUNCTIONS) | {"reference_pose"} == {
        n for n in fl.__all__ if callable(getattr(fl, n)) and not isinstance(getattr(fl, n), type)
    }


def _item7_tests() -> set[str]:
    import ast
    from pathlib import Path

    tree = ast.parse((Path(__file__).parent / "test_api_validation.py").read_text())
    return {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}


_ITEM7_TESTS = _item7_tests()


# ----------------------------------------------------------------------------- NumPy model
def _params(p=P):
    return [np.asarray(getattr(p, k), float) for k in ("mass", "inertia", "length", "com")] + [
        float(p.gravity)
    ]


def kinematics(q, p=P):
    """Link CoMs r (4, 2), joints (5, 2) and ∂r_i/∂q (4, 2, 4) by forward kinematics
    (u(φ) = (−sin φ, cos φ), φ = S q, eq. B.1, B.6–B.9)."""
    _, _, L, lc, _ = _params(p)
    phi = np.cumsum(q)
    u = np.stack([-np.sin(phi), np.cos(phi)], -1)
    du = np.stack([-np.cos(phi), -np.sin(phi)], -1)
    joints = np.vstack([np.zeros(2), np.cumsum(L[:, None] * u, 0)])
    r = joints[:4] + lc[:, None] * u
    dr_dphi = np.zeros((4, 2, 4))
    for i in range(4):
        for k in range(i):
            dr_dphi[i, :, k] = L[k] * du[k]
        dr_dphi[i, :, i] = lc[i] * du[i]
    return r, joints, dr_dphi @ np.tril(np.ones((4, 4)))


def M_of(q, p=P):
    """M = Σ m_i J_iᵀJ_i + I_i s_i s_iᵀ (s_i: row i of S, the link's angular rate)."""
    m, J, *_ = _params(p)
    _, _, Jq = kinematics(q, p)
    S = np.tril(np.ones((4, 4)))
    return sum(m[i] * Jq[i].T @ Jq[i] + J[i] * np.outer(S[i], S[i]) for i in range(4))


def G_of(q, p=P):
    """∂V/∂q, V = g Σ m_i y_i."""
    m, *_, g = _params(p)
    return g * sum(m[i] * kinematics(q, p)[2][i][1] for i in range(4))


def H_of(q, qd, p=P, h=1e-6):
    """H = Ṁ q̇ − ½ ∂(q̇ᵀMq̇)/∂q + ∂V/∂q (Lagrange, eq. B.15), ∂M/∂q_k by central differences."""
    dM = [(M_of(q + h * e, p) - M_of(q - h * e, p)) / (2 * h) for e in np.eye(4)]
    Mdot = sum(dM[k] * qd[k] for k in range(4))
    return Mdot @ qd - 0.5 * np.array([qd @ dM[k] @ qd for k in range(4)]) + G_of(q, p)


def qdd_of(q, qd, tau, p=P):
    return np.linalg.solve(M_of(q, p), tau - H_of(q, qd, p))


def com_of(q, p=P):
    m = _params(p)[0]
    r, _, Jq = kinematics(q, p)
    return m @ r / m.sum(), np.einsum("i,ijk->jk", m, Jq) / m.sum()


def com_acc_of(q, qd, qdd, p=P, h=1e-6):
    """d²c/dt² = J_c q̈ + (Σ_k ∂J_c/∂q_k q̇_k) q̇."""
    Jc = com_of(q, p)[1]
    dJ = sum(
        (com_of(q + h * e, p)[1] - com_of(q - h * e, p)[1]) / (2 * h) * qd[k]
        for k, e in enumerate(np.eye(4))
    )
    return Jc @ qdd + dJ @ qd


def ankle_momentum_of(q, qd, p=P):
    m, J, *_ = _params(p)
    r, _, Jq = kinematics(q, p)
    v = Jq @ qd
    w = np.cumsum(qd)
    return sum(m[i] * (r[i, 0] * v[i, 1] - r[i, 1] * v[i, 0]) + J[i] * w[i] for i in range(4))


def reference(name, a, p=P):
    """The NumPy value of the public four-link function ``name`` at the arguments ``a``."""
    q = a.get("q")
    m, *_, g = _params(p)
    if name == "absolute_angles":
        return np.cumsum(q)
    if name in ("com", "com_jacobian"):
        return com_of(q, p)[name == "com_jacobian"]
    if name == "com_velocity":
        return com_of(q, p)[1] @ a["q_dot"]
    if name == "com_acceleration":
        return com_acc_of(q, a["q_dot"], a["q_ddot"], p)
    if name == "link_coms":
        return kinematics(q, p)[0]
    if name == "joint_positions":
        return kinematics(q, p)[1]
    if name == "torso_jacobian":
        return kinematics(q, p)[2][2]
    if name == "total_mass":
        return m.sum()
    if name == "mass_matrix":
        return M_of(q, p)
    if name == "mass_matrix_times":
        return M_of(q, p) @ a["v"]
    if name == "gravity_torque":
        return G_of(q, p)
    if name == "bias":
        return H_of(q, a["q_dot"], p)
    if name == "energy":
        r = kinematics(q, p)[0]
        return 0.5 * a["q_dot"] @ M_of(q, p) @ a["q_dot"], g * m @ r[:, 1]
    if name == "lagrangian":
        T, V = reference("energy", a, p)
        return T - V
    if name == "lagrangian_dynamics":
        return M_of(q, p), H_of(q, a["q_dot"], p)
    if name == "forward_dynamics":
        return qdd_of(q, a["q_dot"], a["tau"], p)
    if name in ("ground_reaction", "zmp"):
        qdd = qdd_of(q, a["q_dot"], a["tau"], p)
        f = m.sum() * (g + com_acc_of(q, a["q_dot"], qdd, p)[1])
        return f if name == "ground_reaction" else a["tau"][0] / f
    if name == "ankle_angular_momentum":
        return ankle_momentum_of(q, a["q_dot"], p)
    if name == "centroidal_angular_momentum":
        (c, Jc), v = com_of(q, p), None
        v = Jc @ a["q_dot"]
        return ankle_momentum_of(q, a["q_dot"], p) - m.sum() * (c[0] * v[1] - c[1] * v[0])
    if name == "impulse_velocity":
        Jp = com_of(q, p)[1] if a.get("point") == "com" else kinematics(q, p)[2][2]
        return np.linalg.solve(M_of(q, p), Jp[0] * a["p"])
    if name == "rk4_step":
        tau, dt = a["tau"], a["dt"]

        def f(x, v):
            return v, qdd_of(x, v, tau, p)

        k1 = f(q, a["q_dot"])
        k2 = f(q + dt / 2 * k1[0], a["q_dot"] + dt / 2 * k1[1])
        k3 = f(q + dt / 2 * k2[0], a["q_dot"] + dt / 2 * k2[1])
        k4 = f(q + dt * k3[0], a["q_dot"] + dt * k3[1])
        return tuple(
            x + dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
            for i, x in enumerate((q, a["q_dot"]))
        )
    raise KeyError(name)


# ----------------------------------------------------------------------------- four-link
def signature(name):
    import inspect

    return list(inspect.signature(getattr(fl, name)).parameters)


RANGES = {"q": math.pi, "q_dot": 3.0, "q_ddot": 10.0, "tau": 100.0, "v": 2.0}
vec4 = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).map(np.array)


@st.composite
def valid_arguments(draw, name):
    a = {}
    for arg in signature(name):
        if arg in RANGES:
            a[arg] = RANGES[arg] * draw(vec4)
        elif arg == "params":
            a[arg] = P
        elif arg == "p":
            a[arg] = draw(st.floats(-20.0, 20.0))
        elif arg == "dt":
            a[arg] = draw(st.floats(1e-4, 1e-2))
        elif arg == "point":
            a[arg] = draw(st.sampled_from(["torso", "com"]))
    if name == "rk4_step":
        a.pop("q_ddot")
    return a


def finite_tree(x) -> bool:
    return all(np.all(np.isfinite(np.asarray(v))) for v in jax.tree_util.tree_leaves(x))


def raises_naming(call, *names):
    with pytest.raises((ValueError, TypeError)) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg and len(msg) < 400, msg
    assert all(n in msg for n in names), (names, msg)
    return msg


# eager: rk4_step compiles its stage loop on every call, lagrangian_dynamics's nested
# autodiff ~10 s of op compiles once (its value: the jaxpr test, jitted, against NumPy)
SLOW_EAGER = ("rk4_step", "lagrangian_dynamics")


@settings(max_examples=60, **SETTINGS)
@given(
    data=st.data(), name=st.sampled_from([n for n in FOUR_LINK_FUNCTIONS if n not in SLOW_EAGER])
)
def test_four_link_matches_numpy(data, name):
    a = data.draw(valid_arguments(name))
    want = reference(name, a)
    if name == "zmp" and not reference("ground_reaction", a) > 0:  # the foot lifts off
        raises_naming(lambda: fl.zmp(**a), "zmp", "ground reaction")
        return
    got = getattr(fl, name)(**a)
    assert finite_tree(got)
    for g, w in zip(jax.tree_util.tree_leaves(got), jax.tree_util.tree_leaves(want), strict=True):
        np.testing.assert_allclose(np.asarray(g), w, rtol=1e-6, atol=1e-6 * (1 + np.max(np.abs(w))))


@settings(max_examples=2, **SETTINGS)
@given(a=valid_arguments("rk4_step"))
def test_rk4_step_matches_numpy(a):
    name = "rk4_step"
    got = fl.rk4_step(**a)
    for g, w in zip(got, reference(name, a), strict=True):
        np.testing.assert_allclose(np.asarray(g), w, rtol=1e-6, atol=1e-6 * (1 + np.max(np.abs(w))))


NOT_ARRAYS = [None, "0.1", {"q": 1}, [0.1, 0.2, 0.3, 0.4], (0.0,) * 4, 1 + 2j, True, object()]


@st.composite
def hostile_vector(draw):
    """Not a finite real (4,) array: NaN/inf in one place, another shape, another type."""
    kind = draw(st.sampled_from(["nonfinite", "shape", "type"]))
    if kind == "nonfinite":
        v = np.array(draw(vec4))
        v[draw(st.integers(0, 3))] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        return v
    if kind == "shape":
        shape = draw(st.sampled_from([(), (3,), (5,), (4, 1), (1, 4), (2, 4), (0,)]))
        return np.full(shape, 0.1)
    return draw(
        st.sampled_from([*NOT_ARRAYS, np.zeros(4, bool), np.zeros(4, complex), np.array(["a"] * 4)])
    )


@st.composite
def hostile_params(draw):
    """Not Table 3.1's shape: another type, or one field negative, zero, non-finite,
    another shape."""
    if draw(st.booleans()):
        return draw(st.sampled_from([None, {}, (1.0,) * 5, np.ones(4), "DEFAULT"])), "params"
    field = draw(st.sampled_from(["mass", "inertia", "length", "com", "gravity"]))
    if field == "gravity":
        bad = draw(
            st.sampled_from([0.0, -9.81, math.nan, math.inf, np.full(2, 9.81), "9.81", None])
        )
    else:
        bad = np.array(getattr(P, field), float)
        kind = draw(st.sampled_from(["negative", "zero", "nan", "shape", "list"]))
        if kind == "zero" and field == "com":  # a CoM at the joint is allowed
            kind = "negative"
        i = draw(st.integers(0, 3))
        if kind == "negative":
            bad[i] = -draw(st.floats(1e-9, 1e3))
        elif kind == "zero":
            bad[i] = 0.0
        elif kind == "nan":
            bad[i] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        elif kind == "shape":
            bad = bad[:3]
        else:
            bad = bad.tolist()
    return dataclasses.replace(P, **{field: bad}), f"params.{field}"


HOSTILE_SCALAR = {
    "p": [math.nan, math.inf, -math.inf, None, "1", np.zeros(2), True, 1j, [1.0]],
    "dt": [0.0, -1e-3, -math.inf, math.nan, math.inf, np.full(2, 1e-3), None, "0.001"],
    "point": ["x", "Torso", 2, -1, 1.0, True, None, np.array([0, 1])],
}


@settings(max_examples=150, **SETTINGS)
@given(data=st.data(), name=st.sampled_from(FOUR_LINK_FUNCTIONS))
def test_four_link_hostile(data, name):
    a = data.draw(valid_arguments(name))
    arg = data.draw(st.sampled_from(signature(name)))
    if arg in RANGES:
        a[arg], named = data.draw(hostile_vector()), arg
    elif arg == "params":
        a[arg], named = data.draw(hostile_params())
    else:
        a[arg], named = data.draw(st.sampled_from(HOSTILE_SCALAR[arg])), arg
    raises_naming(lambda: getattr(fl, name)(**a), name, named)


@settings(max_examples=40, **SETTINGS)
@given(
    data=st.data(),
    name=st.sampled_from([n for n in FOUR_LINK_FUNCTIONS if n not in SLOW_EAGER]),
    scale=st.sampled_from([1e100, 1e160, 1e200, 1e300]),
)
def test_four_link_huge_values_are_finite_or_an_error(data, name, scale):
    """Finite but huge joint values: the result is finite or one error saying it overflows,
    never ±inf or NaN."""
    a = data.draw(valid_arguments(name))
    joints = [k for k in a if k in RANGES]
    if not joints:
        return
    a[data.draw(st.sampled_from(joints))] = np.full(4, scale)
    try:
        got = getattr(fl, name)(**a)
    except ValueError as err:
        assert "\n" not in str(err) and name in str(err), str(err)
        assert "overflows" in str(err) or "ground reaction" in str(err), str(err)
        return
    assert finite_tree(got)


def test_four_link_is_the_model_with_the_same_jaxprs():
    """Valid input: the facade returns the model's arrays to the byte, and traces to the
    model's jaxpr (tracers skip every check)."""
    from zmpjax.models import four_link_lagrangian

    rng = np.random.default_rng(3)
    fixed = {"params": P, "p": 1.5, "dt": 1e-3, "point": "com"}
    for name in FOUR_LINK_FUNCTIONS:
        a = {k: fixed[k] if k in fixed else rng.uniform(-1, 1, 4) for k in signature(name)}
        if name == "rk4_step":
            a.pop("q_ddot")
        raw = getattr(model, name, None) or getattr(four_link_lagrangian, name)
        if name == "lagrangian_dynamics":  # eager: ~10 s of op compiles; its checks: hostile
            got, want = jax.jit(getattr(fl, name))(**a), jax.jit(raw)(**a)
        else:
            got, want = getattr(fl, name)(**a), raw(**a)
        pairs = zip(jax.tree_util.tree_leaves(got), jax.tree_util.tree_leaves(want), strict=True)
        assert all(np.asarray(g).tobytes() == np.asarray(w).tobytes() for g, w in pairs), name
        if name != "rk4_step":  # and the NumPy model's value (rk4_step: its own test)
            for g, w in zip(
                jax.tree_util.tree_leaves(got),
                jax.tree_util.tree_leaves(reference(name, a)),
                strict=True,
            ):
                np.testing.assert_allclose(
                    np.asarray(g), w, rtol=1e-6, atol=1e-6 * (1 + np.max(np.abs(w)))
                )
        if name == "impulse_velocity":
            a.pop("point")  # a static string: the traced jaxpr of the default
        args = list(a.values())
        assert str(jax.make_jaxpr(getattr(fl, name))(*args)) == str(jax.make_jaxpr(raw)(*args))


# ----------------------------------------------------------------------------- zmpjax.*
NOT_NUMBERS = [None, "0.8", b"1", {"a": 1}, True, 1 + 2j, [0.5, 0.6], object()]
NON_FINITE = [math.nan, math.inf, -math.inf]
A3 = np.array([[1.0, 0.1, 0.0], [0.0, 1.0, 0.1], [0.0, 0.0, 1.0]])
B3 = np.array([[0.0], [0.0], [0.1]])
TIMING = GaitTiming()
GAIT = dict(
    step_time=TIMING.step_time,
    double_support=TIMING.double_support,
    n_steps=TIMING.n_steps,
    accel_step_time=TIMING.accel_step_time,
    accel_double_support=TIMING.accel_double_support,
    stop_step_time=TIMING.stop_step_time,
    stop_double_support=TIMING.stop_double_support,
    settle_time=TIMING.settle_time,
    region=TIMING.zmp_limit_region,
    step_size=SagittalGait().step_size,
    rot_half_width=Foot().rot_half_width(CartModel().safety_margin),
)
KP, KD, M, G = 1000.0, 419.6, 88.02, 9.81
FINITE, POSITIVE, NONNEG = "finite", "positive", "nonneg"
NUMBER_BAD = {
    FINITE: NOT_NUMBERS + NON_FINITE,
    POSITIVE: [*NOT_NUMBERS, *NON_FINITE, 0.0, -0.0, -1.0, -1e-300],
    NONNEG: [*NOT_NUMBERS, *NON_FINITE, -1.0, -1e-300],
}
COUNT_BAD = [0, -1, 2.5, True, None, "8", np.float64(8.0)]


@functools.cache
def _single_support_params():
    from zmpjax.scenarios import cart_single_support as css

    cols = css.SCENARIO.columns(dict(sim_time=0.5, sim_dt=0.005, x0=0.02), n=1)
    return dataclasses.replace(
        css.SCENARIO.make_params({k: v[0] for k, v in cols.items()}), n_kicks=9
    )


@functools.cache
def _bad_single_support():
    p = _single_support_params()
    m = p.model
    return [
        None,
        {},
        "cart",
        dataclasses.replace(p, x0=np.float64(0.5)),  # outside the RoT
        dataclasses.replace(p, sim_dt=np.float64(math.nan)),
        dataclasses.replace(p, n_samples=10),
        dataclasses.replace(p, rounds=0),
        dataclasses.replace(p, n_kicks=1),
        dataclasses.replace(p, model=dataclasses.replace(m, com_height=np.float64(-1.0))),
        dataclasses.replace(p, model=dataclasses.replace(m, mass=np.zeros(2))),
    ]


# function -> (valid keyword arguments, {argument: its hostile values (none of them allowed)})
HOSTILE = {
    "dare": (
        dict(A=A3, B=B3, Q=np.eye(3), R=1.0),
        dict(
            A=[None, "A", A3.tolist(), A3[:2], np.full((3, 3), math.nan), A3.astype(complex)],
            B=[None, B3[:2], np.full((3, 1), math.inf), B3.astype(bool)],
            Q=[None, -np.eye(3), np.triu(np.ones((3, 3))), np.eye(2), np.full((3, 3), math.nan)],
            R=NUMBER_BAD[POSITIVE] + [np.eye(2), -np.eye(1)],
            n_doublings=COUNT_BAD,
            tol=[0.0, -1.0, math.nan, "1e-9"],
            solve=[None, 1.0],
        ),
    ),
    "walking_pattern": (
        dict(dt=0.01, n_samples=600, max_steps=4, **GAIT),
        dict(
            dt=NUMBER_BAD[POSITIVE],
            n_samples=[c for c in COUNT_BAD if c is not None],  # None: the whole pattern
            max_steps=[-1, 2.5, True, 1],  # 1 < n_steps = 4
            step_time=[*NUMBER_BAD[FINITE], 0.0, 20.0],
            double_support=[*NUMBER_BAD[FINITE], 0.0, 1.0],
            n_steps=[*NUMBER_BAD[FINITE], 2.5, -1, 51],
            accel_step_time=[*NUMBER_BAD[FINITE], -1.0, 21.0],
            accel_double_support=[*NUMBER_BAD[FINITE], 0.0, 1.5],
            stop_step_time=[*NUMBER_BAD[FINITE], -0.5],
            stop_double_support=[*NUMBER_BAD[FINITE], -0.1],
            settle_time=[*NUMBER_BAD[FINITE], -1.0, 31.0],
            step_size=[*NUMBER_BAD[FINITE], 1.5, -2.0],
            rot_half_width=NUMBER_BAD[POSITIVE],
            region=["x", "Support", 3, -1, 1.5, None, True],
        ),
    ),
    "in_lqr_basin_explicit": (
        dict(e=0.01, e_dot=0.0, com_height=0.8, xi_lim=0.105, mass=M, gravity=G, Kp=KP, Kd=KD),
        dict(
            e=NUMBER_BAD[FINITE],
            e_dot=NUMBER_BAD[FINITE],
            com_height=NUMBER_BAD[POSITIVE],
            xi_lim=NUMBER_BAD[NONNEG],
            mass=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
            Kp=NUMBER_BAD[POSITIVE],
            Kd=[*NUMBER_BAD[POSITIVE], 5000.0],  # over-damped: the construction fails
        ),
    ),
    "cart_single_support": (None, dict(params=None)),  # its params: _bad_single_support
    "load": (dict(path="."), dict(path=[None, 5, 1.5, b"/tmp", ["/tmp"], ""])),
    "get_scenario": (
        dict(name="cart_walking"),
        dict(name=[None, 5, b"cart_walking", ["cart_walking"], 1.5]),
    ),
    "preview_gains": (
        dict(com_height=0.8, T=0.005, Qe=1.0, Qx=0.0, R=1e-6, n_preview=8, gravity=G),
        dict(
            com_height=NUMBER_BAD[POSITIVE],
            T=NUMBER_BAD[POSITIVE],
            Qe=NUMBER_BAD[POSITIVE],
            Qx=NUMBER_BAD[NONNEG],
            R=NUMBER_BAD[POSITIVE],
            n_preview=COUNT_BAD,
            gravity=NUMBER_BAD[POSITIVE],
        ),
    ),
    "preview_reference": (
        None,  # needs gains: _preview_reference_kwargs
        dict(
            gains=[None, (1.0, 2.0), {}],
            p_ref=[None, [0.0] * 5, np.zeros((3, 3)), np.zeros(0), np.array([0.0, math.nan])],
            com_height=NUMBER_BAD[POSITIVE],
            T=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
        ),
    ),
    "lqr_gains": (
        dict(mass=M, Q=(1.0, 1e-5), R=1e-6),
        dict(
            mass=NUMBER_BAD[POSITIVE],
            Q=[None, 1.0, (1.0,), (1.0, 2.0, 3.0), "Q"],
            R=NUMBER_BAD[POSITIVE],
        ),
    ),
    "lqr_zmp_peak": (
        dict(e=0.02, e_dot=-0.1, com_height=0.8, mass=M, Kp=KP, Kd=KD, gravity=G),
        dict(
            e=NUMBER_BAD[FINITE],
            e_dot=NUMBER_BAD[FINITE],
            com_height=NUMBER_BAD[POSITIVE],
            mass=NUMBER_BAD[POSITIVE],
            Kp=NUMBER_BAD[POSITIVE],
            Kd=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
        ),
    ),
    "in_lqr_basin": (
        dict(e=0.02, e_dot=-0.1, com_height=0.8, xi_lim=0.105, mass=M, Kp=KP, Kd=KD, gravity=G),
        dict(xi_lim=NUMBER_BAD[NONNEG], e=NUMBER_BAD[FINITE], Kd=NUMBER_BAD[POSITIVE]),
    ),
    "capture_point": (
        dict(x=0.01, x_dot=0.1, com_height=0.8, gravity=G),
        dict(
            x=NUMBER_BAD[FINITE],
            x_dot=NUMBER_BAD[FINITE],
            com_height=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
        ),
    ),
    "in_zmp_limit_basin": (
        dict(x=0.01, x_dot=0.1, com_height=0.8, xi_neg=-0.105, xi_pos=0.105, gravity=G),
        dict(
            x=NUMBER_BAD[FINITE],
            xi_neg=NUMBER_BAD[FINITE],
            xi_pos=NUMBER_BAD[FINITE],
            com_height=NUMBER_BAD[POSITIVE],
        ),
    ),
    "max_single_support_impulse": (
        dict(com_height=0.8, xi_neg=-0.105, xi_pos=0.105, mass=M, gravity=G, x0=0.0),
        dict(
            com_height=NUMBER_BAD[POSITIVE],
            mass=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
            xi_neg=NUMBER_BAD[FINITE],
            x0=[*NUMBER_BAD[FINITE], 0.5],  # outside the RoT
        ),
    ),
    "cart_walking_params": (
        dict(),
        dict(
            com_height=[*NUMBER_BAD[FINITE], 0.1, 3.0],
            n_steps=[*NUMBER_BAD[FINITE], 2.5, -1],
            impulse_scale=NUMBER_BAD[FINITE],
        ),
    ),
    "cart_walking": (None, dict(params=[None, {}, {"foot": 1}, 0.8, "cart"])),
    "four_link.reference_pose": (
        dict(com_height=0.7, params=P),
        dict(com_height=[*NUMBER_BAD[POSITIVE], 2.0], params=[None, {}], com_x=NUMBER_BAD[FINITE]),
    ),
}


def _function(name):
    return getattr(fl, name.split(".")[1]) if name.startswith("four_link.") else getattr(zj, name)


@functools.cache
def _gains():
    return zj.preview_gains(0.8, 0.005, 1.0, 0.0, 1e-6, 8, G)


@settings(max_examples=250, **SETTINGS)
@given(data=st.data(), name=st.sampled_from(sorted(HOSTILE)))
def test_hostile_everywhere(data, name):
    """One argument replaced by a value it may not take: one line naming the function and
    the argument (dare's solve failures and the RoT's order name what failed)."""
    valid, bad = HOSTILE[name]
    arg = data.draw(st.sampled_from(sorted(bad)))
    if name == "cart_single_support":
        value = data.draw(st.sampled_from(range(len(_bad_single_support()))))
        value = _bad_single_support()[value]
        valid = {}
    else:
        value = data.draw(st.sampled_from(bad[arg]))
    if name == "preview_reference":
        valid = dict(
            gains=_gains(),
            p_ref=np.zeros(50),
            com_height=0.8,
            T=0.005,
            gravity=G,
        )
    elif name == "cart_walking":
        valid = {}
    call = lambda: _function(name)(**{**valid, arg: value})  # noqa: E731
    # cart_walking_params's messages name the scenario's column (cart_walking.com_height)
    where = {"cart_walking_params": "cart_walking"}.get(name, name.split(".")[-1])
    names = {"Q": "Q", "xi_neg": "xi_", "xi_pos": "xi_", "x0": "x0"}.get(arg, arg)
    with pytest.raises((ValueError, TypeError)) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg and len(msg) < 400, msg
    assert where in msg, msg
    if name == "cart_single_support":
        return  # the field it names: test_cart_single_support_checks_its_fields
    assert names in msg or (name == "dare" and "no stabilising solution" in msg), msg


def test_cart_single_support_checks_its_fields():
    names = [
        None,
        None,
        None,
        "x0",
        "sim_dt",
        "n_samples",
        "rounds",
        "n_kicks",
        "com_height",
        "mass",
    ]
    for bad, field in zip(_bad_single_support(), names, strict=True):
        msg = raises_naming(lambda b=bad: zj.cart_single_support(b), "cart_single_support")
        assert field is None or field in msg, msg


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
