"""The ``zj.four_link`` functions under hostile and valid arguments (issue 31; the table of
every public name: ``tests/test_api_validation_all.py``).

Hostile: a joint vector with NaN/±inf, another shape or type; params of another type or
with a field negative, zero, non-finite or of another shape; p, dt, point outside their
sets: one ValueError/TypeError naming the function and the argument. Huge finite values:
a finite result or one error saying it overflows. Valid: the value of a NumPy
re-derivation of the model from Table 3.1 and the Lagrangian (eq. B.2–B.15): link CoMs
by forward kinematics, their Jacobians written out, M = Σ m_i J_iᵀJ_i + I_i s_i s_iᵀ,
H = Ṁq̇ − ½∂(q̇ᵀMq̇)/∂q + ∂V/∂q with central differences of that M, the ZMP of
eq. 3.2–3.3, RK4 on that dynamics; and the model's own bytes and jaxprs (the facade adds
checks only). Shapes are fixed (the eager path compiles a primitive once per shape);
rk4_step compiles its stage loop on every eager call and runs valid input twice.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_api_hostile import raises_naming

import zmpjax as zj
from zmpjax.models import four_link as model

fl = zj.four_link
P = fl.DEFAULT
SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
FOUR_LINK_FUNCTIONS = [  # reference_pose: tests/test_api_validation.py (item 7)
    n
    for n in fl.__all__
    if callable(getattr(fl, n)) and not isinstance(getattr(fl, n), type) and n != "reference_pose"
]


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


@pytest.mark.slow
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
