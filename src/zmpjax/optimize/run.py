"""The pose-optimisation pipeline behind ``zmpjax optimize-pose`` and the report section.

For each controller and CoM height: Adam on the controller's surrogate from
``n_starts`` starting poses (the energy-optimised pose and random admissible
ones), all (start, height) lanes in one vmapped call; the best admissible
end pose per height (largest surrogate) is verified with the exact bisection
in both push directions, against the energy-optimised pose. Robustness is the
worst case over the two directions (``max_impulse_*``, kg m/s).

Outputs in ``out``: ``summary.json`` (one record per (controller, com_height); a record
whose optimised pose violates the joint limits, misses its CoM target or whose verified
impulse is not finite has ``feasible`` false and its reasons in ``problems``, and
``zmpjax optimize-pose`` reports it as a failure),
``poses.json`` (every optimised pose), ``correlation.json`` (Spearman ρ of each
surrogate vs the exact values over random poses) and the figures the caller's
``plot`` draws from the results (``zmpjax optimize-pose`` and the report pass
:func:`zmpjax.analysis.pose_figures.save_pose_figures`: ``loss_trace``,
``poses_before_after`` and ``correlation``, PNG + PDF). Optimisation draws
nothing itself: figures are analysis, a layer above.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
from scipy.stats import spearmanr

from zmpjax.models import four_link as fl
from zmpjax.optimize import constraints as cons
from zmpjax.optimize import pose_opt as po
from zmpjax.optimize import surrogate as sur
from zmpjax.optimize.config import PoseOptConfig

JOINTS = ("ankle", "knee", "hip", "shoulder")
COM_TOLERANCE = 1e-3  # m: the optimised pose's CoM off its target by more is a failure


def problems(record: dict, limits: tuple[np.ndarray, np.ndarray]) -> list[str]:
    """Why one (controller, height) result is not a success, in words (empty: it is): the
    optimised pose outside the joint limits (the joint, its angle and the limit), its CoM
    off the target, a non-finite verified impulse."""
    out = []
    q = np.asarray(record["q_after"], float)
    lo, hi = (np.asarray(a, float) for a in limits)
    for name, v, a, b in zip(JOINTS, q, lo, hi, strict=True):
        if not a <= v <= b:
            out.append(f"{name} {v:.3f} rad outside the joint limits [{a:.3f}, {b:.3f}]")
    if not record["com_error_m"] <= COM_TOLERANCE:
        out.append(f"CoM {record['com_error_m']:.3g} m off its target")
    for k in ("max_impulse_before", "max_impulse_after"):
        if not np.isfinite(record[k]):
            out.append(f"{k} is {record[k]}")
    return out


def _log(quiet: bool, msg: str) -> None:
    if not quiet:
        print(msg, flush=True)


def starting_poses(cfg: PoseOptConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u0 (B, 2), heights (B,), reference poses (H, 4)): per height the energy-optimised
    pose then n_starts − 1 random admissible ones (seeded)."""
    us, hs = [], []
    refs = np.asarray(cons.reference_poses(np.asarray(cfg.com_heights), params=fl.DEFAULT))
    key = jax.random.PRNGKey(cfg.seed)
    for h, q_ref in zip(cfg.com_heights, refs, strict=True):
        us.append(np.asarray(cons.upper_body(jnp.asarray(q_ref))))
        if cfg.n_starts > 1:
            key, sub = jax.random.split(key)
            us.extend(cons.random_admissible(sub, cfg.n_starts - 1, h, fl.DEFAULT, cfg.limits))
        hs.extend([h] * cfg.n_starts)
    return np.array(us), np.array(hs), refs


def correlation_study(cfg: PoseOptConfig, quiet: bool = True) -> dict:
    """Spearman ρ between each surrogate and the exact worst-case impulse per controller."""
    c = cfg.correlation
    us = cons.random_admissible(
        jax.random.PRNGKey(cfg.seed + 1), c.n_poses, c.com_height, fl.DEFAULT, cfg.limits
    )
    qs = jax.vmap(lambda u: cons.pose(u, c.com_height, params=fl.DEFAULT))(jnp.asarray(us))
    cp = po.single(po.controller_params("mfc"))
    values = {
        s: np.asarray(
            jax.jit(
                jax.vmap(lambda q, s=s: sur.capacity(s, q, cp, fl.DEFAULT, cfg.rollout_impulse))
            )(qs)
        )
        for s in c.surrogates
    }
    exact = {}
    for ctrl in cfg.controllers:
        ex = po.exact_max_impulse(
            np.asarray(qs),
            np.full(c.n_poses, c.com_height),
            ctrl,
            cfg.verify.impulse_max[ctrl],
            cfg.verify.resolution,
            cfg.verify.sim_time,
        )
        exact[ctrl] = ex["min"]
    rho = {
        ctrl: {s: float(spearmanr(values[s], exact[ctrl]).statistic) for s in c.surrogates}
        for ctrl in cfg.controllers
    }
    _log(quiet, f"correlation over {c.n_poses} poses at {c.com_height} m: {rho}")
    return dict(
        com_height=c.com_height,
        n_poses=c.n_poses,
        spearman=rho,
        surrogate={s: v.tolist() for s, v in values.items()},
        exact={k: v.tolist() for k, v in exact.items()},
        q=np.asarray(qs).tolist(),
    )


def optimise_controller(cfg: PoseOptConfig, controller: str, quiet: bool = True) -> dict:
    """Optimise, select and verify the poses of one controller at every configured height."""
    u0, hs, refs = starting_poses(cfg)
    surrogate = cfg.surrogate[controller]
    cp = po.single(po.controller_params(controller if surrogate == "rollout" else "mfc"))
    t0 = time.perf_counter()
    res = po.optimise(
        u0,
        hs,
        surrogate,
        cfg.n_iter,
        cfg.learning_rate,
        cfg.penalty_weight,
        cfg.limits,
        cp,
        cfg.rollout_impulse,
    )
    jax.block_until_ready(res.q)
    seconds = time.perf_counter() - t0
    adm = np.asarray(
        jax.vmap(lambda q, u, h: cons.admissible(q, u, h, fl.DEFAULT, cfg.limits))(
            res.q, res.u, jnp.asarray(hs)
        )
    )
    cap_end = np.asarray(res.capacity)[-1]
    q_end = np.asarray(res.q)
    best = []
    for k, _ in enumerate(cfg.com_heights):
        lanes = np.arange(k * cfg.n_starts, (k + 1) * cfg.n_starts)
        ok = lanes[adm[lanes]]
        best.append(int(ok[np.argmax(cap_end[ok])]) if ok.size else int(lanes[0]))
    best = np.array(best)
    heights = np.array(cfg.com_heights)
    ex = po.exact_max_impulse(
        np.concatenate([refs, q_end[best]]),
        np.concatenate([heights, heights]),
        controller,
        cfg.verify.impulse_max[controller],
        cfg.verify.resolution,
        cfg.verify.sim_time,
    )
    n = len(heights)
    cap_ref = np.asarray(
        jax.vmap(lambda q: sur.capacity(surrogate, q, cp, fl.DEFAULT, cfg.rollout_impulse))(
            jnp.asarray(refs)
        )
    )
    records = []
    for k, h in enumerate(heights):
        q_after = q_end[best[k]]
        com = np.asarray(fl.com(jnp.asarray(q_after), params=fl.DEFAULT))
        records.append(
            dict(
                controller=controller,
                com_height=float(h),
                surrogate=surrogate,
                q_before=refs[k].tolist(),
                q_after=q_after.tolist(),
                max_impulse_before=float(ex["min"][k]),
                max_impulse_after=float(ex["min"][n + k]),
                max_impulse_before_fwd_bwd=[float(ex["forward"][k]), float(ex["backward"][k])],
                max_impulse_after_fwd_bwd=[
                    float(ex["forward"][n + k]),
                    float(ex["backward"][n + k]),
                ],
                improvement=float(ex["min"][n + k] / ex["min"][k] - 1.0),
                surrogate_before=float(cap_ref[k]),
                surrogate_after=float(cap_end[best[k]]),
                com_error_m=float(np.max(np.abs(com - [fl.ROT_CENTRE, h]))),
                within_joint_limits=bool(
                    np.all((q_after >= cfg.limits[0]) & (q_after <= cfg.limits[1]))
                ),
                saturated=bool(ex["saturated"][k] or ex["saturated"][n + k]),
                best_start=int(best[k] - k * cfg.n_starts),
                within_joint_limits_before=bool(
                    np.all((refs[k] >= cfg.limits[0]) & (refs[k] <= cfg.limits[1]))
                ),
            )
        )
        records[-1]["problems"] = problems(records[-1], cfg.limits)
        records[-1]["feasible"] = not records[-1]["problems"]
        r = records[-1]
        verdict = "" if r["feasible"] else " (INFEASIBLE: " + "; ".join(r["problems"]) + ")"
        _log(
            quiet,
            f"{controller} y_c {h:.2f} m: {r['max_impulse_before']:.2f} -> "
            f"{r['max_impulse_after']:.2f} kg m/s{verdict}",
        )
    return dict(
        records=records,
        loss=np.asarray(res.loss),
        lanes=best,
        heights=hs,
        q_all=q_end,
        admissible=adm,
        seconds=seconds,
    )


PlotFn = Callable[[dict, dict | None, Path], list[Path]]


def run_optimisation(
    cfg: PoseOptConfig, out: Path, quiet: bool = True, plot: PlotFn | None = None
) -> dict:
    """Run the whole pipeline into ``out``; returns the summary (also ``summary.json``).

    ``plot(results, correlation, out) -> figure files``: draws the figures from
    ``results`` (controller -> :func:`optimise_controller`'s dict) and the
    :func:`correlation_study` (None when not configured); the summary's
    ``figures`` lists the files it returns. Without ``plot`` nothing is drawn.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = {c: optimise_controller(cfg, c, quiet) for c in cfg.controllers}
    records = [r for c in cfg.controllers for r in results[c]["records"]]
    summary = dict(
        records=records,
        config=cfg.model_dump(),
        seconds={c: results[c]["seconds"] for c in cfg.controllers},
    )
    corr = None
    if cfg.correlation is not None:
        corr = correlation_study(cfg, quiet)
        (out / "correlation.json").write_text(json.dumps(corr, indent=1))
        summary["spearman"] = corr["spearman"]
    figures = plot(results, corr, out) if plot is not None else []
    summary["figures"] = [str(p) for p in figures]
    poses = {
        c: dict(
            com_height=results[c]["heights"].tolist(),
            q=results[c]["q_all"].tolist(),
            admissible=results[c]["admissible"].tolist(),
        )
        for c in cfg.controllers
    }
    (out / "poses.json").write_text(json.dumps(poses, indent=1))
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary
