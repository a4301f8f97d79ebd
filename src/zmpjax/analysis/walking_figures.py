"""Time-domain figures of the walking push test (thesis Fig. 2.6a, 2.9a/b).

Fig. 2.6a: desired ZMP, the preview reference's planned ZMP (its overshoot)
and CoM, with the RoT. Fig. 2.9: every pushed run of the walking test
(worst admissible single-support impulse every 0.05 s, both signs) overlaid
— CoM and ZMP — with the support RoT, with and without the acceleration and
stopping steps. ``plot_walking`` draws any configuration (``zmpjax simulate``).
The time series are ``cart_walking``'s record (:func:`zmpjax.sweep.engine.run_one`).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection

from zmpjax.analysis.plotting import save_figure
from zmpjax.scenarios import get_scenario
from zmpjax.sim.push_test import FAILURE_MODES
from zmpjax.sweep.engine import run_one

FIG_2_6A = dict(com_height=0.8, step_size=0.3, step_time=1.0, double_support=0.3)
FIG_2_9 = dict(com_height=0.5, step_size=0.3, step_time=1.0, double_support=0.5)
NO_ACCEL_STOP = dict(accel_step_time=0.0, stop_step_time=0.0)


def _rot(ax, t, pattern, label="RoT (support polygon)"):
    ax.fill_between(
        t,
        pattern["lower"],
        pattern["upper"],
        color="tab:green",
        alpha=0.12,
        step="post",
        label=label,
    )
    ax.plot(t, pattern["lower"], color="tab:green", lw=0.8, drawstyle="steps-post")
    ax.plot(t, pattern["upper"], color="tab:green", lw=0.8, drawstyle="steps-post")


def recorded_walk(overrides: dict) -> tuple[dict, dict]:
    """(parameter values, record) of one ``cart_walking`` configuration (its record mode):
    what :func:`draw_fig_2_6a` and :func:`draw_walking` draw."""
    scenario = get_scenario("cart_walking")
    values = {**scenario.defaults(), **overrides}
    return values, run_one(scenario, overrides, record=True)


def _runs(ax, t: np.ndarray, runs: np.ndarray, color: str, lw: float, alpha: float) -> None:
    """The pushed runs (columns of ``runs`` over ``t``) as one collection, rasterised in
    vector output: a walk's hundreds of runs drew 4-8 s per figure as separate lines, most
    of it writing their points into the PDF; the PNG is drawn the same either way."""
    segments = np.stack([np.broadcast_to(t[:, None], runs.shape), runs], axis=-1)
    lines = LineCollection(
        segments.transpose(1, 0, 2), colors=color, linewidths=lw, alpha=alpha, rasterized=True
    )
    ax.add_collection(lines)
    ax.autoscale_view()


def fig_2_6a(out_dir, **overrides) -> list[Path]:
    """Desired vs planned ZMP and CoM reference (thesis Fig. 2.6a)."""
    return draw_fig_2_6a(out_dir, *recorded_walk({**FIG_2_6A, **overrides}))


def draw_fig_2_6a(out_dir, p: dict, rec: dict) -> list[Path]:
    """Fig. 2.6a from one walk's values and record (:func:`recorded_walk`)."""
    s = rec["setup"]
    end = round(float(s.pattern.end) / float(p["preview_T"])) + 1
    t = np.asarray(s.pattern.t)[:end]
    pat = {k: np.asarray(getattr(s.pattern, k))[:end] for k in ("lower", "upper", "zmp")}
    planned = np.asarray(s.planned_zmp)[:end]
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, height_ratios=[2.2, 1])
    _rot(ax, t, pat)
    ax.plot(t, pat["zmp"], color="k", ls="--", lw=1.2, label="desired ZMP")
    ax.plot(t, planned, color="tab:orange", lw=1.4, label="planned ZMP (preview reference)")
    ax.plot(t, np.asarray(s.reference)[:end, 0], color="tab:blue", lw=1.6, label="reference CoM")
    ax.set_ylabel("x [m]")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(
        f"Preview reference, z_c {float(p['com_height']):.2f} m, "
        f"d_S {float(p['step_size']):.2f} m, "
        f"T_S {float(p['step_time']):.1f} s, f_DS {float(p['double_support']):.0%}"
    )
    r = float(s.rot_half_width)
    ax2.plot(t, (planned - pat["zmp"]) / r * 100, color="tab:orange", lw=1.2)
    ax2.axhline(0, color="k", lw=0.6)
    ax2.set_ylabel("planned − desired\nZMP [% of RoT half-width]")
    ax2.set_xlabel("time t [s]")
    ax2.set_xlim(t[0], t[-1])
    return save_figure(fig, out_dir, "fig_2_6a_reference")


def plot_walking(
    out_dir, name: str, title: str | None = None, **overrides
) -> tuple[list[Path], dict]:
    """All pushed runs of one configuration's walking test; returns (paths, metrics)."""
    return draw_walking(out_dir, name, title, *recorded_walk(overrides))


def draw_walking(
    out_dir, name: str, title: str | None, p: dict, rec: dict
) -> tuple[list[Path], dict]:
    """:func:`plot_walking` from one walk's values and record (:func:`recorded_walk`)."""
    s = rec["setup"]
    metrics = {k: np.asarray(v).item() for k, v in rec["metrics"].items()}
    h = float(p["preview_T"]) / int(p["sim_substeps"])
    end = round(float(s.sim_pattern.end) / h) + 1
    t = np.asarray(s.sim_pattern.t)[:end]
    pat = {k: np.asarray(getattr(s.sim_pattern, k))[:end] for k in ("lower", "upper", "zmp")}
    traj = s.outcome.trajectory
    valid = np.concatenate([np.asarray(s.kick_valid)] * 2)
    failed = np.asarray(rec["failed"])[:-1]
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for ax, key, label in ((axes[0], "x", "CoM"), (axes[1], "zmp", "ZMP")):
        _rot(ax, t, pat)
        runs = np.asarray(traj[key])[:end, :-1]
        ok = valid & ~failed
        _runs(ax, t, runs[:, ok], color="tab:blue", lw=0.3, alpha=0.25)
        if np.any(valid & failed):
            _runs(ax, t, runs[:, valid & failed], color="tab:red", lw=0.5, alpha=0.6)
        ax.plot([], [], color="tab:blue", lw=1, label=f"{label}, survived pushes ({int(ok.sum())})")
        ax.plot(
            [],
            [],
            color="tab:red",
            lw=1,
            label=f"{label}, failed pushes ({int((valid & failed).sum())})",
        )
        ax.plot(t, np.asarray(traj[key])[:end, -1], color="k", lw=1.2, label=f"{label}, no push")
        ax.set_ylabel(f"{label} x [m]")
        lo, hi = pat["lower"].min() - 0.3, pat["upper"].max() + 0.3
        ax.set_ylim(lo, hi)
        ax.legend(loc="upper left", fontsize=8)
    axes[1].plot(t, pat["zmp"], color="k", ls="--", lw=0.8, label="desired ZMP")
    axes[1].set_xlabel("time t [s]")
    axes[1].set_xlim(t[0], t[-1])
    verdict = (
        "stable"
        if metrics["stable"]
        else f"unstable ({FAILURE_MODES[int(metrics['failure_mode'])]})"
    )
    axes[0].set_title(
        (title + "\n" if title else "")
        + f"z_c {float(p['com_height']):.2f} m, d_S {float(p['step_size']):.2f} m, "
        f"T_S {float(p['step_time']):.2f} s, "
        f"f_DS {float(p['double_support']):.0%}, push ±{float(s.impulse):.1f} kg m/s every "
        f"{float(p['impulse_every']):.2f} s: {verdict}, "
        f"{metrics['n_failed']}/{metrics['n_impulses']} failed",
        fontsize=9,
    )
    return save_figure(fig, out_dir, name), metrics


FIG_2_9_WALKS = {  # figure name -> (title, configuration)
    "fig_2_9a_with_accel_stop": ("Fig. 2.9a: with acceleration and stopping steps", FIG_2_9),
    "fig_2_9b_without_accel_stop": (
        "Fig. 2.9b: without acceleration and stopping steps",
        {**FIG_2_9, **NO_ACCEL_STOP},
    ),
}


def fig_2_9(out_dir, **overrides) -> list[Path]:
    """Fig. 2.9a (with acceleration/stopping steps) and 2.9b (without)."""
    return [
        path
        for name, (title, config) in FIG_2_9_WALKS.items()
        for path in plot_walking(out_dir, name, title, **{**config, **overrides})[0]
    ]


def walking_figures(out_dir) -> list[Path]:
    """Fig. 2.6a and Fig. 2.9a/b with the thesis's configurations."""
    return fig_2_6a(out_dir) + fig_2_9(out_dir)
