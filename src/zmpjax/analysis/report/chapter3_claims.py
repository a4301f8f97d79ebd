"""The chapter-3 claims of the report as data (thesis §3.3, Fig. 3.5b, 3.7, 3.8, Table 3.2).

Each :class:`~zmpjax.analysis.report.claims.ClaimSpec` holds the thesis's statement,
the thresholds that decide its verdict, the reason printed when it differs and the
study that measures that reason (``docs/thesis_match.md``, chapter 3). The facts are
measured in :mod:`.chapter3` (Fig. 3.7a's, from its example run, here).
"""

from __future__ import annotations

import numpy as np

from zmpjax.analysis.report.chapter3_runs import HEEL_TOLERANCE, PUSH
from zmpjax.analysis.report.claims import Claim, ClaimSpec, Facts
from zmpjax.models.four_link import ROT

THESIS_TIMES = {"tracking": (0.45, 10.3), "rejection": (0.46, 14.6)}  # Table 3.2 [s]
STUDY = "docs/thesis_match.md, chapter 3"
FIG_3_5B = ClaimSpec(
    "Fig. 3.5b",
    "Both MFC and MPC track the CoM precisely with the ZMP close to the planned one; "
    "MPC's tracking error is three times MFC's.",
    # MPC's CoM RMS error / MFC's, against the Kajita CoM: "three times", within 1.5×
    thresholds={"min_rms_ratio": 2.0, "max_rms_ratio": 4.5},
    check=lambda f, t: (
        f["all_stable"] and t["min_rms_ratio"] <= f["rms_ratio"] <= t["max_rms_ratio"]
    ),
    why=lambda f: (
        "a run is unstable"
        if not f["all_stable"]
        else f"the ratio measures our CoM mapping more than the controllers (MFC tracks its "
        f"joint reference to {f['rms_mapped_mfc'] * 1e6:.0f} µm): against the Kajita CoM both "
        f"errors are the mapping's own error ({f['mapping_rms'] * 1e3:.2f} mm RMS), so the ratio "
        f"is {f['rms_ratio']:.1f}, and against the CoM of the joint reference each controller is "
        f"given MPC's error is {f['rms_ratio_mapped']:.0f}× MFC's. The thesis's 3× lies between, "
        "and no MPC weight or window screened moves it past 1.2× against the Kajita CoM"
    ),
    mechanism=f"{STUDY}, Fig. 3.5b screen (sweeps/study/c3_track.yaml, c3_track_window.yaml)",
)
FIG_3_7B = ClaimSpec(
    "Fig. 3.7b",
    "The four-link basin (MFC and MPC) coincides with the cart's inside the RoT and is smaller "
    "outside it.",
    thresholds={"min_jaccard_inside": 0.9},
    check=lambda f, t: (
        all(j >= t["min_jaccard_inside"] for j in f["jaccard_inside"])
        and all(n < c for n, c in f["outside_counts"])
    ),
    why=lambda f: (
        "the four-link basin is smaller than the cart's inside the RoT too (Jaccard < 0.9 under "
        "the strict ZMP test): "
        + "; ".join(
            f"{name.upper()} loses {n} cart-stable starts there: {ok} recover (end state within "
            f"the tolerances) with their ZMP beyond the RoT by {med:.1f} mm (median), "
            f"{n - ok} fall"
            for name, n, ok, med in f["lost_inside"]
            if n
        )
        + "; with the 1 cm heel tolerance the Jaccard is "
        + ", ".join(f"{j:.2f}" for j in f["jaccard_inside_heel"])
    ),
    mechanism=f"{STUDY}, Fig. 3.7b screen (Jaccard per ZMP tolerance, sweeps/study/c3_basin_*.yaml)",
)
FIG_3_8A_RANKING = ClaimSpec(
    "Fig. 3.8a ranking",
    "MPC > ATR > MFC at every CoM height.",
    thresholds={},
    check=lambda f, t: f["ranking"] and not f["saturated"],
    why=lambda f: (
        "the ranking MPC > ATR > MFC does not hold at every height"
        if not f["ranking"]
        else "bisection saturated"
    ),
)
RATIO_NAMES = {"mpc_mfc": "MPC/MFC", "mpc_atr": "MPC/ATR", "atr_mfc": "ATR/MFC"}
FIG_3_8A_RATIOS = ClaimSpec(
    "Fig. 3.8a ratios",
    "MPC increases the robustness by a factor of up to 4.9 compared to MFC and by up to 20 % "
    "compared to ATR; ATR up to ~4.5× MFC.",
    # the largest ratio over the heights (forward pushes), within rel_tol of the thesis's
    thresholds={"mpc_mfc": 4.9, "mpc_atr": 1.2, "atr_mfc": 4.5, "rel_tol": 0.1},
    check=lambda f, t: all(abs(f["max_ratio"][k] / t[k] - 1) <= t["rel_tol"] for k in RATIO_NAMES),
    why=lambda f: (
        "largest "
        + ", ".join(f"{RATIO_NAMES[k]} {v:.2f}" for k, v in f["max_ratio"].items())
        + " (thesis 4.9, 1.2, 4.5, ±10 %): MFC fails at the first control step, where its "
        "high-gain reaction to the velocity jump (K_d Δq̇) puts the ZMP beyond the RoT, so "
        "every ratio to MFC follows the ZMP test at the impulse instant; a 1 cm tolerance "
        "raises MFC's largest impulse by 9–12 % and leaves ATR's and MPC's unchanged"
    ),
    mechanism=f"{STUDY}, ZMP-test screen (sweeps/study/c3_zmp_tolerance.yaml)",
)
PUSH_POINT = (
    "the push hits the torso CoM (appendix C's centre of body), which gives the ankle ~16 % "
    "more angular momentum (−p y_torso) than the cart line's point-mass push of the same size "
    "(−p y_CoM); pushed on the whole-body CoM our MPC is 1.10–1.18× the line at every height "
    "and ATR and MPC survive 35 kg m/s (thesis-matching variant below)"
)
FIG_3_8A_CART = ClaimSpec(
    "Fig. 3.8a vs the cart line",
    "MPC leads to a higher robustness than the cart-on-table model.",
    thresholds={"min_mpc_over_cart": 1.0},
    check=lambda f, t: all(r > t["min_mpc_over_cart"] for r in f["mpc_over_cart"]),
    why="our MPC stays within a few % of the cart line and falls below it at the higher CoM "
    f"heights: {PUSH_POINT}; no MPC weight moves the ratio by more than ±0.03",
    mechanism=f"{STUDY}, impulse-point and MPC screens (sweeps/study/c3_impulse_point.yaml, "
    "c3_mpc_*.yaml)",
)
FIG_3_8B = ClaimSpec(
    "Fig. 3.8b",
    f"A {PUSH:.0f} kg m/s push on the centre of body fails under MFC and is survived by ATR and MPC.",
    thresholds={"push": PUSH},  # [kg m/s]
    check=lambda f, t: any(
        not m >= t["push"] and a >= t["push"] and p >= t["push"] for m, a, p in f["max_impulse_fwd"]
    ),
    why=lambda f: (
        f"ATR's largest admissible impulse stays below {PUSH:.0f} kg m/s at every height "
        f"(max {max(a for _, a, _ in f['max_impulse_fwd']):.1f}): {PUSH_POINT}"
    ),
    mechanism=f"{STUDY}, impulse-point and ATR t_crit screens (sweeps/study/c3_impulse_point.yaml, "
    "c3_atr_t_crit.yaml)",
)


def _thesis_start(f: Facts, t) -> bool:
    return abs(f["x0"] - t["x0"]) < 1e-9 and abs(f["v0"] - t["v0"]) < 1e-9


def _why_fig_3_7a(f: Facts) -> str:
    if not _thesis_start(f, FIG_3_7A.thresholds):
        return f"the example starts at ({f['x0']} m, {f['v0']} m/s), not the thesis's"
    return "; ".join(
        f"{k.upper()}'s ZMP leaves the RoT by {f['zmp_excess'][k] * 1e3:.1f} mm at t = "
        f"{f['excess_time'][k]:.3f} s ("
        + ("within" if f["zmp_excess"][k] <= HEEL_TOLERANCE else "beyond")
        + f" the {HEEL_TOLERANCE * 100:.0f} cm heel tolerance), so the strict ZMP test of "
        "Fig. 3.7b fails; "
        f"its CoM ends at {f['com_end'][k]:.4f} m, the cart reference's at {f['cart_end']:.4f} m"
        for k, ok in f["stable"].items()
        if not ok
    )


FIG_3_7A = ClaimSpec(
    "Fig. 3.7a",
    "Example of the basin test from x_CoM = {x0} m, ẋ_CoM = {v0} m/s: the four-link robot "
    "(MFC, MPC) tracks the cart reference from this start and recovers.",
    thresholds={"x0": 0.0, "v0": 0.65},  # [m], [m/s]: the start of the thesis's example
    check=lambda f, t: _thesis_start(f, t) and len(f["stable"]) > 0 and all(f["stable"].values()),
    why=_why_fig_3_7a,
    mechanism=FIG_3_7B.mechanism,
)


def measure_fig_3_7a(example: dict) -> Facts:
    """The facts of :data:`FIG_3_7A` from :func:`.chapter3_runs.basin_example`: the start,
    each controller's verdict (the scenario's), how far [m] and when [s] its ZMP leaves
    the RoT the most, its final CoM x [m], and the cart reference's."""
    excess, when, end = {}, {}, {}
    for k, tr in example["traces"].items():
        zmp = np.asarray(tr.zmp)
        beyond = np.maximum(ROT[0] - zmp, zmp - ROT[1])
        i = int(np.argmax(beyond))
        excess[k], when[k] = max(float(beyond[i]), 0.0), float(np.asarray(tr.t)[i])
        end[k] = float(np.asarray(tr.com)[-1, 0])
    return dict(
        x0=example["x0"],
        v0=example["v0"],
        stable=dict(example["stable"]),
        zmp_excess=excess,
        excess_time=when,
        com_end=end,
        cart_end=float(np.asarray(example["cart"][0])[-1]),
    )


def claim_fig_3_7a(example: dict, images) -> Claim:
    """Fig. 3.7a judged on its example run (:func:`.chapter3_runs.basin_example`)."""
    f = measure_fig_3_7a(example)
    ours = "Cart reference and four-link CoM/ZMP: " + ", ".join(
        f"{k.upper()} {'stable' if ok else 'unstable'} (ZMP at most "
        f"{f['zmp_excess'][k] * 1e3:.1f} mm beyond the RoT, CoM ends at {f['com_end'][k]:.4f} m)"
        for k, ok in f["stable"].items()
    )
    return FIG_3_7A.judge(f, ours + ".", images, x0=f["x0"], v0=f["v0"])


TABLE_3_2 = ClaimSpec(
    "Table 3.2",
    "MATLAB: MFC 0.45 / 0.46 s, MPC 10.3 / 14.6 s per scenario (MPC's applicability questionable).",
    thresholds={"min_speedup": 100.0},  # over the thesis's MPC times (THESIS_TIMES)
    check=lambda f, t: f["speedup"] >= t["min_speedup"],
    why=lambda f: (
        f"the MPC is {f['speedup']:.0f}× faster than the thesis's, below the 100× target "
        "on this machine now: the QP (dual active set, zmpjax.control.qp) and the condensing "
        "dominate where the ZMP limits are active "
        "(benchmarks/RESULTS.md)"
    ),
    mechanism=(
        "benchmarks/bench_mpc.py (benchmarks/RESULTS.md: the QP and condensing shares of the MPC"
        " run time)"
    ),
)
