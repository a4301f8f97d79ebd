"""Figures of the pose optimisation, drawn from :func:`zmpjax.optimize.run.run_optimisation`'s
results: stick figures before/after, loss traces, surrogate-vs-exact correlation.

Nothing is optimised or simulated here; poses are drawn with the four-link
kinematics (:func:`zmpjax.models.four_link.joint_positions`, ``com``).
"""

from __future__ import annotations

from pathlib import Path

import jax.numpy as jnp
import matplotlib.pyplot as plt
import numpy as np

from zmpjax.analysis.plotting import save_figure
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT


def save_pose_figures(results: dict, corr: dict | None, out: Path) -> list[Path]:
    """Draw every pose-optimisation figure into ``out``; returns the PNG of each, in the
    order poses_before_after, loss_trace (and correlation when ``corr`` is given).

    ``results``: controller -> :func:`zmpjax.optimize.run.optimise_controller`'s dict;
    ``corr``: :func:`zmpjax.optimize.run.correlation_study`'s dict or None.
    """
    figures = plot_poses(results, out)[:1] + plot_loss(results, out)[:1]
    if corr is not None:
        figures += plot_correlation(corr, out)[:1]
    return figures


def _draw(ax, q, style):
    """Stick figure of pose ``q`` (4,) [rad] with its CoM (×) on ``ax``."""
    pts = np.asarray(fl.joint_positions(jnp.asarray(q), params=fl.DEFAULT))
    ax.plot(pts[:, 0], pts[:, 1], marker="o", ms=3, **{"ls": "-", **style})
    c = np.asarray(fl.com(jnp.asarray(q), params=fl.DEFAULT))
    ax.plot(c[0], c[1], "x", ms=7, color=style.get("color", "k"))


def plot_poses(results: dict, out: Path) -> list[Path]:
    """One figure: stick figures before (grey) and after (colour) per controller and height."""
    ctrls = list(results)
    heights = [r["com_height"] for r in results[ctrls[0]]["records"]]
    fig, axes = plt.subplots(
        len(ctrls),
        len(heights),
        figsize=(3.2 * len(heights), 3.6 * len(ctrls)),
        squeeze=False,
        sharex=True,
        sharey=True,
    )
    for i, ctrl in enumerate(ctrls):
        for j, rec in enumerate(results[ctrl]["records"]):
            ax = axes[i, j]
            ax.axvspan(ROT[0], ROT[1], ymax=0.03, color="tab:green", alpha=0.6)
            _draw(ax, rec["q_before"], dict(color="0.55", ls="--", label="energy-optimised"))
            _draw(
                ax,
                rec["q_after"],
                dict(
                    color="tab:red" if ctrl == "mfc" else "tab:blue",
                    label=f"optimised for {ctrl.upper()}",
                ),
            )
            ax.set_title(
                f"{ctrl.upper()}, $y_c$ = {rec['com_height']:.2f} m\n"
                f"{rec['max_impulse_before']:.1f} → {rec['max_impulse_after']:.1f} kg m/s",
                fontsize=9,
            )
            ax.set_aspect("equal")
            ax.grid(alpha=0.3)
            if i == len(ctrls) - 1:
                ax.set_xlabel("x [m]")
            if j == 0:
                ax.set_ylabel("y [m]")
    handles = {
        h.get_label(): h for ax in axes[:, 0] for h in ax.get_lines() if h.get_label()[0] != "_"
    }
    handles = list(handles.values())
    fig.legend(
        handles=handles,
        loc="lower center",
        ncol=len(handles),
        fontsize=8,
        bbox_to_anchor=(0.5, -0.02),
    )
    fig.suptitle(
        "Standing pose before/after optimisation (× CoM, green bar: RoT; "
        "worst-direction largest admissible impulse)",
        fontsize=9,
    )
    return save_figure(fig, out, "poses_before_after")


def plot_loss(results: dict, out: Path) -> list[Path]:
    """Loss per iteration of every lane (thin) and of the selected lane per height (thick)."""
    fig, axes = plt.subplots(1, len(results), figsize=(5 * len(results), 3.6), squeeze=False)
    for ax, (ctrl, res) in zip(axes[0], results.items(), strict=True):
        loss = res["loss"]
        for lane in range(loss.shape[1]):
            ax.plot(loss[:, lane], color="0.8", lw=0.6)
        for k, lane in enumerate(res["lanes"]):
            h = res["records"][k]["com_height"]
            ax.plot(loss[:, lane], lw=1.6, label=f"$y_c$ = {h:.2f} m (selected)")
        ax.set_xlabel("Adam iteration")
        ax.set_ylabel("loss −log p̂ + w·penalty  [−]")
        ax.set_title(f"{ctrl.upper()}: surrogate '{res['records'][0]['surrogate']}'", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return save_figure(fig, out, "loss_trace")


def plot_correlation(corr: dict, out: Path) -> list[Path]:
    """Scatter of each surrogate against the exact worst-case impulse, ρ in the legend."""
    ctrls = list(corr["exact"])
    fig, axes = plt.subplots(1, len(ctrls), figsize=(4.6 * len(ctrls), 3.8), squeeze=False)
    for ax, ctrl in zip(axes[0], ctrls, strict=True):
        ex = np.asarray(corr["exact"][ctrl])
        for s, vals in corr["surrogate"].items():
            vals = np.asarray(vals)
            ax.plot(
                vals / np.median(vals),
                ex,
                "o",
                ms=4,
                alpha=0.8,
                label=f"{s} (median {np.median(vals):.1f} kg m/s): ρ = {corr['spearman'][ctrl][s]:.3f}",
            )
        ax.set_xlabel("surrogate's predicted admissible impulse / its median [−]")
        ax.set_ylabel(f"exact {ctrl.upper()} largest impulse [kg m/s]")
        ax.set_title(f"{corr['n_poses']} random poses, $y_c$ = {corr['com_height']} m", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return save_figure(fig, out, "correlation")
