"""Report section: the frontal plane (thesis §1.3, §2 intro, outlook §4.2; SPEC §4).

The thesis analyses the sagittal plane only and assumes that the frontal plane,
decoupled from it (§1.3), "can be treated the same way". This section does so
with ``cart_frontal`` / ``cart_walking_3d`` (docs/frontal_plane.md):

* time-domain figures of the lateral reference (desired ZMP alternating
  between the feet, planned ZMP, CoM, RoT) and of the pushed runs;
* a check batch: mirror symmetry (first support left vs right), lateral pushes
  against the capture-point basin of eq. 2.25 (standing on both feet, the last
  stance foot) and, mid-walk, against the capture point of the time-varying
  support (closed forms evaluated here from the hand timeline of the gait);
* the sweep ``sweeps/frontal_map.yaml`` (both planes over step width × step
  time, standard and thesis-matching preview tuning) and its stability maps.
"""

from __future__ import annotations

from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd

import zmpjax
from zmpjax.analysis.plotting import save_figure
from zmpjax.analysis.reproduce import Claim, Section, markdown, sweep_dir
from zmpjax.scenarios import cart_frontal as cf
from zmpjax.sim.push_test import FAILURE_MODES, run_failures
from zmpjax.sweep.engine import run_sweep

TITLE = "Beyond the thesis: the frontal plane"
NAME = "frontal_map"
G = 9.81
THESIS_R = 3e-3  # preview_R of the thesis-matching variant (configs/thesis_match.yaml)
# verdict column -> map panel (the letters order the panels: plot_map sorts them)
PLANES = {
    "sagittal_stable": "a) sagittal",
    "frontal_stable": "b) frontal",
    "stable": "c) both planes",
}
# time-domain figures: the default gait, and a thesis-matching gait that fails laterally
REFERENCE_GAIT = dict(step_width=0.2, step_time=1.0)
PUSHED_GAIT = dict(step_width=0.22, step_time=0.6, preview_R=THESIS_R)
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


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _columns(configs: list[dict]) -> dict[str, np.ndarray]:
    defaults = cf.SCENARIO.defaults()
    keys = sorted({k for c in configs for k in c})
    values = {k: np.array([c.get(k, defaults[k]) for c in configs]) for k in keys}
    return cf.SCENARIO.columns(values, n=len(configs))


# --- time-domain figures ---------------------------------------------------------------------


def time_domain_figures(figs: Path) -> tuple[list[Path], dict]:
    """Lateral reference of the default gait and every pushed run of a failing gait."""
    cols = _columns([REFERENCE_GAIT, PUSHED_GAIT])
    static = cf.static_sizes(cols)
    run = jax.jit(jax.vmap(lambda p: (cf.frontal_setup(p, record=True), cf.cart_frontal(p))))
    setups, metrics = jax.device_get(run(cf.make_params(cols, static)))
    plt = _plt()
    h = float(cols["preview_T"][0])
    paths, facts = [], {}
    for i, (name, title) in enumerate(
        (
            ("frontal_reference", "Lateral preview reference (standard tuning)"),
            ("frontal_pushes", "Lateral pushes (thesis-matching tuning, R 3e-3)"),
        )
    ):
        s = jax.tree.map(lambda a, i=i: np.asarray(a)[i], setups)
        m = {k: np.asarray(v)[i].item() for k, v in metrics.items()}
        end = round(float(s.sim_pattern.end) / h) + 1
        t = np.asarray(s.sim_pattern.t)[:end]
        lo, hi = np.asarray(s.sim_pattern.lower)[:end], np.asarray(s.sim_pattern.upper)[:end]
        fig, axes = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
        for ax in axes if i == 1 else axes[:1]:
            ax.fill_between(t, lo, hi, color="tab:green", alpha=0.12, step="post", label="RoT")
            ax.plot(t, lo, color="tab:green", lw=0.8)
            ax.plot(t, hi, color="tab:green", lw=0.8)
            ax.plot(t, np.asarray(s.pattern.zmp)[:end], "k--", lw=1.0, label="desired ZMP")
        traj = s.outcome.trajectory
        if i == 0:
            axes[0].plot(
                t,
                np.asarray(s.planned_zmp)[:end],
                color="tab:orange",
                lw=1.3,
                label="planned ZMP (preview reference)",
            )
            axes[0].plot(
                t, np.asarray(s.reference)[:end, 0], color="tab:blue", lw=1.6, label="reference CoM"
            )
            r = float(s.rot_half_width)
            axes[1].plot(
                t,
                (np.asarray(s.planned_zmp)[:end] - np.asarray(s.pattern.zmp)[:end]) / r * 100,
                color="tab:orange",
            )
            axes[1].set_ylabel("planned − desired ZMP\n[% of r_y]")
            axes[1].set_ylim(-30, 30)
            facts["reference"] = m
        else:
            zmp_exit, not_rec = run_failures(s)
            failed = np.asarray(zmp_exit | not_rec)[:-1]
            valid = np.concatenate([np.asarray(s.kick_valid)] * 2)
            for ax, key, label in ((axes[0], "x", "CoM"), (axes[1], "zmp", "ZMP")):
                runs = np.asarray(traj[key])[:end, :-1]
                ok, bad = valid & ~failed, valid & failed
                ax.plot(t, runs[:, ok], color="tab:blue", lw=0.3, alpha=0.25)
                ax.plot(t, runs[:, bad], color="tab:red", lw=0.6, alpha=0.7)
                ax.plot([], [], color="tab:blue", label=f"{label}, survived ({int(ok.sum())})")
                ax.plot([], [], color="tab:red", label=f"{label}, failed ({int(bad.sum())})")
                ax.plot(t, np.asarray(traj[key])[:end, -1], color="k", lw=1.0, label="no push")
                ax.set_ylim(lo.min() - 0.15, hi.max() + 0.15)
            axes[1].set_ylabel("lateral ZMP y [m]")
            facts["pushed"] = m
        axes[0].set_ylabel("lateral position y [m]")
        axes[1].set_xlabel("time t [s]")
        axes[1].set_xlim(t[0], t[-1])
        for ax in axes:
            if ax.get_legend_handles_labels()[0]:
                ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
        verdict = "stable" if m["stable"] else f"unstable ({FAILURE_MODES[m['failure_mode']]})"
        axes[0].set_title(
            f"{title}: z_c {cols['com_height'][i]:.2f} m, w {cols['step_width'][i]:.2f} m, "
            f"T_S {cols['step_time'][i]:.2f} s, f_DS {cols['double_support'][i]:.0%}\npush "
            f"±{m['impulse']:.1f} kg m/s every {cols['impulse_every'][i]:.2f} s: {verdict}, "
            f"{m['n_failed']}/{m['n_impulses']} pushes failed",
            fontsize=9,
        )
        paths += save_figure(fig, figs, name)
    return paths, facts


# --- check batch: mirror symmetry and the capture-point basins --------------------------------


def _evaluate(p):
    s = cf.frontal_setup(p)
    zmp_exit, not_recovered = run_failures(s)
    h = p.preview.T / p.push.sim_substeps
    k = jnp.clip(jnp.round(s.t_kick / h).astype(jnp.int32), 0, s.reference.shape[0] - 1)
    return dict(
        cf.cart_frontal(p),
        failed=zmp_exit | not_recovered,
        min_margin=s.outcome.min_margin,
        x_end=s.outcome.x_end,
        ref_at_kick=s.reference[k],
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
    run = jax.jit(jax.vmap(_evaluate))
    probe = _columns(_check_configs([[1.0] * n_last] * len(LAST_STANCE), [1.0] * len(MID_FACTORS)))
    static = cf.static_sizes(probe)
    first = jax.device_get(run(cf.make_params(probe, static)))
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
    cols = _columns(_check_configs(last_scales, [f * s_mid for f in MID_FACTORS]))
    out = jax.device_get(run(cf.make_params(cols, static)))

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
        zmpjax.in_zmp_limit_basin(0.0, dv, cols["com_height"][rows], -(w / 2 + r), w / 2 + r)
    )
    stand_agree = int(np.sum(out["stable"][rows] == basin))
    # last stance foot: the outward push's verdict vs the basin at the foot's outer edge
    last_agree, last_total = 0, 0
    for i, (y, v, edge) in enumerate(last_rows):
        idx = np.arange(start + i * n_last, start + (i + 1) * n_last)
        dv = out["impulse"][idx] / cols["mass"][idx]
        inside = np.asarray(
            zmpjax.in_zmp_limit_basin(y, v + dv, cols["com_height"][idx[0]], -edge, edge)
        )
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


# --- the sweep and its maps -------------------------------------------------------------------


def _tiny_sweep(out: Path) -> Path:
    import yaml

    spec = yaml.safe_load((sweep_dir(True) / f"{NAME}.yaml").read_text())
    spec["name"] = f"{NAME}_tiny"
    spec["config"] = str((sweep_dir(True) / spec["config"]).resolve())
    spec["fixed"] = dict(spec.get("fixed", {}), n_steps=2, settle_time=2.0, impulse_every=0.1)
    spec["grid"]["step_width"] = {"values": [0.14, 0.3]}
    spec["grid"]["step_time"] = {"values": [0.4, 1.2]}
    path = out / "sweeps" / f"{NAME}_tiny.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(spec))
    return path


def long_table(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (configuration, plane) with that plane's verdict in ``stable``."""
    keys = ["config_id", "preview_R", "com_height", "step_width", "step_time"]
    parts = [
        df[keys].assign(plane=label, stable=df[col].to_numpy(bool)) for col, label in PLANES.items()
    ]
    return pd.concat(parts, ignore_index=True)


def stability_maps(df: pd.DataFrame, figs: Path) -> list[Path]:
    from zmpjax.analysis.maps import plot_map

    long = long_table(df)
    several = long["com_height"].nunique() > 1
    if several:
        # one row of panels per CoM height (plot_map sorts the panel labels)
        long["plane"] = long["com_height"].map("z_c {:g} m: ".format) + long["plane"]
    paths = []
    for r in sorted(long["preview_R"].unique()):
        rows = long[long.preview_R == r][["step_time", "step_width", "plane", "stable"]]
        tuning = "thesis-matching" if np.isclose(r, THESIS_R) else "standard"
        paths += plot_map(
            rows,
            x="step_time",
            y="step_width",
            panel="plane",
            iso_speeds=(),
            out_dir=figs,
            name=f"{NAME}_R{r:g}",
            title=(
                f"Stable fraction over step width × step time, {tuning} preview tuning (R {r:g}); "
                "f_DS 50 %, sagittal d_S 0.3 m"
            ),
        )
    return paths


def summary_table(df: pd.DataFrame) -> pd.DataFrame:
    g = df.groupby(["preview_R", "com_height"], observed=True)
    return pd.DataFrame(
        {
            "configs": g.size(),
            **{f"{label} stable": g[col].mean().round(3) for col, label in PLANES.items()},
            "frontal-only failures": g.apply(
                lambda d: int((d.sagittal_stable & ~d.frontal_stable).sum()), include_groups=False
            ),
            "worst frontal planned ZMP margin [m]": g["frontal_planned_zmp_margin"].min().round(4),
        }
    )


def boundary_table(df: pd.DataFrame) -> pd.DataFrame:
    """Shortest step time from which every longer one is frontally stable, per step width."""

    def shortest(d: pd.DataFrame) -> float:
        d = d.sort_values("step_time")
        bad = d[~d.frontal_stable]
        longer = d[d.step_time > bad.step_time.max()] if len(bad) else d
        return float(longer.step_time.min()) if len(longer) else np.nan

    rows = (
        df.assign(step_width=df.step_width.round(3))
        .groupby(["preview_R", "com_height", "step_width"], observed=True)
        .apply(shortest, include_groups=False)
    )
    return rows.unstack("step_width").round(2)


# --- the section ------------------------------------------------------------------------------


def section(out: Path, *, quick: bool, quiet: bool, tiny: bool = False) -> Section:
    out = Path(out)
    figs = out / "figures"
    sweep = _tiny_sweep(out) if tiny else sweep_dir(quick) / f"{NAME}.yaml"
    df = zmpjax.load(run_sweep(sweep, out / "data" / NAME, quiet=quiet))
    time_images, facts = time_domain_figures(figs)
    checks = check_batch()
    maps = stability_maps(df, figs)
    claims = []

    std = df[np.isclose(df.preview_R, 1e-6)]
    thm = df[np.isclose(df.preview_R, THESIS_R)]
    only_frontal = df[df.sagittal_stable & ~df.frontal_stable]
    ref = facts["reference"]

    def frac(s: pd.Series) -> str:
        return f"{int(s.sum())}/{len(s)}"

    claims.append(
        Claim(
            "§2 intro, §4.2: the frontal plane",
            "The analysis is done in the sagittal plane only; it is assumed that the frontal "
            "plane can be treated the same way (§2); repeating it for the frontal plane would be "
            "straightforward (§4.2).",
            f"Same push test laterally (foot width 0.14 m, r_y 0.05 m, push 0.99 m ω r_y = "
            f"{ref['impulse']:.1f} kg m/s at z_c 0.8 m, both signs every 0.05 s). Standard tuning: "
            f"frontal stable {frac(std.frontal_stable)}, sagittal {frac(std.sagittal_stable)}; "
            f"thesis-matching tuning (R 3e-3): frontal {frac(thm.frontal_stable)}, sagittal "
            f"{frac(thm.sagittal_stable)}. Gaits stable sagittally that fail laterally: "
            f"{len(only_frontal)}"
            + (
                f", at step times ≤ {only_frontal.step_time.max():.2f} s (wider steps need longer "
                "step times, table below)"
                if len(only_frontal)
                else ""
            )
            + ".",
            len(only_frontal) == 0,
            "the frontal plane fails where the sagittal one survives: a sagittal-only analysis "
            "overstates the stable region (the lateral RoT is narrower, r_y 0.05 vs 0.105 m, and "
            "the lateral ZMP crosses the whole step width every step)",
            tuple(maps) + tuple(time_images),
        )
    )
    s_agree, s_total, s_inside = checks["stand"]
    l_agree, l_total = checks["last"]
    claims.append(
        Claim(
            "Eq. 2.25 laterally: capture-point basin",
            "A push is survivable iff the capture point x + ẋ/ω stays inside the RoT "
            "(eq. 2.25, single support, sagittal).",
            f"Lateral push test vs zmpjax.in_zmp_limit_basin: standing on both feet (RoT = hull "
            f"of the feet, 2 step widths × 2 CoM heights × impulses 0.95–1.05 × the bound) "
            f"{s_agree}/{s_total} verdicts agree ({s_inside} inside); outward pushes on the last "
            f"stance foot (3 gaits, 0.9–1.1 × the bound at the foot's outer edge) {l_agree}/"
            f"{l_total} agree. (The exact ZOH boundary lies ~ωh/4 ≈ 0.5 % beyond the continuous "
            "one: tests/test_cart_frontal.py.)",
            s_agree == s_total and l_agree == l_total,
            "verdicts differ from the capture-point basin",
        )
    )
    claims.append(
        Claim(
            "Frontal plane, mid-walk push",
            "(No thesis statement.) Mid-walk the support switches to the other foot, so the "
            "basin is the capture point of a time-varying RoT: y_cp(t0) ≤ ω∫e^{−ω(s−t0)} "
            "upper(s) ds.",
            f"Outward push on the first support foot at 3.0 s (z_c 0.8 m, w 0.2 m, T_S 1 s, "
            f"f_DS 20 %): bound {checks['mid_bound']:.3f} × m ω r_y; the combined controller "
            f"survives up to {checks['mid_reached']:.3f} × the bound and fails from "
            f"{checks['mid_first_fail']:.3f} ×: it does not reach the bound (its ZMP-limit side "
            "follows the error's divergent component, not the viability of the capture point).",
            checks["mid_first_fail"] <= 1.02 + 1e-9 and checks["mid_monotone"],
            "a push beyond the time-varying capture-point bound survived",
        )
    )
    claims.append(
        Claim(
            "Frontal plane, mirror symmetry",
            "(No thesis statement.) Left and right are symmetric.",
            f"First support left vs right (thesis-matching tuning, T_S 0.4 s, w 0.14 m, "
            f"{checks['mirror_failed']} failing push(es)): identical verdicts, every run's outcome "
            "mirrored (margins to 1e-12 m, final CoM negated), first failure sign opposite.",
            checks["mirror"],
            "the two sides differ",
        )
    )
    both = bool((df.stable == (df.sagittal_stable & df.frontal_stable)).all())
    claims.append(
        Claim(
            "cart_walking_3d",
            "§1.3: the dynamics in x and y are decoupled and can be treated separately.",
            f"Both planes with one gait timing: {frac(df.stable)} stable overall; failing plane: "
            + ", ".join(
                f"{name} {int((df.failing_plane == name).sum())}"
                for name in ("sagittal", "frontal", "both")
            )
            + "; stable = sagittal ∧ frontal on every row.",
            both,
            "the combined verdict is not the conjunction",
        )
    )
    tables = {
        "Frontal plane: stable fraction per tuning and CoM height (sweep frontal_map)": markdown(
            summary_table(df)
        ),
        "Frontal plane: shortest step time [s] from which every longer one is stable, per step "
        "width [m] (NaN: none)": markdown(boundary_table(df)),
    }
    intro = (
        "The lateral cart y under the same model, controller and gait timing as the sagittal "
        "one; the desired ZMP alternates between the feet at ±w/2 (start and stop in the "
        "middle, both feet's hull as the RoT in double support), pushes from the side with the "
        "worst lateral single-support impulse (docs/frontal_plane.md)."
    )
    return Section(TITLE, claims, tables, intro)
