"""`cart_walking` (JAX) against the independent NumPy/SciPy reference.

The reference (:mod:`zmpjax.testing.numpy_cart`) is written from SPEC §2.1–2.4
with SciPy's Riccati solvers, direct preview sums and an amplitude/phase form
of the LQR basin peak; it shares no code with ``zmpjax``. Both simulate the
same discrete system, so they agree to round-off: verdicts and counts must be
identical, continuous metrics within MARGIN_TOL.

MARGIN_TOL = 1e-9 m: the two implementations differ only in round-off of the
gains (DARE by doubling vs SciPy's Schur method, ~1e-13 relative), of the
feed-forward (FFT vs direct sum, ~1e-13 m) and of the arithmetic order; on
runs that recover these stay below ~1e-10 m (measured: reference trajectories
agree to ~2e-11, margins and capture points to ~4e-14 m), and 1e-9 m is
three orders below the ZMP tolerance 1e-6 m that decides a verdict.

A run that fails diverges exponentially under the ZMP-limit force (capture
point outside the RoT) and reaches |x| ~ 1e10–1e13 m by the end of the settle
phase. Its ZMP x − z_c F/(m g) then carries a cancellation error ~eps·|x|, so
its margin is round-off (up to −1e-2 m; both codes agree on this to a few
eps·|x|), and the final capture point agrees only relatively: the ~1e-11 m
reference discrepancy at the moment a run starts to diverge is amplified
with it (measured: ~1e-8 relative at z_c 0.5). So the margin tolerance
grows with the largest final deviation, MARGIN_TOL + 8 eps |final_capture_point|,
and a final capture point beyond 1 m (a diverged run) is compared with rtol 1e-6.
"""

from __future__ import annotations

import jax
import numpy as np
import pytest
import scipy.linalg

import zmpjax  # noqa: F401  (float64)
from zmpjax.scenarios.cart_walking import SCENARIO, cart_walking, make_params, static_sizes
from zmpjax.testing import numpy_cart as ref

MARGIN_TOL = 1e-9  # m
TIME_TOL = 1e-9  # s

BASE = dict(n_steps=2, impulse_every=0.05)
CONFIGS = [
    dict(double_support=0.1, step_time=0.8),  # short double support (80 ms)
    dict(com_height=0.5, step_size=0.4, step_time=0.7, double_support=0.3),
    dict(com_height=0.9, double_support=0.3, step_size=0.45),
    dict(accel_step_time=0.0, stop_step_time=0.0, step_size=0.35),  # no accel/stop steps
    dict(impulse_scale=1.3),  # beyond the single-support limit: failures
    dict(zmp_limit_region="desired", double_support=0.3, impulse_scale=1.05),
    dict(zmp_limit_region="stance", double_support=0.2, step_time=0.6, impulse_scale=1.1),
    # the thesis's symmetric basin: LQR can drive the ZMP out of the RoT (real exits)
    dict(lqr_basin="symmetric", accel_step_time=0.0, stop_step_time=0.0, step_size=0.35),
    dict(lqr_basin="symmetric", com_height=0.5, double_support=0.3, zmp_limit_region="stance"),
]
EXACT = ("stable", "n_impulses", "n_failed", "first_failure_sign", "failure_mode", "nominal_stable")
CLOSE = {"first_failure_time": TIME_TOL, "zmp_limit_time": TIME_TOL}
EPS = np.finfo(float).eps


def _columns(configs, **extra):
    rows = [{**BASE, **extra, **c} for c in configs]
    keys = sorted({k for r in rows for k in r})
    defaults = SCENARIO.defaults()
    cols = {k: np.array([r.get(k, defaults[k]) for r in rows]) for k in keys}
    return SCENARIO.columns(cols, n=len(rows))


def _jax_batch(cols):
    out = jax.jit(jax.vmap(cart_walking))(make_params(cols, static_sizes(cols)))
    out = {k: np.asarray(v) for k, v in out.items()}
    return [{k: v[i] for k, v in out.items()} for i in range(len(out["stable"]))]


def _assert_agree(jax_rows, ref_rows, configs):
    for cfg, j, r in zip(configs, jax_rows, ref_rows):
        for k in EXACT:
            assert j[k] == r[k], (cfg, k, j[k], r[k])
        for k, tol in CLOSE.items():
            if np.isnan(r[k]):
                assert np.isnan(j[k]), (cfg, k, j[k])
            else:
                assert abs(j[k] - r[k]) <= tol, (cfg, k, j[k], r[k])
        cp = abs(r["final_capture_point"])
        margin_tol = MARGIN_TOL + 8 * EPS * cp
        assert abs(j["worst_zmp_margin"] - r["worst_zmp_margin"]) <= margin_tol, (cfg, j, r)
        cp_tol = MARGIN_TOL if cp <= 1.0 else 1e-6 * cp
        assert abs(j["final_capture_point"] - r["final_capture_point"]) <= cp_tol, (cfg, j, r)


@pytest.fixture(scope="module")
def batch():
    cols = _columns(CONFIGS)
    return cols, _jax_batch(cols), ref.cart_walking_vectorised(cols)


def test_jax_equals_numpy_reference(batch):
    _, jax_rows, ref_rows = batch
    _assert_agree(jax_rows, ref_rows, CONFIGS)


def test_configurations_exercise_both_verdicts(batch):
    """The set is only a test if it has stable and failing configurations and
    runs that leave the RoT (so margins far from zero are compared too)."""
    _, _, ref_rows = batch
    verdicts = [r["stable"] for r in ref_rows]
    assert any(verdicts) and not all(verdicts)
    assert min(r["worst_zmp_margin"] for r in ref_rows) < -0.1  # a real ZMP exit
    assert {r["failure_mode"] for r in ref_rows} >= {0, 1, 2}
    assert sum(r["n_failed"] for r in ref_rows) > 10


def test_python_loop_equals_vectorised(batch):
    """The MATLAB-style scalar loop (benchmark baseline (b)) computes the same numbers."""
    cols, _, ref_rows = batch
    pick = [0, 7]  # a stable configuration and one with real ZMP exits
    sub = {k: v[pick] for k, v in cols.items()}
    for r_loop, i in zip(ref.cart_walking_loop(sub), pick):
        for k in EXACT:
            assert r_loop[k] == ref_rows[i][k], (k, i)
        for k in (*CLOSE, "worst_zmp_margin", "final_capture_point"):
            a, b = r_loop[k], ref_rows[i][k]
            tol = MARGIN_TOL + 1e-12 * abs(b)
            assert (np.isnan(a) and np.isnan(b)) or abs(a - b) <= tol, (k, i, a, b)


@pytest.mark.slow
def test_half_step_simulation_agrees():
    """sim_substeps = 2 (exact jerk-input reference between generator samples)."""
    configs = [CONFIGS[1], CONFIGS[4]]
    cols = _columns(configs, sim_substeps=2)
    _assert_agree(_jax_batch(cols), ref.cart_walking_vectorised(cols), configs)


def test_reference_lqr_peak_matches_brute_force():
    """The reference's own basin peak vs the closed-loop ZMP error sampled densely."""
    m, zc, g = 88.02, 0.8, 9.81
    Kp, Kd = ref.lqr_gains(m, 1.0, 1e-5, 1e-6)
    A = np.array([[0.0, 1.0], [-Kp / m, -Kd / m]])
    dt, n = 1e-3, 4000
    Phi = scipy.linalg.expm(A * dt)
    rng = np.random.default_rng(0)
    e, ed = rng.uniform(-0.1, 0.1, 200), rng.uniform(-0.5, 0.5, 200)
    s = np.stack([e, ed])
    peak = np.zeros(200)
    for _ in range(n):
        xi = s[0] - zc / g * (A[1] @ s)
        peak = np.maximum(peak, np.abs(xi))
        s = Phi @ s
    closed = ref.lqr_peak(e, ed, Kp, Kd, m, zc, g)
    assert np.all(closed >= peak - 1e-12)
    assert np.max(closed - peak) < 1e-4 * np.max(peak)  # sampling error of a 1 ms grid


def test_reference_preview_gains_match_notes():
    """SciPy-based gains against the reference values recorded in NOTES.md."""
    Gi, Gx, Gp = ref.preview_gains(0.8, 0.005, 1.0, 0.0, 1e-6, 320, 9.81)
    assert Gi == pytest.approx(621.16, rel=1e-4)
    np.testing.assert_allclose(Gx, [72402, 21279, 175.7], rtol=1e-3)
    assert Gp[0] == -Gi
