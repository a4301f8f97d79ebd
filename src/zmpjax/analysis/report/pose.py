"""Report section "Beyond the thesis: pose optimisation" (thesis outlook §4.2; SPEC §4; issue 7).

Runs :func:`zmpjax.optimize.run.run_optimisation` (``configs/optimize_pose.yaml``
with fewer starts/iterations in quick mode, one height and one controller in
tiny mode) into ``out / "data" / "pose_optimisation"`` and puts the exact
before/after largest admissible impulses in a table. Verdicts come from the
data: the ≥ 15 % target at 0.7 m for MFC, the CoM and joint-limit constraints,
and the surrogates' rank correlation with the exact value.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from zmpjax.analysis.pose_figures import save_pose_figures
from zmpjax.analysis.report.claims import ClaimSpec, Section
from zmpjax.config import CONFIGS
from zmpjax.optimize.config import PoseOptConfig, load_pose_config
from zmpjax.optimize.run import run_optimisation

TITLE = "Beyond the thesis: pose optimisation"
CONFIG = CONFIGS / "optimize_pose.yaml"

OUTLOOK = ClaimSpec(
    "Outlook §4.2 (MFC, y_c 0.7 m)",
    "A pose optimisation of the MFC controller could improve its robustness significantly (issue "
    "target: ≥ 15 % at 0.7 m).",
    thresholds={"min_improvement": 0.15},  # issue 7: relative gain of the exact largest impulse
    check=lambda f, t: f["improvement"] >= t["min_improvement"],
    why=lambda f: f"improvement {100 * f['improvement']:.1f} % below the 15 % target",
)
CONSTRAINTS = ClaimSpec(
    "Constraints",
    "Optimised poses keep the CoM at the RoT centre and height (1 mm) and the joint limits.",
    thresholds={"max_com_error": 1e-3},  # [m]
    check=lambda f, t: all(e <= t["max_com_error"] and ok for e, ok in f["poses"]),
    why="a pose violates the CoM or joint-limit constraint",
)
SURROGATE = ClaimSpec(
    "Surrogate",
    "The configured surrogate ranks poses like the exact largest admissible impulse (Spearman "
    "ρ ≥ 0.9 over random admissible poses).",
    thresholds={"min_spearman": 0.9},
    check=lambda f, t: all(rho >= t["min_spearman"] for rho in f["configured_rho"]),
    why=lambda f: f"best-ranking surrogates {f['best']}",
)


def _config(quick: bool, tiny: bool) -> PoseOptConfig:
    cfg = load_pose_config(CONFIG) if CONFIG.is_file() else PoseOptConfig()
    if tiny:
        corr = cfg.correlation.model_copy(update=dict(n_poses=6, surrogates=["linear"]))
        verify = cfg.verify.model_copy(update=dict(resolution=0.05))
        return cfg.model_copy(
            update=dict(
                controllers=["mfc"],
                com_heights=[0.7],
                n_starts=2,
                n_iter=60,
                correlation=corr,
                verify=verify,
            )
        )
    if quick:
        corr = cfg.correlation.model_copy(update=dict(n_poses=20, surrogates=["linear", "capture"]))
        verify = cfg.verify.model_copy(update=dict(resolution=0.05))
        return cfg.model_copy(update=dict(n_starts=3, n_iter=250, correlation=corr, verify=verify))
    return cfg


def _table(records) -> str:
    rows = [
        "| controller | y_c [m] | energy-optimised [kg m/s] | optimised [kg m/s] | change | "
        "fwd / bwd after [kg m/s] | CoM error [mm] | in limits |",
        "|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in records:
        f, b = r["max_impulse_after_fwd_bwd"]
        rows.append(
            f"| {r['controller'].upper()} | {r['com_height']:.2f} | {r['max_impulse_before']:.2f} | "
            f"{r['max_impulse_after']:.2f} | {100 * r['improvement']:+.1f} % | {f:.2f} / {b:.2f} | "
            f"{1e3 * r['com_error_m']:.1e} | {'yes' if r['within_joint_limits'] else 'NO'} |"
        )
    return "\n".join(rows)


def section(out: Path, *, quick: bool, quiet: bool, tiny: bool = False) -> Section:
    """The pose-optimisation part: optimise, verify exactly, judge (see the module docstring)."""
    cfg = _config(quick, tiny)
    data = Path(out) / "data" / "pose_optimisation"
    summary = run_optimisation(cfg, data, quiet=quiet, plot=save_pose_figures)
    figures = Path(out) / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    images = {}
    for src in map(Path, summary["figures"]):
        dst = figures / f"pose_opt_{src.name}"
        shutil.copyfile(src, dst)
        images[src.stem] = dst
    recs = summary["records"]
    claims = []
    mfc07 = [r for r in recs if r["controller"] == "mfc" and abs(r["com_height"] - 0.7) < 1e-9]
    if mfc07:
        r = mfc07[0]
        claims.append(
            OUTLOOK.judge(
                dict(improvement=r["improvement"]),
                f"exact worst-direction largest impulse {r['max_impulse_before']:.2f} → "
                f"{r['max_impulse_after']:.2f} kg m/s ({100 * r['improvement']:+.1f} %)",
                (images["poses_before_after"], images["loss_trace"]),
            )
        )
    poses = [(r["com_error_m"], r["within_joint_limits"]) for r in recs]
    ok = [CONSTRAINTS.agrees(dict(poses=[p])) for p in poses]
    claims.append(
        CONSTRAINTS.judge(
            dict(poses=poses),
            f"{sum(ok)}/{len(ok)} poses; largest CoM error "
            f"{max(r['com_error_m'] for r in recs):.1e} m",
            (images["poses_before_after"],),
        )
    )
    tables = {"Exact largest admissible impulse, energy-optimised vs optimised pose": _table(recs)}
    if "spearman" in summary:
        rho = summary["spearman"]
        best = {c: max(v, key=v.get) for c, v in rho.items()}
        text = "; ".join(
            f"{c.upper()}: " + ", ".join(f"{s} ρ = {x:.3f}" for s, x in v.items())
            for c, v in rho.items()
        )
        facts = dict(configured_rho=[rho[c][cfg.surrogate[c]] for c in rho], best=best)
        claims.append(SURROGATE.judge(facts, text, (images["correlation"],)))
    intro = (
        "The thesis's outlook suggests optimising the reference pose for robustness. Here the "
        "upper-body angles (φ3, φ4) are optimised with optax Adam on a smooth surrogate (MFC: "
        "linearised ZMP response to a push; ATR: lumped-pendulum capture bound), the legs "
        "solving the CoM constraints in closed form, the joint limits as a penalty; every result "
        "is verified with the exact bisection of the largest admissible impulse on the centre of "
        "body (worst of both directions). The push's ankle angular momentum is −y_torso·p, so "
        "the optimiser lowers the torso CoM (deeper crouch, arms raised) until joint limits bind. "
        "Method: docs/pose_optimisation.md."
    )
    return Section(TITLE, claims, tables=tables, intro=intro)
