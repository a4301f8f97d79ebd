"""Report claim "Fig. 2.2–2.4": single-support basins and impulse responses (thesis §2.2).

What the thesis's figures state, checked on the runs they draw
(:func:`zmpjax.analysis.cart_figures.single_support_runs`, ``cart_single_support``
in record mode, Table 2.1 model; the chapter-2 part's measure :func:`single_support`,
its figure :func:`single_support_figure`):

* Fig. 2.2b: after an impulse to 0.2 m/s the LQR keeps the ZMP inside the RoT
  ("for stability, the ZMP must remain within the RoT") and the CoM returns.
* Fig. 2.3b: after 0.33 m/s the ZMP-limit force alone holds the ZMP on the limit
  and stops the CoM inside the RoT (the criterion of eq. 2.21–2.25), but "as a
  stand-alone is not capable of stabilizing the system": the CoM then leaves the RoT.
* Fig. 2.4b: after 0.33 m/s the combined controller keeps the ZMP inside the RoT
  and brings the CoM back.
* Fig. 2.2a, 2.4a: the basins agree with brute force: the stable set of a grid of
  LQR runs with the explicit LQR basin (Appendix A, A.48–A.50), that of combined
  runs with the union of the LQR and ZMP-limit (eq. 2.25) basins, each as a
  Jaccard index (|both| / |either|) of the grid points.

A response survives under the scenario's verdict: ZMP inside the RoT (to
``zmp_tolerance``) throughout and the CoM inside the RoT at the end.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from zmpjax.analysis.cart_figures import single_support_figures, single_support_runs
from zmpjax.analysis.report.claims import Claim, ClaimSpec, Facts, Thresholds
from zmpjax.control.basins import in_lqr_basin_explicit
from zmpjax.control.zmp_limit import in_zmp_limit_basin
from zmpjax.sim.push_test import ZMP_TOLERANCE

RESPONSES = {"lqr": "LQR", "limit": "ZMP limit alone", "combined": "combined"}
V0_KEY = {"lqr": "v0_lqr", "limit": "v0_limit", "combined": "v0_limit"}
EPS = 1e-9  # the measured initial velocity is the thesis's to this tolerance [m/s]


def _survives(f: Facts, name: str, t: Thresholds) -> bool:
    return (
        f[f"{name}_zmp_peak"] <= t["xi_lim"] + t["zmp_tolerance"]
        and abs(f[f"{name}_x_end"]) <= t["xi_lim"]
    )


def _problems(f: Facts, t: Thresholds) -> list[str]:
    """What differs from the thesis's statements (empty: it agrees)."""
    out = [
        f"the {RESPONSES[k]} response starts at {f[f'{k}_v0']} m/s, not {t[V0_KEY[k]]} m/s"
        for k in RESPONSES
        if abs(f[f"{k}_v0"] - t[V0_KEY[k]]) > EPS
    ]
    out += [
        f"the {RESPONSES[k]} response fails (ZMP peak {f[f'{k}_zmp_peak'] * 1e3:.1f} mm, CoM "
        f"ends at {f[f'{k}_x_end'] * 1e3:.1f} mm; RoT ±{t['xi_lim'] * 1e3:.0f} mm)"
        for k in ("lqr", "combined")
        if not _survives(f, k, t)
    ]
    if f["limit_zmp_peak"] > t["xi_lim"] + t["zmp_tolerance"]:
        out.append("the ZMP-limit force lets the ZMP leave the RoT")
    if not f["limit_x_peak"] < t["xi_lim"]:
        out.append("the ZMP-limit force does not stop the CoM inside the RoT")
    if not abs(f["limit_x_end"]) > t["xi_lim"]:
        out.append("the ZMP-limit force alone stabilises the cart (the thesis: it does not)")
    out += [
        f"the {name} basin agrees with brute force to a Jaccard index of only "
        f"{f[f'jaccard_{name}']:.3f} (< {t['min_jaccard']})"
        for name in ("lqr", "combined")
        if not f[f"jaccard_{name}"] >= t["min_jaccard"]
    ]
    return out


FIG_2_2 = ClaimSpec(
    "Fig. 2.2–2.4",
    "Basins of attraction of LQR, ZMP-limit force and the combined controller; impulse responses "
    "to 0.2 m/s (LQR) and 0.33 m/s (ZMP limit, combined): LQR and combined keep the ZMP in the "
    "RoT and recover, the ZMP-limit force alone stops the CoM inside the RoT but does not "
    "stabilise it.",
    thresholds={
        "v0_lqr": 0.2,  # m/s, Fig. 2.2b
        "v0_limit": 0.33,  # m/s, Fig. 2.3b and 2.4b
        "xi_lim": 0.105,  # m, the RoT half-width of Table 2.1
        "zmp_tolerance": ZMP_TOLERANCE,  # m, the scenario's ZMP test
        "min_jaccard": 0.98,  # brute-force stable set vs closed-form basin (grid points)
    },
    check=lambda f, t: not _problems(f, t),
    why=lambda f: "; ".join(_problems(f, FIG_2_2.thresholds)),
)


def _jaccard(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def measure_fig_2_2(runs: dict) -> Facts:
    """The facts of :data:`FIG_2_2` from :func:`~zmpjax.analysis.cart_figures.single_support_runs`."""
    par = runs["params"]
    z, xi, mass, g = par["com_height"], par["xi_lim"], par["mass"], par["gravity"]
    facts = {}
    for name, kind in (("lqr", "lqr"), ("limit", "zmp_limit"), ("combined", "combined")):
        run = runs["response"][kind]
        x = np.asarray(run["x"])
        facts.update(
            {
                f"{name}_v0": float(run["v0"]),
                f"{name}_zmp_peak": float(np.max(np.abs(run["zmp"]))),
                f"{name}_x_peak": float(np.max(x)),  # the furthest excursion along the push
                f"{name}_x_end": float(x[-1]),
            }
        )
    closed = {}
    for kind, grid in runs["grid"].items():
        X, V = np.meshgrid(grid["grid_x"], grid["grid_v"], indexing="ij")
        lqr = np.asarray(in_lqr_basin_explicit(X, V, z, xi, mass, g, par["Kp"], par["Kd"]))
        limit = np.asarray(in_zmp_limit_basin(X, V, z, -xi, xi, g))
        closed[kind] = lqr if kind == "lqr" else lqr | limit
        facts[f"jaccard_{kind}"] = _jaccard(closed[kind], np.asarray(grid["stable"], bool))
    facts["grid"] = int(runs["grid"]["combined"]["grid_x"].size)
    return facts


def single_support(data, build) -> dict:
    """Measure: the record runs of Fig. 2.2–2.4 (``single_support``) and the facts of
    :data:`FIG_2_2` on them (``fig_2_2``)."""
    runs = single_support_runs()
    return dict(single_support=runs, fig_2_2=measure_fig_2_2(runs))


def single_support_figure(data, facts, figs: Path) -> list[Path]:
    """Fig. 2.2–2.5 (:func:`~zmpjax.analysis.cart_figures.single_support_figures`) from
    the measured runs."""
    return single_support_figures(figs, facts["single_support"])


def claim_fig_2_2(f: Facts, images) -> Claim:
    """Fig. 2.2–2.4 judged on the facts of its runs (:func:`measure_fig_2_2`), shown by
    ``images``."""
    mm = {k: v * 1e3 for k, v in f.items() if "_zmp_peak" in k or "_x_" in k}
    ours = (
        f"LQR from {f['lqr_v0']} m/s: ZMP peak {mm['lqr_zmp_peak']:.1f} mm (RoT ±105 mm), CoM "
        f"ends at {mm['lqr_x_end']:.2f} mm; ZMP limit alone from {f['limit_v0']} m/s: the ZMP "
        f"on the limit, the CoM stops at {mm['limit_x_peak']:.1f} mm and then leaves the RoT "
        f"(at the end {f['limit_x_end']:.3g} m); combined from {f['combined_v0']} m/s: ZMP peak "
        f"{mm['combined_zmp_peak']:.1f} mm, CoM ends at {mm['combined_x_end']:.2f} mm. "
        f"Brute-force stable sets ({f['grid']}² grid, 4 s) vs the closed-form basins: Jaccard "
        f"{f['jaccard_lqr']:.3f} (LQR, Appendix A) and {f['jaccard_combined']:.3f} (combined, "
        "LQR ∪ eq. 2.25)."
    )
    return FIG_2_2.judge(f, ours, images)
