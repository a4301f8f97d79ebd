"""References for the event-exact rollout (:mod:`zmpjax.sim.cart_exact`, issue 27).

Two independent checks of the continuous closed loop of the combined stabiliser:

* :func:`compare_runs`: the plain discrete rollout (:func:`zmpjax.sim.cart.rollout`,
  force held over h, the jerk-input reference sampled at h) at several h, its O(h)
  sequence extrapolated by Richardson, R = 2 f(h/2) − f(h), with the error bar
  max(|R(h/2) − R(h)|, |f(h/2) − f(h)|) (the change of the extrapolate between the two
  finest pairs, at least the last increment);
* :func:`ivp_run`: SciPy ``solve_ivp`` (DOP853, rtol 1e-10) of the same hybrid system
  with ``events=`` for the switches, the basin test of the NumPy reference
  (:func:`zmpjax.testing.numpy_cart.lqr_extremes`), not the library's.

Four gaits of one length (``step_time`` 0.9 s, so one set of static sizes and one
compile each): both basins, preview_R 1e-6 and 3e-3 (:data:`GAITS`).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

from zmpjax.scenarios.cart_walking import cart_walking_params
from zmpjax.sim import cart_exact
from zmpjax.sim.cart import CONTROLLERS, Pushes, controller_reference, rollout
from zmpjax.sim.planes import sagittal_plane
from zmpjax.sim.push_test import STABILISER, push_plan
from zmpjax.testing.numpy_cart import lqr_extremes

_COMMON = dict(step_time=0.9, n_steps=2)
GAITS = (
    dict(com_height=0.6, double_support=0.3, step_size=0.45, preview_R=3e-3, lqr_basin="symmetric"),
    dict(com_height=0.9, double_support=0.2, step_size=0.3, preview_R=3e-3, lqr_basin="region"),
    dict(com_height=0.5, double_support=0.5, step_size=0.45, preview_R=1e-6, lqr_basin="region"),
    dict(com_height=0.7, double_support=0.1, step_size=0.2, preview_R=1e-6, lqr_basin="symmetric"),
)
QUANTITIES = ("x_end", "min_margin", "limit_time")


def gait_params(kw: dict):
    """The configuration of one of :data:`GAITS` (binary push test, 5 ms)."""
    return cart_walking_params(**_COMMON, **kw)


@jax.jit
def _plan(p):
    plan = push_plan(p, *sagittal_plane(p)[:2])
    ref = cart_exact.exact_reference(plan, 1)
    end = jnp.round(plan.pattern.end / ref.T).astype(jnp.int32)
    return ref, plan.law, plan.impulse / p.model.mass, plan.t_kick, plan.kick_valid, end


@jax.jit
def _exact(law, ref, pushes):
    return cart_exact.rollout_exact(law, (ref.states[0, 0], ref.states[0, 1]), ref, pushes)


def _plain(p, law, ref, pushes, sub: int):
    return _plain_jit(p, law, ref, pushes, sub)


def _plain_fn(p, law, ref, pushes, sub):
    h = ref.T / sub
    tau = jnp.arange(sub) * h
    x, v, a = jax.vmap(lambda r, j: cart_exact._ref_at(r, j, tau))(ref.states, ref.jerk)
    states = jnp.stack([x, v, a], -1).reshape(-1, 3)
    pattern = sagittal_plane(p)[0](h, ref.states.shape[0] * sub)
    reference = controller_reference(STABILISER, law, states, pattern.lower, pattern.upper)
    fine = Pushes(
        pushes.kick, jnp.where(pushes.index < 0, -1, pushes.index * sub), pushes.end_index * sub
    )
    x0 = (states[0, 0], states[0, 1])
    return rollout(CONTROLLERS[STABILISER], law, p.model, h, x0, reference, fine)


_plain_jit = jax.jit(_plain_fn, static_argnums=4)


def pick_runs(valid: np.ndarray, n_runs: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``n_runs`` seeded (slot, sign) pairs among the valid impulse slots."""
    rng = np.random.default_rng(seed)
    slots = np.sort(rng.choice(np.flatnonzero(valid), n_runs, replace=False))
    return slots, np.where(np.arange(n_runs) % 2 == 0, 1.0, -1.0)


def compare_runs(kw: dict, n_runs: int = 6, subs=(5, 10, 20, 40), seed: int = 0) -> pd.DataFrame:
    """Per pushed run of gait ``kw``: the exact outcome, the plain one at h = T/sub for
    each sub (ascending), the Richardson extrapolate of the two finest and its error bar
    (module docstring; for the limit time, which the plain rollout counts in samples,
    plus 3 h_fine per switch), and the exact rollout's event counts."""
    p = gait_params(kw)
    ref, law, dv, t_kick, valid, end = _plan(p)
    slots, signs = pick_runs(np.asarray(valid), n_runs, seed)
    at = np.round(np.asarray(t_kick)[slots] / float(ref.T)).astype(np.int32)
    pushes = Pushes(jnp.asarray(signs * float(dv)), jnp.asarray(at), end)
    ex, stats = _exact(law, ref, pushes)
    df = pd.DataFrame(
        dict(
            slot=slots,
            sign=signs,
            events=np.asarray(stats.events),
            overflow=np.asarray(stats.overflow),
        )
    )
    plain = {s: _plain(p, law, ref, pushes, s) for s in subs}
    for q in QUANTITIES:
        df[f"{q}_exact"] = np.asarray(getattr(ex, q))
        seq = [np.asarray(getattr(plain[s], q)) for s in subs]
        for s, f in zip(subs, seq, strict=True):
            df[f"{q}_{s}"] = f
        r_fine = 2 * seq[-1] - seq[-2]
        r_coarse = 2 * seq[-2] - seq[-3]
        df[f"{q}_rich"] = r_fine
        # the change of the extrapolate, at least the last increment (an O(h²) quantity,
        # the sampled minimum of a smooth margin, is not O(h): the increment bounds it)
        bar = np.maximum(np.abs(r_fine - r_coarse), np.abs(seq[-1] - seq[-2]))
        if q == "limit_time":  # counted in samples: up to h_fine per switch and per R term
            bar = bar + 3 * float(ref.T) / subs[-1] * (1 + df["events"].to_numpy())
        df[f"{q}_bar"] = bar
    return df


def ivp_run(kw: dict, slot: int, sign: float, rtol: float = 1e-10) -> dict:
    """One pushed run of gait ``kw`` by ``solve_ivp`` (module docstring): x_end, limit time
    [s] and the number of switches. The reference's polynomials and the controller's
    constants come from the plan; the dynamics, the mode rule and the events are written
    here from thesis eq. 2.5, 2.18 and the SPEC's basin definitions."""
    p = gait_params(kw)
    ref, law, dv, t_kick, _, end = jax.device_get(_plan(p))
    T, m, kp, kd = float(ref.T), float(law.mass), float(law.Kp), float(law.Kd)
    zc, g = float(p.model.com_height), float(p.model.gravity)
    c, w = zc / g, np.sqrt(g / zc)
    xi_lim, shrink, region = float(law.lqr_xi_lim), float(law.lqr_shrink), bool(law.region_basin)
    S, J, LO, UP = (np.asarray(a) for a in (ref.states, ref.jerk, ref.lower, ref.upper))
    kick_at = round(float(t_kick[slot]) / T)

    def refs(k, tau):
        r, j = S[k], J[k]
        return (
            r[0] + r[1] * tau + r[2] * tau**2 / 2 + j * tau**3 / 6,
            r[1] + r[2] * tau + j * tau**2 / 2,
            r[2] + j * tau,
        )

    def excess(k, tau, y):
        xr, vr, ar = refs(k, tau)
        lo, hi = lqr_extremes(y[0] - xr, y[1] - vr, kp, kd, m, zc, g)
        pp = xr - c * ar
        b_hi = UP[k] - pp - shrink if region else xi_lim
        b_lo = LO[k] - pp + shrink if region else -xi_lim
        return max(hi - b_hi, b_lo - lo)

    def zeta(k, tau, y):
        xr, vr, _ = refs(k, tau)
        return (y[0] - xr) + (y[1] - vr) / w

    y = np.array([S[0, 0], S[0, 1]])
    mode, limit_t, switches = 0, 0.0, 0
    for k in range(int(end)):
        if k == kick_at:
            y = y + np.array([0.0, sign * float(dv)])
        if excess(k, 0.0, y) > (1e-12 if mode == 0 else 0.0):
            mode = 1 if zeta(k, 0.0, y) > 0 else 2
        else:
            mode = 0
        tau = 0.0
        for _ in range(8):

            def rhs(t, s, k=k, mode=mode):
                xr, vr, ar = refs(k, t)
                if mode == 0:
                    return [s[1], -(kp * (s[0] - xr) + kd * (s[1] - vr)) / m + ar]
                pb = UP[k] if mode == 1 else LO[k]
                return [s[1], w * w * (s[0] - pb)]

            if mode == 0:
                evs = [lambda t, s, k=k: excess(k, t, s) - 1e-12]
            else:
                sg = 1.0 if mode == 1 else -1.0
                evs = [
                    lambda t, s, k=k: excess(k, t, s),
                    lambda t, s, k=k, sg=sg: sg * zeta(k, t, s),
                ]
            for e, d in zip(evs, (1.0,) if mode == 0 else (-1.0, -1.0), strict=True):
                e.terminal, e.direction = True, d
            sol = solve_ivp(rhs, (tau, T), y, method="DOP853", rtol=rtol, atol=1e-13, events=evs)
            y = sol.y[:, -1]
            t_stop = sol.t[-1]
            limit_t += (t_stop - tau) if mode else 0.0
            if sol.status != 1:  # reached T
                break
            switches += 1
            if mode == 0:
                mode = 1 if zeta(k, t_stop, y) > 0 else 2
            elif len(sol.t_events[0]):
                mode = 0
            else:
                raise RuntimeError(f"bound switch (sliding) at interval {k}: not modelled here")
            tau = t_stop
        else:
            raise RuntimeError(f"more than 8 switches in interval {k}")
    return dict(x_end=float(y[0]), v_end=float(y[1]), limit_time=limit_t, switches=switches)
