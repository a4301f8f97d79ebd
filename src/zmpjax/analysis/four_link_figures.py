"""Four-link figures of thesis ch. 3: Fig. 3.3a/b (mapping, CoM height), 3.5a (MFC tracking), 3.5b (MPC vs MFC, the report's), 3.6a/b (ZMP peaks, ankle angular momentum).

Both mapping variants (constant / counter-rotating upper body, :mod:`zmpjax.models.poses`)
at y_c = 0.7 m; tracking with the default ``four_link_tracking`` configuration.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import jax
import jax.numpy as jnp
import matplotlib.pyplot as plt
import numpy as np

from zmpjax.analysis.plotting import save_figure
from zmpjax.models import four_link as fl
from zmpjax.models.poses import make_mapping, map_com
from zmpjax.scenarios import four_link_tracking as trk
from zmpjax.sweep.engine import run_one

VARIANTS = (("constant", "--"), ("counter", "-"))
JOINTS = ("θ1 ankle", "θ2 knee", "θ3 hip", "θ4 shoulder")


def mapping_figures(out_dir: str | Path, com_height: float = 0.7) -> list[Path]:
    """Fig. 3.3a (q_ref(x_CoM) per joint) and Fig. 3.3b (resulting CoM height)."""
    xs = jnp.linspace(fl.ROT[0], fl.ROT[1], 201)
    fa, axa = plt.subplots(figsize=(6.5, 4))
    fb, axb = plt.subplots(figsize=(6, 3.5))
    for name, ls in VARIANTS:
        m = make_mapping(com_height, name == "counter", params=fl.DEFAULT)
        q = jax.vmap(lambda x, m=m: map_com(m, x)[0])(xs)
        y = jax.vmap(lambda x: fl.com(x, fl.DEFAULT))(q)[:, 1]
        for j in range(4):
            axa.plot(xs, q[:, j], ls, color=f"C{j}", label=f"{JOINTS[j]} ({name})")
        axa.plot(np.stack([fl.ROT[0], float(m.x0), fl.ROT[1]]), m.poses, "k.", ms=4)
        axb.plot(xs, (y - com_height) * 1e3, ls, color="k", label=name)
    for ax in (axa, axb):
        _rot_edges(ax, vertical=True)
    axa.set(
        xlabel="x_CoM [m]",
        ylabel="joint angle q_ref (relative) [rad]",
        title=f"Fig. 3.3a mapping function (y_c = {com_height} m; dots: the three poses)",
    )
    axa.legend(fontsize=7, ncol=2, loc="center left", bbox_to_anchor=(1.01, 0.5))
    axb.set(
        xlabel="x_CoM [m]",
        ylabel="y_CoM − y_c [mm]",
        title=f"Fig. 3.3b CoM height (y_c = {com_height} m)",
    )
    axb.legend()
    return save_figure(fa, out_dir, "fig3_3a_mapping") + save_figure(
        fb, out_dir, "fig3_3b_com_height"
    )


def _rot_edges(ax, vertical: bool = False) -> None:
    """Draw the RoT limits [−0.04, 0.18] m (dashed) and shade the RoT."""
    span, line = (ax.axvspan, ax.axvline) if vertical else (ax.axhspan, ax.axhline)
    span(*fl.ROT, color="g", alpha=0.06, lw=0)
    for i, edge in enumerate(fl.ROT):
        line(edge, color="g", ls="--", lw=1, label="RoT limits" if i == 0 else None)


def _tracking_axes(ax, title: str) -> None:
    """Fig. 3.5a/b's axes: the RoT, its limits ± 2 cm, labels, ``title``, the legend beside."""
    _rot_edges(ax)
    ax.set(
        ylim=(fl.ROT[0] - 0.02, fl.ROT[1] + 0.02),
        xlabel="t [s]",
        ylabel="CoM x, ZMP [m]",
        title=title,
    )
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))


def tracking_runs(overrides: dict | None = None):
    """Recorded tracking of both variants (``four_link_tracking`` through
    :func:`zmpjax.sweep.engine.run_one`): {name: (time, trace, ref, metrics)}, trace with
    ``com``, ``zmp``, ``ankle_momentum``, ``centroidal_momentum``, ref = (CoM, None,
    None, planned ZMP, desired ZMP)."""
    out = {}
    for name, _ in VARIANTS:
        rec = run_one(trk.SCENARIO, {**(overrides or {}), "mapping": name})
        metrics = {k: float(rec[k]) for k in trk.SCENARIO.metrics}
        ref = (rec["com_ref"], None, None, rec["planned"], rec["desired"])
        out[name] = (rec["t"], SimpleNamespace(**rec), ref, metrics)
    return out


def tracking_figures(out_dir: str | Path, runs=None) -> list[Path]:
    """Fig. 3.5a (CoM and ZMP tracking), 3.6a (ZMP peaks, enlarged), 3.6b (ankle angular momentum)."""
    runs = runs or tracking_runs()
    f5, ax5 = plt.subplots(figsize=(8, 4))
    f6a, ax6a = plt.subplots(figsize=(6, 3.5))
    f6b, ax6b = plt.subplots(figsize=(6, 3.5))
    t, _, ref, _ = runs["counter"]
    xs, _, _, planned, desired = ref
    for ax in (ax5, ax6a):
        ax.plot(t, desired, color="0.6", lw=1, label="desired ZMP")
        ax.plot(t, planned, "k:", lw=1, label="planned ZMP (cart)")
    ax5.plot(t, xs, "k", lw=2, alpha=0.3, label="reference CoM")
    for (name, ls), color in zip(VARIANTS, ("C0", "C3")):
        t, trace, _, m = runs[name]
        ax5.plot(
            t,
            trace.com[:, 0],
            ls,
            color=color,
            label=f"CoM, {name} (RMS {m['com_rms_error'] * 1e3:.2f} mm)",
        )
        ax5.plot(
            t,
            trace.zmp,
            ls,
            color=color,
            lw=0.8,
            alpha=0.7,
            label=f"ZMP, {name} (max dev {m['zmp_max_dev'] * 1e3:.2f} mm)",
        )
        ax6a.plot(
            t,
            trace.zmp,
            ls,
            color=color,
            label=f"ZMP, {name} (overshoot {m['zmp_overshoot'] * 1e3:.1f} mm)",
        )
        ax6b.plot(
            t,
            trace.ankle_momentum,
            ls,
            color=color,
            label=f"L about ankle, {name} (peak {m['peak_ankle_momentum']:.2f})",
        )
        ax6b.plot(
            t,
            trace.centroidal_momentum,
            ":",
            color=color,
            lw=1.2,
            alpha=0.9,
            label=f"L about CoM, {name}",
        )
    _tracking_axes(ax5, "Fig. 3.5a MFC tracking (y_c = 0.7 m)")
    step_at = float(trk.SCENARIO.param("step_at").default)
    ax6a.set(
        xlim=(step_at - 0.3, step_at + 0.4),
        ylim=(0.03, 0.11),
        xlabel="t [s]",
        ylabel="ZMP x [m]",
        title="Fig. 3.6a ZMP peaks (enlarged)",
    )
    ax6a.text(
        0.99,
        0.03,
        f"RoT [{fl.ROT[0]}, {fl.ROT[1]}] m: beyond the enlarged range",
        transform=ax6a.transAxes,
        ha="right",
        fontsize=7,
        color="g",
    )
    ax6a.legend(fontsize=7, loc="upper left")
    ax6b.axhline(0.0, color="0.6", lw=0.5)
    ax6b.set(
        xlabel="t [s]",
        ylabel="angular momentum [kg m²/s]",
        title="Fig. 3.6b angular momentum (about the ankle, about the CoM)",
    )
    ax6b.legend(fontsize=7, loc="lower left")
    return (
        save_figure(f5, out_dir, "fig3_5a_mfc_tracking")
        + save_figure(f6a, out_dir, "fig3_6a_zmp_peaks")
        + save_figure(f6b, out_dir, "fig3_6b_ankle_momentum")
    )


def fig_3_5b(runs, out_dir: str | Path, dt: float) -> list[Path]:
    """Fig. 3.5b: CoM tracking of MFC and MPC on the Kajita reference (``runs``: the
    report's tracking measure, :mod:`zmpjax.analysis.report.chapter3_runs`: ``ref`` (the
    reference CoM, planned and desired ZMP), ``traces`` {mfc, mpc} with ``com`` and
    ``zmp``, ``rms``, ``zmp_dev``; ``dt`` the records' sample time [s])."""
    xs, planned, desired = (np.asarray(a) for a in runs["ref"])
    t = np.arange(xs.size) * dt
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, desired, color="0.6", lw=1, label="desired ZMP")
    ax.plot(t, planned, "k:", lw=1, label="planned ZMP (cart)")
    ax.plot(t, xs, "k", lw=2, alpha=0.3, label="reference CoM")
    for name, color in (("mfc", "C0"), ("mpc", "C3")):
        tr = runs["traces"][name]
        rms, dev = runs["rms"][name] * 1e3, runs["zmp_dev"][name] * 1e3
        ax.plot(t, tr.com[:, 0], color=color, label=f"CoM, {name.upper()} (RMS {rms:.2f} mm)")
        ax.plot(
            t,
            tr.zmp,
            color=color,
            lw=0.8,
            alpha=0.7,
            label=f"ZMP, {name.upper()} (max dev {dev:.1f} mm)",
        )
    _tracking_axes(ax, "Fig. 3.5b MPC vs MFC tracking (counter-rotating mapping, y_c = 0.7 m)")
    return save_figure(fig, out_dir, "fig3_5b_mpc_tracking")


def all_figures(out_dir: str | Path) -> list[Path]:
    """Every figure of this module written under out_dir; returns the written paths."""
    return mapping_figures(out_dir) + tracking_figures(out_dir)
