"""Report section: the predictive ZMP generator of the second paper (SPEC §4).

Seed 2 (``seeds/001_4a9980e5208a53dd.txt``) generates the CoM by a finite-horizon
predictive ZMP controller on the cart-table model: eq. 9 (stacked prediction),
eq. 10–11 (analytic minimiser, receding horizon), eq. 12 (ZMP limits, a QP per
sample). This section redraws its Fig. 2–3 (ZMP output and CoM following the
reference, two scenarios) and Fig. 4 (the ZMP limitation), runs the sweep
``sweeps/predictive_generators.yaml`` (generator × double support × step size ×
tuning through the walking push test) and draws a stability map per generator.
The figures' time series are the generated references of ``cart_walking``'s record
mode (:func:`zmpjax.sweep.execute.run_one`, :func:`zmpjax.sweep.engine.run_batch`) with
``generator`` predictive, preview or predictive_constrained; the spectral-radius table
is an analytic property of the generator's linear loop, computed here. The paper gives
no numbers (horizon, weights, T): ours are stated with each figure.
"""

from __future__ import annotations

from pathlib import Path

import jax
import numpy as np
import pandas as pd

from zmpjax.analysis.maps import plot_map
from zmpjax.analysis.plotting import save_figure
from zmpjax.analysis.report.claims import ClaimSpec, Section
from zmpjax.analysis.report.pipeline import Part
from zmpjax.analysis.report.predictive_records import LIMITED, SCENARIOS, following, limitation
from zmpjax.analysis.report.render import markdown
from zmpjax.constants import GRAVITY as G
from zmpjax.control import predictive as pr
from zmpjax.models.cart_table import CartModel, Foot

TITLE = "Beyond the thesis: the predictive ZMP generator of the second paper"
NAME = "predictive_generators"
R_HALF = Foot().rot_half_width(CartModel().safety_margin)  # m, the RoT of Table 2.1 (0.105)
T_QP = LIMITED["preview_T"]
FOLLOWING = ClaimSpec(
    "Seed 2, Fig. 2–3",
    "ZMP output and CoM response follow the proposed ZMP reference; the CoM moves before the "
    "reference changes (paper Fig. 2–3, conclusion).",
    thresholds={"max_zmp_error": 0.1 * R_HALF, "max_com_end": 1e-3},  # [m]
    check=lambda f, t: f["zmp_error"] < t["max_zmp_error"] and f["com_end"] < t["max_com_end"],
    why="the ZMP output misses the reference by more than 10 % of the RoT half-width",
)
LIMITATION = ClaimSpec(
    "Seed 2, Fig. 4",
    "With the limits of eq. 12 the ZMP is kept inside [Y_min, Y_max] (the ZMP limitation).",
    thresholds={"max_lim_excess": 1e-6},  # [m] beyond the bounds
    check=lambda f, t: (
        f["lim_excess"] <= t["max_lim_excess"] and f["converged"] and f["free_excess"] > 0
    ),
    why="the QP plan leaves its bounds or a QP did not converge",
)
SWEEP_BOUNDS = ClaimSpec(
    "Seed 2, eq. 12 over the sweep",
    "The ZMP-limited generator plans the ZMP inside the bounds it is given.",
    thresholds={"margin_tolerance": 1e-6},  # [m]
    check=lambda f, t: (
        f["least_margin"] >= f["bound_margin"] - t["margin_tolerance"] and f["qp_failures"] == 0
    ),
    why="a QP plan left its bounds or a QP did not converge",
)
ROBUSTNESS = ClaimSpec(
    "Seed 2, robustness",
    "The predictive ZMP generator makes walking smoother and avoids the fall of the robot "
    "(abstract, conclusion: 'a good performance').",
    thresholds={"tolerance": 1e-12},  # on the stable fractions
    check=lambda f, t: (
        f["stable"]["predictive_constrained"] >= f["stable"]["preview"] - t["tolerance"]
    ),
    why=lambda f: (
        "Kajita's preview control is more robust on these gaits (best: "
        f"{max(f['stable'], key=f['stable'].get)})"
    ),
)
RECEDING = ClaimSpec(
    "Seed 2, eq. 10 receding horizon",
    "The analytic solution (eq. 10–11) applied in receding horizon generates the pattern (no "
    "condition on horizon or weights is stated).",
    thresholds={"max_radius": 1.0},  # spectral radius of the closed loop
    check=lambda f, t: f["max_radius"] < t["max_radius"],
    why="eq. 10 without a terminal cost diverges for short horizons or small R/Q",
    mechanism=(
        "tests/test_predictive.py::test_closed_loop_radius_short_horizon_diverges (closed-loop "
        "spectral radius > 1, and the spectral-radius table of this section)"
    ),
)


def _plt():
    import matplotlib.pyplot as plt

    return plt


def following_figure(label: str):
    """Paper Fig. 2/3 (``label``): desired ZMP, the analytic generator's ZMP and CoM,
    Kajita's for reference."""

    def figure(data, facts, figs: Path) -> list[Path]:
        return _draw_following(figs, label, **facts["following"][label])

    return figure


def _draw_following(figs, label, gait, t, ref, zmp, com, kaj, stats) -> list[Path]:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t, ref, "k", lw=2.2, label="ZMP reference $Y_{ref}$")
    ax.plot(t, zmp, "C3", lw=1.2, label="ZMP output (predictive, eq. 10)")
    ax.plot(t, com, "C0", lw=1.4, label="CoM x (predictive)")
    ax.plot(t, kaj, "C2--", lw=1.0, label="CoM x (Kajita preview)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("position [m]")
    ax.set_title(
        f"Paper {label}: d_S {gait['step_size']} m, T_S {gait['step_time']} s, "
        f"f_DS {gait['double_support']}; T 5 ms, horizon 1.6 s, R/Q 1e-6"
    )
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    name = "predictive_" + label.lower().replace(". ", "_")
    return save_figure(fig, figs, name)


def limitation_figure(data, facts, figs: Path) -> list[Path]:
    """Paper Fig. 4: the analytic plan overshoots the ZMP bounds, the eq.-12 QP keeps inside."""
    f = facts["limitation"]
    t, lo, hi, ref, z_free, z_lim, com_lim = (
        f[k] for k in ("t", "lo", "hi", "ref", "z_free", "z_lim", "com_lim")
    )
    plt = _plt()
    fig, (ax, dev) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True, height_ratios=(3, 2))
    for a, base in ((ax, 0.0), (dev, ref)):
        a.fill_between(
            t,
            lo - base,
            hi - base,
            step="mid",
            color="0.85",
            label="[$Y_{min}$, $Y_{max}$] (RoT − 2 cm)",
        )
        a.plot(t, ref - base, "k", lw=2, label="ZMP reference")
        a.plot(t, z_free - base, "C3", lw=1.2, label="ZMP output, analytic (eq. 10)")
        a.plot(t, z_lim - base, "C0", lw=1.2, label="ZMP output, ZMP-limited QP (eq. 12)")
        a.grid(alpha=0.3)
    ax.plot(t, com_lim, "C0:", lw=1.0, label="CoM x, ZMP-limited")
    ax.set_ylabel("position [m]")
    dev.set_ylabel("relative to the reference [m]")
    dev.set_xlabel("time t [s]")
    ax.set_title("Paper Fig. 4: ZMP limitation (d_S 0.4 m, f_DS 0.2; T 50 ms, 1.6 s, R/Q 1e-3)")
    ax.legend(loc="upper left", fontsize=8)
    return save_figure(fig, figs, "predictive_fig_4")


def radius(data, build) -> dict:
    """Measure: the spectral-radius table of the analytic generator's loop (``radius``)."""
    return dict(radius=radius_table())


def maps_figure(data, facts, figs: Path) -> list[Path]:
    """A stability map per generator and tuning of the sweep."""
    df, maps = data[NAME], []
    for r in sorted(df["preview_R"].unique()):
        maps += plot_map(
            df[df.preview_R == r],
            x="double_support",
            y="step_size",
            panel="generator",
            iso_speeds=(),
            out_dir=figs,
            name=f"{NAME}_map_R{r:g}",
            note=f"T 50 ms, R {r:g} (preview_R = predictive_R), bound margin 2 cm",
        )
    return maps


def radius_table(horizons=(0.4, 0.8, 1.2, 1.6, 2.4), ratios=(1e-6, 1e-4, 1e-3)) -> pd.DataFrame:
    """Spectral radius of the analytic generator's loop (eq. 10) at T 50 ms, z_c 0.8 m."""
    n_max = round(max(horizons) / T_QP)

    def radius(n, ratio):  # horizon traced inside n_max slots: one vmapped evaluation
        return pr.closed_loop_radius(pr.predictive_problem(0.8, T_QP, 1.0, ratio, n_max, n, G))

    n, r = np.meshgrid(np.round(np.asarray(horizons) / T_QP), np.asarray(ratios), indexing="ij")
    values = np.asarray(jax.vmap(radius)(n.ravel(), r.ravel())).reshape(n.shape)
    return pd.DataFrame(
        values, index=pd.Index(horizons, name="horizon [s]"), columns=[f"R/Q {x:g}" for x in ratios]
    )


def _summary(df: pd.DataFrame) -> pd.DataFrame:
    keys = ["generator", "preview_R"] if df["preview_R"].nunique() > 1 else ["generator"]
    g = df.groupby(keys, observed=True)
    return pd.DataFrame(
        {
            "configs": g.size(),
            "stable": g["stable"].mean().round(3),
            "max planned overshoot / r": g["planned_zmp_error"].max().round(3),
            "min planned ZMP margin [m]": g["planned_zmp_margin"].min().round(4),
            "plans outside RoT": g["planned_zmp_margin"].apply(lambda s: int((s < -1e-6).sum())),
            "QP failures": g["generator_failures"].sum(),
        }
    )


def write(data, facts, images, build) -> Section:
    """Judge the paper's claims on the measures and the sweep; the tables and text."""
    df, claims = data[NAME], []
    for label in SCENARIOS:
        s = facts["following"][label]["stats"]
        ours = (
            f"Analytic generator (eq. 10, T 5 ms, 1.6 s, R/Q 1e-6): max |ZMP − ref| "
            f"{s['zmp_error'] * 1e3:.1f} mm ({s['zmp_error'] / R_HALF:.1%} of r), CoM ends "
            f"{s['com_end'] * 1e3:.2f} mm from the last foothold; vs Kajita's preview control: "
            f"max |Δ CoM| {s['vs_kajita_com'] * 1e3:.2f} mm, |Δ ZMP| "
            f"{s['vs_kajita_zmp'] * 1e3:.2f} mm."
        )
        claims.append(FOLLOWING.judge(s, ours, images[label], figure=f"Seed 2, {label}"))

    s = facts["limitation"]["stats"]
    ours = (
        f"d_S 0.4 m, f_DS 0.2, R/Q 1e-3, bounds = RoT − 2 cm: the analytic plan exceeds them by "
        f"{s['free_excess'] * 1e3:.1f} mm, the QP plan by {max(s['lim_excess'], 0) * 1e3:.4f} mm "
        f"(≤ 0: inside); {s['n_qp']} QPs, all converged: {s['converged']}."
    )
    claims.append(LIMITATION.judge(s, ours, images["Fig. 4"]))

    summary = _summary(df)
    qp_rows = df[df.generator == "predictive_constrained"]
    margin = float(qp_rows["zmp_bound_margin"].min())
    tol = SWEEP_BOUNDS.thresholds["margin_tolerance"]
    bounds = dict(
        least_margin=float(qp_rows["planned_zmp_margin"].min(skipna=False)),
        bound_margin=margin,
        qp_failures=int(qp_rows["generator_failures"].sum()),
    )
    free_rows = df[df.generator != "predictive_constrained"]
    overshoot = int((free_rows["planned_zmp_margin"] < margin - tol).sum())
    ours = (
        f"{len(qp_rows)} gaits: least planned margin {bounds['least_margin'] * 1e3:.2f} mm "
        f"for bounds at {margin * 1e3:.0f} mm inside the RoT, {bounds['qp_failures']} non-converged "
        f"QPs; the unconstrained generators come closer than {margin * 1e3:.0f} mm on "
        f"{overshoot}/{len(free_rows)} of the same gaits."
    )
    claims.append(SWEEP_BOUNDS.judge(bounds, ours))

    maps = images["maps"]
    stable = df.groupby("generator", observed=True)["stable"].mean()
    ours = (
        "Stable fraction under the walking push test (worst single-support impulse every "
        "0.05 s): " + ", ".join(f"{g} {v:.0%}" for g, v in stable.items()) + " of the same gaits."
    )
    claims.append(ROBUSTNESS.judge(dict(stable=stable.to_dict()), ours, maps))

    radius = facts["radius"]
    unstable = {(h, r): v for h, row in radius.iterrows() for r, v in row.items() if v > 1.0}
    ours = (
        f"Spectral radius of its closed loop (T 50 ms): > 1 (the pattern diverges) for "
        f"{len(unstable)}/{radius.size} of the horizon × R/Q pairs in the table below, e.g. "
        + ", ".join(f"{h:g} s at {r}: {v:.3f}" for (h, r), v in list(unstable.items())[:3])
        + "; no terminal cost, so the CoM's divergent mode e^{ωT} is left alone when the "
        "horizon is short or R/Q small."
    )
    claims.append(RECEDING.judge(dict(max_radius=float(radius.to_numpy().max())), ours))

    tables = {
        "Seed 2: generators over the sweep (planned ZMP overshoot and robustness)": markdown(
            summary
        ),
        "Seed 2: spectral radius of the analytic generator's loop (T 50 ms, z_c 0.8 m)": markdown(
            radius.round(4)
        ),
    }
    intro = (
        "Generators compared on one 50 ms generator grid (5 ms simulation step, the QP generator "
        "solves a 32-variable QP per sample with the warm-started dual active-set solver of "
        "zmpjax.control.qp), horizon 1.6 s, Q = 1; bounds of the QP = the "
        "RoT (support polygon, hull in double support) shrunk by 2 cm. `planned_zmp_margin` is the "
        "least distance of the planned ZMP inside the RoT at the generator samples."
    )
    return Section(TITLE, claims, tables, intro)


PART = Part(
    name="predictive",
    sweeps={NAME: NAME},  # sweeps/{,quick/,tiny/}predictive_generators.yaml
    measures=(following, limitation, radius),
    figures={
        **{label: following_figure(label) for label in SCENARIOS},
        "Fig. 4": limitation_figure,
        "maps": maps_figure,
    },
    claims=(FOLLOWING, LIMITATION, SWEEP_BOUNDS, ROBUSTNESS, RECEDING),
    write=write,
)
section = PART.section
