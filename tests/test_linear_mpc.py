"""Wieber's (2006) trajectory-free linear MPC, generator ``linear_mpc``
(zmpjax.control.predictive.constrained_reference, objective="jerk"), with the
CoM-velocity term (Herdt et al. 2010) and the terminal capture-point rows that bring it
to rest.

Reference: every QP the generator solves along its walks — min ½|U|² + ½α|Ẋ|² s.t. the
predicted ZMP F x_k + Φ U inside the RoT shrunk by the margin over the horizon and the
capture point x + ẋ/ω at its end inside that sample's bounds — rebuilt here in NumPy
(the cart stepped sample by sample) from the generator's own states and solved by
quadprog (Goldfarb–Idnani, C); its first input must equal the generator's jerk.
"""

import jax
import numpy as np
import pytest
import quadprog

import zmpjax as zj
from zmpjax.control.generators import generate_reference
from zmpjax.scenarios.cart_walking import SCENARIO, make_params
from zmpjax.sim.planes import sagittal_plane

pytestmark = pytest.mark.slow  # the fast tier leaves this file out (issue 26)

G = 9.81
JERK_TOL = 1e-6  # m/s³


def numpy_prediction(zc, T, N, C=None):
    """F (N, 3), Φ (N, N): the output C x (default the ZMP, thesis eq. 1.14) at
    t_{k+1..k+N} by stepping the cart."""
    A = np.array([[1, T, T**2 / 2], [0, 1, T], [0, 0, 1]])
    B = np.array([T**3 / 6, T**2 / 2, T])
    C = np.array([1, 0, -zc / G]) if C is None else np.asarray(C, float)
    F, h, M = np.empty((N, 3)), np.empty(N), np.eye(3)
    x = B.copy()
    for i in range(N):
        M = A @ M
        F[i] = C @ M
        h[i] = C @ x  # response at t_{i+1} to a unit input at t_0
        x = A @ x
    Phi = np.zeros((N, N))
    for i in range(N):
        Phi[i, : i + 1] = h[i::-1]
    return F, Phi


def quadprog_first_input(zc, T, N, alpha, x, lo, hi):
    """argmin ½|U|² + ½α|Ẋ|² s.t. lo ≤ F x + Φ U ≤ hi and lo_N ≤ ξ_N ≤ hi_N
    (ξ = x + ẋ/ω at t_{k+N}), by quadprog; its first input."""
    F, Phi = numpy_prediction(zc, T, N)
    Fv, Phiv = numpy_prediction(zc, T, N, [0, 1, 0])
    omega = np.sqrt(G / zc)
    Fxi, Phixi = numpy_prediction(zc, T, N, [1, 1 / omega, 0])
    P = np.eye(N) + alpha * Phiv.T @ Phiv
    q = alpha * Phiv.T @ (Fv @ x)
    free = F @ x
    xi = Fxi[-1] @ x
    C = np.hstack([-Phi.T, Phi.T, -Phixi[-1:].T, Phixi[-1:].T])  # quadprog: Cᵀ U ≥ b
    b = np.concatenate([free - hi, lo - free, [xi - hi[-1]], [lo[-1] - xi]])
    return quadprog.solve_qp(P, -q, C, b, 0)[0][0]


GAITS = dict(  # 8 walks at the 50 ms grid (N = 32) and 4 at 25 ms (N = 64)
    step_size=np.array([0.3, 0.45, 0.2, 0.5, 0.3, 0.4, 0.25, 0.35, 0.3, 0.45, 0.2, 0.4]),
    step_time=np.array([1.0, 0.75, 1.5, 1.0, 1.0, 0.8, 1.2, 1.0, 1.0, 0.75, 1.5, 1.0]),
    double_support=np.array([0.5, 0.4, 0.3, 0.5, 0.8, 0.5, 0.3, 0.6, 0.5, 0.4, 0.3, 0.5]),
    com_height=np.array([0.8, 0.7, 0.9, 0.5, 0.8, 0.6, 0.8, 0.9, 0.8, 0.7, 0.9, 0.5]),
    zmp_bound_margin=np.array([0.0, 0.02, 0.01, 0.0, 0.03, 0.0, 0.02, 0.0, 0.0, 0.02, 0, 0.01]),
    mpc_velocity_weight=np.array([20.0, 20, 0, 5, 20, 40, 20, 10, 20, 0, 20, 30]),
)


def generated(rows, T):
    cols = SCENARIO.columns(
        {
            **{k: v[rows] for k, v in GAITS.items()},
            "generator": "linear_mpc",
            "preview_T": T,
            "sim_substeps": round(T / 0.005),
            "impulse_every": 0.1,
        },
        n=len(rows),
    )
    params = make_params(cols)

    def one(p):
        pattern_on, _, _ = sagittal_plane(p)
        pat = pattern_on(p.preview.T, p.n_samples)
        g = generate_reference(
            p.model, p.preview, p.gen, p.n_preview, pat.zmp, pat.lower, pat.upper
        )
        return g.states, g.jerk, g.qp_failed, pat.lower, pat.upper

    return cols, params, jax.device_get(jax.jit(jax.vmap(one))(params))


def sampled_qps():
    """(errors, relative errors, number of QPs, worst bound violation) over every QP of the
    12 walks, each QP rebuilt and solved by quadprog."""
    errs, rel, viol, n_qp = [], [], [], 0
    for rows, T in ((np.arange(8), 0.05), (np.arange(8, 12), 0.025)):
        _, params, (states, jerk, failed, lower, upper) = generated(rows, T)
        assert not np.any(failed)
        N = params.gen.n_horizon
        assert N == round(1.6 / T)
        for i, row in enumerate(rows):
            zc, m = GAITS["com_height"][row], GAITS["zmp_bound_margin"][row]
            alpha = GAITS["mpc_velocity_weight"][row]
            F, Phi = numpy_prediction(zc, T, N)
            n = states.shape[1]
            for k in range(n - 1):
                idx = np.minimum(k + 1 + np.arange(N), n - 1)
                lo, hi = lower[i, idx] + m, upper[i, idx] - m
                u = quadprog_first_input(zc, T, N, alpha, states[i, k], lo, hi)
                errs.append(abs(u - jerk[i, k]))
                rel.append(abs(u - jerk[i, k]) / max(1.0, abs(u)))
                y1 = F[0] @ states[i, k] + Phi[0, 0] * jerk[i, k]
                viol.append(max(lo[0] - y1, y1 - hi[0]))
                n_qp += 1
    return np.array(errs), np.array(rel), n_qp, max(viol)


@pytest.fixture(scope="module")
def sampled():
    return sampled_qps()


def test_every_qp_matches_quadprog(sampled):
    errs, rel, n_qp, viol = sampled
    assert n_qp >= 1000
    assert np.max(errs) < JERK_TOL, (np.max(errs), int(np.argmax(errs)))
    assert np.max(rel) < JERK_TOL  # relative to max(1, |u|)
    assert viol < 1e-9  # the planned ZMP one sample ahead inside the shrunk bounds


def test_differs_from_zmp_tracking():
    """Not a renamed predictive_constrained: without a ZMP reference the plan leaves the
    desired ZMP (it rides the bounds), the tracking QP (same horizon, default R/Q) does not."""
    cols = SCENARIO.columns(
        {
            "generator": np.array(["linear_mpc", "predictive_constrained"]),
            "preview_T": 0.05,
            "sim_substeps": 10,
            "impulse_every": 0.1,
        },
        n=2,
    )
    outs = []
    for i in range(2):
        one = SCENARIO.columns({k: np.asarray(v)[i : i + 1] for k, v in cols.items()}, n=1)
        outs.append(jax.device_get(jax.jit(jax.vmap(zj.cart_walking))(make_params(one))))
    mpc, tracking = outs
    assert mpc["planned_zmp_margin"][0] == pytest.approx(0.0, abs=1e-9)  # on a bound
    assert tracking["planned_zmp_margin"][0] > 0.02
    # max |planned − desired ZMP| / r, measured 1.44 (linear_mpc) and 0.020 (tracking)
    assert mpc["planned_zmp_error"][0] > 1.0 > 0.1 > tracking["planned_zmp_error"][0]
    assert mpc["nominal_stable"][0] and mpc["generator_failures"][0] == 0


def test_parameter_errors():
    with pytest.raises(ValueError, match="320 samples is too long for generator 'linear_mpc'"):
        SCENARIO.columns({"generator": "linear_mpc"})
    with pytest.raises(ValueError, match="zmp_bound_margin must be smaller"):
        SCENARIO.columns(
            {"generator": "linear_mpc", "preview_T": 0.05, "sim_substeps": 10,
             "impulse_every": 0.1, "zmp_bound_margin": 0.2}
        )  # fmt: skip
