"""Four-link robot (issue 5): dynamics vs SymPy and MuJoCo, physics checks, poses, scenarios."""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.models import four_link as fl
from zmpjax.models import poses as ps
from zmpjax.models.four_link_lagrangian import lagrangian_dynamics
from zmpjax.scenarios import four_link_impulse as imp
from zmpjax.scenarios import four_link_tracking as trk
from zmpjax.sim.four_link import PoseOffset

P = fl.DEFAULT
M_ = np.asarray(P.mass)
J_ = np.asarray(P.inertia)
L_ = np.asarray(P.length)
LC = np.asarray(P.com)
G = 9.81
reference_pose = jax.jit(ps.reference_pose)
make_mapping = jax.jit(ps.make_mapping)


def _states(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, (n, 4)), rng.uniform(-3.0, 3.0, (n, 4))


def _rel(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(np.asarray(b)))


# ----------------------------------------------------------------------------- references


@pytest.fixture(scope="module")
def sympy_dynamics():
    """M(q), H(q, q̇) from a SymPy Lagrange derivation written from eq. B.6–B.15 (typo fixed)."""
    sp = pytest.importorskip("sympy")
    q = sp.symbols("q1:5")
    qd = sp.symbols("qd1:5")
    phi = [sum(q[: i + 1]) for i in range(4)]
    T = 0
    V = 0
    for i in range(4):
        x = sum(-L_[k] * sp.sin(phi[k]) for k in range(i)) - LC[i] * sp.sin(phi[i])
        y = sum(L_[k] * sp.cos(phi[k]) for k in range(i)) + LC[i] * sp.cos(phi[i])
        vx = sum(sp.diff(x, q[j]) * qd[j] for j in range(4))
        vy = sum(sp.diff(y, q[j]) * qd[j] for j in range(4))
        w = sum(qd[: i + 1])
        T += sp.Rational(1, 2) * M_[i] * (vx**2 + vy**2) + sp.Rational(1, 2) * J_[i] * w**2
        V += M_[i] * G * y
    Lag = T - V
    dL = [sp.diff(Lag, v) for v in qd]
    M = sp.Matrix(4, 4, lambda i, j: sp.diff(dL[i], qd[j]))
    H = sp.Matrix(
        [sum(sp.diff(dL[i], q[j]) * qd[j] for j in range(4)) - sp.diff(Lag, q[i]) for i in range(4)]
    )
    fM = sp.lambdify([q, qd], M, "numpy")
    fH = sp.lambdify([q, qd], H, "numpy")
    return lambda a, b: (np.asarray(fM(a, b), float), np.asarray(fH(a, b), float).ravel())


MJCF = """
<mujoco>
  <option gravity="0 0 -9.81" timestep="0.001" integrator="RK4"/>
  <worldbody>
    <body name="shank">
      <joint name="ankle" type="hinge" axis="0 -1 0"/>
      <inertial pos="0 0 {lc0}" mass="{m0}" diaginertia="{J0} {J0} {J0}"/>
      <body name="thigh" pos="0 0 {L0}">
        <joint name="knee" type="hinge" axis="0 -1 0"/>
        <inertial pos="0 0 {lc1}" mass="{m1}" diaginertia="{J1} {J1} {J1}"/>
        <body name="torso" pos="0 0 {L1}">
          <joint name="hip" type="hinge" axis="0 -1 0"/>
          <inertial pos="0 0 {lc2}" mass="{m2}" diaginertia="{J2} {J2} {J2}"/>
          <body name="arms" pos="0 0 {L2}">
            <joint name="shoulder" type="hinge" axis="0 -1 0"/>
            <inertial pos="0 0 {lc3}" mass="{m3}" diaginertia="{J3} {J3} {J3}"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="ankle"/><motor joint="knee"/><motor joint="hip"/><motor joint="shoulder"/>
  </actuator>
</mujoco>
"""


def mujoco_model():
    """MuJoCo model of the same robot: hinge axis −y so positive angles tilt z towards −x."""
    mujoco = pytest.importorskip("mujoco")
    fmt = {}
    for i in range(4):
        fmt.update({f"m{i}": M_[i], f"J{i}": J_[i], f"L{i}": L_[i], f"lc{i}": LC[i]})
    model = mujoco.MjModel.from_xml_string(MJCF.format(**fmt))
    return mujoco, model


# ----------------------------------------------------------------------------- dynamics


def test_mass_matrix_and_bias_match_sympy_and_autodiff(sympy_dynamics):
    qs, vs = _states(20)
    Mb = jax.jit(jax.vmap(functools.partial(fl.mass_matrix, params=fl.DEFAULT)))(qs)
    Hb = jax.jit(jax.vmap(functools.partial(fl.bias, params=fl.DEFAULT)))(qs, vs)
    Ma, Ha = jax.jit(jax.vmap(functools.partial(lagrangian_dynamics, params=fl.DEFAULT)))(qs, vs)
    for i, (q, v) in enumerate(zip(qs, vs)):
        Ms, Hs = sympy_dynamics(q, v)
        assert _rel(Mb[i], Ms) < 1e-9
        assert _rel(Hb[i], Hs) < 1e-9
        assert _rel(Ma[i], Ms) < 1e-9 and _rel(Ha[i], Hs) < 1e-9
        np.testing.assert_allclose(Mb[i], np.asarray(Mb[i]).T, rtol=0, atol=1e-12)
        assert np.min(np.linalg.eigvalsh(np.asarray(Mb[i]))) > 0


def test_mass_matrix_and_bias_match_mujoco():
    mujoco, model = mujoco_model()
    data = mujoco.MjData(model)
    qs, vs = _states(20, seed=1)
    Mb, Hb, cb, rb = jax.jit(
        jax.vmap(
            lambda q, v: (
                fl.mass_matrix(q, params=fl.DEFAULT),
                fl.bias(q, v, params=fl.DEFAULT),
                fl.com(q, params=fl.DEFAULT),
                fl.link_coms(q, params=fl.DEFAULT),
            )
        )
    )(qs, vs)
    for i, (q, v) in enumerate(zip(qs, vs)):
        data.qpos[:] = q
        data.qvel[:] = v
        mujoco.mj_forward(model, data)
        Mm = np.zeros((4, 4))
        try:  # MuJoCo >= 3.3: mj_fullM(m, d, dst); before: mj_fullM(m, dst, d.qM)
            mujoco.mj_fullM(model, data, Mm)
        except TypeError:
            mujoco.mj_fullM(model, Mm, data.qM)
        assert _rel(Mb[i], Mm) < 1e-9
        assert _rel(Hb[i], data.qfrc_bias) < 1e-9
        # CoM and torso CoM positions ((x, z) in MuJoCo = (x, y) here)
        np.testing.assert_allclose(cb[i], data.subtree_com[1][[0, 2]], atol=1e-12)
        np.testing.assert_allclose(rb[i][2], data.xipos[3][[0, 2]], atol=1e-12)


def test_forward_dynamics_and_vmap():
    qs, vs = _states(8, seed=2)
    tau = np.random.default_rng(3).normal(0, 50, (8, 4))
    qdd = jax.vmap(functools.partial(fl.forward_dynamics, params=fl.DEFAULT))(qs, vs, tau)
    for i in range(8):
        M = np.asarray(fl.mass_matrix(jnp.asarray(qs[i]), params=fl.DEFAULT))
        H = np.asarray(fl.bias(jnp.asarray(qs[i]), jnp.asarray(vs[i]), params=fl.DEFAULT))
        np.testing.assert_allclose(qdd[i], np.linalg.solve(M, tau[i] - H), rtol=1e-10, atol=1e-9)


@jax.jit
def _com_kinematics(q, v, a):
    """(model, nested-jvp reference) pairs for CoM velocity, acceleration and ankle momentum."""
    # velocity and acceleration of q(t) = q + v t + a t²/2 at t = 0 by nested jvp
    path = lambda t: fl.com(q + v * t + 0.5 * a * t**2, params=fl.DEFAULT)  # noqa: E731
    vel = jax.jvp(path, (0.0,), (1.0,))[1]
    acc = jax.jvp(lambda t: jax.jvp(path, (t,), (1.0,))[1], (0.0,), (1.0,))[1]
    # angular momentum about the ankle from the link CoM velocities
    r = fl.link_coms(q, params=fl.DEFAULT)
    rv = jax.jvp(functools.partial(fl.link_coms, params=fl.DEFAULT), (q,), (v,))[1]
    L = jnp.sum(P.mass * (r[:, 0] * rv[:, 1] - r[:, 1] * rv[:, 0])) + jnp.sum(
        P.inertia * jnp.cumsum(v)
    )
    return (
        (fl.com_velocity(q, v, params=fl.DEFAULT), vel),
        (fl.com_acceleration(q, v, a, params=fl.DEFAULT), acc),
        (fl.ankle_angular_momentum(q, v, params=fl.DEFAULT), L),
    )


def test_com_kinematics_and_angular_momentum():
    qs, vs = _states(5, seed=4)
    rng = np.random.default_rng(5)
    for q, v in zip(jnp.asarray(qs), jnp.asarray(vs)):
        a = jnp.asarray(rng.normal(size=4))
        (v_model, v_ref), (a_model, a_ref), (L_model, L_ref) = _com_kinematics(q, v, a)
        np.testing.assert_allclose(v_model, v_ref, atol=1e-12)
        np.testing.assert_allclose(a_model, a_ref, atol=1e-10)
        np.testing.assert_allclose(L_model, L_ref, rtol=1e-12)


def test_ankle_momentum_rate_equals_ankle_torque_minus_gravity_moment():
    """L̇ = τ1 − m g x_CoM: checked by central differences along an RK4 trajectory."""
    q, v = jnp.asarray(_states(1, seed=6)[0][0]), jnp.asarray(_states(1, seed=6)[1][0])
    tau = jnp.array([30.0, -20.0, 10.0, 5.0])
    dt = 1e-4
    qm, vm = fl.rk4_step(q, v, tau, -dt, params=fl.DEFAULT)
    qp, vp = fl.rk4_step(q, v, tau, dt, params=fl.DEFAULT)
    Ldot = (
        fl.ankle_angular_momentum(qp, vp, params=fl.DEFAULT)
        - fl.ankle_angular_momentum(qm, vm, params=fl.DEFAULT)
    ) / (2 * dt)
    expected = tau[0] - fl.total_mass(params=fl.DEFAULT) * G * fl.com(q, params=fl.DEFAULT)[0]
    np.testing.assert_allclose(Ldot, expected, rtol=1e-6)


@jax.jit
def _energies(q0, v0, params, dt):
    """Total energy at 2000 unforced RK4 steps of dt (one compilation for every dt)."""

    def body(s, _):
        return fl.rk4_step(*s, jnp.zeros(4), dt, params), s

    _, traj = jax.lax.scan(body, (q0, v0), None, length=2000)
    return jax.vmap(lambda qq, vv: sum(fl.energy(qq, vv, params)))(*traj)


def _energy_drift(q0, v0, params, dt):
    """Largest |E(t) − E(0)| / |E(0)| over 2 s of unforced RK4 at step dt (1 or 2 ms)."""
    e = np.asarray(_energies(q0, v0, params, dt))
    e = e[: round(2.0 / dt)]
    return float(np.max(np.abs(e - e[0])) / abs(e[0]))


def test_energy_conservation():
    q0 = jnp.array([0.2, -0.4, 0.3, 0.5])
    v0 = jnp.array([1.0, -2.0, 1.5, 2.0])
    no_g = dataclasses.replace(P, gravity=jnp.asarray(0.0))
    d1 = _energy_drift(q0, v0, no_g, 2e-3)
    d2 = _energy_drift(q0, v0, no_g, 1e-3)
    print(f"kinetic energy drift over 2 s (g = 0): {d1:.2e} (2 ms), {d2:.2e} (1 ms)")
    assert d2 < 1e-9
    assert d1 / d2 > 8  # RK4: error ~ dt⁴ (ratio 16), not dt or dt²
    # with gravity: hanging (stable) swing, and the falling inverted robot
    dh = _energy_drift(jnp.array([np.pi - 0.4, 0.3, -0.2, 0.4]), v0, P, 1e-3)
    df = _energy_drift(jnp.array([0.05, 0.1, -0.1, 0.2]), jnp.zeros(4), P, 1e-3)
    print(f"total energy drift over 2 s with gravity (1 ms): hanging {dh:.2e}, falling {df:.2e}")
    assert dh < 1e-8
    assert df < 1e-4  # the fall ends in a fast tumble (|q̇| ~ 10 rad/s)


def test_static_holding_torque_puts_zmp_at_com():
    qs, _ = _states(10, seed=7)
    for q in jnp.asarray(qs * 0.5):
        tau = fl.gravity_torque(q, params=fl.DEFAULT)
        xi = fl.zmp(q, jnp.zeros(4), tau, params=fl.DEFAULT)
        np.testing.assert_allclose(xi, fl.com(q, params=fl.DEFAULT)[0], atol=1e-12)
        np.testing.assert_allclose(
            fl.forward_dynamics(q, jnp.zeros(4), tau, params=fl.DEFAULT), 0.0, atol=1e-10
        )


def test_ground_reaction_matches_mujoco_ankle_force():
    """F_GRF = m (g + ÿ_CoM) equals the vertical world→shank force of MuJoCo (cfrc_int)."""
    mujoco, model = mujoco_model()
    data = mujoco.MjData(model)
    qs, vs = _states(5, seed=8)
    tau = np.random.default_rng(9).normal(0, 40, (5, 4))
    for q, v, t in zip(qs, vs, tau):
        data.qpos[:], data.qvel[:], data.ctrl[:] = q, v, t
        mujoco.mj_forward(model, data)
        mujoco.mj_rnePostConstraint(model, data)
        f_world = data.cfrc_int[1][3:]  # force on the shank from the world [fx, fy, fz]
        F = fl.ground_reaction(jnp.asarray(q), jnp.asarray(v), jnp.asarray(t), params=fl.DEFAULT)
        np.testing.assert_allclose(F, f_world[2], rtol=1e-9)


JACOBIANS = {"torso": fl.torso_jacobian, "com": fl.com_jacobian}


@functools.partial(jax.jit, static_argnames="point")
def _short_force(q, p, eps, point="torso"):
    """q̇ after a force p/ε at ``point`` for ε [s], 20 RK4 steps (one compilation per point)."""
    dt = eps / 20

    def body(s, _):
        qq, vv = s
        force = JACOBIANS[point](qq, fl.DEFAULT)[0] * (p / eps)
        return fl.rk4_step(qq, vv, force, dt, params=fl.DEFAULT), None

    (_q1, v1), _ = jax.lax.scan(body, (q, jnp.zeros(4)), None, length=20)
    return v1


@functools.partial(jax.jit, static_argnames="point")
def _impulse_terms(q, p, point):
    """Δq̇ of impulse p at ``point`` of pose q, the height y of the point, the ankle angular
    momentum and kinetic energy after it, the point's x velocity (one compile per point;
    run eagerly, ~20 operations compiled one by one)."""
    dv = fl.impulse_velocity(q, p, point=point, params=fl.DEFAULT)
    y = fl.link_coms(q, fl.DEFAULT)[2, 1] if point == "torso" else fl.com(q, fl.DEFAULT)[1]
    L = fl.ankle_angular_momentum(q, dv, params=fl.DEFAULT)
    T, _ = fl.energy(q, dv, params=fl.DEFAULT)
    return dv, y, L, T, (JACOBIANS[point](q, fl.DEFAULT) @ dv)[0]


@pytest.mark.parametrize("point", fl.IMPULSE_POINTS)
@pytest.mark.slow
def test_impulse_map(point):
    q = reference_pose(0.7, params=fl.DEFAULT)
    p = 20.0
    dv, y, L, T, vx = _impulse_terms(q, p, point)
    # angular momentum about the ankle changes by the moment of the impulse: −y p at the
    # height y of the point hit (the torso CoM, or the whole-body CoM: a point-mass push)
    np.testing.assert_allclose(L, -y * p, rtol=1e-12)
    # kinetic energy from rest = ½ p (velocity of the point)_x
    np.testing.assert_allclose(T, 0.5 * p * vx, rtol=1e-12)
    # finite-time integration of a short, large force F = p/ε at the point
    errors = [_rel(_short_force(q, p, eps, point), dv) for eps in (1e-3, 1e-4)]
    print(
        f"impulse map ({point}) vs short force: rel. error {errors[0]:.2e} (1 ms), "
        f"{errors[1]:.2e} (0.1 ms)"
    )
    assert errors[1] < 1e-2
    assert errors[0] / errors[1] > 5  # converges like O(ε)
    with pytest.raises(ValueError, match="impulse point"):
        fl.impulse_velocity(q, p, point="hip", params=fl.DEFAULT)


# ----------------------------------------------------------------------------- poses


@pytest.mark.parametrize("yc", [0.55, 0.7, 0.85])
def test_reference_pose_is_constrained_minimum(yc):
    q = reference_pose(yc, params=fl.DEFAULT)
    np.testing.assert_allclose(fl.com(q, params=fl.DEFAULT), [fl.ROT_CENTRE, yc], atol=1e-10)
    # no feasible neighbour on the constraint manifold has lower cost
    phi = fl.absolute_angles(q)
    cost0 = float(jnp.sum(fl.gravity_torque(q, params=fl.DEFAULT) ** 2))
    for d3, d4 in [(1e-3, 0), (-1e-3, 0), (0, 1e-3), (0, -1e-3), (1e-3, 1e-3)]:
        qn = ps.leg_ik(fl.ROT_CENTRE, yc, phi[2] + d3, phi[3] + d4, params=fl.DEFAULT)
        np.testing.assert_allclose(fl.com(qn, params=fl.DEFAULT), [fl.ROT_CENTRE, yc], atol=1e-10)
        assert float(jnp.sum(fl.gravity_torque(qn, params=fl.DEFAULT) ** 2)) >= cost0 - 1e-6
    assert q[1] > 0  # knee bent forward


@jax.jit
def _mapped_path(m, xs):
    """Along the CoM path xs (ẋ 0.3 m/s, ẍ −0.7 m/s²) of mapping m: q̇, the CoM of q, and
    ∂q/∂x by autodiff; one compile for every mapping (run eagerly, its ~60 operations
    compiled one by one: 62 compiles, 10.4 CPU-s in CI)."""
    q, dq, _ddq = jax.vmap(lambda x: ps.map_com(m, x, 0.3, -0.7))(xs)
    c = jax.vmap(functools.partial(fl.com, params=fl.DEFAULT))(q)
    dq_ad = jax.vmap(jax.jacfwd(lambda x: ps.map_com(m, x)[0]))(xs)
    return dq, c, dq_ad


@pytest.mark.parametrize("yc", [0.55, 0.7, 0.85])
@pytest.mark.parametrize("counter", [False, True])
@pytest.mark.slow
def test_mapping_keeps_com_height(yc, counter):
    m = make_mapping(yc, jnp.asarray(counter), params=fl.DEFAULT)
    for x, pose in zip((*fl.ROT, fl.ROT_CENTRE), (m.poses[0], m.poses[2], m.poses[1])):
        np.testing.assert_allclose(fl.com(pose, params=fl.DEFAULT), [x, yc], atol=1e-9)
    xs = jnp.linspace(fl.ROT[0], fl.ROT[1], 201)
    dq, c, dq_ad = _mapped_path(m, xs)
    assert float(jnp.max(jnp.abs(c[:, 1] - yc))) < 0.01
    assert float(jnp.max(jnp.abs(c[:, 0] - xs))) < 0.005
    # chain rule derivatives vs autodiff of the mapping
    np.testing.assert_allclose(dq, 0.3 * dq_ad, atol=1e-10)
    if counter:  # counter-rotating: upper body turns against the shank
        dphi = fl.absolute_angles(m.poses[2]) - fl.absolute_angles(m.poses[0])
        assert dphi[0] * dphi[2] < 0 and dphi[0] * dphi[3] < 0
    else:
        np.testing.assert_allclose(
            fl.absolute_angles(m.poses)[:, 2:],
            fl.absolute_angles(m.poses[1])[2:][None].repeat(3, 0),
            atol=1e-9,
        )


@pytest.mark.slow
def test_counter_rotation_cancels_centroidal_momentum():
    q = reference_pose(0.7, params=fl.DEFAULT)
    kappa = ps.counter_rotation_gain(q, params=fl.DEFAULT)
    # one compilation for both κ: the pose family's tangent d q / d x_CoM at the centre
    tangent = jax.jit(jax.jacfwd(functools.partial(ps.limit_pose, params=fl.DEFAULT)))
    x = jnp.asarray(fl.ROT_CENTRE)
    k_counter = fl.centroidal_angular_momentum(q, tangent(x, q, kappa), params=fl.DEFAULT)
    assert abs(float(k_counter)) < 1e-8
    k_constant = fl.centroidal_angular_momentum(
        q, tangent(x, q, jnp.zeros_like(kappa)), params=fl.DEFAULT
    )
    assert abs(float(k_constant)) > 1.0


# ----------------------------------------------------------------------------- scenarios


def _batch(scenario_module, overrides, n):
    cols = scenario_module.SCENARIO.columns(overrides, n=n)
    static = scenario_module.static_sizes(cols)
    return cols, scenario_module.make_params(cols, static)


def _unbatch(params, i):
    return jax.tree_util.tree_map(lambda a: a[i], params)


def _value_and_grad(run, metric):
    """(p, pose_offset) → ((metric, all metrics), ∂metric/∂pose_offset), all metrics from
    the same forward pass: one compiled function per scenario serves the per-configuration
    runs, the gradient and the finite differences."""

    def f(p, offset):
        out = run(dataclasses.replace(p, pose=PoseOffset.of(offset)))
        return out[metric], out

    return jax.jit(jax.value_and_grad(f, argnums=1, has_aux=True))


IMPULSE_BATCH = {
    "impulse": np.array([0.0, 4.0, -6.0, 12.0]),
    "com_height": np.array([0.7, 0.6, 0.8, 0.7]),
    "sim_time": 1.0,
}
TRACKING_BATCH = {
    "mapping": np.array(["constant", "counter", "counter"]),
    "com_height": np.array([0.7, 0.7, 0.8]),
}


@pytest.fixture(scope="module")
def scenarios():
    """Per scenario: (batch, compiled jit(vmap(run)), compiled value-and-grad of one config).

    The four compilations dominate this module's time and XLA compiles each on one thread
    without holding the GIL, so they are traced here and compiled in two threads. (Starting
    them in the background while the other tests run was slower on 2 shared cores: the
    eager tests starve.)"""
    from concurrent.futures import ThreadPoolExecutor

    specs = {
        "impulse": (imp, IMPULSE_BATCH, 4, imp.four_link_impulse, "zmp_margin"),
        "tracking": (trk, TRACKING_BATCH, 3, trk.four_link_tracking, "zmp_max_dev"),
    }
    lowered, batches = {}, {}
    for name, (module, overrides, n, run, metric) in specs.items():
        _cols, batch = _batch(module, overrides, n)
        p1 = _unbatch(batch, 1)
        batches[name] = batch
        lowered[name, "vmap"] = jax.jit(jax.vmap(run)).lower(batch)
        lowered[name, "single"] = _value_and_grad(run, metric).lower(p1, p1.pose.vector())
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = {k: pool.submit(low.compile) for k, low in lowered.items()}
        compiled = {k: f.result() for k, f in futures.items()}
    return {
        name: (batches[name], compiled[name, "vmap"], compiled[name, "single"]) for name in specs
    }


def _check_vmap_equals_single(out, single, batch, n):
    """vmap(run)(batch)[i] == run(batch[i]) for every metric; returns the single runs."""
    ones = []
    for i in range(n):
        p = _unbatch(batch, i)
        (_, one), _ = single(p, p.pose.vector())
        for k in one:
            np.testing.assert_allclose(out[k][i], one[k], rtol=1e-10, atol=1e-12, err_msg=k)
        ones.append(one)
    return ones


@pytest.mark.slow
def test_impulse_scenario_vmap_and_grads(scenarios):
    batch, vmapped, single = scenarios["impulse"]
    out = vmapped(batch)
    _check_vmap_equals_single(out, single, batch, 4)
    assert bool(out["stable"][0]) and bool(out["stable"][1]) and not bool(out["stable"][3])
    assert float(out["failure_time"][3]) < 1.0 and np.isinf(float(out["failure_time"][0]))

    p1 = _unbatch(batch, 1)
    (_, _), g = single(p1, jnp.zeros(4))
    assert np.all(np.isfinite(g)) and np.any(g != 0)
    h = 1e-6

    def margin(offset):
        return single(p1, offset)[0][0]

    fd = [(margin(jnp.eye(4)[j] * h) - margin(-jnp.eye(4)[j] * h)) / (2 * h) for j in range(4)]
    np.testing.assert_allclose(g, fd, rtol=1e-3, atol=1e-6)


@pytest.mark.slow
def test_tracking_scenario_vmap_variants_and_grads(scenarios):
    batch, vmapped, single = scenarios["tracking"]
    out = vmapped(batch)
    _check_vmap_equals_single(out, single, batch, 3)
    c, r = {k: float(v[0]) for k, v in out.items()}, {k: float(v[1]) for k, v in out.items()}
    print("constant:", c)
    print("counter:", r)
    assert c["stable"] and r["stable"]
    # MFC tracks the Kajita CoM; the ZMP follows the planned ZMP closely
    assert c["com_rms_error"] < 2e-3 and r["com_rms_error"] < 2e-3
    # ... and its joint reference to microns: what remains is the mapping's own CoM error
    # (the triangle inequality links the three RMS errors)
    for m in (c, r):
        assert m["com_rms_error_mapped"] < 0.05 * m["mapping_rms_error"]
        assert abs(m["com_rms_error"] - m["mapping_rms_error"]) <= m["com_rms_error_mapped"] + 1e-12
    assert c["zmp_max_dev"] < 0.01 and r["zmp_max_dev"] < 0.01
    # thesis Fig. 3.6: counter rotation -> smaller ZMP peaks, larger counter angular momentum
    assert r["zmp_max_dev"] < c["zmp_max_dev"]
    assert r["zmp_overshoot"] < c["zmp_overshoot"]
    assert r["counter_momentum"] > c["counter_momentum"]
    assert r["peak_ankle_momentum"] < c["peak_ankle_momentum"]

    (_, _), g = single(_unbatch(batch, 1), jnp.zeros(4))
    assert np.all(np.isfinite(g)) and np.any(g != 0)
