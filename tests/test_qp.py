"""The dual active-set QP solver (zmpjax.control.qp) against quadprog (Goldfarb–Idnani, C),
its answer polished to the KKT conditions by an exact solve on quadprog's active set.

Sampled problems: >= 1,000 QPs from four-link MPC rollouts (pushes 0–40 kg m/s both ways,
CoM heights 0.55–0.85 m) and >= 1,000 from ZMP-limited generator runs (active and
inactive bounds); constructed ones: degenerate (duplicated and redundant rows, zero
rows), infeasible, not convex. Also: warm start = cold start, vmap = per problem, no
recompilation on a second call, and the qpax backend on the same problems. Every check of
the dual algorithm runs for both of its implementations, ``"dual"`` (XLA operations) and
``"native"`` (the compiled FFI kernel), against the same references.
"""

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import quadprog

from zmpjax.batching import tiled_vmap
from zmpjax.control import mpc, qp
from zmpjax.control import predictive as pr
from zmpjax.models import four_link as fl
from zmpjax.models.poses import reference_pose

N_RUNS, N_SAMPLES, SUBSTEPS = 12, 100, 4  # 12 rollouts of 2 s at T_s = 0.02 s
DUAL_BACKENDS = ("dual", "native")


def reference(P, q, G, h):
    """quadprog's minimiser, then the equality-constrained KKT system on its active set
    solved exactly (kept when it is feasible with λ ≥ 0, else quadprog's own answer)."""
    P, q, G, h = (np.array(a, float) for a in (P, q, G, h))
    x, _f, _xu, _it, _lam, act = quadprog.solve_qp(P, -q, -G.T, -h, 0)
    act = np.sort(act[act > 0] - 1)
    if act.size:
        Ga = G[act]
        n, m = P.shape[0], act.size
        K = np.block([[P, Ga.T], [Ga, np.zeros((m, m))]])
        sol = np.linalg.lstsq(K, np.concatenate([-q, h[act]]), rcond=None)[0]
        xp, lp = sol[:n], sol[n:]
        if np.max(G @ xp - h) <= 1e-12 * (1 + np.max(np.abs(h))) and np.all(lp >= -1e-12):
            x = xp
    return x


@functools.cache
def _batch_solver(backend):
    """The jitted tiled solve of one backend, made once: every test's batch of the same
    shapes reuses its compiled program instead of tracing and compiling it again."""
    return jax.jit(tiled_vmap(lambda a: qp.solve(*a, backend=backend), 16))


def batch_solve(*args, backend="dual"):
    """qp.solve vmapped tile by tile (16 problems per tile stay in cache)."""
    return _batch_solver(backend)(args)


@pytest.fixture(scope="module")
def cold_solve():
    """batch_solve of a sampled case ("mpc", "generator") from λ₀ = 0, computed once per
    case and backend for the tests that read it. λ₀ = 0 is the cold start of both
    implementations (dual: no λ₀ > 0, so the cold active set; native: a λ₀ of None is
    zeros), passed explicitly so that the cold and the warm solves of a case are one
    compiled program."""
    solved = {}

    def cold(name, args, backend):
        if (name, backend) not in solved:
            lam0 = jnp.zeros(args[2].shape[:2])  # (problems, rows of G)
            solved[name, backend] = batch_solve(*args, lam0, backend=backend)
        return solved[name, backend]

    return cold


def one_solver(backend):
    """qp.solve of one problem, jitted (``"native"``: the kernel's one-problem path)."""
    return jax.jit(lambda *a: qp.solve(*a, backend=backend))


def objective(P, q, x):
    return 0.5 * x @ P @ x + q @ x


def mpc_samples():
    """QPData of every sample of N_RUNS closed-loop MPC rollouts (N_RUNS · N_SAMPLES QPs)."""
    ctrl = mpc.MPCController(params=fl.DEFAULT)
    rng = np.random.default_rng(3)
    heights = jnp.asarray(rng.uniform(0.55, 0.85, N_RUNS))
    impulses = jnp.asarray(np.linspace(0, 40, N_RUNS) * np.resize([1, -1], N_RUNS))

    def run(zc, p):
        pose = reference_pose(zc, params=fl.DEFAULT)
        x0 = (pose, fl.impulse_velocity(pose, p, params=fl.DEFAULT))
        u_ref = fl.gravity_torque(pose, params=fl.DEFAULT)

        def sample(carry, _):
            q, v, lam = carry
            data = mpc.build_qp(ctrl, q, v, pose)
            res = qp.solve(data.P, data.q, data.G, data.h, lam)
            tau = jnp.where(res.converged, res.x[:4], u_ref)
            lam = jnp.where(res.converged, res.lam, lam)
            for _ in range(SUBSTEPS):
                q, v = fl.rk4_step(q, v, tau, ctrl.ts / SUBSTEPS, params=fl.DEFAULT)
            return (q, v, lam), (data, res.iterations)

        _, out = jax.lax.scan(sample, (*x0, jnp.zeros(30)), None, length=N_SAMPLES)
        return out

    data, warm_iters = jax.jit(jax.vmap(run))(heights, impulses)
    flat = jax.tree.map(lambda a: np.array(a).reshape(-1, *a.shape[2:]), data)
    return ctrl, flat, np.asarray(warm_iters).ravel()


def zmp_rows(ctrl, G, U):
    """The MPC QP's ZMP rows τ1,k − ξ m (g + ÿ_k) at the inputs U, divided by the
    nominal normal force m g: the planned ZMP's distance to the bound [m]."""
    return G @ U / (fl.total_mass(ctrl.params) * ctrl.params.gravity)


@pytest.fixture(scope="module")
def mpc_case():
    """The sampled MPC QPs and quadprog's polished reference of each (computed once)."""
    ctrl, data, warm_iters = mpc_samples()
    refs = [
        reference(*(a[i] for a in (data.P, data.q, data.G, data.h))) for i in range(len(data.P))
    ]
    return ctrl, data, warm_iters, np.array(refs)


@pytest.mark.slow
@pytest.mark.parametrize("backend", DUAL_BACKENDS)
def test_mpc_qps_match_quadprog_cold_and_warm(mpc_case, cold_solve, backend):
    ctrl, data, warm_iters, refs = mpc_case
    P, q, G, h = data.P, data.q, data.G, data.h
    n = P.shape[0]
    assert n >= 1000
    cold = cold_solve("mpc", (P, q, G, h), backend)
    assert np.all(np.asarray(cold.converged))
    # warm start from the solution of the sample before (shifted problems of one rollout)
    prev = np.concatenate([np.zeros((1, G.shape[1])), np.asarray(cold.lam)[:-1]])
    warm = batch_solve(P, q, G, h, jnp.asarray(prev), backend=backend)
    assert np.all(np.asarray(warm.converged))
    x_c, x_w = np.asarray(cold.x), np.asarray(warm.x)
    worst_obj = worst_zmp = 0.0
    n_active = 0
    for i in range(n):
        xr = refs[i]
        fr = objective(P[i], q[i], xr)
        for x in (x_c[i], x_w[i]):
            worst_obj = max(worst_obj, abs(objective(P[i], q[i], x) - fr) / max(1.0, abs(fr)))
            dz = zmp_rows(ctrl, G[i], x - xr)
            worst_zmp = max(worst_zmp, np.max(np.abs(dz)))
        n_active += np.max(G[i] @ xr - h[i]) > -1e-9
    iters = np.asarray(cold.iterations)
    print(
        f"MPC, {backend}: {n} QPs, {n_active} with an active ZMP row; worst rel. objective {worst_obj:.1e}, "
        f"worst ZMP {worst_zmp:.1e} m; factorisations cold median/p99/max "
        f"{np.median(iters):.0f}/{np.percentile(iters, 99):.0f}/{iters.max()}, warm (in the "
        f"rollout) {np.median(warm_iters):.0f}/{np.percentile(warm_iters, 99):.0f}/{warm_iters.max()}"
    )
    assert worst_obj < 1e-6 and worst_zmp < 1e-6
    assert n_active >= 50  # the sample covers the constrained case
    np.testing.assert_allclose(x_w, x_c, rtol=0, atol=1e-8 * (1 + np.max(np.abs(x_c))))
    assert np.median(np.asarray(warm.iterations)) <= np.median(iters)


def generator_samples():
    """(H, q, G, h) of every sample of ZMP-limited generator runs on stepping ZMP patterns."""
    T, N, n = 0.05, 32, 60
    cases = np.array(
        [
            (0.8, 1e-6, 0.2, 0.02),
            (0.8, 1e-3, 0.3, 0.02),
            (0.6, 1e-3, 0.4, 0.05),
            (0.7, 1e-6, 0.1, 0.0),
        ]
        * 5
    )
    cases[:, 2] *= np.repeat(np.linspace(0.8, 1.2, 5), 4)  # five step lengths of each
    k = np.arange(n)

    def run(zc, ratio, step, margin):
        prob = pr.predictive_problem(zc, T, 1.0, ratio, N, None, 9.81)
        p_ref = step * jnp.floor(jnp.clip(k - 10, 0, None) / 16)  # a step every 0.8 s
        lower, upper = p_ref - 0.1, p_ref + 0.1
        states, _, conv, _ = pr.constrained_reference(prob, p_ref, lower, upper, margin)
        free = states @ prob.F.T  # (n, N)
        Yr = pr.horizon_window(p_ref, N)
        Yh, Yl = pr.horizon_window(upper, N) - margin, pr.horizon_window(lower, N) + margin
        q = (free - Yr) @ prob.Phi
        h = jnp.concatenate([Yh - free, free - Yl], axis=1)
        G = jnp.concatenate([prob.Phi, -prob.Phi])
        return jnp.broadcast_to(prob.H, (n, N, N)), q, jnp.broadcast_to(G, (n, 2 * N, N)), h, conv

    *out, conv = jax.jit(jax.vmap(run))(*(jnp.asarray(c) for c in cases.T))
    assert np.all(np.asarray(conv))
    return [np.array(a).reshape(-1, *a.shape[2:]) for a in out]


@pytest.fixture(scope="module")
def generator_case():
    """The sampled generator QPs and quadprog's polished reference of each (computed once)."""
    H, q, G, h = generator_samples()
    return (H, q, G, h), np.array([reference(H[i], q[i], G[i], h[i]) for i in range(len(H))])


@pytest.mark.slow
@pytest.mark.parametrize("backend", DUAL_BACKENDS)
def test_generator_qps_match_quadprog(generator_case, cold_solve, backend):
    (H, q, G, h), refs = generator_case
    n = H.shape[0]
    assert n >= 1000
    res = cold_solve("generator", (H, q, G, h), backend)
    assert np.all(np.asarray(res.converged))
    x = np.asarray(res.x)
    worst_obj = worst_zmp = 0.0
    n_active = 0
    for i in range(n):
        xr = refs[i]
        fr = objective(H[i], q[i], xr)
        worst_obj = max(worst_obj, abs(objective(H[i], q[i], x[i]) - fr) / max(1.0, abs(fr)))
        worst_zmp = max(worst_zmp, np.max(np.abs(G[i] @ (x[i] - xr))))  # rows in m
        n_active += np.max(G[i] @ xr - h[i]) > -1e-9
    iters = np.asarray(res.iterations)
    print(
        f"generator, {backend}: {n} QPs, {n_active} with an active bound; worst rel. objective "
        f"{worst_obj:.1e}, worst ZMP {worst_zmp:.1e} m; factorisations cold median/p99/max "
        f"{np.median(iters):.0f}/{np.percentile(iters, 99):.0f}/{iters.max()}"
    )
    assert worst_obj < 1e-6 and worst_zmp < 1e-6
    assert 100 <= n_active <= n - 100  # active and inactive bounds both covered


def random_qp(rng, n, p):
    A = rng.standard_normal((n, n))
    return (
        A @ A.T + 0.1 * np.eye(n),
        3 * rng.standard_normal(n),
        rng.standard_normal((p, n)),
        rng.random(p),
    )


@pytest.mark.parametrize("backend", DUAL_BACKENDS)
def test_constructed_degenerate_problems(backend):
    rng = np.random.default_rng(5)
    solve = one_solver(backend)
    for trial in range(20):
        P, q, G, h = random_qp(rng, 12, 18)
        xr = reference(P, q, G, h)
        act = np.flatnonzero(G @ xr - h > -1e-9)
        extra = [G[act[:1]]] if act.size else []
        # duplicated active rows, a redundant row through the same vertex, a zero row
        Gd = np.vstack([G, *extra, 2 * G[act[:1]] if act.size else G[:0], np.zeros((1, 12))])
        hd = np.concatenate([h, h[act[:1]], 2 * h[act[:1]], [1.0]])
        r = solve(P, q, Gd, hd)
        assert int(r.status) == qp.CONVERGED, trial
        fr = objective(P, q, xr)
        assert abs(objective(P, q, np.asarray(r.x)) - fr) <= 1e-9 * max(1, abs(fr))
        assert float(r.max_violation) <= 1e-9
        assert np.all(np.asarray(r.lam) >= 0)


@pytest.mark.parametrize("backend", DUAL_BACKENDS)
def test_constructed_infeasible_and_nonconvex_problems(backend):
    solve = one_solver(backend)
    rng = np.random.default_rng(6)
    for trial in range(10):
        P, q, G, h = random_qp(rng, 8, 10)
        g = rng.standard_normal(8)
        # g·x ≤ −1 and −g·x ≤ −1 cannot both hold
        Gi, hi = np.vstack([G, g, -g]), np.concatenate([h, [-1.0, -1.0]])
        r = solve(P, q, Gi, hi)
        assert int(r.status) == qp.INFEASIBLE and not bool(r.converged), trial
        assert np.all(np.isnan(np.asarray(r.x)))  # never returned as a solution
    P = np.diag([1.0, -1.0])
    r = solve(P, np.zeros(2), np.eye(2), np.ones(2))
    assert int(r.status) == qp.NOT_CONVEX and not bool(r.converged)


@pytest.mark.parametrize("backend", DUAL_BACKENDS)
@pytest.mark.slow
def test_vmap_equals_per_problem_and_no_recompilation(backend):
    rng = np.random.default_rng(7)
    size = 13  # not a multiple of the native kernel's 8 lanes: its last group is padded
    batch = [np.stack(a) for a in zip(*[random_qp(rng, 10, 16) for _ in range(size)])]
    traces = []

    def counted(*a):
        traces.append(1)
        return qp.solve(*a, backend=backend)

    def counted_batch(*a):
        traces.append(2)
        return jax.vmap(lambda *b: qp.solve(*b, backend=backend))(*a)

    one = jax.jit(counted)
    batched = jax.jit(counted_batch)
    many = batched(*batch)
    again = batched(*batch[:3], batch[3] + 0.5)  # new values, same shapes
    assert np.all(np.asarray(again.converged)) and traces == [2]
    for i in range(size):
        r = one(*(a[i] for a in batch))
        np.testing.assert_allclose(np.asarray(r.x), np.asarray(many.x[i]), rtol=0, atol=1e-12)
        assert int(r.status) == int(many.status[i])
    assert traces == [2, 1]  # 2 batched and 13 single calls with new values: one trace each
    if backend == "native":  # each lane of the kernel is independent of the others in its group
        for i in range(size):  # the same problem beside another one: the same bits
            pair = batched(*(np.stack([a[i], a[(i + 5) % size]]) for a in batch))
            np.testing.assert_array_equal(np.asarray(pair.x[0]), np.asarray(many.x[i]))
            np.testing.assert_array_equal(np.asarray(pair.lam[0]), np.asarray(many.lam[i]))


def test_qpax_backend_agrees():
    rng = np.random.default_rng(8)
    solve = jax.jit(lambda *a: qp.solve(*a, backend="qpax"))
    for _ in range(5):
        P, q, G, h = random_qp(rng, 10, 16)
        r = solve(P, q, G, h)
        assert bool(r.converged)
        np.testing.assert_allclose(np.asarray(r.x), reference(P, q, G, h), atol=1e-6)


def assert_same_solution(k, d):
    """k (native) and d (dual) QPResults: the same status and number of factorisations,
    x and λ within 1e-9 of their scale."""
    np.testing.assert_array_equal(np.asarray(k.status), np.asarray(d.status))
    np.testing.assert_array_equal(np.asarray(k.iterations), np.asarray(d.iterations))
    scale = 1 + np.max(np.abs(np.asarray(d.x)))
    np.testing.assert_allclose(np.asarray(k.x), np.asarray(d.x), rtol=0, atol=1e-9 * scale)
    lam_scale = 1 + np.max(np.abs(np.asarray(d.lam)))
    np.testing.assert_allclose(np.asarray(k.lam), np.asarray(d.lam), rtol=0, atol=1e-9 * lam_scale)


@pytest.mark.slow
def test_native_equals_dual_to_rounding(mpc_case, generator_case, cold_solve):
    """The kernel is the dual algorithm step for step: the same status, the same number of
    factorisations and the same x and λ to rounding, cold and warm, on the sampled QPs."""
    _ctrl, data, _w, _refs = mpc_case
    (H, q, G, h), _ = generator_case
    for name, args in (("mpc", (data.P, data.q, data.G, data.h)), ("generator", (H, q, G, h))):
        d, k = (cold_solve(name, args, b) for b in ("dual", "native"))
        assert_same_solution(k, d)
        prev = jnp.asarray(np.roll(np.asarray(d.lam), 1, axis=0))
        d = batch_solve(*args, prev, backend="dual")
        k = batch_solve(*args, prev, backend="native")
        assert_same_solution(k, d)


@pytest.mark.slow
def test_native_single_problem_equals_dual_to_rounding(mpc_case, generator_case, cold_solve):
    """The kernel's one-problem path (W = 1: the factorisation vectorised within the problem,
    what an unbatched run calls) against the XLA dual path, each QP solved alone: the same
    status and factorisations, x and λ to rounding, cold and warm."""
    _ctrl, data, _w, _refs = mpc_case
    (H, q, G, h), _ = generator_case
    solvers = {  # one problem per call; λ₀ = 0 is the cold start
        b: jax.jit(lambda *a, b=b: jax.lax.map(lambda x: qp.solve(*x, backend=b), a))
        for b in ("dual", "native")
    }
    for name, args in (("mpc", (data.P, data.q, data.G, data.h)), ("generator", (H, q, G, h))):
        prev = jnp.asarray(np.roll(np.asarray(cold_solve(name, args, "dual").lam), 1, axis=0))
        args = tuple(jnp.asarray(a) for a in args)
        for lam0 in (jnp.zeros_like(prev), prev):
            d, k = (solvers[b](*args, lam0) for b in ("dual", "native"))
            assert_same_solution(k, d)


def test_native_unavailable_is_a_clear_error(monkeypatch, tmp_path, capsys):
    """Without a compiler the backend says so (no silent fallback to another solver), and a
    sweep asking for it ends in one line naming the column, before writing anything."""
    from zmpjax.cli import main
    from zmpjax.control.qp import native

    monkeypatch.setattr(native, "_state", {})
    monkeypatch.setattr(native, "_compiler", lambda: None)
    monkeypatch.setenv("ZMPJAX_CACHE", str(tmp_path / "cache"))
    assert not native.available()
    with pytest.raises(native.NativeUnavailable, match=r"needs a C\+\+ compiler"):
        qp.solve(np.eye(2), np.ones(2), np.eye(2), np.ones(2), backend="native")
    sweep = tmp_path / "s.yaml"
    sweep.write_text(
        "name: s\nscenario: four_link_basin\n"
        "fixed: {controller: mpc, sim_time: 0.1, mpc_qp_backend: native}\n"
        "grid:\n  x0: {values: [0.0, 0.01]}\n"
    )
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mpc_qp_backend 'native'" in err[0] and "compiler" in err[0], err
    assert not (tmp_path / "out").exists()
