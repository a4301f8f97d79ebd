"""The second paper's predictive ZMP generator (zmpjax.control.predictive, its eq. 9–12).

References are independent: the cart simulated step by step in NumPy, NumPy's
least squares on the stacked problem, SciPy's bounded least squares for an
active-constraint QP, and Kajita's preview control (zmpjax.control.preview).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.optimize import lsq_linear

import zmpjax as zj
from zmpjax.control import predictive as pr
from zmpjax.control import qp
from zmpjax.control.preview import preview_gains, preview_reference
from zmpjax.gait import walking_pattern
from zmpjax.gait.timing import GaitTiming, SagittalGait
from zmpjax.models.cart_table import CartModel, Foot
from zmpjax.scenarios.cart_walking import SCENARIO, make_params, static_sizes

G = 9.81
R_HALF = Foot().rot_half_width(CartModel().safety_margin)  # 0.105 m, Table 2.1
# walking_pattern's arguments at their declared defaults (GaitTiming, SagittalGait, the
# Foot's RoT half-width; max_steps None: n_steps slots), overridden per test
GAIT = dict(
    GaitTiming().pattern_kwargs(max_steps=None),
    step_size=SagittalGait().step_size,
    rot_half_width=R_HALF,
)


def numpy_cart(zc, T):
    A = np.array([[1, T, T**2 / 2], [0, 1, T], [0, 0, 1]])
    B = np.array([T**3 / 6, T**2 / 2, T])
    C = np.array([1, 0, -zc / G])
    return A, B, C


def numpy_outputs(zc, T, x0, U):
    """y_{k+1..k+N} by stepping the cart (paper eq. 5–6) in NumPy."""
    A, B, C = numpy_cart(zc, T)
    x, ys = np.array(x0, float), []
    for u in U:
        x = A @ x + B * u
        ys.append(C @ x)
    return np.array(ys)


def test_stacked_prediction_equals_simulation():
    zc, T, N = 0.7, 0.05, 25
    rng = np.random.default_rng(0)
    F, Phi = map(np.asarray, pr.prediction_matrices(zc, T, N, 9.81))
    for _ in range(3):
        x0, U = rng.normal(size=3), rng.normal(size=N)
        np.testing.assert_allclose(F @ x0 + Phi @ U, numpy_outputs(zc, T, x0, U), atol=1e-12)


@pytest.mark.parametrize("horizon", [30, 18])
def test_analytic_minimiser_equals_lstsq(horizon):
    """Eq. 10 (first input) vs numpy.linalg.lstsq of the stacked N = horizon problem."""
    zc, T, N, ratio = 0.8, 0.05, 30, 1e-5
    rng = np.random.default_rng(1)
    x0, y_ref = rng.normal(size=3) * [0.1, 0.3, 1.0], rng.normal(size=N) * 0.1
    prob = jax.jit(pr.predictive_problem, static_argnums=4)(
        zc, T, 2.0, 2.0 * ratio, N, horizon, 9.81
    )
    u0 = float(-prob.gain @ (prob.F @ x0 - y_ref))
    # independent stacked problem: Φ column j = response to a unit input at j
    n = horizon
    Phi = np.stack([numpy_outputs(zc, T, np.zeros(3), np.eye(n)[j]) for j in range(n)], axis=1)
    free = numpy_outputs(zc, T, x0, np.zeros(n))
    M = np.vstack([Phi, np.sqrt(ratio) * np.eye(n)])
    b = np.concatenate([y_ref[:n] - free, np.zeros(n)])
    U = np.linalg.lstsq(M, b, rcond=None)[0]
    assert u0 == pytest.approx(U[0], rel=1e-8, abs=1e-10)


def test_long_horizon_matches_kajita_preview():
    """Default gait at f_DS 0.3, T 5 ms, 1.6 s horizon, R/Q = 1e-6 (Kajita: R = 1e-6 on Δu).

    Measured: max |Δx_CoM| 1.12 mm, max |Δ planned ZMP| 3.75 mm (3.6 % of the RoT
    half-width); with a 3.2 s horizon 0.82 mm / 3.3 mm (the laws differ: jerk vs
    jerk-increment cost, no integral action).
    """
    T, zc = 0.005, 0.8
    pat = walking_pattern(T, **dict(GAIT, step_time=1.0, double_support=0.3))

    @jax.jit
    def run(zmp):
        kajita, _ = preview_reference(
            preview_gains(zc, T, 1.0, 0.0, 1e-6, 320, 9.81), zmp, zc, T, 9.81
        )
        states, _ = pr.predictive_reference(
            pr.predictive_problem(zc, T, 1.0, 1e-6, 320, None, 9.81), zmp
        )
        return kajita, states

    kajita, states = map(np.asarray, run(pat.zmp))
    C = np.array([1, 0, -zc / G])
    dx = np.max(np.abs(states[:, 0] - kajita[:, 0]))
    dzmp = np.max(np.abs((states - kajita) @ C))
    assert dx < 1.5e-3 and dzmp < 4.5e-3, (dx, dzmp)
    assert np.abs(states[-1, 0] - pat.zmp[-1]) < 1e-6  # both end on the last foothold
    assert np.max(np.abs(kajita @ C - pat.zmp)) < 0.05 * R_HALF


@pytest.mark.slow
def test_closed_loop_radius_short_horizon_diverges():
    """Eq. 10 without terminal cost: 1.2 s at R/Q 1e-6 diverges (radius > 1), 1.6 s does not,
    and the radius predicts the simulated growth of the pattern."""
    T, zc = 0.05, 0.8
    pat = walking_pattern(T, **dict(GAIT, step_time=1.0, double_support=0.3))

    @jax.jit
    def run(horizon):  # one compile: horizon traced inside a 32-slot problem
        prob = pr.predictive_problem(zc, T, 1.0, 1e-6, 32, horizon, 9.81)
        return pr.closed_loop_radius(prob), pr.predictive_reference(prob, pat.zmp)[0]

    for N, diverges in ((24, True), (32, False)):
        rho, states = run(N)
        rho = float(rho)
        blown = bool(np.max(np.abs(np.asarray(states)[:, 0])) > 10.0)
        assert (rho > 1.0) == diverges == blown, (N, rho)
    # the unstable pole left alone is the CoM's divergent mode e^{ωT}
    rho_short = float(pr.closed_loop_radius(pr.predictive_problem(zc, T, 1.0, 1e-8, 8, None, 9.81)))
    assert rho_short == pytest.approx(np.exp(np.sqrt(G / zc) * T), rel=1e-3)


@pytest.fixture(scope="module")
def random_gaits():
    """Analytic vs constrained generator (eq. 10 vs 12) on a seeded random set of gaits.

    Rows 0-5: loose tuning R/Q 1e-3 with bound margins drawn in [2, 6] cm (the
    analytic plan crosses those bounds on most); rows 6-7: R/Q 1e-6, margin 0
    (bounds inactive).
    """
    T, n = 0.05, 8
    rng = np.random.default_rng(7)
    g = dict(
        step_size=rng.uniform(0.2, 0.5, n) * rng.choice([-1, 1], n),
        step_time=rng.uniform(0.8, 1.4, n),
        double_support=rng.uniform(0.2, 0.6, n),
        com_height=rng.uniform(0.5, 0.9, n),
    )
    R = np.array([1e-3] * 6 + [1e-6] * 2)
    N_used = np.array([24] * 6 + [32] * 2)  # 1.6 s at R/Q 1e-6: a stable analytic loop
    margins = np.concatenate([rng.uniform(0.02, 0.06, 6), np.zeros(2)])

    short = dict(n_steps=4, max_steps=4, accel_step_time=1.5, stop_step_time=1.5, settle_time=2.0)

    def run(step_size, step_time, ds, zc, R, horizon, margin):
        pat = walking_pattern(
            T,
            300,
            **dict(GAIT, step_size=step_size, step_time=step_time, double_support=ds, **short),
        )
        prob = pr.predictive_problem(zc, T, 1.0, R, 32, horizon, 9.81)
        free, _ = pr.predictive_reference(prob, pat.zmp)
        lim, _, conv, _ = pr.constrained_reference(prob, pat.zmp, pat.lower, pat.upper, margin)
        C = jnp.array([1.0, 0.0, -zc / G])
        return pat.lower, pat.upper, free, lim, free @ C, lim @ C, conv

    f = jax.jit(jax.vmap(run))
    cols = (g["step_size"], g["step_time"], g["double_support"], g["com_height"])
    out = jax.device_get(f(*cols, R, N_used, margins))
    return margins, out


def test_constrained_generator_never_plans_outside_its_bounds(random_gaits):
    margins, (lower, upper, _, _, zmp_free, zmp_lim, converged) = random_gaits
    assert converged.all()
    m = margins[:, None]
    # eq. 12 holds at every generator sample (interior point: within 1e-6 m)
    assert np.all(zmp_lim >= lower + m - 1e-6) and np.all(zmp_lim <= upper - m + 1e-6)
    # the set includes gaits where the unconstrained generator leaves those bounds
    free_excess = np.max(np.maximum(lower + m - zmp_free, zmp_free - (upper - m)), axis=1)
    assert np.sum(free_excess[:6] > 1e-3) >= 4, free_excess


def test_qp_generator_with_inactive_bounds_equals_analytic(random_gaits):
    _, (lower, upper, free, lim, zmp_free, _, converged) = random_gaits
    inside = np.min(np.minimum(zmp_free - lower, upper - zmp_free), axis=1)
    assert np.all(inside[6:] > 0.05)  # the analytic plan stays 5 cm inside: bounds inactive
    assert converged[6:].all()
    assert np.max(np.abs(free[6:] - lim[6:])) < 1e-6  # m; the QP's tolerance is 1e-8 (scaled)


def test_qp_with_active_bounds_equals_bounded_lstsq():
    """One eq.-12 QP with active bounds vs SciPy's bounded least squares in ZMP coordinates."""
    zc, T, N, ratio = 0.8, 0.05, 20, 1e-3
    prob = pr.predictive_problem(zc, T, 1.0, ratio, N, None, 9.81)
    F, Phi = np.asarray(prob.F), np.asarray(prob.Phi)
    x0 = np.array([0.0, 0.4, 0.0])  # moving forward
    y_ref = np.where(np.arange(N) < 6, 0.0, 0.3)  # a step in the desired ZMP
    lo, hi = np.full(N, -0.105), np.where(np.arange(N) < 10, 0.105, 0.405)
    # scipy: variables Y (box), U = Φ⁻¹(Y − F x0)
    Pinv = np.linalg.inv(Phi)
    M = np.vstack([np.eye(N), np.sqrt(ratio) * Pinv])
    b = np.concatenate([y_ref, np.sqrt(ratio) * Pinv @ (F @ x0)])
    ref = lsq_linear(M, b, bounds=(lo, hi), method="bvls", tol=1e-14)
    assert np.sum((ref.x <= lo + 1e-9) | (ref.x >= hi - 1e-9)) > 0  # some bound is active
    free = F @ x0
    G_ = np.vstack([Phi, -Phi])
    h = np.concatenate([hi - free, free - lo])
    res = jax.jit(qp.solve)(prob.H, Phi.T @ (free - y_ref), G_, h)
    assert bool(res.converged)
    np.testing.assert_allclose(free + Phi @ np.asarray(res.x), ref.x, atol=1e-6)


# ---------------------------------------------------------------- in cart_walking

COARSE = dict(
    preview_T=0.05,
    sim_substeps=10,
    n_steps=2,
    accel_step_time=1.5,
    stop_step_time=1.5,
    settle_time=2.0,
    impulse_every=0.1,
    double_support=0.3,
)


@pytest.mark.slow
def test_cart_walking_constrained_generator_metrics():
    """In cart_walking: the QP plan keeps its margin (R/Q 1e-3, where eq. 10's plan does not,
    see random_gaits), no QP fails, the metric is the distance inside the RoT."""
    cols = SCENARIO.columns(
        {
            **COARSE,
            "generator": "predictive_constrained",
            "predictive_R": 1e-3,
            "zmp_bound_margin": np.array([0.0, 0.03]),
        },
        n=2,
    )
    out = jax.device_get(jax.jit(jax.vmap(zj.cart_walking))(make_params(cols)))
    assert np.all(out["generator_failures"] == 0)
    assert out["planned_zmp_margin"][0] >= -1e-6
    assert out["planned_zmp_margin"][1] >= 0.03 - 1e-6
    # the bound binds: the margin is reached, not exceeded by a wide gap
    assert out["planned_zmp_margin"][1] < 0.03 + 1e-3


def test_generator_parameter_errors():
    with pytest.raises(ValueError, match="predictive_horizon / preview_T = 320 samples"):
        SCENARIO.columns({"generator": "predictive_constrained"})
    with pytest.raises(ValueError, match="zmp_bound_margin must be smaller"):
        SCENARIO.columns({**COARSE, "generator": "predictive_constrained", "zmp_bound_margin": 0.2})
    with pytest.raises(ValueError, match="generator"):
        SCENARIO.columns({"generator": "mpc"})
    with pytest.raises(ValueError, match="at least one sample"):
        SCENARIO.columns({**COARSE, "generator": "predictive", "predictive_horizon": 0.01})
    cols = SCENARIO.columns({**COARSE, "generator": np.array(["preview", "predictive"])}, n=2)
    with pytest.raises(ValueError, match="generator is static"):
        static_sizes(cols)
