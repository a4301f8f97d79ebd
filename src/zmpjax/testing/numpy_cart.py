"""Independent NumPy/SciPy implementation of the walking push test (SPEC §2.4).

Written from SPEC §2.1–2.4a and the documented conventions, not from the JAX
code, to serve as the test reference of ``zmpjax.scenarios.cart_walking``
(``tests/test_cart_walking_reference.py``) and as the baseline of
``benchmarks/bench_cart_walking.py``. It imports nothing from the zmpjax
library (SciPy, in the ``dev`` extra, for the Riccati solvers):

* gait and preview control: :mod:`zmpjax.testing.numpy_preview`;
* LQR gains from ``scipy.linalg.solve_continuous_are`` (eq. 2.9);
* the LQR basin test from the extremes of the damped ZMP-error sinusoid in
  amplitude/phase form, ξ(t) = A e^{−σt} cos(ω_d t − φ): its extrema lie at
  ω_d t_n = φ − β + nπ (sin β = ζ) and alternate in sign, so over t ≥ 0 its
  max and min are among ξ(0), ξ(t_1) and ξ(t_2) = −ξ(t_1) e^{−σπ/ω_d}.
  Basin ``symmetric`` (thesis): |ξ(t)| ≤ (1 − margin)·r; ``region``: the
  predicted ZMP p_plan + ξ(t), p_plan = x_ref − (z_c/g) ẍ_ref, stays inside
  the current RoT shrunk by margin·r on each side;
* the cart under the combined controller, exact ZOH, ZMP at the samples,
  impulses as velocity jumps at sample round(t_i/h) before that sample's
  control, every 0.05 s (both signs) up to the end of the stopping step, plus
  one unpushed run.

Two simulators: :func:`simulate_vectorised` advances all (configs, runs)
lanes together with NumPy array operations (one Python loop over time);
:func:`simulate_loop` is the thesis's MATLAB style — scalar Python loops over
runs and time, one configuration at a time.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import scipy.linalg

from zmpjax.testing.numpy_preview import (  # noqa: F401  (preview_gains: part of the reference)
    cart_table,
    config_rows,
    gait,
    preview_batch,
    preview_gains,
)

ZMP_TOL = 1e-6  # m
BASINS = ("region", "symmetric")


# --------------------------------------------------------------------------- runs
def lqr_gains(mass, q_pos, q_vel, R):
    """(Kp, Kd) of eq. 2.9 by scipy's continuous-time ARE."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0 / mass]])
    P = scipy.linalg.solve_continuous_are(A, B, np.diag([q_pos, q_vel]), np.array([[R]]))
    K = (B.T @ P / R).ravel()
    return K[0], K[1]


def run_setup(cfg: Mapping, pre: Mapping) -> dict:
    """Simulation-grid reference, bounds and impulse schedule of one configuration."""
    sub = int(cfg.get("sim_substeps", 1))
    T = pre["T"]
    h = T / sub
    pat = pre["pattern"]
    if sub == 1:
        ref, lower, upper = pre["states"], pat["lower"], pat["upper"]
    else:
        # exact jerk-input trajectory between generator samples
        zc, g = cfg["com_height"], cfg["gravity"]
        parts = []
        for s in range(sub):
            As, Bs, _ = cart_table(zc, s * h, g)
            parts.append(pre["states"] @ As.T + np.outer(pre["jerk"], Bs))
        ref = np.stack(parts, axis=1).reshape(-1, 3)
        fine = gait(cfg, h, pre["n"] * sub)
        lower, upper = fine["lower"], fine["upper"]
    r = pat["r"]
    zc, m, g = cfg["com_height"], cfg["mass"], cfg["gravity"]
    w = math.sqrt(g / zc)
    dv = cfg["impulse_scale"] * w * r  # impulse m ω r / m
    every = cfg["impulse_every"]
    n_imp = math.floor(pat["walk_end"] / every + 1e-9) + 1
    t_imp = np.arange(n_imp) * every
    t_imp = t_imp[t_imp <= pat["walk_end"] + 1e-9]
    idx = np.round(t_imp / h).astype(int)
    Kp, Kd = lqr_gains(m, cfg["lqr_Q_pos"], cfg["lqr_Q_vel"], cfg["lqr_R"])
    return dict(
        ref=ref,
        lower=lower,
        upper=upper,
        h=h,
        end=round(pat["end"] / h),
        final=pat["final"],
        r=r,
        t_imp=t_imp,
        kick_at=np.concatenate([idx, idx, [-1]]),
        kick=np.concatenate([np.full(len(idx), dv), np.full(len(idx), -dv), [0.0]]),
        Kp=Kp,
        Kd=Kd,
        zc=zc,
        m=m,
        g=g,
        w=w,
        lim=(1 - cfg["lqr_margin"]) * r,
        shrink=cfg["lqr_margin"] * r,
        region_basin=float(cfg.get("lqr_basin", "region") == "region"),
    )


def _peak_consts(Kp, Kd, m):
    wn = np.sqrt(Kp / m)
    zeta = Kd / (2 * np.sqrt(Kp * m))
    sigma, wd = zeta * wn, wn * np.sqrt(1 - zeta**2)
    return sigma, wd, np.arcsin(zeta), np.exp(-sigma * np.pi / wd)


def lqr_extremes(e, ed, Kp, Kd, m, zc, g):
    """(min, max) over t ≥ 0 of the LQR ZMP error ξ_e(t) from (e, ė) (broadcasts)."""
    sigma, wd, beta, decay = _peak_consts(Kp, Kd, m)
    c = zc / g
    edd = -(Kp * e + Kd * ed) / m
    eddd = -(Kp * ed + Kd * edd) / m
    a = e - c * edd  # ξ(0)
    b = (ed - c * eddd + sigma * a) / wd  # ξ = e^{-σt}(a cos ω_d t + b sin ω_d t)
    t1 = np.mod(np.arctan2(b, a) - beta, np.pi) / wd  # first extremum at t ≥ 0
    v1 = np.exp(-sigma * t1) * (a * np.cos(wd * t1) + b * np.sin(wd * t1))
    v2 = -v1 * decay  # the next one, opposite sign
    return np.minimum(a, np.minimum(v1, v2)), np.maximum(a, np.maximum(v1, v2))


def lqr_peak(e, ed, Kp, Kd, m, zc, g):
    """max_{t≥0} |ξ_e(t)| (broadcasts)."""
    lo, hi = lqr_extremes(e, ed, Kp, Kd, m, zc, g)
    return np.maximum(hi, -lo)


def _metrics(setup, margin, limit_steps, x_end, v_end) -> dict:
    n = len(setup["t_imp"])
    failed_zmp = margin < -ZMP_TOL
    failed_end = np.abs(x_end - setup["final"]) > setup["r"]
    failed = failed_zmp | failed_end
    pushed = failed[:-1]
    t_runs = np.concatenate([setup["t_imp"], setup["t_imp"]])
    sign = np.concatenate([np.ones(n), -np.ones(n)])
    if pushed.any():
        # earliest time, the positive push first at equal times
        cand = [(t_runs[i], -sign[i], i) for i in np.flatnonzero(pushed)]
        i = min(cand)[2]
        first_t, first_sign, mode = t_runs[i], int(sign[i]), 1 if failed_zmp[i] else 2
    else:
        first_t, first_sign = math.nan, 0
        mode = 0 if not failed[-1] else (1 if failed_zmp[-1] else 2)
    cp = x_end + v_end / setup["w"] - setup["final"]
    return dict(
        stable=not failed.any(),
        n_impulses=2 * n,
        n_failed=int(pushed.sum()),
        worst_zmp_margin=float(margin[-1]),  # the unpushed run's (the last run)
        first_failure_time=float(first_t),
        first_failure_sign=first_sign,
        failure_mode=mode,
        zmp_limit_time=float(limit_steps.max() * setup["h"]),
        final_capture_point=float(cp[np.argmax(np.abs(cp))]),
        nominal_stable=not failed[-1],
    )


def simulate_vectorised(setups: Sequence[Mapping], zmp_on_bound: bool = True) -> list[dict]:
    """All runs of all configurations at once: arrays shaped (configs, runs).

    zmp_on_bound: in ZMP-limit mode take the ZMP as the bound itself (the model, as in zmpjax)
    instead of x − z_c F/(m g), which cancels catastrophically once a failed
    run has diverged to |x| ~ 1e10 m (round-off ~ eps·|x| > the 1e-6 m tolerance).
    """
    nc = len(setups)
    nr = max(len(s["kick"]) for s in setups)
    K = max(s["end"] for s in setups) + 1

    def col(key):
        return np.array([s[key] for s in setups])[:, None]

    kick = np.zeros((nc, nr))
    kick_at = np.full((nc, nr), -1)
    used = np.zeros((nc, nr), bool)
    ref = np.empty((nc, K, 3))
    lower = np.empty((nc, K))
    upper = np.empty((nc, K))
    for c, s in enumerate(setups):
        nk = len(s["kick"])
        kick[c, :nk], kick_at[c, :nk], used[c, :nk] = s["kick"], s["kick_at"], True
        k = min(K, len(s["lower"]))
        ref[c, :k], lower[c, :k], upper[c, :k] = s["ref"][:k], s["lower"][:k], s["upper"][:k]
        ref[c, k:], lower[c, k:], upper[c, k:] = ref[c, k - 1], lower[c, k - 1], upper[c, k - 1]
    Kp, Kd, m, zc, g, w, h, lim, shrink, region, end = (
        col(k)
        for k in ("Kp", "Kd", "m", "zc", "g", "w", "h", "lim", "shrink", "region_basin", "end")
    )
    region = region > 0
    sigma, wd, beta, decay = _peak_consts(Kp, Kd, m)
    c_ = zc / g
    x = np.repeat(ref[:, 0, 0:1], nr, axis=1)
    v = np.repeat(ref[:, 0, 1:2], nr, axis=1)
    margin = np.full((nc, nr), np.inf)
    limit_steps = np.zeros((nc, nr), int)
    x_end, v_end = x.copy(), v.copy()
    for k in range(K):
        v = v + np.where(kick_at == k, kick, 0.0)
        xr, vr, ar = ref[:, k, 0:1], ref[:, k, 1:2], ref[:, k, 2:3]
        lo, hi = lower[:, k : k + 1], upper[:, k : k + 1]
        e, ed = x - xr, v - vr
        # LQR basin (lqr_extremes inlined with per-config constants)
        edd = -(Kp * e + Kd * ed) / m
        a = e - c_ * edd
        b = (ed + c_ * (Kp * ed + Kd * edd) / m + sigma * a) / wd
        t1 = np.mod(np.arctan2(b, a) - beta, np.pi) / wd
        v1 = np.exp(-sigma * t1) * (a * np.cos(wd * t1) + b * np.sin(wd * t1))
        v2 = -v1 * decay
        p_plan = xr - c_ * ar
        allow_hi = np.where(region, hi - p_plan - shrink, lim)
        allow_lo = np.where(region, lo - p_plan + shrink, -lim)
        limit = (np.maximum(a, np.maximum(v1, v2)) > allow_hi) | (
            np.minimum(a, np.minimum(v1, v2)) < allow_lo
        )
        xi_lim = np.where(e + ed / w > 0, hi, lo)
        force = np.where(limit, m * g * (x - xi_lim) / zc, -Kp * e - Kd * ed + m * ar)
        zmp = x - zc * force / (m * g)
        if zmp_on_bound:
            zmp = np.where(limit, xi_lim, zmp)
        live = k <= end
        margin = np.where(live, np.minimum(margin, np.minimum(zmp - lo, hi - zmp)), margin)
        limit_steps += live & limit
        at_end = k == end
        x_end = np.where(at_end, x, x_end)
        v_end = np.where(at_end, v, v_end)
        acc = force / m
        x = x + v * h + 0.5 * acc * h * h
        v = v + acc * h
    results = []
    for c, s in enumerate(setups):
        u = used[c]
        results.append(_metrics(s, margin[c, u], limit_steps[c, u], x_end[c, u], v_end[c, u]))
    return results


def simulate_loop(s: Mapping) -> dict:
    """One configuration, scalar Python loops over runs and time (MATLAB style)."""
    Kp, Kd, m, zc, g, w, h, lim, shrink = (
        float(s[k]) for k in ("Kp", "Kd", "m", "zc", "g", "w", "h", "lim", "shrink")
    )
    region = bool(s["region_basin"])
    sigma, wd, beta, decay = (float(v) for v in _peak_consts(Kp, Kd, m))
    c_ = zc / g
    ref = s["ref"].tolist()
    lower = s["lower"].tolist()
    upper = s["upper"].tolist()
    end = s["end"]
    nr = len(s["kick"])
    margin = np.empty(nr)
    limit_steps = np.empty(nr, int)
    x_end = np.empty(nr)
    v_end = np.empty(nr)
    for run in range(nr):
        kick_at, kick = int(s["kick_at"][run]), float(s["kick"][run])
        x, v = ref[0][0], ref[0][1]
        worst, nlim = math.inf, 0
        for k in range(end + 1):
            if k == kick_at:
                v += kick
            xr, vr, ar = ref[k]
            lo, hi = lower[k], upper[k]
            e, ed = x - xr, v - vr
            edd = -(Kp * e + Kd * ed) / m
            a = e - c_ * edd
            b = (ed + c_ * (Kp * ed + Kd * edd) / m + sigma * a) / wd
            t1 = math.fmod(math.atan2(b, a) - beta + 2 * math.pi, math.pi) / wd
            v1 = math.exp(-sigma * t1) * (a * math.cos(wd * t1) + b * math.sin(wd * t1))
            v2 = -v1 * decay
            if region:
                p_plan = xr - c_ * ar
                allow_hi, allow_lo = hi - p_plan - shrink, lo - p_plan + shrink
            else:
                allow_hi, allow_lo = lim, -lim
            if max(a, v1, v2) > allow_hi or min(a, v1, v2) < allow_lo:
                xi_lim = hi if e + ed / w > 0 else lo
                force = m * g * (x - xi_lim) / zc
                zmp = xi_lim  # the limit law puts the ZMP on the bound (eq. 2.18)
                nlim += 1
            else:
                force = -Kp * e - Kd * ed + m * ar
                zmp = x - zc * force / (m * g)
            worst = min(worst, zmp - lo, hi - zmp)
            if k == end:
                x_end[run], v_end[run] = x, v
            acc = force / m
            x += v * h + 0.5 * acc * h * h
            v += acc * h
        margin[run], limit_steps[run] = worst, nlim
    return _metrics(s, margin, limit_steps, x_end, v_end)


# --------------------------------------------------------------------------- drivers
def cart_walking_vectorised(cols: Mapping[str, np.ndarray]) -> list[dict]:
    """Walking push test of every configuration of the columns, NumPy-vectorised."""
    rows = config_rows(cols)
    pre = preview_batch(rows)
    return simulate_vectorised([run_setup(c, p) for c, p in zip(rows, pre)])


def cart_walking_loop(cols: Mapping[str, np.ndarray]) -> list[dict]:
    """Same, simulated configuration by configuration with scalar Python loops."""
    rows = config_rows(cols)
    out = []
    for cfg in rows:
        (pre,) = preview_batch([cfg])
        out.append(simulate_loop(run_setup(cfg, pre)))
    return out
