"""Figures of the report part "Thesis chapter 3" (thesis §3.3, Fig. 3.5b, 3.7, 3.8).

Fig. 3.5b is drawn with Fig. 3.5a, in :mod:`zmpjax.analysis.four_link_figures`. Fig. 3.5b, 3.7a
and 3.8b draw the record-mode runs of :mod:`.chapter3_runs` (the
part's facts ``track``, ``example``, ``push``); Fig. 3.7b and 3.8a the sweep datasets
``four_link_basin_{mfc,mpc}`` and ``four_link_max_impulse``. The ``draw_*`` functions are
the part's figures (``figure(data, facts, figs) -> paths``, :data:`.chapter3.PART`); the
thesis-matching variant's Fig. 3.8a/b carry the suffix ``_thesis_match``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from zmpjax.analysis.four_link_figures import fig_3_5b
from zmpjax.analysis.plotting import save_figure
from zmpjax.analysis.report.chapter3_runs import DT, HEEL_TOLERANCE, PUSH, VARIANT, N
from zmpjax.control.zmp_limit import omega
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT

# ----------------------------------------------------------------------------- figures

COLORS = {"mfc": "C0", "atr": "C2", "mpc": "C3", "cart": "k"}


def _t(n):
    return np.arange(n) * DT


def _rot(ax):
    ax.axhspan(*ROT, color="g", alpha=0.06, lw=0)
    for i, e in enumerate(ROT):
        ax.axhline(e, color="g", ls="--", lw=1, label="RoT limits" if i == 0 else None)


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


# ----------------------------------------------------------------------------- the part's figures

VARIANT_NOTE = "thesis-matching variant: impulse on the whole-body CoM"


def draw_3_5b(data, facts, figs: Path) -> list[Path]:
    return fig_3_5b(facts["track"], figs, DT)


def draw_3_7a(data, facts, figs: Path) -> list[Path]:
    return fig_3_7a(facts["example"], figs)


def draw_3_7b(data, facts, figs: Path) -> list[Path]:
    return fig_3_7b({c: data[f"four_link_basin_{c}"] for c in ("mfc", "mpc")}, figs)


def draw_3_8a(data, facts, figs: Path) -> list[Path]:
    return fig_3_8a(data["four_link_max_impulse"], figs)


def draw_3_8b(data, facts, figs: Path) -> list[Path]:
    return fig_3_8b(facts["push"], figs)


def draw_3_8a_variant(data, facts, figs: Path) -> list[Path]:
    return fig_3_8a(data[VARIANT], figs, "_thesis_match", VARIANT_NOTE)


def draw_3_8b_variant(data, facts, figs: Path) -> list[Path]:
    return fig_3_8b(facts["push_variant"], figs, "_thesis_match", VARIANT_NOTE)


FIGURES = {
    "fig_3_5b": draw_3_5b,
    "fig_3_7a": draw_3_7a,
    "fig_3_7b": draw_3_7b,
    "fig_3_8a": draw_3_8a,
    "fig_3_8b": draw_3_8b,
    "fig_3_8a_variant": draw_3_8a_variant,
    "fig_3_8b_variant": draw_3_8b_variant,
}
