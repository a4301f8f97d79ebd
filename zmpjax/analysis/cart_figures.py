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
  height and vs support-polygon size, closed form and bisection over
  closed-loop runs of :func:`zmpjax.sim.cart.simulate_pushes`.

Each ``fig_*`` writes PNG and PDF into ``out_dir`` and returns their paths.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import jax
import jax.numpy as jnp
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from zmpjax.analysis.plotting import save_figure
from zmpjax.control.basins import lqr_basin_boundary
from zmpjax.control.combined import CombinedController, combined_force
from zmpjax.control.lqr import lqr_gains
from zmpjax.control.zmp_limit import (
    max_single_support_impulse,
    omega,
    zmp_limit_force,
)
from zmpjax.models.cart_table import cart_zmp, zoh_step
from zmpjax.sim.cart import simulate_pushes

MASS = 88.02
COM_HEIGHT = 0.8
XI_LIM = 0.105
LQR_MARGIN = 0.2
SAFETY_MARGIN = 0.02  # foot edge to RoT (Table 2.1)

_simulate_pushes = jax.jit(simulate_pushes)

plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3})


def _controller(mass, com_height, lqr_xi_lim) -> CombinedController:
    Kp, Kd = lqr_gains(mass)
    f = jnp.asarray
    return CombinedController(f(mass), f(com_height), Kp, Kd, f(lqr_xi_lim))


def _rollout(force_fn: Callable, x0, v0, h: float, n: int, com_height, mass):
    """Exact-ZOH run of x, ẋ under force_fn(x, ẋ) -> (F, limit_flag); returns arrays (n,)."""

    def step(carry, _):
        x, v = carry
        force, flag = force_fn(x, v)
        zmp = cart_zmp(x, force, com_height, mass)
        return zoh_step(x, v, force, mass, h), (x, v, zmp, flag)

    _, out = jax.lax.scan(step, (jnp.asarray(x0, float), jnp.asarray(v0, float)), None, length=n)
    return out


def _combined_rollout(ctrl, x0, v0, xi_lim, h, n):
    def force_fn(x, v):
        return combined_force(ctrl, x, v, 0.0, 0.0, 0.0, -xi_lim, xi_lim)

    return _rollout(force_fn, x0, v0, h, n, ctrl.com_height, ctrl.mass)


def simulated_max_impulse(
    com_height: float = COM_HEIGHT,
    xi_lim: float = XI_LIM,
    mass: float = MASS,
    lqr_margin: float = LQR_MARGIN,
    h: float = 1e-3,
    t_end: float = 4.0,
    v_max: float = 2.0,
    n_kicks: int = 33,
    rounds: int = 4,
) -> float:
    """Largest impulse [kg m/s] the combined controller survives from rest at the foot centre.

    Single support (RoT ±xi_lim [m], reference at rest at 0), one kick at t = 0 of
    velocity in [0, v_max] [m/s]; a run is stable iff the ZMP stays in the RoT (1e-6 m)
    and the CoM ends inside it after t_end [s]. Vectorised bisection: each of ``rounds``
    rounds simulates ``n_kicks`` kicks spanning the current bracket.
    """
    n = round(t_end / h)
    ctrl = _controller(mass, com_height, (1.0 - lqr_margin) * xi_lim)
    ref = jnp.zeros((n, 3))
    lower = jnp.full(n, -xi_lim)
    upper = jnp.full(n, xi_lim)
    idx = jnp.zeros(n_kicks, jnp.int32)
    lo, hi = 0.0, v_max
    for _ in range(rounds):
        kicks = np.linspace(lo, hi, n_kicks)
        out = _simulate_pushes(ctrl, h, ref, lower, upper, jnp.asarray(kicks), idx, n - 1)
        stable = (np.asarray(out.min_margin) >= -1e-6) & (np.abs(np.asarray(out.x_end)) <= xi_lim)
        if not stable[0] or stable[-1]:
            raise ValueError(f"bracket [{lo}, {hi}] m/s does not straddle the stability limit")
        first_bad = int(np.argmin(stable))
        lo, hi = kicks[first_bad - 1], kicks[first_bad]
    return mass * 0.5 * (lo + hi)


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


def _lqr_basin_patch(ax, com_height, xi_lim, mass, **kw):
    e, v = (np.asarray(a) for a in lqr_basin_boundary(721, com_height, xi_lim, mass))
    ax.fill(e, v, **kw)
    return e, v


def fig_2_2(
    out_dir, mass=MASS, com_height=COM_HEIGHT, xi_lim=XI_LIM, v0=0.2, lqr_margin=LQR_MARGIN
) -> list[Path]:
    """Fig. 2.2: (a) LQR basin in (x, ẋ); (b) LQR response to the initial velocity v0 [m/s]."""
    h, n = 1e-3, 3000
    ctrl = _controller(mass, com_height, np.inf)  # never leaves LQR mode
    x, v, zmp, _ = (np.asarray(a) for a in _combined_rollout(ctrl, 0.0, v0, xi_lim, h, n))
    t = np.arange(n) * h

    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(11, 4.2))
    _lqr_basin_patch(ax_a, com_height, xi_lim, mass, color="tab:blue", alpha=0.3, label="LQR basin")
    e_r, v_r = (
        np.asarray(a) for a in lqr_basin_boundary(721, com_height, (1 - lqr_margin) * xi_lim, mass)
    )
    ax_a.plot(e_r, v_r, color="tab:blue", ls=":", lw=1.2, label=f"basin, RoT −{lqr_margin:.0%}")
    _rot_lines(ax_a, xi_lim)
    ax_a.plot(x, v, color="k", lw=1.2, label="response trajectory")
    ax_a.plot([0.0], [v0], "ko", ms=5, label=rf"initial state $\dot x_0$ = {v0} m/s")
    _phase_axes(ax_a)
    ax_a.set_title(f"(a) LQR basin of attraction (z_c = {com_height} m)")
    ax_a.legend(loc="upper right", fontsize=8)
    _time_panel(ax_b, t, x, zmp, xi_lim, rf"(b) LQR response to $\dot x_0$ = {v0} m/s")
    return save_figure(fig, out_dir, "fig_2_2_lqr")


def fig_2_3(out_dir, mass=MASS, com_height=COM_HEIGHT, xi_lim=XI_LIM, v0=0.33) -> list[Path]:
    """Fig. 2.3: (a) ZMP-limit basin; (b) response to v0 [m/s], ZMP held on +xi_lim (eq. 2.18)."""
    h = 1e-3
    w = float(omega(com_height))
    # Eq. 2.22: stopping time of the CoM under the constant-limit law.
    c1 = 0.5 * (0.0 - xi_lim) + 0.5 * v0 / w
    c2 = 0.5 * (0.0 - xi_lim) - 0.5 * v0 / w
    t_c = 0.5 / w * np.log(c2 / c1) if c2 / c1 > 0 else np.nan

    def force_fn(x, v):
        return zmp_limit_force(x, xi_lim, com_height, mass), jnp.asarray(True)

    x, v, zmp, _ = (np.asarray(a) for a in _rollout(force_fn, 0.0, v0, h, 4000, com_height, mass))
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


def _combined_stable_grid(ctrl, xi_lim, xs, vs, h=5e-3, n=800):
    X, V = np.meshgrid(xs, vs, indexing="ij")
    run = jax.jit(jax.vmap(lambda x0, v0: _combined_rollout(ctrl, x0, v0, xi_lim, h, n)))
    x, _, zmp, _ = run(jnp.asarray(X.ravel()), jnp.asarray(V.ravel()))
    zmp_ok = jnp.all(jnp.abs(zmp) <= xi_lim + 1e-6, axis=1)
    end_ok = jnp.abs(x[:, -1]) <= xi_lim
    return np.asarray(zmp_ok & end_ok).reshape(X.shape)


def fig_2_4(
    out_dir, mass=MASS, com_height=COM_HEIGHT, xi_lim=XI_LIM, v0=0.33, lqr_margin=LQR_MARGIN
) -> list[Path]:
    """Fig. 2.4: (a) combined basin; (b) combined-controller response to v0 [m/s]."""
    ctrl = _controller(mass, com_height, (1.0 - lqr_margin) * xi_lim)
    h, n = 1e-3, 3000
    x, v, zmp, limit = (np.asarray(a) for a in _combined_rollout(ctrl, 0.0, v0, xi_lim, h, n))
    t = np.arange(n) * h
    w = float(omega(com_height))

    xs, vs = np.linspace(-0.3, 0.3, 121), np.linspace(-1.2, 1.2, 121)
    stable = _combined_stable_grid(ctrl, xi_lim, xs, vs)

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
    _lqr_basin_patch(ax_a, com_height, xi_lim, mass, color="tab:blue", alpha=0.3, label="LQR basin")
    e_r, v_r = (
        np.asarray(a) for a in lqr_basin_boundary(721, com_height, (1 - lqr_margin) * xi_lim, mass)
    )
    ax_a.plot(
        e_r,
        v_r,
        color="tab:blue",
        ls=":",
        lw=1.2,
        label=f"LQR region of the switch (RoT −{lqr_margin:.0%})",
    )
    X, V = np.meshgrid(xs, vs, indexing="ij")
    ax_a.contour(X, V, stable.astype(float), levels=[0.5], colors="k", linewidths=1.0)
    ax_a.plot([], [], color="k", lw=1.0, label=f"stable set, simulated {xs.size}² grid")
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


def fig_2_5(
    out_dir,
    mass=MASS,
    com_height=COM_HEIGHT,
    xi_lim=XI_LIM,
    lqr_margin=LQR_MARGIN,
    n_markers=5,
) -> list[Path]:
    """Fig. 2.5: p_max [kg m/s] vs (a) CoM height 0.5–0.9 m, (b) support polygon size [m].

    Support polygon size SP is the foot length; the RoT half-width is SP/2 − 0.02 m.
    """
    z_line = np.linspace(0.5, 0.9, 101)
    z_mark = np.linspace(0.5, 0.9, n_markers)
    sp_default = 2 * (xi_lim + SAFETY_MARGIN)
    sp_line = np.linspace(0.1, 0.4, 101)
    sp_mark = np.linspace(0.1, 0.4, n_markers)

    def closed(z, xi):
        return np.asarray(max_single_support_impulse(z, -xi, xi, mass))

    sim_z = [simulated_max_impulse(z, xi_lim, mass, lqr_margin) for z in z_mark]
    sim_sp = [
        simulated_max_impulse(com_height, sp / 2 - SAFETY_MARGIN, mass, lqr_margin)
        for sp in sp_mark
    ]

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


def single_support_figures(out_dir) -> list[Path]:
    """All single-support figures (Fig. 2.2–2.5) with the Table 2.1 defaults."""
    paths: list[Path] = []
    for fig in (fig_2_2, fig_2_3, fig_2_4, fig_2_5):
        paths += fig(out_dir)
    return paths
