"""MPC (zmpjax.control.mpc) and its QP wrapper (zmpjax.control.qp) against independent references."""

import dataclasses
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

from zmpjax.control import mpc, qp
from zmpjax.models import four_link as fl
from zmpjax.models.poses import reference_pose
from zmpjax.scenarios import four_link_max_impulse as mi
from zmpjax.sim import four_link as sim

Q0 = reference_pose(0.7, params=fl.DEFAULT)


def _with(ctrl, **tuning):
    """ctrl with its MPCTuning fields replaced."""
    return dataclasses.replace(ctrl, tuning=dataclasses.replace(ctrl.tuning, **tuning))


# Programs several tests share (XLA compiles, ~5-9 s each, are most of this file's time):
# one batched build of the condensed QP (in_axes 0 for the state and the reference window,
# so that per-sample and common windows go through the same program) and one batched
# linearise → ZOH → Q_N of the default controller.
_build_batch = jax.jit(jax.vmap(mpc.build_qp_tracking, in_axes=(None, 0, 0, 0, 0)))


@jax.jit
@jax.vmap
def _lin_zoh_dare(q, v):
    """(linearise's 6 arrays, discretise's (A_d, B_d, h_d) at T_s, Q_N) per state."""
    ctrl = mpc.MPCController(params=fl.DEFAULT)
    lin = mpc.linearise(q, v, params=fl.DEFAULT)
    zoh = mpc.discretise(*lin[:3], ctrl.ts)
    return lin, zoh, mpc.terminal_weight(ctrl, *zoh[:2])


def _linearisation_state():
    rng = np.random.default_rng(0)
    return Q0 + jnp.asarray(rng.normal(0, 0.05, 4)), jnp.asarray(rng.normal(0, 0.5, 4))


def _expm_states():
    """Pushed states and states of a falling robot (‖A T_s‖₁ to ~10³)."""
    q, v = _sampled_states(12, 7)
    rng = np.random.default_rng(8)
    q = np.concatenate([q, q[:4] + rng.normal(0, 0.6, (4, 4))])
    v = np.concatenate([v, 30.0 * rng.normal(size=(4, 4))])
    return q, v


@pytest.fixture(scope="module")
def zoh_cases():
    """_lin_zoh_dare of the states of three tests in one call: name → (q, v, lin, zoh, Q_N)."""
    sets = {
        "linearisation": tuple(a[None] for a in _linearisation_state()),
        "expm": _expm_states(),
        "dare": _sampled_states(40, 3),
    }
    q = np.concatenate([np.asarray(s[0]) for s in sets.values()])
    v = np.concatenate([np.asarray(s[1]) for s in sets.values()])
    out = _lin_zoh_dare(q, v)
    cases, start = {}, 0
    for name, (qs, vs) in sets.items():
        rows = slice(start, start + qs.shape[0])
        start = rows.stop
        cases[name] = (qs, vs, *jax.tree.map(lambda a, r=rows: np.asarray(a)[r], out))
    return cases


@pytest.mark.slow
def test_linearisation_and_discretisation(zoh_cases):
    q, v, lin, zoh, _ = zoh_cases["linearisation"]
    q, v = q[0], v[0]
    A, B, h, S, T, c = (a[0] for a in lin)
    x0, u0 = np.concatenate([q, v]), np.asarray(fl.gravity_torque(q, params=fl.DEFAULT))

    def f(x, u):
        return np.concatenate([x[4:], fl.forward_dynamics(x[:4], x[4:], u, params=fl.DEFAULT)])

    eps = 1e-6  # central differences, independent of jacfwd
    A_fd = np.stack([(f(x0 + eps * e, u0) - f(x0 - eps * e, u0)) / (2 * eps) for e in np.eye(8)], 1)
    B_fd = np.stack([(f(x0, u0 + eps * e) - f(x0, u0 - eps * e)) / (2 * eps) for e in np.eye(4)], 1)
    np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(A @ x0 + B @ u0 + h, f(x0, u0), atol=1e-9)
    ydd0 = fl.com_acceleration(
        q, v, fl.forward_dynamics(q, v, jnp.asarray(u0), params=fl.DEFAULT), params=fl.DEFAULT
    )[1]
    np.testing.assert_allclose(S @ x0 + T @ u0 + c, ydd0, atol=1e-9)
    # ZOH: x_{k+1} = e^{A Ts} x_k + ∫ e^{A s} ds (B u + h), by SciPy's expm of a bigger block
    Ad, Bd, hd = (a[0] for a in zoh)  # at T_s = 0.02 s
    big = np.zeros((9, 9))
    big[:8, :8], big[:8, 8] = A, B @ u0 + h
    E = scipy.linalg.expm(big * 0.02)
    np.testing.assert_allclose(Ad @ x0 + Bd @ u0 + hd, E[:8, :8] @ x0 + E[:8, 8], rtol=1e-10)
    # one sample of the linear model vs the nonlinear plant (RK4, 1 ms): close for 20 ms
    qn, vn = q, v
    for _ in range(20):
        qn, vn = fl.rk4_step(qn, vn, jnp.asarray(u0), 1e-3, params=fl.DEFAULT)
    np.testing.assert_allclose(Ad @ x0 + Bd @ u0 + hd, np.concatenate([qn, vn]), atol=2e-3)


def _reference_qp(P, q, G, h):
    """Independent reference: SciPy SLSQP for the active set, then a primal active-set
    polish in NumPy (exact KKT solve on the working set; drop the most negative
    multiplier / add the most violated constraint until the KKT conditions hold)."""
    s = 1.0 / np.max(np.abs(P))
    Ps, qs = P * s, q * s
    x0 = np.linalg.solve(Ps, -qs)
    res = scipy.optimize.minimize(
        lambda x: 0.5 * x @ Ps @ x + qs @ x,
        x0,
        jac=lambda x: Ps @ x + qs,
        constraints=[{"type": "ineq", "fun": lambda x: h - G @ x, "jac": lambda x: -G}],
        method="SLSQP",
        options=dict(ftol=1e-12, maxiter=1000),
    )
    # SLSQP only proposes the working set (it may stop early on these ill-conditioned
    # problems); the exact KKT conditions are what the loop below enforces
    tol = 1e-9 * (1 + np.max(np.abs(h)))
    work = list(np.flatnonzero(G @ res.x - h > -1e-6 * (1 + np.max(np.abs(h)))))
    n = P.shape[0]
    for _ in range(200):
        Gw = G[work]
        K = np.block([[Ps, Gw.T], [Gw, np.zeros((len(work), len(work)))]])
        sol = np.linalg.solve(K, np.concatenate([-qs, h[work]]))
        x, lam = sol[:n], sol[n:]
        viol = G @ x - h
        if lam.size and lam.min() < -1e-12:
            work.pop(int(np.argmin(lam)))
        elif viol.max() > tol:
            work.append(int(np.argmax(viol)))
        else:
            return x, len(work)
    raise AssertionError("active-set polish did not converge")


@pytest.mark.slow
def test_qp_matches_scipy_on_sampled_mpc_problems():
    rng = np.random.default_rng(1)
    n = 100
    heights, q_noise = rng.uniform(0.55, 0.85, n), rng.normal(0, 0.03, (n, 4))
    poses, q, v = _pushed(heights, q_noise, rng.uniform(-45, 45, n))
    v = v + rng.normal(0, 0.1, (n, 4))
    ctrl = mpc.MPCController(params=fl.DEFAULT)
    refs = jax.vmap(partial(mpc.standing_reference, ctrl))(poses)  # what build_qp passes
    data = _build_batch(ctrl, q, v, *refs)
    res = jax.jit(jax.vmap(qp.solve))(data.P, data.q, data.G, data.h)
    assert np.all(res.converged)
    n_active, worst = 0, 0.0
    for i in range(n):
        P, qv, G, h = (np.asarray(a[i]) for a in data)
        ref, n_working = _reference_qp(P, qv, G, h)
        x = np.asarray(res.x[i])
        scale = 1.0 + np.max(np.abs(ref))
        worst = max(worst, np.max(np.abs(x - ref)) / scale)
        assert np.max(np.abs(x - ref)) / scale < 1e-5, (i, np.max(np.abs(x - ref)))
        n_active += n_working > 0
    print("problems with an active ZMP constraint:", n_active, "of", n, "worst rel. error", worst)
    assert n_active >= 20  # the sample covers the constrained case


def test_qp_reports_infeasible_problems():
    P, q = jnp.eye(2), jnp.zeros(2)
    G = jnp.array([[1.0, 0.0], [-1.0, 0.0]])
    h = jnp.array([-1.0, -1.0])  # x ≤ −1 and x ≥ 1
    assert not bool(jax.jit(qp.solve)(P, q, G, h).converged)


@pytest.mark.slow
def test_failed_mpc_qp_is_reported_and_not_used():
    # a non-finite state makes the QP data non-finite: the solve must be flagged and the
    # torque fall back to the reference's, never the solver's output
    ctrl = mpc.MPCController(params=fl.DEFAULT)
    q0 = reference_pose(0.7, params=fl.DEFAULT)
    v = jnp.zeros(4).at[1].set(jnp.nan)
    tau, _, info = jax.jit(
        lambda q, v: mpc.step(
            ctrl, mpc.init(ctrl, (q, v)), (q, v), mpc.standing_reference(ctrl, q0)
        )
    )(q0, v)
    assert not bool(info.converged)
    np.testing.assert_allclose(tau, fl.gravity_torque(q0, params=fl.DEFAULT))
    # note: an inset larger than the RoT half-width is *not* infeasible for the linearised
    # rows (they admit m (g + y'') <= 0, a lifted-off foot): the QP has no F_GRF >= 0 row


@jax.jit
def _poses_and_pushes(heights, q_noise, impulses):
    """Reference poses at the CoM heights (n,) [m], q = pose + q_noise (n, 4) [rad], and
    the joint velocities (n, 4) after the impulses (n,) [kg m/s] in pose q."""
    poses = jax.vmap(partial(reference_pose, params=fl.DEFAULT))(heights)
    q = poses + q_noise
    return poses, q, jax.vmap(partial(fl.impulse_velocity, params=fl.DEFAULT))(q, impulses)


def _pushed(heights, q_noise, impulses, size=100):
    """_poses_and_pushes of n ≤ size rows as NumPy arrays, padded to one batch size: one
    compiled program for every test's sample (run eagerly, each n compiled the ~80
    operations of the pose solve again)."""
    n = len(heights)

    def pad(a, fill):
        return np.concatenate([a, np.full((size - n, *np.shape(a)[1:]), fill)])

    out = _poses_and_pushes(pad(heights, 0.7), pad(q_noise, 0.0), pad(impulses, 0.0))
    return tuple(np.asarray(a)[:n] for a in out)


def _sampled_states(n, seed):
    rng = np.random.default_rng(seed)
    heights, q_noise = rng.uniform(0.55, 0.85, n), rng.normal(0, 0.05, (n, 4))
    _poses, q, v = _pushed(heights, q_noise, rng.uniform(-40, 40, n))
    return q, v + rng.normal(0, 0.2, (n, 4))


@pytest.mark.slow
def test_discretisation_is_scipys_expm(zoh_cases):
    """(A_d, B_d, h_d) against SciPy's expm of the unscaled augmented matrix
    [[A, B, h], [0, 0, 0]] T_s, block by block (the affine column is scaled by a power of
    two inside), on pushed states and on states of a falling robot (‖A T_s‖₁ to ~10³)."""
    q, _v, lin, (Ad, Bd, hd), _ = zoh_cases["expm"]  # T_s = 0.02 s
    for i in range(q.shape[0]):
        A, B, h = (np.asarray(a[i]) for a in lin[:3])
        big = np.zeros((13, 13))
        big[:8, :8], big[:8, 8:12], big[:8, 12] = A, B, h
        E = scipy.linalg.expm(big * 0.02)
        for got, ref in [(Ad[i], E[:8, :8]), (Bd[i], E[:8, 8:12]), (hd[i], E[:8, 12])]:
            assert np.max(np.abs(np.asarray(got) - ref)) <= 1e-12 * np.max(np.abs(ref)), i


@pytest.mark.slow
def test_terminal_weight_is_scipys_dare(zoh_cases):
    """Q_N by SDA doublings (stopped once an update is under mpc.DARE_TOL, at most
    mpc.DARE_DOUBLINGS) vs SciPy's Schur-method DARE on the discretised linearisations of
    40 perturbed, pushed states at CoM heights 0.55–0.85 m."""
    t = mpc.MPCController(params=fl.DEFAULT).tuning
    Q = np.diag([t.q_angle] * 4 + [t.q_rate] * 4)
    R = t.r * np.eye(4)
    _q, _v, _lin, (Ad, Bd, _hd), QN = zoh_cases["dare"]
    worst = 0.0
    for i in range(40):
        ref = scipy.linalg.solve_discrete_are(np.asarray(Ad[i]), np.asarray(Bd[i]), Q, R)
        worst = max(worst, np.max(np.abs(np.asarray(QN[i]) - ref)) / np.max(np.abs(ref)))
    assert worst < 1e-10, worst


@jax.jit
def _model(ctrl, q, v):
    return mpc.linearise(q, v, ctrl.params)


_build = jax.jit(mpc.build_qp_tracking)  # ctrl is a pytree: one compile per backend


@jax.jit
def _held_qp(ctrl, q_lin, v_lin, x0, x_refs, u_refs):
    """(P, q, G, h) of the linearisation about (q_lin, v_lin), started from x0 (8,)."""
    lin = mpc.linearisation(ctrl, q_lin, v_lin, powers=True)
    qv, hv = mpc.qp_vectors(ctrl, lin, mpc.free_response(lin, x0), x_refs, u_refs)
    return lin.P, qv, lin.G, hv


def _check_condensed(ctrl, q, v, rng, start=None):
    """The QP about (q, v) against NumPy's step-by-step horizon; with start = (q₀, v₀) the
    QP of that linearisation held and started from (q₀, v₀) (relinearise_every > 1)."""
    N, t = ctrl.horizon, ctrl.tuning
    m_tot, g = float(fl.total_mass(ctrl.params)), float(ctrl.params.gravity)
    x_refs = jnp.asarray(np.concatenate([q, np.zeros(4)]) + rng.normal(0, 0.02, (N, 8)))
    u_refs = jnp.asarray(fl.gravity_torque(q, params=fl.DEFAULT) + rng.normal(0, 1.0, (N, 4)))
    if start is None:
        data = _build(ctrl, q, v, x_refs, u_refs)
        x_start = np.concatenate([q, v])
    else:
        x_start = np.concatenate(start)
        data = _held_qp(ctrl, q, v, x_start, x_refs, u_refs)
    A, B, h, S, T, c = (np.asarray(a) for a in _model(ctrl, q, v))
    Q = np.diag([t.q_angle] * 4 + [t.q_rate] * 4)
    # the ZOH and Q_N by SciPy (expm of the augmented matrix, the Schur-method DARE)
    big = np.zeros((13, 13))
    big[:8, :8], big[:8, 8:12], big[:8, 12] = A, B, h
    E = scipy.linalg.expm(big * ctrl.ts)
    Ad, Bd, hd = E[:8, :8], E[:8, 8:12], E[:8, 12]
    QN = scipy.linalg.solve_discrete_are(Ad, Bd, Q, t.r * np.eye(4)) if t.terminal == 0 else Q
    xr, ur = np.asarray(x_refs), np.asarray(u_refs)
    hi, lo = ctrl.rot_hi - t.zmp_margin, ctrl.rot_lo + t.zmp_margin

    def simulate(U):
        x = x_start.copy()
        J, rows_hi, rows_lo = 0.0, [], []
        for k in range(N):
            u = U[4 * k : 4 * k + 4]
            ydd = S @ x + T @ u + c
            rows_hi.append(u[0] - hi * m_tot * (g + ydd))
            rows_lo.append(-u[0] + lo * m_tot * (g + ydd))
            J += t.r * np.sum((u - ur[k]) ** 2)
            x = Ad @ x + Bd @ u + hd
            e = x - xr[k]
            J += e @ (QN if k == N - 1 else Q) @ e
        return J, np.array(rows_hi + rows_lo)

    P, qv, G, hv = (np.asarray(a) for a in data)
    J0, _ = simulate(np.zeros(4 * N))
    for _ in range(3):
        U = rng.normal(0, 20.0, 4 * N)
        J, rows = simulate(U)
        np.testing.assert_allclose(0.5 * U @ P @ U + qv @ U, J - J0, rtol=1e-9)
        np.testing.assert_allclose(G @ U - hv, rows, rtol=1e-9, atol=1e-9 * np.max(np.abs(hv)))


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["dual", "native"])
def test_condensed_qp_is_the_simulated_cost_and_zmp_rows(backend):
    """½UᵀPU + qᵀU equals J(U) − J(0) of the horizon simulated step by step in NumPy
    (x_{k+1} = A_d x_k + B_d u_k + h_d with SciPy's ZOH, the cost of eq. 3.17 with SciPy's
    DARE as Q_N), and GU − h equals the linearised ZMP rows τ1,k − ξ m (g + S x_k + T u_k + c)
    of the same simulation; random states, references and torque sequences. ``"native"``:
    the condensing kernel (``mpc_native.cc``), also with Q_N = Q."""
    ctrl = _with(mpc.MPCController(params=fl.DEFAULT), qp_backend=backend)
    rng = np.random.default_rng(5)
    for q, v in zip(*_sampled_states(6, 4)):
        _check_condensed(ctrl, q, v, rng)
    if backend == "native":
        q, v = _sampled_states(2, 9)
        _check_condensed(_with(ctrl, terminal="q"), q[0], v[0], rng)


@pytest.mark.slow
def test_native_condensing_equals_the_python_to_rounding():
    """The kernel's (P, q, G, h) against :func:`mpc.build_qp_tracking`'s XLA path, on 100
    sampled states (40 and 60 more: the batch size of the sampled-problem test, whose
    compiled XLA build this test reuses), single (unbatched) and under ``vmap``: within
    1e-12 of each array's largest entry (the order of some sums differs)."""
    ctrl = mpc.MPCController(params=fl.DEFAULT)
    nat = _with(ctrl, qp_backend="native")
    q, v = (np.concatenate(p) for p in zip(_sampled_states(40, 11), _sampled_states(60, 13)))
    rng = np.random.default_rng(12)
    x_refs = jnp.asarray(np.concatenate([q[0], np.zeros(4)]) + rng.normal(0, 0.02, (15, 8)))
    u_refs = jnp.asarray(rng.normal(0, 5.0, (15, 4)))
    windows = [jnp.broadcast_to(a, (100, *a.shape)) for a in (x_refs, u_refs)]
    ref, got = (_build_batch(c, q, v, *windows) for c in (ctrl, nat))
    for name in ref._fields:
        r = np.asarray(getattr(ref, name))
        scale = np.max(np.abs(r), axis=tuple(range(1, r.ndim)), keepdims=True)
        assert np.max(np.abs(np.asarray(getattr(got, name)) - r) / scale) < 1e-12, name
    for i in (0, 17, 39):
        one = _build(nat, q[i], v[i], x_refs, u_refs)
        for name in ref._fields:
            r = np.asarray(getattr(ref, name)[i])
            np.testing.assert_allclose(
                np.asarray(getattr(one, name)), r, rtol=0, atol=1e-12 * np.max(np.abs(r))
            )
    for horizon, ts, terminal in ((2, 0.02, "q"), (37, 0.004, "dare")):  # other shapes
        c = _with(ctrl, horizon=horizon, ts=ts, terminal=terminal)
        xr, ur = mpc.standing_reference(c, q[5])
        r, k = (_build(b, q[5], v[5], xr, ur) for b in (c, _with(c, qp_backend="native")))
        for a, b in zip(r, k):
            np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * np.max(np.abs(np.asarray(a))))


@pytest.mark.slow
def test_held_linearisation_is_the_affine_model_from_the_current_state():
    """relinearise_every > 1: the QP of a linearisation about (q, v), held and started from
    a later state (q₀, v₀) (the free response x̄ + A_d^k (x₀ − x_lin)), is the horizon of
    that affine model simulated from (q₀, v₀) step by step in NumPy (cost and ZMP rows)."""
    ctrl = mpc.MPCController(params=fl.DEFAULT)
    rng = np.random.default_rng(9)
    q, v = _sampled_states(4, 10)
    for i in range(4):
        q0 = np.asarray(q[i]) + rng.normal(0, 0.02, 4)
        v0 = np.asarray(v[i]) + rng.normal(0, 0.3, 4)
        _check_condensed(ctrl, q[i], v[i], rng, start=(q0, v0))


def _quadprog(P, qv, G, h):
    import quadprog

    P, qv, G, h = (np.array(a, dtype=float) for a in (P, qv, G, h))  # writable copies
    return quadprog.solve_qp(P, -qv, -G.T, -h, 0)[0]


@pytest.mark.slow
def test_relinearise_every_holds_the_linearisation_for_k_samples():
    """A 30 kg m/s push, 9 samples with relinearise_every 1 and 3: each torque is the first
    input of the QP built by hand (linearised every sample, or at samples 0, 3, 6 and held,
    then started from the sample's state), solved by quadprog, on the rollout's own states;
    k = 1 is today's controller and k = 3 differs from it on held samples only."""
    q_pose = reference_pose(0.7, params=fl.DEFAULT)
    x_refs, u_refs = mpc.standing_reference(mpc.MPCController(params=fl.DEFAULT), q_pose)
    v0 = fl.impulse_velocity(q_pose, 30.0, params=fl.DEFAULT)
    n = 9
    # the hand-built QP does not read relinearise_every (a static field, one compile per
    # value): built with the default controller's, the same QP in one program for every k
    by_hand = mpc.MPCController(params=fl.DEFAULT)
    for k in (1, 3):
        ctrl = mpc.MPCController(mpc.MPCTuning(relinearise_every=k), params=fl.DEFAULT)
        run = jax.jit(
            lambda v, ctrl=ctrl: sim.rollout(
                sim.CONTROLLERS["mpc"],
                ctrl,
                (q_pose, v),
                sim.constant((x_refs, u_refs)),
                n,
                20,
                1e-3,
                record=True,
                params=fl.DEFAULT,
            )
        )(v0)
        assert bool(run.converged)
        qs, vs, taus = (np.asarray(a[::20]) for a in (run.trace.q, run.trace.q_dot, run.trace.tau))
        for i in range(n):
            j = i - i % k  # the sample whose state was the linearisation point
            x_i = jnp.concatenate([qs[i], vs[i]])
            P, qv, G, hv = (
                np.asarray(a) for a in _held_qp(by_hand, qs[j], vs[j], x_i, x_refs, u_refs)
            )
            u = _quadprog(P, qv, G, hv)
            np.testing.assert_allclose(taus[i], u[:4], rtol=1e-6, atol=1e-6 * np.abs(u).max())
            if k == 3 and i % k:  # a held sample is not the re-linearised QP
                fresh = _held_qp(by_hand, qs[i], vs[i], x_i, x_refs, u_refs)[0]
                assert np.max(np.abs(np.asarray(fresh) - P)) > 1e-9 * np.abs(P).max()


@pytest.mark.slow
def test_held_linearisation_is_a_branch_under_vmap():
    """The sample counter is unbatched, so vmapped the re-linearisation stays a ``cond``
    (skipped on held samples), not a select that computes both branches."""
    ctrl = mpc.MPCController(mpc.MPCTuning(relinearise_every=4), params=fl.DEFAULT)
    ref = mpc.standing_reference(ctrl, Q0)

    def one(v, solves):
        state = mpc.init(ctrl, (Q0, v))._replace(solves=solves)
        return mpc.step(ctrl, state, (Q0, v), ref)[0]

    def top_level_cond(jaxpr):  # the solver's loops hold conds of their own, deeper down
        return any(e.primitive.name == "cond" for e in jaxpr.jaxpr.eqns)

    v = jnp.zeros((8, 4))
    assert top_level_cond(jax.make_jaxpr(jax.vmap(one, in_axes=(0, None)))(v, 5))
    # the check can fail: a batched counter makes the branch a select of both
    assert not top_level_cond(jax.make_jaxpr(jax.vmap(one))(v, jnp.arange(8)))


@pytest.mark.slow
def test_horizon_and_sample_time_are_tuning_parameters():
    """mpc_horizon / mpc_ts (issue 17's screen): the controller reads N and T_s from its
    tuning, and a T_s that the RK4 step does not divide is refused with its column named."""

    ctrl = mpc.MPCController(mpc.MPCTuning(horizon=20, ts=0.04), params=fl.DEFAULT)
    assert ctrl.horizon == 20 and ctrl.ts == 0.04
    assert mpc.init(ctrl, (Q0, jnp.zeros(4))).lam.shape == (40,)
    # the shapes are fixed when build_qp is traced: eval_shape traces it (as jit would) and
    # skips the ~12 CPU-s of running its ~400 operations one by one
    data = jax.eval_shape(partial(mpc.build_qp, ctrl), Q0, jnp.zeros(4), Q0)
    assert data.P.shape == (80, 80) and data.G.shape == (40, 80)
    cols = mi.SCENARIO.columns(dict(controller="mpc", mpc_ts=0.04, mpc_horizon=20), n=1)
    st = mi.static_sizes(cols)
    assert st["mpc_substeps"] == 40 and st["mpc_horizon"] == 20 and st["n_steps"] % 40 == 0
    bad = mi.SCENARIO.columns(dict(controller="mpc", mpc_ts=0.0215), n=1)
    with pytest.raises(ValueError, match="mpc_ts"):
        mi.static_sizes(bad)
