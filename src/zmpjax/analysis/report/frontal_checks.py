"""Check batch of the frontal-plane report part: mirror symmetry and capture-point basins.

One compiled batch of ``cart_frontal`` runs (two passes: the second places the
impulses relative to the first's reference at the push): the mirror pair
(first support left vs right), pushes standing on both feet against the
ZMP-limit basin of the hull (eq. 2.25), outward pushes on the last stance foot
against the basin at its outer edge, and a mid-walk push against the capture
point of the time-varying support, y_cp(t0) ≤ ω∫e^{−ω(s−t0)} upper(s) ds.
"""

from __future__ import annotations

import numpy as np

from zmpjax.constants import GRAVITY as G
from zmpjax.control.zmp_limit import in_zmp_limit_basin
from zmpjax.scenarios import cart_frontal as cf
from zmpjax.sweep.engine import run_batch

THESIS_R = 3e-3  # preview_R of the thesis-matching variant (configs/thesis_match.yaml)
# check batch: standing on both feet (step width, CoM height) x impulse factors
STAND = dict(n_steps=0, accel_step_time=0.0, stop_step_time=0.0, settle_time=4.0)
STAND_FACTORS = (0.95, 0.99, 1.01, 1.05)
# outward pushes on the last stance foot: (com_height, step_width, foot_width, push time)
LAST_STANCE = ((0.8, 0.2, 0.14, 2.75), (0.5, 0.3, 0.14, 2.6), (0.9, 0.16, 0.16, 3.0))
LAST_FACTORS = (0.9, 0.97, 0.99, 1.01, 1.03, 1.1)
# mid-walk outward push on the first support foot at 3.0 s (left foot SS 2.5-3.3 s,
# transfer to 3.5 s, right foot SS to 4.25 s, then both feet)
MID_WALK = dict(com_height=0.8, step_width=0.2, step_time=1.0, double_support=0.2, n_steps=1)
MID_FACTORS = (0.8, 0.85, 0.9, 0.925, 0.95, 0.975, 1.0, 1.02)
MIRROR = dict(preview_R=THESIS_R, step_time=0.4, step_width=0.14, n_steps=2, impulse_every=0.1)


def columns(configs: list[dict]) -> dict[str, np.ndarray]:
    """Scenario columns of ``cart_frontal`` for a list of configurations (defaults filled in)."""
    defaults = cf.SCENARIO.defaults()
    keys = sorted({k for c in configs for k in c})
    values = {k: np.array([c.get(k, defaults[k]) for c in configs]) for k in keys}
    return cf.SCENARIO.columns(values, n=len(configs))


def _evaluate(cols: dict[str, np.ndarray]) -> dict:
    """The metrics and per-run results of a batch of ``cart_frontal`` configurations
    (its record mode through the engine), with the reference state at each push."""
    rec = run_batch(cf.SCENARIO, cols)
    s = rec["setup"]
    h = cols["preview_T"] / cols["sim_substeps"]
    k = np.clip(np.round(s.t_kick / h[:, None]).astype(int), 0, s.reference.shape[1] - 1)
    return dict(
        rec["metrics"],
        failed=rec["failed"],
        min_margin=s.outcome.min_margin,
        x_end=s.outcome.x_end,
        ref_at_kick=np.take_along_axis(s.reference, k[..., None], axis=1),
    )


def _check_configs(last_scales, mid_scales) -> list[dict]:
    configs = [dict(MIRROR, first_support="left"), dict(MIRROR, first_support="right")]
    for w in (0.14, 0.3):
        for z in (0.5, 0.9):
            bound = (w / 2 + 0.05) / 0.05  # both feet: hull half-width / r_y
            configs += [
                dict(STAND, step_width=w, com_height=z, impulse_scale=f * bound)
                for f in STAND_FACTORS
            ]
    for (z, w, fw, tp), scales in zip(LAST_STANCE, last_scales):
        configs += [
            dict(
                com_height=z,
                step_width=w,
                foot_width=fw,
                n_steps=0,
                impulse_every=tp,
                impulse_scale=s,
            )
            for s in scales
        ]
    configs += [dict(MID_WALK, impulse_every=3.0, impulse_scale=s) for s in mid_scales]
    return configs


def mid_walk_bound(y: float, v: float) -> float:
    """Largest outward impulse scale of MID_WALK at 3.0 s with a viable capture point.

    ẏ_cp = ω(y_cp − p), p(t) ≤ upper(t): y_cp stays bounded iff y_cp(t0) ≤
    ω ∫ e^{−ω(s−t0)} upper(s) ds — eq. 2.25 with a time-varying limit. upper is
    w/2 + r until the right foot's single support [3.5, 4.25] s (−w/2 + r), then
    w/2 + r again (both feet).
    """
    z, w, r = MID_WALK["com_height"], MID_WALK["step_width"], 0.05
    om = np.sqrt(G / z)
    bound = (w / 2 + r) - w * (np.exp(-om * 0.5) - np.exp(-om * 1.25))
    return (bound - y - v / om) / r


def check_batch() -> dict:
    """Run the mirror / basin checks (two passes of one compiled batch); return their facts."""
    n_last = len(LAST_FACTORS)
    probe = columns(_check_configs([[1.0] * n_last] * len(LAST_STANCE), [1.0] * len(MID_FACTORS)))
    static = cf.static_sizes(probe)
    first = _evaluate(probe)
    n_stand = 4 * len(STAND_FACTORS)
    start = 2 + n_stand
    last_scales, last_rows = [], []
    for i, (z, w, fw, _) in enumerate(LAST_STANCE):
        y, v, _ = first["ref_at_kick"][start + i * n_last, 1]
        r = fw / 2 - 0.02
        s_cont = (w / 2 + r - y - v / np.sqrt(G / z)) / r  # capture point on the outer edge
        last_scales.append([f * s_cont for f in LAST_FACTORS])
        last_rows.append((y, v, w / 2 + r))
    mid = start + len(LAST_STANCE) * n_last
    y, v, _ = first["ref_at_kick"][mid, 1]
    s_mid = mid_walk_bound(y, v)
    cols = columns(_check_configs(last_scales, [f * s_mid for f in MID_FACTORS]))
    out = _evaluate(cols)

    # mirror: run by run, a + push with the left foot first is a − push with the right first
    n = static["n_impulses"]
    swap = np.concatenate([np.arange(n, 2 * n), np.arange(n), [2 * n]])
    mirror = bool(
        np.array_equal(out["failed"][0], out["failed"][1][swap])
        and np.allclose(out["min_margin"][0], out["min_margin"][1][swap], atol=1e-12)
        and np.allclose(out["x_end"][0], -out["x_end"][1][swap], rtol=1e-9, atol=1e-12)
        and out["stable"][0] == out["stable"][1]
        and out["first_failure_sign"][0] == -out["first_failure_sign"][1]
    )
    # standing on both feet: verdict vs the ZMP-limit basin of the hull (eq. 2.25)
    rows = slice(2, start)
    w = cols["step_width"][rows]
    r = cols["foot_width"][rows] / 2 - cols["safety_margin"][rows]
    dv = out["impulse"][rows] / cols["mass"][rows]
    basin = np.asarray(
        in_zmp_limit_basin(
            0.0, dv, cols["com_height"][rows], -(w / 2 + r), w / 2 + r, cols["gravity"][rows]
        )
    )
    stand_agree = int(np.sum(out["stable"][rows] == basin))
    # last stance foot: the outward push's verdict vs the basin at the foot's outer edge
    last_agree, last_total = 0, 0
    for i, (y, v, edge) in enumerate(last_rows):
        idx = np.arange(start + i * n_last, start + (i + 1) * n_last)
        dv = out["impulse"][idx] / cols["mass"][idx]
        g, z = cols["gravity"][idx[0]], cols["com_height"][idx[0]]
        inside = np.asarray(in_zmp_limit_basin(y, v + dv, z, -edge, edge, g))
        last_agree += int(np.sum(~out["failed"][idx, 1] == inside))
        last_total += n_last
    # mid-walk: the simulated limit as a fraction of the time-varying bound
    failed_mid = out["failed"][mid : mid + len(MID_FACTORS), 1]
    factors = np.asarray(MID_FACTORS)
    survived = factors[~failed_mid]
    return dict(
        mirror=mirror,
        mirror_failed=int(out["n_failed"][0]),
        stand=(stand_agree, n_stand, int(basin.sum())),
        last=(last_agree, last_total),
        mid_bound=s_mid,
        mid_reached=float(survived.max()) if survived.size else 0.0,
        mid_first_fail=float(factors[failed_mid].min()) if failed_mid.any() else np.inf,
        mid_monotone=bool(np.all(np.diff(failed_mid.astype(int)) >= 0)),
    )
