"""The public Python API under hostile arguments (issue 31 item 7).

Each public function of :mod:`zmpjax` defined in the control, pose and cart-walking
modules is called with one argument replaced by a hostile value (NaN, ±inf, negative,
zero, lists and arrays, strings, None, bools, complex numbers, non-integers for integer
arguments). Each call either raises ValueError/TypeError whose message names the
argument, or, where the value is in fact allowed, returns a finite answer that equals an
independent computation (SciPy's Riccati solvers, the closed forms, the four-link
forward kinematics). The checks run only on concrete input: the last tests trace the
same functions under jit/vmap.

Functions covered: cart_walking_params, cart_walking, preview_gains,
preview_reference, lqr_gains, lqr_zmp_peak, in_lqr_basin, capture_point,
in_zmp_limit_basin, max_single_support_impulse, four_link.reference_pose.

Cost: concrete calls take JAX's eager path (no new XLA programs but a few small ones);
the valid preview and pose calls are few and fixed (@example), the hostile ones end in
the checks before any computation.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import zmpjax as zj

fl = zj.four_link
FAST = settings(
    max_examples=12,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
G, M = 9.81, 88.02

# values no real-number argument should take silently
NOT_NUMBERS = [None, "0.8", b"1", {"a": 1}, True, False, 1 + 2j, [[1.0], [2.0, 3.0]], object()]
NON_FINITE = [math.nan, math.inf, -math.inf]
SIGNED = [0.0, -0.0, -1.0, -1e-12, -1e300]
hostile_scalar = st.one_of(
    st.sampled_from(NOT_NUMBERS + NON_FINITE + SIGNED + [[], [0.5, 0.6], [0.7]]),
    st.floats(allow_nan=True, allow_infinity=True),
)


def is_number(v) -> bool:
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)


def real_values(v) -> np.ndarray | None:
    """v as a float array where it is a real number or a NumPy array of them (a list is
    refused, as JAX refuses it), else None."""
    if is_number(v):
        return np.asarray(v, float)
    if isinstance(v, np.ndarray) and v.dtype.kind in "iuf":
        return v.astype(float)
    return None


def finite_values(v) -> bool:
    a = real_values(v)
    return a is not None and bool(np.all(np.isfinite(a)))


def positive(v) -> bool:
    return is_number(v) and math.isfinite(v) and v > 0


def raises_naming(call, *names: str) -> str:
    """The call raises ValueError or TypeError whose one-line message names one of names."""
    with pytest.raises((ValueError, TypeError)) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg, msg
    assert any(n in msg for n in names), msg
    return msg


# ----------------------------------------------------------------------------- references
def preview_reference_gains(z, T, Qe, Qx, R, n, g=G):
    """Preview gains of SPEC §2.1 from scipy.linalg.solve_discrete_are (NumPy)."""
    A = np.array([[1, T, T * T / 2], [0, 1, T], [0, 0, 1]])
    B = np.array([T**3 / 6, T * T / 2, T])
    C = np.array([1, 0, -z / g])
    At = np.block([[np.ones((1, 1)), (C @ A)[None]], [np.zeros((3, 1)), A]])
    Bt = np.concatenate([[C @ B], B])[:, None]
    Qt = np.diag([Qe, Qx, Qx, Qx])
    P = scipy.linalg.solve_discrete_are(At, Bt, Qt, np.array([[R]]))
    S = R + (Bt.T @ P @ Bt)[0, 0]
    K = (Bt.T @ P @ At)[0] / S
    Ac = At - Bt @ K[None]
    X = -Ac.T @ P @ np.array([1.0, 0, 0, 0])
    Gp = [-K[0]]
    for _ in range(n - 1):
        Gp.append((Bt[:, 0] @ X) / S)
        X = Ac.T @ X
    return K[0], K[1:], np.array(Gp)


def lqr_reference(m, qx, qv, R):
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0 / m]])
    P = scipy.linalg.solve_continuous_are(A, B, np.diag([qx, qv]), np.array([[R]]))
    return (B.T @ P / R)[0]


def peak_reference(e, ed, z, m, Kp, Kd, g=G):
    """max_t |e − (z/g) ë| by dense sampling of the closed loop's exact solution."""
    Acl = np.array([[0.0, 1.0], [-Kp / m, -Kd / m]])
    zeta = Kd / (2 * math.sqrt(Kp * m))
    wd = math.sqrt(Kp / m) * math.sqrt(1 - zeta**2)
    t = np.linspace(0.0, min(12.0 * m / Kd, 3 * 2 * math.pi / wd), 60001)
    w, V = np.linalg.eig(Acl)
    c = np.linalg.solve(V, [e, ed])
    x = np.real(V @ (c[:, None] * np.exp(w[:, None] * t)))
    acc = Acl[1] @ x
    return np.max(np.abs(x[0] - z / g * acc))


# ----------------------------------------------------------------------------- cart walking
@FAST
@given(value=hostile_scalar, name=st.sampled_from(["com_height", "step_time", "n_steps"]))
@example(value=[0.5, 0.6], name="com_height")
@example(value=[], name="com_height")
@example(value=0.5, name="com_height")
@example(value=0.5 + 2j, name="com_height")
@example(value=True, name="com_height")
@example(value=2.5, name="n_steps")
def test_cart_walking_params_one_value_in_range(value, name):
    ranges = {"com_height": (0.3, 1.5), "step_time": (0.1, 10.0)}
    if name in ranges:
        ok = is_number(value) and ranges[name][0] <= value <= ranges[name][1]
    else:  # n_steps: an integer >= 0
        ok = is_number(value) and math.isfinite(value) and value == int(value) and value >= 0
        ok = ok and value <= 50
    try:
        p = zj.cart_walking_params(**{name: value})
    except (ValueError, TypeError) as err:
        assert name in str(err) and "\n" not in str(err), str(err)
        assert not ok or name == "step_time", (value, str(err))  # step_time: timing rules
        return
    assert ok, f"{name}={value!r} accepted"
    got = {"com_height": p.model.com_height, "step_time": p.gait.step_time}.get(name)
    if got is not None:
        assert float(got) == value


@pytest.mark.parametrize("thing", [None, {}, {"foot": 1}, 0.8, "cart"])
def test_cart_walking_wants_its_params(thing):
    raises_naming(lambda: zj.cart_walking(thing), "params", "CartWalkingParams")


def test_cart_walking_checks_replaced_fields():
    p = zj.cart_walking_params()
    high = dataclasses.replace(p, model=dataclasses.replace(p.model, com_height=np.float64(3)))
    raises_naming(lambda: zj.cart_walking(high), "com_height")
    longer = dataclasses.replace(p, gait=dataclasses.replace(p.gait, step_time=np.float64(2)))
    raises_naming(lambda: zj.cart_walking(longer), "n_samples")


# ----------------------------------------------------------------------------- preview gains
PREVIEW = dict(com_height=0.8, T=0.005, Qe=1.0, Qx=0.0, R=1e-6, n_preview=8, gravity=G)
NONNEG = {"Qx"}


@settings(max_examples=12, deadline=None, derandomize=True)
@given(
    name=st.sampled_from(sorted(PREVIEW)),
    value=st.one_of(
        st.sampled_from(NOT_NUMBERS + NON_FINITE + SIGNED + [[0.8], [0.5, 0.6], 2.5, 8.0]),
        st.floats(max_value=0.0),
    ),
)
@example(name="com_height", value=1.2)
@example(name="R", value=1e-3)
@example(name="Qx", value=0.0)
@example(name="n_preview", value=1)
@pytest.mark.slow
def test_preview_gains_check_or_match_scipy(name, value):
    kw = {**PREVIEW, name: value}
    if name == "n_preview":
        ok = isinstance(value, int) and not isinstance(value, bool) and value >= 1
    elif name in NONNEG:
        ok = is_number(value) and math.isfinite(value) and value >= 0
    else:
        ok = positive(value)
    if not ok:
        raises_naming(lambda: zj.preview_gains(**kw), name)
        return
    g = zj.preview_gains(**kw)
    Gi, Gx, Gp = preview_reference_gains(
        kw["com_height"], kw["T"], kw["Qe"], kw["Qx"], kw["R"], kw["n_preview"], kw["gravity"]
    )
    np.testing.assert_allclose(float(g.Gi), Gi, rtol=1e-6)
    np.testing.assert_allclose(np.asarray(g.Gx), Gx, rtol=1e-6, atol=1e-9 * abs(Gi))
    np.testing.assert_allclose(np.asarray(g.Gp), Gp, rtol=1e-5, atol=1e-9 * abs(Gi))


def test_preview_gains_unsolvable_is_an_error_not_nan():
    msg = raises_naming(lambda: zj.preview_gains(**{**PREVIEW, "R": 1e-300}), "R=")
    assert "residual" in msg


def test_preview_reference_checks_its_arguments():
    g = zj.preview_gains(**PREVIEW)
    good = dict(gains=g, p_ref=np.zeros(50), com_height=0.8, T=0.005, gravity=G)
    for name, bad in [
        ("gains", (1.0, 2.0)),
        ("p_ref", np.zeros((3, 3))),
        ("p_ref", []),
        ("p_ref", [0.0, math.nan]),
        ("com_height", -0.8),
        ("T", 0.0),
        ("gravity", math.inf),
    ]:
        raises_naming(lambda n=name, b=bad: zj.preview_reference(**{**good, n: b}), name)


# ----------------------------------------------------------------------------- LQR
@FAST
@given(
    which=st.sampled_from(["mass", "qx", "qv", "R", "Q"]),
    value=st.one_of(hostile_scalar, st.floats(1e-6, 1e6)),
)
@example(which="mass", value=[])
@example(which="R", value=0.0)
@example(which="R", value=-1.0)
@example(which="qv", value=0.0)
@example(which="Q", value=(1.0,))
def test_lqr_gains_check_or_match_scipy(which, value):
    args = dict(mass=M, qx=1.0, qv=1e-5, R=1e-6)
    if which == "Q":  # the pair itself: only a pair of weights will do
        pair = isinstance(value, list | tuple) and len(value) == 2
        if not (pair and positive(value[0]) and finite_values(value[1]) and value[1] >= 0):
            raises_naming(lambda: zj.lqr_gains(M, value, 1e-6), "Q")
            return
        args["qx"], args["qv"] = value
        value = value[0]
    else:
        args[which] = value
    nonneg = is_number(value) and math.isfinite(value) and value >= 0
    ok = nonneg if which == "qv" else positive(value)
    name = {"qx": "q_x", "qv": "q_v"}.get(which, which)

    def call():
        return zj.lqr_gains(args["mass"], (args["qx"], args["qv"]), args["R"])

    if not ok:
        raises_naming(call, name)
        return
    try:
        Kp, Kd = call()
    except ValueError as err:  # only where the gains overflow float
        assert "overflow" in str(err)
        return
    got = [float(Kp), float(Kd)]
    assert np.all(np.isfinite(got))
    if 1e-6 <= value <= 1e6 or (which == "qv" and value == 0):  # where SciPy's solver is accurate
        want = lqr_reference(args["mass"], args["qx"], args["qv"], args["R"])
        np.testing.assert_allclose(got, want, rtol=1e-6)


KP, KD = 1000.0, 419.6  # eq. 2.9's gains for Table 2.1


@FAST
@given(
    which=st.sampled_from(["e", "e_dot", "com_height", "mass", "Kp", "Kd", "gravity", "xi_lim"]),
    value=st.one_of(hostile_scalar, st.floats(-0.3, 0.3)),
)
@example(which="Kd", value=5000.0)  # over-damped: the closed form does not hold
@example(which="e", value=np.array([0.01, -0.02, 0.03]))
@example(which="e", value=[0.01, -0.02])
@example(which="e_dot", value=0.25)
def test_lqr_peak_and_basin_check_or_match_simulation(which, value):
    args = dict(e=0.02, e_dot=-0.1, com_height=0.8, mass=M, Kp=KP, Kd=KD, gravity=G)
    xi_lim = 0.105
    if which == "xi_lim":
        xi_lim = value
    else:
        args[which] = value
    finite = finite_values(value)
    if which in ("e", "e_dot"):
        ok = finite
    elif which == "xi_lim":
        ok = finite and bool(np.all(real_values(value) >= 0))
    else:
        ok = positive(value)
    names = [which]
    if ok and which in ("mass", "Kp", "Kd"):  # the closed form holds for ζ < 1
        ok = args["Kd"] / (2 * math.sqrt(args["Kp"] * args["mass"])) < 1
        names = ["Kd"]
    peak_args = [args[k] for k in ("e", "e_dot", "com_height", "mass", "Kp", "Kd", "gravity")]
    if not ok:
        raises_naming(lambda: zj.lqr_zmp_peak(*peak_args), *names)
        raises_naming(lambda: zj.in_lqr_basin(*peak_args[:3], xi_lim, *peak_args[3:]), *names)
        return
    try:
        peak = np.asarray(zj.lqr_zmp_peak(*peak_args))
    except ValueError as err:  # only where the magnitudes overflow float
        mag = np.abs(real_values(value))
        assert "overflows" in str(err) and which in str(err), str(err)
        assert np.max(mag) > 1e100 or np.min(mag) < 1e-100, str(err)
        return
    assert np.all(np.isfinite(peak))
    if which in ("e", "e_dot", "com_height", "Kd", "Kp") and np.ndim(value) == 0:
        want = peak_reference(*[float(a) for a in peak_args])
        np.testing.assert_allclose(peak, want, rtol=1e-4, atol=1e-9)
    basin = np.asarray(zj.in_lqr_basin(*peak_args[:3], xi_lim, *peak_args[3:]))
    assert np.array_equal(basin, peak <= xi_lim)


# ----------------------------------------------------------------------------- ZMP limit
@FAST
@given(
    which=st.sampled_from(["com_height", "xi_neg", "xi_pos", "mass", "gravity", "x0"]),
    value=st.one_of(hostile_scalar, st.floats(-0.3, 0.3)),
)
@example(which="x0", value=0.5)  # outside the RoT: was -121.7
@example(which="com_height", value=-1.0)
@example(which="com_height", value=0.0)
@example(which="x0", value=0.05)
@example(which="xi_pos", value=np.array([0.1, 0.2]))
@example(which="x0", value=np.array([[0.0], [0.2]]))
def test_max_single_support_impulse_check_or_closed_form(which, value):
    args = dict(com_height=0.8, xi_neg=-0.105, xi_pos=0.105, mass=M, gravity=G, x0=0.0)
    args[which] = value
    finite = finite_values(value)
    if which in ("com_height", "mass", "gravity"):
        ok = positive(value)
    else:
        ok = finite
        if ok:
            lo, hi, x = (np.asarray(args[k], float) for k in ("xi_neg", "xi_pos", "x0"))
            ok = bool(np.all(lo <= hi) and np.all((lo <= x) & (x <= hi)))
    call = lambda: zj.max_single_support_impulse(**args)  # noqa: E731
    if not ok:
        raises_naming(call, which, "xi_neg", "xi_pos")  # the RoT's order names both
        return
    lo, hi, x = (np.asarray(args[k], float) for k in ("xi_neg", "xi_pos", "x0"))
    with np.errstate(over="ignore"):
        w = np.sqrt(args["gravity"] / args["com_height"])
        want = args["mass"] * w * np.minimum(hi - x, x - lo)
    if not np.all(np.isfinite(want)):
        raises_naming(call, "overflows")
        return
    got = np.asarray(call())
    assert np.all(np.isfinite(got)) and np.all(got >= 0)
    np.testing.assert_allclose(got, want, rtol=1e-12)


@FAST
@given(
    which=st.sampled_from(["x", "x_dot", "com_height", "gravity", "xi_neg"]),
    value=st.one_of(hostile_scalar, st.floats(-0.2, 0.2)),
)
def test_capture_point_and_basin_check_or_closed_form(which, value):
    args = dict(x=0.01, x_dot=0.1, com_height=0.8, gravity=G, xi_neg=-0.105)
    args[which] = value
    finite = finite_values(value)
    ok = positive(value) if which in ("com_height", "gravity") else finite
    if which == "xi_neg" and ok:
        ok = bool(np.all(np.asarray(value, float) <= 0.105))
    cp = lambda: zj.capture_point(args["x"], args["x_dot"], args["com_height"], args["gravity"])  # noqa: E731
    basin = lambda: zj.in_zmp_limit_basin(  # noqa: E731
        args["x"], args["x_dot"], args["com_height"], args["xi_neg"], 0.105, args["gravity"]
    )
    if not ok:
        if which != "xi_neg":
            raises_naming(cp, which)
        raises_naming(basin, which, "xi_pos")
        return
    x, v = np.asarray(args["x"], float), np.asarray(args["x_dot"], float)
    w = math.sqrt(args["gravity"] / args["com_height"])
    with np.errstate(over="ignore"):  # a far CoM: the bounds are ±inf, still ordered
        want_cp = x + v / w
        lo = np.asarray(args["xi_neg"], float)
        want_basin = (v > w * (lo - x)) & (v < w * (0.105 - x))
    if np.all(np.isfinite(want_cp)):
        np.testing.assert_allclose(np.asarray(cp()), want_cp, rtol=1e-12, atol=1e-15)
    else:
        raises_naming(cp, "overflows")
    assert np.array_equal(np.asarray(basin()), want_basin)


# ----------------------------------------------------------------------------- reference pose
@settings(max_examples=10, deadline=None, derandomize=True)
@given(value=st.one_of(hostile_scalar, st.floats(1.03, 1e6)))
@example(value=2.0)
@example(value=1.2)
@example(value=-1.0)
@example(value=0.6)
@example(value=0.85)
@pytest.mark.slow
def test_reference_pose_reaches_its_height_or_says_which_it_can(value):
    reachable = positive(value) and value <= 1.0
    if not reachable:
        msg = raises_naming(lambda: fl.reference_pose(value, fl.DEFAULT), "com_height")
        if positive(value):  # too high: the reachable range, from the model
            assert "reachable: 0 < com_height <= 1.029 m" in msg, msg
        return
    q = fl.reference_pose(value, fl.DEFAULT)
    # forward kinematics of the model: the CoM is where it was asked to be
    np.testing.assert_allclose(np.asarray(fl.com(q, fl.DEFAULT)), [fl.ROT_CENTRE, value], atol=1e-9)


def test_reference_pose_wants_a_robot_and_says_when_its_search_misses():
    raises_naming(lambda: fl.reference_pose(0.7, None), "params")
    raises_naming(lambda: fl.reference_pose(0.7, fl.DEFAULT, com_x=math.nan), "com_x")
    # 0.40 m is within the legs' reach but the grid start + Gauss-Newton end 3 cm off
    msg = raises_naming(lambda: fl.reference_pose(0.4, fl.DEFAULT), "com_height")
    assert "no energy-optimised pose" in msg


# ----------------------------------------------------------------------------- tracing
def test_checks_do_not_break_jit_or_vmap():
    z = jnp.array([0.6, 0.8])
    f = jax.jit(jax.vmap(lambda h: zj.max_single_support_impulse(h, -0.1, 0.1, M, G, 0.0)))
    np.testing.assert_allclose(f(z), M * np.sqrt(G / np.asarray(z)) * 0.1, rtol=1e-12)
    kp, kd = jax.jit(jax.vmap(lambda r: zj.lqr_gains(M, (1.0, 1e-5), r)))(jnp.array([1e-6, 1e-5]))
    assert np.all(np.isfinite(kp)) and np.all(np.isfinite(kd))
    inside = jax.jit(lambda e: zj.in_lqr_basin(e, 0.0, 0.8, 0.105, M, KP, KD, G))(0.01)
    assert bool(inside)
    cp = jax.vmap(zj.capture_point, in_axes=(0, None, None, None))(jnp.zeros(2), 0.1, 0.8, G)
    np.testing.assert_allclose(cp, 0.1 / math.sqrt(G / 0.8))
    # a traced params pytree passes cart_walking's type check without its value checks
    p = zj.cart_walking_params()
    from zmpjax.scenarios.cart_walking import check_params

    jax.jit(lambda q: (check_params(q), q.model.com_height)[1])(p)
