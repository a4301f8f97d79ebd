"""Report section "Thesis chapter 3: the four-link robot" (thesis §3.3, Fig. 3.5b, 3.7, 3.8, Table 3.2).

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

import json
import time
from pathlib import Path
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import zmpjax
from zmpjax.analysis.plotting import save_figure
from zmpjax.analysis.reproduce import Claim, Section, sweep_dir
from zmpjax.control.zmp_limit import omega
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT
from zmpjax.scenarios import four_link_basin as fb
from zmpjax.scenarios import four_link_impulse as imp
from zmpjax.scenarios import four_link_tracking as trk
from zmpjax.sweep.engine import run_one, run_sweep

TITLE = "Thesis chapter 3: the four-link robot"
DT, N_SUB, T_SIM = 1e-3, 20, 2.0  # RK4 step, steps per MPC sample, simulated time [s]
N = round(T_SIM / DT)
PUSH = 35.0  # kg m/s, thesis Fig. 3.8b
PUSH_HEIGHT = 0.7  # m, our choice (the thesis does not give the height of Fig. 3.8b)
HEEL_TOLERANCE = 0.01  # m: the RoT lies 1 cm inside the heel (four_link.ROT)
THESIS_TIMES = {"tracking": (0.45, 10.3), "rejection": (0.46, 14.6)}  # Table 3.2 [s]
TINY = {
    "four_link_max_impulse": "fixed: {impulse_max: 64.0, resolution: 2.0, direction: 1}\n"
    "grid:\n  controller: {values: [mfc, atr, mpc]}\n  com_height: {values: [0.7]}\nchunk: 1\n",
    "four_link_basin_mfc": "fixed: {controller: mfc, com_height: 0.7, sim_time: 2.0}\n"
    "grid:\n  x0: {linspace: [-0.2, 0.34, 5]}\n  v0: {linspace: [-1.2, 1.2, 5]}\nchunk: 25\n",
    "four_link_basin_mpc": "fixed: {controller: mpc, com_height: 0.7, sim_time: 2.0}\n"
    "grid:\n  x0: {values: [0.07, 0.3]}\n  v0: {values: [-0.9, 0.3]}\nchunk: 4\n",
}


def _sweep_file(name: str, out: Path, quick: bool, tiny: bool) -> Path:
    if not tiny:
        return sweep_dir(quick) / f"{name}.yaml"
    scenario = "four_link_basin" if name.startswith("four_link_basin") else name
    path = out / "sweeps_chapter3" / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"name: {name}_tiny\nscenario: {scenario}\n{TINY[name]}")
    return path


def _run(name: str, out: Path, quick: bool, quiet: bool, tiny: bool) -> tuple[pd.DataFrame, dict]:
    folder = run_sweep(_sweep_file(name, out, quick, tiny), out / "data" / name, quiet=quiet)
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    return zmpjax.load(folder), manifest


def _amortised(manifest: dict) -> tuple[float, int]:
    """(execution seconds per configuration, batch size) from a sweep's chunk timings."""
    chunks = [c for c in manifest["chunks"] if c.get("status") == "done"]
    rows = sum(c["rows"] for c in chunks)
    return sum(c["seconds"] for c in chunks) / max(rows, 1), int(manifest["batch"])


# ----------------------------------------------------------------------------- simulations

# one unbatched scenario at a time: the QP's unconstrained-first shortcut applies (mpc.py)
MPC_SINGLE = {"controller": "mpc", "mpc_qp_shortcut": True}


def _timed(scenario, overrides: dict, repeats: int = 3):
    """(record as an attribute namespace, median execution seconds) of one configuration
    through :func:`zmpjax.sweep.engine.run_one` (the first call compiles)."""
    rec = run_one(scenario, overrides)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run_one(scenario, overrides)
        times.append(time.perf_counter() - t0)
    return SimpleNamespace(**rec), float(np.median(times))


def tracking_runs():
    """Fig. 3.5b: MFC and MPC on the same Kajita reference (ZMP step at 1 s, 2 s, y_c 0.7 m)."""
    base = {"step_at": 1.0, "sim_time": T_SIM, "mapping": "counter"}
    mfc, t_mfc = _timed(trk.SCENARIO, {**base, "controller": "mfc"})
    mpc_tr, t_mpc = _timed(trk.SCENARIO, {**base, **MPC_SINGLE})
    traces = {"mfc": mfc, "mpc": mpc_tr}
    return dict(
        ref=(mfc.com_ref, mfc.planned, mfc.desired),
        traces=traces,
        rms={k: float(tr.com_rms_error) for k, tr in traces.items()},
        zmp_dev={k: float(tr.zmp_max_dev) for k, tr in traces.items()},
        stable={k: bool(tr.stable) for k, tr in traces.items()},
        times={"mfc": t_mfc, "mpc": t_mpc},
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


def push_responses(impulse: float = PUSH, com_height: float = PUSH_HEIGHT):
    """Fig. 3.8b: responses to one impulse on the centre of body under MFC, ATR and MPC."""
    base = {"impulse": impulse, "com_height": com_height, "sim_time": T_SIM}
    mfc, t_mfc = _timed(imp.SCENARIO, {**base, "controller": "mfc"})
    mpc_tr, t_mpc = _timed(imp.SCENARIO, {**base, **MPC_SINGLE})
    atr_tr = SimpleNamespace(**run_one(imp.SCENARIO, {**base, "controller": "atr"}))
    traces = {"mfc": mfc, "atr": atr_tr, "mpc": mpc_tr}
    return dict(
        traces=traces,
        stable={k: bool(tr.stable) for k, tr in traces.items()},
        times={"mfc": t_mfc, "mpc": t_mpc},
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


def fig_3_7b(basins: dict[str, pd.DataFrame], figs: Path) -> list[Path]:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    w = float(omega(0.7))
    x_c, r = fl.ROT_CENTRE, 0.5 * (ROT[1] - ROT[0])
    for ax, (name, df) in zip(axes, basins.items()):
        xs = np.linspace(df.x0.min(), df.x0.max(), 50)
        ax.fill_between(
            xs, w * (x_c - r - xs), w * (x_c + r - xs), color="0.85", label="cart basin (eq. 2.25)"
        )
        strict = df.stable
        tol = df.end_ok & (df.zmp_margin >= -HEEL_TOLERANCE)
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
        for e in ROT:
            ax.axvline(e, color="g", ls="--", lw=1)
        ax.set(
            xlabel="initial x_CoM [m] (about the ankle; dashed: RoT)",
            title=f"Fig. 3.7b basin, {name.upper()} (y_c = 0.7 m)",
            ylim=(df.v0.min() - 0.1, df.v0.max() + 0.1),
            xlim=(df.x0.min() - 0.02, df.x0.max() + 0.02),
        )
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_ylabel("initial ẋ_CoM [m/s]")
    return save_figure(fig, figs, "fig3_7b_basin")


def fig_3_8a(df: pd.DataFrame, figs: Path) -> list[Path]:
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
        title="Fig. 3.8a largest admissible impulse on the centre of body",
    )
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return save_figure(fig, figs, "fig3_8a_max_impulse")


def fig_3_8b(push, figs: Path) -> list[Path]:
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
        title=f"Fig. 3.8b response to {push['impulse']:.0f} kg m/s on the centre of body (y_c = {push['com_height']} m)",
    )
    a2.set(xlabel="t [s]", ylabel="ZMP x [m]", ylim=(ROT[0] - 0.06, ROT[1] + 0.06))
    return save_figure(fig, figs, "fig3_8b_push_response")


# ----------------------------------------------------------------------------- claims


def claims_max_impulse(df: pd.DataFrame, images) -> list[Claim]:
    piv = df.pivot_table(
        index=["com_height", "direction"], columns="controller", values="max_impulse"
    )
    cart = df.groupby(["com_height", "direction"]).cart_max_impulse.first()
    ranking = bool(((piv.mpc > piv.atr) & (piv.atr > piv.mfc)).all())
    r_mpc_mfc, r_mpc_atr, r_atr_mfc = (piv.mpc / piv.mfc), (piv.mpc / piv.atr), (piv.atr / piv.mfc)
    above = piv.mpc > cart
    rows = "; ".join(
        f"{h:.2f} m{'' if d > 0 else ' back'}: MFC {r.mfc:.1f}, ATR {r.atr:.1f}, MPC {r.mpc:.1f}, cart {cart[(h, d)]:.1f}"
        for (h, d), r in piv.iterrows()
    )
    sat = bool(df.saturated.any())
    claims = [
        Claim(
            "Fig. 3.8a ranking",
            "MPC > ATR > MFC; MPC up to 4.9× MFC and ~20 % above ATR; ATR up to ~4.5× MFC.",
            f"[kg m/s] {rows}. MPC/MFC up to {r_mpc_mfc.max():.1f}×, MPC/ATR {r_mpc_atr.min():.2f}–{r_mpc_atr.max():.2f}, "
            f"ATR/MFC up to {r_atr_mfc.max():.1f}×."
            + (" Some bisections saturated." if sat else ""),
            ranking and not sat,
            "the ranking MPC > ATR > MFC does not hold at every height"
            if not ranking
            else "bisection saturated",
            images,
        ),
        Claim(
            "Fig. 3.8a vs the cart line",
            "MPC leads to a higher robustness than the cart-on-table model.",
            f"MPC above the cart line at {int(above.sum())}/{len(above)} (height, direction) cases; "
            f"MPC/cart {float((piv.mpc / cart).min()):.2f}–{float((piv.mpc / cart).max()):.2f}.",
            bool(above.all()),
            "our MPC (linearised ZMP rows with a 1 mm inset, Q/R weights of zmpjax.control.mpc) stays within "
            "a few % of the cart line and falls below it at the higher CoM heights; the thesis's weights are unknown",
            images,
        ),
    ]
    return claims


def claim_push(df: pd.DataFrame, push, images) -> Claim:
    piv = df[df.direction == 1].pivot_table(
        index="com_height", columns="controller", values="max_impulse"
    )
    survive = piv >= PUSH
    per_h = "; ".join(
        f"{h:.2f} m: "
        + ", ".join(
            f"{c.upper()} {'survives' if survive.loc[h, c] else 'fails'}"
            for c in ("mfc", "atr", "mpc")
        )
        for h in piv.index
    )
    sim = ", ".join(
        f"{k.upper()} {'stable' if v else 'unstable'}" for k, v in push["stable"].items()
    )
    want = (~survive.mfc) & survive.atr & survive.mpc
    return Claim(
        "Fig. 3.8b",
        f"A {PUSH:.0f} kg m/s push on the centre of body fails under MFC and is survived by ATR and MPC.",
        f"From the largest admissible impulses (forward): {per_h}. Time domain at y_c = {push['com_height']} m: {sim}.",
        bool(want.any()),
        f"ATR's largest admissible impulse stays below {PUSH:.0f} kg m/s at every height "
        f"(max {piv.atr.max():.1f}); MPC reaches it only at the lowest heights",
        images,
    )


def claim_basin(basins: dict[str, pd.DataFrame], images) -> tuple[Claim, str]:
    lines = [
        "| controller | ZMP test | region | cart stable | four-link stable | both | Jaccard |",
        "|---|---|---|---|---|---|---|",
    ]
    ok_inside, ok_outside, summary = True, True, []
    for name, df in basins.items():
        inside = (df.x0 >= ROT[0]) & (df.x0 <= ROT[1])
        for test, st in (
            ("strict", df.stable),
            (f"{HEEL_TOLERANCE * 100:.0f} cm", df.end_ok & (df.zmp_margin >= -HEEL_TOLERANCE)),
        ):
            for region, m in (("inside RoT", inside), ("outside RoT", ~inside)):
                c, f = df.cart_stable[m], st[m]
                both, union = int((c & f).sum()), int((c | f).sum())
                jac = both / union if union else 1.0
                lines.append(
                    f"| {name.upper()} | {test} | {region} | {int(c.sum())} | {int(f.sum())} | {both} | {jac:.2f} |"
                )
                if test == "strict":
                    summary.append(
                        f"{name.upper()} {region}: Jaccard {jac:.2f} ({int(f.sum())} vs {int(c.sum())} cart)"
                    )
                    if region == "inside RoT":
                        ok_inside &= jac >= 0.9
                    else:
                        ok_outside &= int(f.sum()) < int(c.sum())
    agree_cf = {n: float((df.cart_stable == df.cart_basin).mean()) for n, df in basins.items()}
    claim = Claim(
        "Fig. 3.7b",
        "The four-link basin (MFC and MPC) coincides with the cart's inside the RoT and is smaller outside it.",
        "Strict ZMP test: "
        + "; ".join(summary)
        + ". Simulated cart basin vs the closed form eq. 2.25: "
        + ", ".join(f"{k.upper()} grid {v:.0%}" for k, v in agree_cf.items())
        + " agree. Table below.",
        ok_inside and ok_outside,
        "the four-link basin is smaller than the cart's inside the RoT too (Jaccard < 0.9): where the cart's "
        "ZMP sits on the RoT limit (ZMP-limit mode) the four-link ZMP overshoots it by millimetres",
        images,
    )
    return claim, "\n".join(lines)


def table_3_2(track, push, amort: dict[str, tuple[float, int]]) -> tuple[Claim, str]:
    rows = [
        "| problem | MFC [s] (thesis) | MPC [s] (thesis) |",
        "|---|---|---|",
        f"| reference tracking (Fig. 3.5b), one run, {T_SIM:.0f} s simulated | {track['times']['mfc']:.4f} (0.45) | {track['times']['mpc']:.3f} (10.3) |",
        f"| disturbance rejection (Fig. 3.8b), one run, {T_SIM:.0f} s | {push['times']['mfc']:.4f} (0.46) | {push['times']['mpc']:.3f} (14.6) |",
        f"| basin run, amortised in a sweep batch (batch {amort['mfc'][1]} / {amort['mpc'][1]}) | {amort['mfc'][0]:.4f} | {amort['mpc'][0]:.3f} |",
    ]
    single = max(track["times"]["mpc"], push["times"]["mpc"])
    speedup = min(10.3 / track["times"]["mpc"], 14.6 / push["times"]["mpc"])
    claim = Claim(
        "Table 3.2",
        "MATLAB: MFC 0.45 / 0.46 s, MPC 10.3 / 14.6 s per scenario (MPC's applicability questionable).",
        f"One {T_SIM:.0f} s MPC run at most {single:.3f} s (≥ {speedup:.0f}× faster than the thesis's 10.3 / 14.6 s; "
        f"target ≥ 100×), amortised "
        f"{amort['mpc'][0]:.2f} s per run in a batch of {amort['mpc'][1]}; MFC {track['times']['mfc'] * 1e3:.1f} ms "
        f"single, {amort['mfc'][0] * 1e3:.2f} ms amortised (CPU, this machine; benchmarks/bench_mpc.py).",
        speedup >= 100,
        f"the MPC is {speedup:.0f}× faster than the thesis's, below the 100× target on this machine now: the "
        "interior-point QP (qpax) dominates where the ZMP limits are active (benchmarks/RESULTS.md)",
    )
    return claim, "\n".join(rows)


def section(out: Path, *, quick: bool, quiet: bool, tiny: bool = False) -> Section:
    """The chapter-3 part of the report (see the module docstring)."""
    out = Path(out)
    figs = out / "figures"
    t0 = time.perf_counter()
    mi_df, _ = _run("four_link_max_impulse", out, quick, quiet, tiny)
    basins, amort = {}, {}
    for name in ("mfc", "mpc"):
        df, manifest = _run(f"four_link_basin_{name}", out, quick, quiet, tiny)
        basins[name], amort[name] = df, _amortised(manifest)
    track = tracking_runs()
    example = basin_example()
    push = push_responses()
    img_35b = tuple(fig_3_5b(track, figs))
    img_37 = tuple(fig_3_7a(example, figs)) + tuple(fig_3_7b(basins, figs))
    img_38a = tuple(fig_3_8a(mi_df, figs))
    img_38b = tuple(fig_3_8b(push, figs))
    ratio = track["rms"]["mpc"] / track["rms"]["mfc"]
    claims = [
        Claim(
            "Fig. 3.5b",
            "Both MFC and MPC track the CoM precisely with the ZMP close to the planned one; "
            "MPC's tracking error is three times MFC's.",
            f"CoM RMS error MFC {track['rms']['mfc'] * 1e3:.2f} mm, MPC {track['rms']['mpc'] * 1e3:.2f} mm "
            f"(ratio {ratio:.1f}); max |ZMP − planned| MFC {track['zmp_dev']['mfc'] * 1e3:.1f} mm, "
            f"MPC {track['zmp_dev']['mpc'] * 1e3:.1f} mm; both stable: {all(track['stable'].values())}.",
            all(track["stable"].values()) and ratio > 1,
            "MPC tracks at least as well as MFC here" if ratio <= 1 else "a run is unstable",
            img_35b,
        ),
    ]
    basin_claim, basin_table = claim_basin(basins, img_37)
    claims += [
        Claim(
            "Fig. 3.7a",
            f"Example of the basin test from x_CoM = {example['x0']} m, ẋ_CoM = {example['v0']} m/s.",
            "Drawn: cart reference and four-link CoM/ZMP; "
            + ", ".join(
                f"{k.upper()} {'stable' if v else 'unstable'}" for k, v in example["stable"].items()
            )
            + ".",
            True,
            "",
            img_37[:2],
        ),
        basin_claim,
        *claims_max_impulse(mi_df, img_38a),
        claim_push(mi_df, push, img_38a + img_38b),
    ]
    t_claim, t_table = table_3_2(track, push, amort)
    claims.append(t_claim)
    intro = (
        "Four-link robot (Table 3.1) with MFC, ATR and MPC (N = 15, T_s = 0.02 s, DARE terminal weight, "
        "qpax interior point); RK4 at 1 ms. "
        f"{'Tiny' if tiny else 'Quick' if quick else 'Full'} grids; section time {time.perf_counter() - t0:.0f} s."
    )
    return Section(
        TITLE,
        claims,
        tables={
            "Fig. 3.7b basin overlap (grid points)": basin_table,
            "Table 3.2 run time per scenario": t_table,
        },
        intro=intro,
    )
