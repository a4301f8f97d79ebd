"""Report part "Thesis chapter 3: the four-link robot" (thesis §3.3, Fig. 3.5b, 3.7, 3.8, Table 3.2).

Declared as data (:data:`PART`, :class:`.pipeline.Part`): the sweeps
``four_link_max_impulse`` (Fig. 3.8a), its thesis-matching variant
``four_link_max_impulse_thesis_match`` (base config
``configs/thesis_match_four_link.yaml``: the push on the whole-body CoM) and
``four_link_basin_{mfc,mpc}`` (Fig. 3.7b), one file each per grid tier
(``sweeps/``, ``sweeps/quick/``, ``sweeps/tiny/``), run by the report's runner with
every other part's (stage 1); then the record-mode runs of :mod:`.chapter3_runs`
(Fig. 3.5b, 3.7a, 3.8b and Table 3.2's single-run times, taken with no other report
part computing), the figures of :mod:`.chapter3_figures`, and :func:`write`, which
judges the claims of :mod:`.chapter3_claims` (stage 2). Table 3.2's amortised batch
times come from the basin sweeps' own chunk timings (manifest).
"""

from __future__ import annotations

import pandas as pd

from zmpjax.analysis.report import chapter3_figures as figures
from zmpjax.analysis.report import chapter3_runs as runs
from zmpjax.analysis.report.chapter3_claims import (
    FIG_3_5B,
    FIG_3_7A,
    FIG_3_7B,
    FIG_3_8A_CART,
    FIG_3_8A_RANKING,
    FIG_3_8A_RATIOS,
    FIG_3_8B,
    TABLE_3_2,
    THESIS_TIMES,
    claim_fig_3_7a,
)
from zmpjax.analysis.report.chapter3_runs import HEEL_TOLERANCE, PUSH, T_SIM, VARIANT
from zmpjax.analysis.report.claims import Claim, Section
from zmpjax.analysis.report.pipeline import Part
from zmpjax.models.four_link import ROT

TITLE = "Thesis chapter 3: the four-link robot"
SWEEPS = {  # dataset: sweep file stem (sweeps/{,quick/,tiny/}<stem>.yaml)
    "four_link_max_impulse": "four_link_max_impulse",
    "four_link_basin_mfc": "four_link_basin_mfc",
    "four_link_basin_mpc": "four_link_basin_mpc",
    VARIANT: VARIANT,
}


def claims_max_impulse(df: pd.DataFrame, images) -> list[Claim]:
    """Fig. 3.8a from the ``four_link_max_impulse`` dataset: ranking, ratios, the cart line."""
    piv = df.pivot_table(
        index=["com_height", "direction"], columns="controller", values="max_impulse"
    )
    cart = df.groupby(["com_height", "direction"]).cart_max_impulse.first()
    r_mpc_mfc, r_mpc_atr, r_atr_mfc = (piv.mpc / piv.mfc), (piv.mpc / piv.atr), (piv.atr / piv.mfc)
    above = piv.mpc > cart
    rows = "; ".join(
        f"{h:.2f} m{'' if d > 0 else ' back'}: MFC {r.mfc:.1f}, ATR {r.atr:.1f}, MPC {r.mpc:.1f}, "
        f"cart {cart[(h, d)]:.1f}"
        for (h, d), r in piv.iterrows()
    )
    ranking = dict(
        ranking=bool(((piv.mpc > piv.atr) & (piv.atr > piv.mfc)).all()),
        saturated=bool(df.saturated.any()),
    )
    ratio = piv.mpc / cart
    # the thesis's ratios: forward pushes (as Fig. 3.8b and the study), over the heights
    fwd = piv.xs(1, level="direction")
    f_mpc_mfc, f_mpc_atr, f_atr_mfc = fwd.mpc / fwd.mfc, fwd.mpc / fwd.atr, fwd.atr / fwd.mfc
    return [
        FIG_3_8A_RANKING.judge(
            ranking,
            f"[kg m/s] {rows}. MPC/MFC up to {r_mpc_mfc.max():.1f}×, MPC/ATR "
            f"{r_mpc_atr.min():.2f}–{r_mpc_atr.max():.2f}, ATR/MFC up to {r_atr_mfc.max():.1f}×."
            + (" Some bisections saturated." if ranking["saturated"] else ""),
            images,
        ),
        FIG_3_8A_RATIOS.judge(
            dict(
                max_ratio=dict(
                    mpc_mfc=float(f_mpc_mfc.max()),
                    mpc_atr=float(f_mpc_atr.max()),
                    atr_mfc=float(f_atr_mfc.max()),
                )
            ),
            f"Forward pushes, largest over the heights: MPC/MFC {f_mpc_mfc.max():.2f} (at "
            f"{f_mpc_mfc.idxmax():.2f} m), MPC/ATR {f_mpc_atr.max():.2f} (at "
            f"{f_mpc_atr.idxmax():.2f} m), ATR/MFC {f_atr_mfc.max():.2f} (at "
            f"{f_atr_mfc.idxmax():.2f} m).",
            images,
        ),
        FIG_3_8A_CART.judge(
            dict(mpc_over_cart=ratio.tolist()),
            f"MPC above the cart line at {int(above.sum())}/{len(above)} (height, direction) "
            f"cases; MPC/cart {float(ratio.min()):.2f}–{float(ratio.max()):.2f}.",
            images,
        ),
    ]


def claim_push(df: pd.DataFrame, push, images) -> Claim:
    """Fig. 3.8b: the forward largest admissible impulses against the thesis's push."""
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
    facts = dict(max_impulse_fwd=list(piv[["mfc", "atr", "mpc"]].itertuples(index=False)))
    return FIG_3_8B.judge(
        facts,
        f"From the largest admissible impulses (forward): {per_h}. Time domain at y_c = "
        f"{push['com_height']} m: {sim}.",
        images,
    )


def claim_basin(basins: dict[str, pd.DataFrame], images) -> tuple[Claim, str]:
    """Fig. 3.7b: four-link vs cart basins (Jaccard inside / outside the RoT) and its table."""
    lines = [
        "| controller | ZMP test | region | cart stable | four-link stable | both | Jaccard |",
        "|---|---|---|---|---|---|---|",
    ]
    facts = dict(jaccard_inside=[], outside_counts=[], jaccard_inside_heel=[], lost_inside=[])
    summary = []
    for name, df in basins.items():
        res = f"{df.x0.nunique()} × {df.v0.nunique()}"
        inside = (df.x0 >= ROT[0]) & (df.x0 <= ROT[1])
        lost = df[inside & df.cart_stable & ~df.stable]
        recover = lost[lost.end_ok]
        facts["lost_inside"].append(
            (
                name,
                len(lost),
                len(recover),
                float((-recover.zmp_margin).median() * 1e3) if len(recover) else 0.0,
            )
        )
        for test, st in (
            ("strict", df.stable),
            (f"{HEEL_TOLERANCE * 100:.0f} cm", df.end_ok & (df.zmp_margin >= -HEEL_TOLERANCE)),
        ):
            for region, m in (("inside RoT", inside), ("outside RoT", ~inside)):
                c, f = df.cart_stable[m], st[m]
                both, union = int((c & f).sum()), int((c | f).sum())
                jac = both / union if union else 1.0
                lines.append(
                    f"| {name.upper()} ({res} grid) | {test} | {region} | {int(c.sum())} | {int(f.sum())} | "
                    f"{both} | {jac:.2f} |"
                )
                if test != "strict" and region == "inside RoT":
                    facts["jaccard_inside_heel"].append(jac)
                if test == "strict":
                    summary.append(
                        f"{name.upper()} ({res} grid) {region}: Jaccard {jac:.2f} ({int(f.sum())} vs "
                        f"{int(c.sum())} cart)"
                    )
                    if region == "inside RoT":
                        facts["jaccard_inside"].append(jac)
                    else:
                        facts["outside_counts"].append((int(f.sum()), int(c.sum())))
    agree_cf = {n: float((df.cart_stable == df.cart_basin).mean()) for n, df in basins.items()}
    ours = (
        "Strict ZMP test: "
        + "; ".join(summary)
        + ". Simulated cart basin vs the closed form eq. 2.25: "
        + ", ".join(f"{k.upper()} grid {v:.0%}" for k, v in agree_cf.items())
        + " agree. Table below."
    )
    return FIG_3_7B.judge(facts, ours, images), "\n".join(lines)


def table_3_2(single: dict, amort: dict[str, tuple[float, int]]) -> tuple[Claim, str]:
    """Table 3.2: single-run times ``single`` {(problem, controller): s} and amortised
    ones against the thesis's (:data:`THESIS_TIMES`)."""
    (mfc_track, mpc_track), (mfc_push, mpc_push) = THESIS_TIMES.values()
    rows = [
        "| problem | MFC [s] (thesis) | MPC [s] (thesis) |",
        "|---|---|---|",
        f"| reference tracking (Fig. 3.5b), one run, {T_SIM:.0f} s simulated | "
        f"{single['track', 'mfc']:.4f} ({mfc_track}) | {single['track', 'mpc']:.3f} ({mpc_track}) |",
        f"| disturbance rejection (Fig. 3.8b), one run, {T_SIM:.0f} s | "
        f"{single['push', 'mfc']:.4f} ({mfc_push}) | {single['push', 'mpc']:.3f} ({mpc_push}) |",
        f"| basin run, amortised in a sweep batch (batch {amort['mfc'][1]} / {amort['mpc'][1]}) | "
        f"{amort['mfc'][0]:.4f} | {amort['mpc'][0]:.3f} |",
    ]
    slowest = max(single["track", "mpc"], single["push", "mpc"])
    speedup = min(mpc_track / single["track", "mpc"], mpc_push / single["push", "mpc"])
    ours = (
        f"One {T_SIM:.0f} s MPC run at most {slowest:.3f} s (≥ {speedup:.0f}× faster than the "
        f"thesis's 10.3 / 14.6 s; target ≥ 100×), amortised {amort['mpc'][0]:.2f} s per run in a "
        f"batch of {amort['mpc'][1]}; MFC {single['track', 'mfc'] * 1e3:.1f} ms single, "
        f"{amort['mfc'][0] * 1e3:.2f} ms amortised (CPU, this machine, single runs with no "
        "other report part computing; benchmarks/bench_mpc.py)."
    )
    return TABLE_3_2.judge(dict(speedup=speedup), ours), "\n".join(rows)


def claim_tracking(track: dict, images) -> Claim:
    """Fig. 3.5b from its record-mode runs (:func:`.chapter3_runs.tracking_runs`)."""
    ratio = track["rms"]["mpc"] / track["rms"]["mfc"]
    ratio_mapped = track["rms_mapped"]["mpc"] / track["rms_mapped"]["mfc"]
    all_stable = all(track["stable"].values())
    return FIG_3_5B.judge(
        dict(
            all_stable=all_stable,
            rms_ratio=ratio,
            rms_ratio_mapped=ratio_mapped,
            rms_mapped_mfc=track["rms_mapped"]["mfc"],
            mapping_rms=track["mapping_rms"],
        ),
        f"CoM RMS error against the Kajita CoM: MFC {track['rms']['mfc'] * 1e3:.2f} mm, MPC "
        f"{track['rms']['mpc'] * 1e3:.2f} mm (ratio {ratio:.1f}); against the CoM of the "
        f"joint reference: MFC {track['rms_mapped']['mfc'] * 1e3:.4f} mm, MPC "
        f"{track['rms_mapped']['mpc'] * 1e3:.3f} mm (ratio {ratio_mapped:.0f}); the mapping's "
        f"own CoM error {track['mapping_rms'] * 1e3:.2f} mm; max |ZMP − planned| MFC "
        f"{track['zmp_dev']['mfc'] * 1e3:.1f} mm, MPC {track['zmp_dev']['mpc'] * 1e3:.1f} mm; "
        f"both stable: {all_stable}.",
        images,
    )


def variant_claims(df: pd.DataFrame, push: dict, default_images, img_a, img_b) -> list[Claim]:
    """Fig. 3.8a/b under the thesis-matching variant (``configs/thesis_match_four_link.yaml``):
    its sweep (``df``) and time-domain push (``push``, the sweep's base config).

    Only the impulse claims: the variant changes where the push hits, and the basin
    (Fig. 3.7) and tracking (Fig. 3.5b) runs have no push.
    """
    judged = [
        *claims_max_impulse(df, tuple(default_images) + img_a),
        claim_push(df, push, img_a + img_b),
    ]
    return [c.renamed(c.figure + " — thesis-matching variant") for c in judged]


def write(data, facts, images, build) -> Section:
    """Judge the chapter's claims on the datasets and the measured facts; its tables."""
    img = {name: tuple(paths) for name, paths in images.items()}
    mi_df = data["four_link_max_impulse"]
    basins = {c: data[f"four_link_basin_{c}"] for c in ("mfc", "mpc")}
    img_37 = img["fig_3_7a"] + img["fig_3_7b"]
    basin_claim, basin_table = claim_basin(basins, img_37)
    t_claim, t_table = table_3_2(facts["single"], facts["amortised"])
    claims = [
        claim_tracking(facts["track"], img["fig_3_5b"]),
        claim_fig_3_7a(facts["example"], img["fig_3_7a"]),
        basin_claim,
        *claims_max_impulse(mi_df, img["fig_3_8a"]),
        claim_push(mi_df, facts["push"], img["fig_3_8a"] + img["fig_3_8b"]),
        t_claim,
        *variant_claims(
            data[VARIANT],
            facts["push_variant"],
            img["fig_3_8a"],
            img["fig_3_8a_variant"],
            img["fig_3_8b_variant"],
        ),
    ]
    intro = (
        "Four-link robot (Table 3.1) with MFC, ATR and MPC (N = 15, T_s = 0.02 s, DARE terminal "
        "weight, warm-started dual active-set QP of zmpjax.control.qp); RK4 at 1 ms. The "
        "thesis-matching variant (configs/thesis_match_four_link.yaml, docs/thesis_match.md) "
        "pushes on the whole-body CoM instead of the torso CoM; its Fig. 3.8 claims follow the "
        f"default's. {build.tier.capitalize()} grids."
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


PART = Part(
    name="chapter3",
    sweeps=SWEEPS,
    # the timings last: every run they time has been compiled by then
    measures=(runs.tracking, runs.example, runs.push, runs.times),
    figures=figures.FIGURES,
    claims=(
        FIG_3_5B,
        FIG_3_7A,
        FIG_3_7B,
        FIG_3_8A_RANKING,
        FIG_3_8A_RATIOS,
        FIG_3_8A_CART,
        FIG_3_8B,
        TABLE_3_2,
    ),
    write=write,
)
section = PART.section
