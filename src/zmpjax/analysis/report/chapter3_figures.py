"""Runs and figures of the report part "Thesis chapter 3" (thesis §3.3, Fig. 3.5b, 3.7, 3.8, Table 3.2).

Sweeps (resumable datasets under ``out/data``): ``four_link_max_impulse``
(Fig. 3.8a) and ``four_link_basin_{mfc,mpc}`` (Fig. 3.7b), from ``sweeps/``
(``sweeps/quick/`` with ``quick``; ``tiny`` writes smaller grids under
``out/sweeps_chapter3``). Time-domain figures (Fig. 3.5b, 3.7a, 3.8b) are
single configurations of the ``four_link_tracking``, ``four_link_basin`` and
``four_link_impulse`` scenarios in record mode
(:func:`zmpjax.sweep.engine.run_one`, 2 s simulated), which also give Table
3.2's single-run times. The amortised batch times come from the
sweeps' own chunk timings (manifest).
"""

from __future__ import annotations

import time
from pathlib import Path
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from zmpjax.analysis.plotting import save_figure
from zmpjax.analysis.report.steps import quiet
from zmpjax.control.zmp_limit import omega
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT
from zmpjax.scenarios import four_link_basin as fb
from zmpjax.scenarios import four_link_impulse as imp
from zmpjax.scenarios import four_link_tracking as trk
from zmpjax.sweep.engine import run_one

DT, N_SUB, T_SIM = 1e-3, 20, 2.0  # RK4 step, steps per MPC sample, simulated time [s]
N = round(T_SIM / DT)
PUSH = 35.0  # kg m/s, thesis Fig. 3.8b
PUSH_HEIGHT = 0.7  # m, our choice (the thesis does not give the height of Fig. 3.8b)
HEEL_TOLERANCE = 0.01  # m: the RoT lies 1 cm inside the heel (four_link.ROT)

# ----------------------------------------------------------------------------- simulations

# one unbatched scenario at a time: the QP's unconstrained-first shortcut applies (mpc.py)
MPC_SINGLE = {"controller": "mpc", "mpc_qp_shortcut": True}


def _recorded(scenario, overrides: dict) -> SimpleNamespace:
    """One configuration's record through :func:`zmpjax.sweep.engine.run_one` (compiles)."""
    return SimpleNamespace(**run_one(scenario, overrides))


def run_times(runs: dict, repeats: int = 3) -> dict:
    """Median wall seconds of one run of each ``key: (scenario, overrides)`` (Table 3.2).

    All runs are timed in one quiet window of the report (:func:`.steps.quiet`): with two
    parts at once (``zmpjax reproduce --jobs 2``) the other part waits at its next step,
    so each time is that of a lone run on this machine (another process's load had made
    a quick run read 47-63x instead of >= 100x, flipping the Table 3.2 verdict). Each
    configuration has been run before (compiled), so the window holds only the repeats.
    """
    times = {}
    with quiet():
        for key, (scenario, overrides) in runs.items():
            ts = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                run_one(scenario, overrides)
                ts.append(time.perf_counter() - t0)
            times[key] = float(np.median(ts))
    return times


def tracking_runs():
    """Fig. 3.5b: MFC and MPC on the same Kajita reference (ZMP step at 1 s, 2 s, y_c 0.7 m)."""
    base = {"step_at": 1.0, "sim_time": T_SIM, "mapping": "counter"}
    timed = {
        "mfc": (trk.SCENARIO, {**base, "controller": "mfc"}),
        "mpc": (trk.SCENARIO, {**base, **MPC_SINGLE}),
    }
    traces = {k: _recorded(*v) for k, v in timed.items()}
    mfc = traces["mfc"]
    return dict(
        ref=(mfc.com_ref, mfc.planned, mfc.desired),
        traces=traces,
        rms={k: float(tr.com_rms_error) for k, tr in traces.items()},
        rms_mapped={k: float(tr.com_rms_error_mapped) for k, tr in traces.items()},
        mapping_rms=float(mfc.mapping_rms_error),
        zmp_dev={k: float(tr.zmp_max_dev) for k, tr in traces.items()},
        stable={k: bool(tr.stable) for k, tr in traces.items()},
        timed=timed,  # what Table 3.2 times (run_times)
    )


def basin_example(x0: float = 0.0, v0: float = 0.65):
    """Fig. 3.7a: cart reference from (x0, ẋ0) and the four-link CoM under MFC and MPC."""
    base = {"x0": x0, "v0": v0, "sim_time": T_SIM}
    traces = {
        "mfc": SimpleNamespace(**run_one(fb.SCENARIO, {**base, "controller": "mfc"})),
        "mpc": SimpleNamespace(**run_one(fb.SCENARIO, {**base, **MPC_SINGLE})),
    }
    mfc = traces["mfc"]
    return dict(
        cart=(mfc.cart_x, mfc.cart_v, mfc.cart_a, mfc.cart_zmp),
        traces=traces,
        stable={k: bool(tr.stable) for k, tr in traces.items()},
        x0=x0,
        v0=v0,
    )


def push_responses(impulse: float = PUSH, com_height: float = PUSH_HEIGHT, overrides=None):
    """Fig. 3.8b: responses to one impulse on the centre of body under MFC, ATR and MPC.

    overrides: further ``four_link_impulse`` parameters (a variant's, e.g. ``impulse_point``).
    """
    base = {**(overrides or {}), "impulse": impulse, "com_height": com_height, "sim_time": T_SIM}
    timed = {
        "mfc": (imp.SCENARIO, {**base, "controller": "mfc"}),
        "mpc": (imp.SCENARIO, {**base, **MPC_SINGLE}),
    }
    traces = {k: _recorded(*v) for k, v in timed.items()}
    traces["atr"] = _recorded(imp.SCENARIO, {**base, "controller": "atr"})
    return dict(
        traces=traces,
        stable={k: bool(tr.stable) for k, tr in traces.items()},
        timed=timed,  # what Table 3.2 times (run_times)
        impulse=impulse,
        com_height=com_height,
    )


# ----------------------------------------------------------------------------- figures

COLORS = {"mfc": "C0", "atr": "C2", "mpc": "C3", "cart": "k"}


def _t(n):
    return np.arange(n) * DT


def _rot(ax):
    ax.axhspan(*ROT, color="g", alpha=0.06, lw=0)
    for i, e in enumerate(ROT):
        ax.axhline(e, color="g", ls="--", lw=1, label="RoT limits" if i == 0 else None)


def fig_3_5b(runs, figs: Path) -> list[Path]:
    """Fig. 3.5b: CoM tracking error of MFC and MPC on the Kajita reference (``tracking_runs``)."""
    xs, planned, desired = (np.asarray(a) for a in runs["ref"])
    t = _t(xs.size)
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, desired, color="0.6", lw=1, label="desired ZMP")
    ax.plot(t, planned, "k:", lw=1, label="planned ZMP (cart)")
    ax.plot(t, xs, "k", lw=2, alpha=0.3, label="reference CoM")
    for name in ("mfc", "mpc"):
        tr = runs["traces"][name]
        ax.plot(
            t,
            tr.com[:, 0],
            color=COLORS[name],
            label=f"CoM, {name.upper()} (RMS {runs['rms'][name] * 1e3:.2f} mm)",
        )
        ax.plot(
            t,
            tr.zmp,
            color=COLORS[name],
            lw=0.8,
            alpha=0.7,
            label=f"ZMP, {name.upper()} (max dev {runs['zmp_dev'][name] * 1e3:.1f} mm)",
        )
    _rot(ax)
    ax.set(
        ylim=(ROT[0] - 0.02, ROT[1] + 0.02),
        xlabel="t [s]",
        ylabel="CoM x, ZMP [m]",
        title="Fig. 3.5b MPC vs MFC tracking (counter-rotating mapping, y_c = 0.7 m)",
    )
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return save_figure(fig, figs, "fig3_5b_mpc_tracking")


def fig_3_7a(ex, figs: Path) -> list[Path]:
    """Fig. 3.7a: one basin run, the cart closed loop through the mapping (``basin_example``)."""
    x, _, _, zmp = (np.asarray(a) for a in ex["cart"])
    t = _t(x.size)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    a1.plot(t, x, "k", lw=2, alpha=0.4, label="cart CoM (reference)")
    a2.plot(t, zmp, "k", lw=2, alpha=0.4, label="cart ZMP")
    for name in ("mfc", "mpc"):
        tr = ex["traces"][name]
        verdict_ = "stable" if ex["stable"][name] else "unstable"
        a1.plot(
            t,
            tr.com[:, 0],
            color=COLORS[name],
            lw=1,
            label=f"four-link CoM, {name.upper()} ({verdict_})",
        )
        a2.plot(t, tr.zmp, color=COLORS[name], lw=1, label=f"four-link ZMP, {name.upper()}")
    for a in (a1, a2):
        _rot(a)
        a.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    a1.set(
        ylabel="CoM x [m]",
        title=f"Fig. 3.7a basin test from x_CoM = {ex['x0']} m, ẋ_CoM = {ex['v0']} m/s (y_c = 0.7 m)",
    )
    a2.set(xlabel="t [s]", ylabel="ZMP x [m]", ylim=(ROT[0] - 0.03, ROT[1] + 0.03))
    return save_figure(fig, figs, "fig3_7a_basin_example")


FINE_GRID = 1600  # grid points above which Fig. 3.7b draws cells, not markers


def _basin_cells(ax, df, strict, tol, color):
    """A fine basin grid as cells (stable / ZMP within the heel tolerance / unstable) and
    the simulated cart basin as a contour."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    xs, vs = np.sort(df.x0.unique()), np.sort(df.v0.unique())
    cat = pd.Series(np.select([strict, tol], [2, 1], 0), index=df.index)

    def grid(values):
        return (
            pd.DataFrame({"x0": df.x0, "v0": df.v0, "c": values})
            .pivot(index="v0", columns="x0", values="c")
            .reindex(index=vs, columns=xs)
            .to_numpy(float)
        )

    cmap = ListedColormap(["white", (*color[:3], 0.35), color])
    ax.pcolormesh(xs, vs, grid(cat), cmap=cmap, vmin=0, vmax=2, shading="nearest")
    ax.contour(xs, vs, grid(df.cart_stable.astype(float)), levels=[0.5], colors="k", linewidths=1)
    return [
        Patch(color=color, label="four-link stable"),
        Patch(
            color=(*color[:3], 0.35), label=f"ZMP ≤ {HEEL_TOLERANCE * 100:.0f} cm outside the RoT"
        ),
        plt.Line2D([], [], color="k", lw=1, label="cart stable (simulated), boundary"),
    ]


def fig_3_7b(basins: dict[str, pd.DataFrame], figs: Path) -> list[Path]:
    """Fig. 3.7b: stable initial CoM states (x0, ẋ0) of the four-link controllers vs the cart
    (markers per grid point; cells for grids finer than :data:`FINE_GRID` points)."""
    from matplotlib.colors import to_rgba

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    w = float(omega(0.7, fl.DEFAULT.gravity))
    x_c, r = fl.ROT_CENTRE, 0.5 * (ROT[1] - ROT[0])
    for ax, (name, df) in zip(axes, basins.items()):
        xs = np.linspace(df.x0.min(), df.x0.max(), 50)
        strict = df.stable
        tol = df.end_ok & (df.zmp_margin >= -HEEL_TOLERANCE)
        res = f"{df.x0.nunique()} × {df.v0.nunique()}"
        if len(df) > FINE_GRID:
            handles = _basin_cells(ax, df, strict, tol, to_rgba(COLORS[name]))
            for lo_hi in (x_c - r, x_c + r):
                ax.plot(xs, w * (lo_hi - xs), color="0.4", ls=":", lw=1)
            handles.append(plt.Line2D([], [], color="0.4", ls=":", label="cart basin (eq. 2.25)"))
            ax.legend(handles=handles, fontsize=7, loc="upper right")
        else:
            ax.fill_between(
                xs,
                w * (x_c - r - xs),
                w * (x_c + r - xs),
                color="0.85",
                label="cart basin (eq. 2.25)",
            )
            ax.plot(
                df.x0[df.cart_stable],
                df.v0[df.cart_stable],
                "s",
                mfc="none",
                mec="k",
                ms=7,
                lw=0.5,
                label="cart stable (simulated)",
            )
            ax.plot(
                df.x0[tol & ~strict],
                df.v0[tol & ~strict],
                "o",
                color=COLORS[name],
                mfc="none",
                ms=5,
                label=f"four-link {name.upper()}: ZMP ≤ {HEEL_TOLERANCE * 100:.0f} cm outside the RoT",
            )
            ax.plot(
                df.x0[strict],
                df.v0[strict],
                "o",
                color=COLORS[name],
                ms=4,
                label=f"four-link {name.upper()} stable",
            )
            ax.legend(fontsize=7, loc="upper right")
        for e in ROT:
            ax.axvline(e, color="g", ls="--", lw=1)
        ax.set(
            xlabel="initial x_CoM [m] (about the ankle; dashed: RoT)",
            title=f"Fig. 3.7b basin, {name.upper()} (y_c = 0.7 m, {res} grid)",
            ylim=(df.v0.min() - 0.1, df.v0.max() + 0.1),
            xlim=(df.x0.min() - 0.02, df.x0.max() + 0.02),
        )
    axes[0].set_ylabel("initial ẋ_CoM [m/s]")
    return save_figure(fig, figs, "fig3_7b_basin")


def fig_3_8a(df: pd.DataFrame, figs: Path, suffix: str = "", note: str = "") -> list[Path]:
    """Fig. 3.8a: largest admissible impulse [kg m/s] vs CoM height per controller and the
    cart line; ``suffix`` ends the file name, ``note`` the title (a variant's)."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for ctrl in ("mfc", "atr", "mpc"):
        for d, ls in ((1, "-"), (-1, "--")):
            s = df[(df.controller == ctrl) & (df.direction == d)].sort_values("com_height")
            if len(s):
                ax.plot(
                    s.com_height,
                    s.max_impulse,
                    ls,
                    marker="o",
                    color=COLORS[ctrl],
                    label=f"{ctrl.upper()} ({'forward' if d > 0 else 'backward'})",
                )
    s = df.groupby("com_height").cart_max_impulse.first()
    ax.plot(s.index, s.values, "k-.", label="cart-on-table (eq. 2.25)")
    ax.axhline(PUSH, color="0.5", lw=0.8, ls=":", label=f"{PUSH:.0f} kg m/s (Fig. 3.8b)")
    ax.set(
        xlabel="CoM height y_c [m]",
        ylabel="largest admissible impulse [kg m/s]",
        title="Fig. 3.8a largest admissible impulse on the centre of body"
        + (f"\n({note})" if note else ""),
    )
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return save_figure(fig, figs, f"fig3_8a_max_impulse{suffix}")


def fig_3_8b(push, figs: Path, suffix: str = "", note: str = "") -> list[Path]:
    """Fig. 3.8b: ZMP and CoM responses to the 35 kg m/s push (``push_responses``);
    ``suffix`` ends the file name, ``note`` the title (a variant's)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    t = _t(N)
    for name in ("mfc", "atr", "mpc"):
        tr = push["traces"][name]
        lab = f"{name.upper()} ({'stable' if push['stable'][name] else 'unstable'})"
        a1.plot(t, tr.com[:, 0], color=COLORS[name], label=lab)
        a2.plot(t, np.clip(tr.zmp, -1, 1), color=COLORS[name], lw=0.8, label=lab)
    for a in (a1, a2):
        _rot(a)
        a.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    a1.set(
        ylabel="CoM x [m]",
        ylim=(-0.3, 0.5),
        title=f"Fig. 3.8b response to {push['impulse']:.0f} kg m/s on the centre of body (y_c = {push['com_height']} m)"
        + (f"\n({note})" if note else ""),
    )
    a2.set(xlabel="t [s]", ylabel="ZMP x [m]", ylim=(ROT[0] - 0.06, ROT[1] + 0.06))
    return save_figure(fig, figs, f"fig3_8b_push_response{suffix}")
