"""Single-support figures of the cart-on-table model (thesis Fig. 2.2–2.5).

SPEC §2.3. Defaults are Table 2.1: m = 88.02 kg, z_c = 0.8 m, RoT ±0.105 m,
LQR margin 0.2 (the combined controller switches to the ZMP-limit force when
the error leaves the LQR basin of the RoT reduced by 20 %).

* Fig. 2.2: LQR basin (Appendix A polar construction) and the LQR response
  to an initial velocity of 0.2 m/s.
* Fig. 2.3: ZMP-limit basin (capture point in the RoT, eq. 2.25) and the
  response to 0.33 m/s under the ZMP-limit force alone, the ZMP held on the
  limit opposing the push (eq. 2.18–2.22): the CoM stops inside the RoT at
  t_c and then falls back — alone, the law does not stabilise.
* Fig. 2.4: combined basin (union of the two, with the set a brute-force
  grid of combined-controller runs stabilises) and the combined response to
  0.33 m/s.
* Fig. 2.5: largest admissible impulse p_max = m √(g/z_c) ξ_lim vs CoM
  height and vs support-polygon size, closed form and the bisection of the
  ``cart_single_support`` scenario.

The time series and the stable sets come from ``cart_single_support`` in record
mode through :func:`zmpjax.sweep.engine.run_one`, all made once by
:func:`single_support_runs` (this module simulates nothing itself); the report
judges Fig. 2.2–2.4 from the same runs (:mod:`zmpjax.analysis.report.single_support`).

Each ``fig_*`` writes PNG and PDF into ``out_dir`` and returns their paths.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from zmpjax.analysis.plotting import save_figure
from zmpjax.constants import GRAVITY
from zmpjax.control.basins import lqr_basin_boundary
from zmpjax.control.lqr import lqr_gains
from zmpjax.control.zmp_limit import max_single_support_impulse, omega
from zmpjax.scenarios import get_scenario
from zmpjax.sweep.engine import run_one

MASS = 88.02
COM_HEIGHT = 0.8
XI_LIM = 0.105
LQR_MARGIN = 0.2
SAFETY_MARGIN = 0.02  # foot edge to RoT (Table 2.1)
V0 = {"lqr": 0.2, "zmp_limit": 0.33, "combined": 0.33}  # thesis Fig. 2.2b, 2.3b, 2.4b [m/s]
SAMPLES = {"lqr": 3000, "zmp_limit": 4000, "combined": 3000}  # 1 ms samples per response
BASIN_GRID = 121  # stable-set grid points per axis (5 ms, 4 s runs)

plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3})


def _single_support(mass, com_height, xi_lim, lqr_margin, h, n, **overrides) -> dict:
    """``cart_single_support`` overrides: the foot of RoT ±xi_lim [m], the symmetric LQR
    basin of the thesis, n samples of h [s]."""
    return dict(
        mass=mass,
        com_height=com_height,
        support_polygon=2 * (xi_lim + SAFETY_MARGIN),
        safety_margin=SAFETY_MARGIN,
        lqr_margin=lqr_margin,
        lqr_basin="symmetric",
        sim_dt=h,
        sim_time=(n - 1) * h,
        **overrides,
    )


def _response(kind, v0, h, n, mass, com_height, xi_lim, lqr_margin, **extra):
    """The recorded run of ``cart_single_support`` (controller ``kind``) from rest at the
    foot centre with initial velocity v0 [m/s]: dict of (n,) t, x, x_dot, zmp, limit."""
    overrides = _single_support(
        mass, com_height, xi_lim, lqr_margin, h, n, controller=kind, v_init=v0, **extra
    )
    return run_one(get_scenario("cart_single_support"), overrides, record=True)


def single_support_runs(
    mass=MASS, com_height=COM_HEIGHT, xi_lim=XI_LIM, lqr_margin=LQR_MARGIN, basin_grid=BASIN_GRID
) -> dict:
    """The record runs of Fig. 2.2–2.4 (RoT ±xi_lim [m], symmetric LQR basin).

    Returns ``params`` (mass [kg], com_height [m], xi_lim [m], lqr_margin, gravity
    [m/s²], the LQR gains Kp [N/m], Kd [N s/m] of the scenario's default tuning); ``response``:
    per controller (lqr, zmp_limit, combined) its record from rest at the foot centre
    with the initial velocity of :data:`V0` (``v0`` [m/s] added; 1 ms samples);
    ``grid``: for lqr and combined the stable set over basin_grid² initial states
    (``grid_x``, ``grid_v``, ``stable``; 5 ms, 4 s); ``fig_2_5``: :func:`fig_2_5_points`.
    """
    args = (mass, com_height, xi_lim, lqr_margin)
    response = {
        kind: dict(_response(kind, v0, 1e-3, SAMPLES[kind], *args), v0=v0)
        for kind, v0 in V0.items()
    }
    grid = {
        kind: _response(kind, 0.0, 5e-3, 800, *args, basin_grid=basin_grid)
        for kind in ("lqr", "combined")
    }
    d = get_scenario("cart_single_support").defaults()
    Kp, Kd = lqr_gains(mass, (d["lqr_Q_pos"], d["lqr_Q_vel"]), d["lqr_R"])
    params = dict(
        mass=mass,
        com_height=com_height,
        xi_lim=xi_lim,
        lqr_margin=lqr_margin,
        gravity=d["gravity"],
        Kp=float(Kp),
        Kd=float(Kd),
    )
    return dict(params=params, response=response, grid=grid, fig_2_5=fig_2_5_points(*args))


def simulated_max_impulse(
    com_height: float = COM_HEIGHT,
    xi_lim: float = XI_LIM,
    mass: float = MASS,
    lqr_margin: float = LQR_MARGIN,
    h: float = 1e-3,
    t_end: float = 4.0,
) -> float:
    """Largest impulse [kg m/s] the combined controller survives from rest at the foot centre.

    The ``cart_single_support`` scenario's bisection (``sim_max_impulse_pos``): single
    support (RoT ±xi_lim [m], reference at rest at 0), one push at t = 0; a run is stable
    iff the ZMP stays in the RoT (1e-6 m) and the CoM ends inside it after t_end [s];
    simulation step h [s].
    """
    overrides = _single_support(mass, com_height, xi_lim, lqr_margin, h, round(t_end / h))
    out = run_one(get_scenario("cart_single_support"), overrides, record=False)
    return float(out["sim_max_impulse_pos"])


def _rot_lines(ax, xi_lim, orientation="v"):
    line = ax.axvline if orientation == "v" else ax.axhline
    line(-xi_lim, color="tab:red", ls="--", lw=1.2, label=f"RoT ±{xi_lim:.3f} m")
    line(xi_lim, color="tab:red", ls="--", lw=1.2)


def _phase_axes(ax, x_range=0.3, v_range=1.2):
    ax.set_xlim(-x_range, x_range)
    ax.set_ylim(-v_range, v_range)
    ax.set_xlabel(r"$x_\mathrm{CoM}$ [m]")
    ax.set_ylabel(r"$\dot x_\mathrm{CoM}$ [m/s]")


def _time_panel(ax, t, x, zmp, xi_lim, title, limit=None):
    if limit is not None and np.any(limit):
        ax.fill_between(t, -1, 1, where=limit, color="0.85", step="post", label="ZMP-limit mode")
    ax.axhspan(-xi_lim, xi_lim, color="tab:green", alpha=0.08)
    _rot_lines(ax, xi_lim, "h")
    ax.plot(t, x, color="tab:blue", lw=1.8, label=r"CoM $x_\mathrm{CoM}$")
    ax.plot(t, zmp, color="tab:orange", lw=1.4, label=r"ZMP $\xi_x$")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("position [m]")
    ax.set_xlim(t[0], t[-1])
    lim = max(1.4 * xi_lim, 1.1 * float(np.max(np.abs(np.concatenate([x, zmp])))))
    ax.set_ylim(-lim, lim)
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)


def _lqr_boundary(runs: dict, xi_lim) -> tuple[np.ndarray, np.ndarray]:
    """The LQR basin's boundary (e, ė) for the RoT ±xi_lim [m] and the runs' model and gains."""
    p = runs["params"]
    curve = lqr_basin_boundary(
        721, p["com_height"], xi_lim, p["mass"], p["gravity"], p["Kp"], p["Kd"]
    )
    return tuple(np.asarray(a) for a in curve)


def _params(runs: dict) -> tuple:
    return tuple(runs["params"][k] for k in ("mass", "com_height", "xi_lim", "lqr_margin"))


def _stable_contour(ax, grid, label):
    """The brute-force stable set of a record grid as its 0.5 contour."""
    X, V = np.meshgrid(grid["grid_x"], grid["grid_v"], indexing="ij")
    ax.contour(X, V, grid["stable"].astype(float), levels=[0.5], colors="k", linewidths=1.0)
    ax.plot([], [], color="k", lw=1.0, label=label)


def fig_2_2(out_dir, runs: dict) -> list[Path]:
    """Fig. 2.2: (a) LQR basin in (x, ẋ) with the simulated stable set; (b) the LQR
    response to the initial velocity of V0 (``runs``: :func:`single_support_runs`)."""
    _, com_height, xi_lim, lqr_margin = _params(runs)
    run, grid = runs["response"]["lqr"], runs["grid"]["lqr"]
    x, v, zmp, t, v0 = run["x"], run["x_dot"], run["zmp"], run["t"], run["v0"]

    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax_a.fill(*_lqr_boundary(runs, xi_lim), color="tab:blue", alpha=0.3, label="LQR basin")
    e_r, v_r = _lqr_boundary(runs, (1 - lqr_margin) * xi_lim)
    ax_a.plot(e_r, v_r, color="tab:blue", ls=":", lw=1.2, label=f"basin, RoT −{lqr_margin:.0%}")
    _stable_contour(ax_a, grid, f"stable set, simulated {grid['grid_x'].size}² grid")
    _rot_lines(ax_a, xi_lim)
    ax_a.plot(x, v, color="k", lw=1.2, label="response trajectory")
    ax_a.plot([0.0], [v0], "ko", ms=5, label=rf"initial state $\dot x_0$ = {v0} m/s")
    _phase_axes(ax_a)
    ax_a.set_title(f"(a) LQR basin of attraction (z_c = {com_height} m)")
    ax_a.legend(loc="upper right", fontsize=8)
    _time_panel(ax_b, t, x, zmp, xi_lim, rf"(b) LQR response to $\dot x_0$ = {v0} m/s")
    return save_figure(fig, out_dir, "fig_2_2_lqr")


def fig_2_3(out_dir, runs: dict) -> list[Path]:
    """Fig. 2.3: (a) ZMP-limit basin; (b) the response to the initial velocity of V0, ZMP
    held on +xi_lim (eq. 2.18) (``runs``: :func:`single_support_runs`)."""
    com_height, xi_lim = runs["params"]["com_height"], runs["params"]["xi_lim"]
    run = runs["response"]["zmp_limit"]
    h, v0 = float(run["t"][1]), run["v0"]
    w = float(omega(com_height, GRAVITY))
    # Eq. 2.22: stopping time of the CoM under the constant-limit law.
    c1 = 0.5 * (0.0 - xi_lim) + 0.5 * v0 / w
    c2 = 0.5 * (0.0 - xi_lim) - 0.5 * v0 / w
    t_c = 0.5 / w * np.log(c2 / c1) if c2 / c1 > 0 else np.nan

    x, v, zmp = run["x"], run["x_dot"], run["zmp"]
    out = np.nonzero(np.abs(x) > 1.3 * xi_lim)[0]
    n = int(out[0]) + 1 if out.size else x.size
    x, v, zmp = x[:n], v[:n], zmp[:n]
    t = np.arange(n) * h

    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(11, 4.2))
    xs = np.linspace(-0.3, 0.3, 2)
    ax_a.fill_between(
        xs,
        w * (-xi_lim - xs),
        w * (xi_lim - xs),
        color="tab:green",
        alpha=0.3,
        label=r"ZMP-limit basin: $x+\dot x/\omega$ in RoT",
    )
    _rot_lines(ax_a, xi_lim)
    ax_a.plot(x, v, color="k", lw=1.2, label="response trajectory")
    ax_a.plot([0.0], [v0], "ko", ms=5, label=rf"initial state $\dot x_0$ = {v0} m/s")
    _phase_axes(ax_a)
    ax_a.set_title(f"(a) ZMP-limit force basin (eq. 2.25, z_c = {com_height} m)")
    ax_a.legend(loc="upper right", fontsize=8)
    _time_panel(ax_b, t, x, zmp, xi_lim, rf"(b) ZMP-limit force alone, $\dot x_0$ = {v0} m/s")
    if np.isfinite(t_c):
        ax_b.axvline(t_c, color="0.4", ls="-.", lw=1)
        ax_b.annotate(
            rf"CoM stops, $t_c$ = {t_c:.2f} s (eq. 2.22)",
            (t_c, 0.0),
            xytext=(4, -30),
            textcoords="offset points",
            fontsize=8,
        )
    return save_figure(fig, out_dir, "fig_2_3_zmp_limit")


def fig_2_4(out_dir, runs: dict) -> list[Path]:
    """Fig. 2.4: (a) combined basin with the simulated stable set; (b) the combined
    controller's response to the initial velocity of V0 (``runs``: :func:`single_support_runs`)."""
    _, com_height, xi_lim, lqr_margin = _params(runs)
    run, grid = runs["response"]["combined"], runs["grid"]["combined"]
    x, v, zmp, limit, t, v0 = (run[k] for k in ("x", "x_dot", "zmp", "limit", "t", "v0"))
    w = float(omega(com_height, GRAVITY))

    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(11, 4.2))
    xl = np.linspace(-0.3, 0.3, 2)
    ax_a.fill_between(
        xl,
        w * (-xi_lim - xl),
        w * (xi_lim - xl),
        color="tab:green",
        alpha=0.25,
        label="ZMP-limit basin",
    )
    ax_a.fill(*_lqr_boundary(runs, xi_lim), color="tab:blue", alpha=0.3, label="LQR basin")
    e_r, v_r = _lqr_boundary(runs, (1 - lqr_margin) * xi_lim)
    ax_a.plot(
        e_r,
        v_r,
        color="tab:blue",
        ls=":",
        lw=1.2,
        label=f"LQR region of the switch (RoT −{lqr_margin:.0%})",
    )
    _stable_contour(ax_a, grid, f"stable set, simulated {grid['grid_x'].size}² grid")
    _rot_lines(ax_a, xi_lim)
    ax_a.plot(x, v, color="tab:purple", lw=1.2, label="response trajectory")
    ax_a.plot([0.0], [v0], "o", color="tab:purple", ms=5, label=rf"$\dot x_0$ = {v0} m/s")
    _phase_axes(ax_a)
    ax_a.set_title(r"(a) combined basin: LQR $\cup$ ZMP-limit")
    ax_a.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, fontsize=8)
    _time_panel(
        ax_b, t, x, zmp, xi_lim, rf"(b) combined controller, $\dot x_0$ = {v0} m/s", limit=limit
    )
    return save_figure(fig, out_dir, "fig_2_4_combined")


def fig_2_5_points(
    mass=MASS, com_height=COM_HEIGHT, xi_lim=XI_LIM, lqr_margin=LQR_MARGIN, n_markers=5
) -> dict:
    """Fig. 2.5's simulated points: the largest admissible impulse [kg m/s]
    (:func:`simulated_max_impulse`) at ``n_markers`` CoM heights 0.5–0.9 m (``z_mark``,
    ``sim_z``) and support polygon sizes 0.1–0.4 m (``sp_mark``, ``sim_sp``; RoT
    half-width SP/2 − 0.02 m, at ``com_height``)."""
    z_mark = np.linspace(0.5, 0.9, n_markers)
    sp_mark = np.linspace(0.1, 0.4, n_markers)
    return dict(
        z_mark=z_mark,
        sim_z=[simulated_max_impulse(z, xi_lim, mass, lqr_margin) for z in z_mark],
        sp_mark=sp_mark,
        sim_sp=[
            simulated_max_impulse(com_height, sp / 2 - SAFETY_MARGIN, mass, lqr_margin)
            for sp in sp_mark
        ],
    )


def fig_2_5(
    out_dir,
    points: dict | None = None,
    mass=MASS,
    com_height=COM_HEIGHT,
    xi_lim=XI_LIM,
) -> list[Path]:
    """Fig. 2.5: p_max [kg m/s] vs (a) CoM height 0.5–0.9 m, (b) support polygon size [m]:
    the closed form and the simulated ``points`` (:func:`fig_2_5_points`, made here with
    the defaults if not given).

    Support polygon size SP is the foot length; the RoT half-width is SP/2 − 0.02 m.
    """
    pts = fig_2_5_points(mass, com_height, xi_lim) if points is None else points
    z_mark, sim_z, sp_mark, sim_sp = (pts[k] for k in ("z_mark", "sim_z", "sp_mark", "sim_sp"))
    z_line = np.linspace(0.5, 0.9, 101)
    sp_default = 2 * (xi_lim + SAFETY_MARGIN)
    sp_line = np.linspace(0.1, 0.4, 101)

    def closed(z, xi):
        return np.asarray(max_single_support_impulse(z, -xi, xi, mass, GRAVITY))

    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax_a.plot(
        z_line,
        closed(z_line, xi_lim),
        lw=1.8,
        label=r"closed form $m\sqrt{g/z_c}\,\xi_\mathrm{lim}$",
    )
    ax_a.plot(z_mark, sim_z, "o", mfc="none", ms=8, mew=1.5, label="simulation (bisection)")
    ax_a.set_xlabel(r"CoM height $z_c$ [m]")
    ax_a.set_ylabel(r"largest admissible impulse $p_{x,\max}$ [kg m/s]")
    ax_a.set_title(f"(a) vs CoM height (RoT ±{xi_lim:.3f} m)")
    ax_a.legend()
    ax_b.plot(
        sp_line,
        closed(com_height, sp_line / 2 - SAFETY_MARGIN),
        lw=1.8,
        label=r"closed form, $\xi_\mathrm{lim}$ = SP/2 − 0.02 m",
    )
    ax_b.plot(sp_mark, sim_sp, "o", mfc="none", ms=8, mew=1.5, label="simulation (bisection)")
    ax_b.axvline(sp_default, color="0.5", ls=":", label=f"Table 2.1 foot, {sp_default:.2f} m")
    ax_b.set_xlabel("support polygon size SP [m]")
    ax_b.set_ylabel(r"largest admissible impulse $p_{x,\max}$ [kg m/s]")
    ax_b.set_title(f"(b) vs support polygon size (z_c = {com_height} m)")
    ax_b.legend()
    return save_figure(fig, out_dir, "fig_2_5_impulse")


def single_support_figures(out_dir, runs: dict | None = None) -> list[Path]:
    """All single-support figures (Fig. 2.2–2.5) with the Table 2.1 defaults; ``runs``:
    those of :func:`single_support_runs` (made here if not given)."""
    runs = single_support_runs() if runs is None else runs
    paths: list[Path] = []
    for fig in (fig_2_2, fig_2_3, fig_2_4):
        paths += fig(out_dir, runs)
    return paths + fig_2_5(out_dir, runs["fig_2_5"])
