"""Independent NumPy/SciPy reference, part 1: gait and preview control (SPEC §2.1–2.2).

Written from the SPEC, not from the JAX code (see :mod:`zmpjax.testing.numpy_cart`,
which simulates the push test on top of it):

* the gait of SPEC §2.2 (zero-duration steps left out, footholds i·d_S over
  the steps present, half-cosine transfer, regions support/desired/stance);
* preview gains from ``scipy.linalg.solve_discrete_are`` on the augmented
  system of SPEC §2.1; the feed-forward Σ_j G_p(j) p_ref[k+j] by direct sums
  (no FFT); the preview loop u_k = −G_i Σe − G_x x_k − f_k from rest at p_ref[0].
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import scipy.linalg

REGION_CODES = {"support": 0, "desired": 1, "stance": 2}


# --------------------------------------------------------------------------- config
def config_rows(cols: Mapping[str, np.ndarray]) -> list[dict]:
    """Columns ((n,) arrays, e.g. ``SCENARIO.columns(...)``) -> list of per-config dicts."""
    n = len(next(iter(cols.values())))
    rows = []
    for i in range(n):
        row = {}
        for k, v in cols.items():
            x = np.asarray(v)[i]
            row[k] = x.item() if hasattr(x, "item") else x
        rows.append(row)
    return rows


# --------------------------------------------------------------------------- gait
def gait(cfg: Mapping, dt: float, n: int) -> dict:
    """Desired ZMP and RoT bounds on t_k = k·dt, k < n (SPEC §2.2)."""
    steps = [(cfg["accel_step_time"], cfg["accel_double_support"])]
    steps += [(cfg["step_time"], cfg["double_support"])] * int(cfg["n_steps"])
    steps += [(cfg["stop_step_time"], cfg["stop_double_support"])]
    steps = [(d, f) for d, f in steps if d > 0]
    d_s = cfg["step_size"]
    r = cfg["support_polygon"] / 2 - cfg["safety_margin"]
    region = cfg["zmp_limit_region"]
    region = REGION_CODES[region] if isinstance(region, str) else int(region)
    final = d_s * len(steps)
    t = np.arange(n) * dt
    zmp = np.full(n, final)
    lo_sup, hi_sup, stance = zmp - r, zmp + r, zmp.copy()
    start = 0.0
    for j, (dur, frac) in enumerate(steps):
        fa, fb = j * d_s, (j + 1) * d_s
        tau = t - start
        inside = (tau >= 0) & (tau < dur)
        ss = (1 - frac) * dur
        tr = inside & (tau >= ss)
        s = np.clip((tau - ss) / (frac * dur), 0.0, 1.0)
        zmp[inside] = fa
        zmp[tr] = fa + (fb - fa) * 0.5 * (1 - np.cos(np.pi * s[tr]))
        lo_sup[inside] = fa - r
        hi_sup[inside] = fa + r
        lo_sup[tr] = min(fa, fb) - r  # hull of both feet (either walking direction)
        hi_sup[tr] = max(fa, fb) + r
        stance[inside] = fa
        stance[tr & (s >= 0.5)] = fb
        start += dur
    if region == REGION_CODES["support"]:
        lower, upper = lo_sup, hi_sup
    elif region == REGION_CODES["desired"]:
        lower, upper = zmp - r, zmp + r
    else:
        lower, upper = stance - r, stance + r
    walk_end = start
    return dict(
        zmp=zmp,
        lower=lower,
        upper=upper,
        walk_end=walk_end,
        end=walk_end + cfg["settle_time"],
        final=final,
        r=r,
    )


# --------------------------------------------------------------------------- preview
def cart_table(zc: float, T: float, g: float):
    """Discrete cart-table model (A (3,3), B (3,), C (3,)) at T [s], CoM height zc [m]."""
    A = np.array([[1.0, T, T * T / 2], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    B = np.array([T**3 / 6, T**2 / 2, T])
    C = np.array([1.0, 0.0, -zc / g])
    return A, B, C


def preview_gains(zc, T, Qe, Qx, R, n_preview, g):
    """(Gi, Gx (3,), Gp (n_preview,)) via scipy's DARE on the augmented system."""
    A, B, C = cart_table(zc, T, g)
    At = np.zeros((4, 4))
    At[0, 0] = 1.0
    At[0, 1:] = C @ A
    At[1:, 1:] = A
    Bt = np.concatenate([[C @ B], B])[:, None]
    Qt = np.diag([Qe, Qx, Qx, Qx])
    Rm = np.array([[R]])
    P = scipy.linalg.solve_discrete_are(At, Bt, Qt, Rm)
    S = float(R + (Bt.T @ P @ Bt)[0, 0])
    K = (Bt.T @ P @ At).ravel() / S
    Ac = At - Bt @ K[None, :]
    X = -Ac.T @ P @ np.array([1.0, 0.0, 0.0, 0.0])
    Gp = np.empty(n_preview)
    Gp[0] = -K[0]
    for j in range(1, n_preview):
        Gp[j] = float(Bt[:, 0] @ X) / S
        X = Ac.T @ X
    return K[0], K[1:], Gp


def preview_batch(rows: Sequence[Mapping]) -> list[dict]:
    """Gait, gains and the preview reference of every configuration.

    The preview loop is vectorised over configurations (padded to the longest
    pattern with the final foothold, i.e. the reference held past its end).
    Returns per configuration: pattern dict plus states (n, 3), jerk (n,), T.
    """
    out = []
    for cfg in rows:
        T = cfg["preview_T"]
        walk = cfg["accel_step_time"] + cfg["n_steps"] * cfg["step_time"] + cfg["stop_step_time"]
        n = round((walk + cfg["settle_time"]) / T) + 1
        pat = gait(cfg, T, n)
        NL = round(cfg["preview_horizon"] / T)
        Gi, Gx, Gp = preview_gains(
            cfg["com_height"],
            T,
            cfg["preview_Qe"],
            cfg["preview_Qx"],
            cfg["preview_R"],
            NL,
            cfg["gravity"],
        )
        out.append(dict(pattern=pat, Gi=Gi, Gx=Gx, Gp=Gp, T=T, n=n))
    nc = len(out)
    nmax = max(o["n"] for o in out)
    lmax = max(len(o["Gp"]) for o in out)
    pref = np.empty((nc, nmax + lmax + 1))
    Gp = np.zeros((nc, lmax))
    A = np.empty((nc, 3, 3))
    B = np.empty((nc, 3))
    C = np.empty((nc, 3))
    for c, (o, cfg) in enumerate(zip(out, rows)):
        z = o["pattern"]["zmp"]
        pref[c, : o["n"]] = z
        pref[c, o["n"] :] = z[-1]
        Gp[c, : len(o["Gp"])] = o["Gp"]
        A[c], B[c], C[c] = cart_table(cfg["com_height"], o["T"], cfg["gravity"])
    ff = np.zeros((nc, nmax))
    for j in range(lmax):  # f_k = Σ_j G_p(j+1) p_ref[k+1+j]
        ff += Gp[:, j : j + 1] * pref[:, 1 + j : 1 + j + nmax]
    Gi = np.array([o["Gi"] for o in out])
    Gx = np.array([o["Gx"] for o in out])
    x = np.zeros((nc, 3))
    x[:, 0] = pref[:, 0]
    esum = np.zeros(nc)
    states = np.empty((nc, nmax, 3))
    jerk = np.empty((nc, nmax))
    for k in range(nmax):
        states[:, k] = x
        esum += np.einsum("ci,ci->c", C, x) - pref[:, k]
        u = -Gi * esum - np.einsum("ci,ci->c", Gx, x) - ff[:, k]
        jerk[:, k] = u
        x = np.einsum("cij,cj->ci", A, x) + B * u[:, None]
    for c, o in enumerate(out):
        o["states"] = states[c, : o["n"]]
        o["jerk"] = jerk[c, : o["n"]]
    return out
