"""Report part "Beyond the thesis: pose optimisation" (thesis outlook §4.2; SPEC §4; issue 7),
declared as data (:data:`PART`).

It has no sweep: its measure (:func:`optimise`) runs
:func:`zmpjax.optimize.run.run_optimisation` (``configs/optimize_pose.yaml``;
``optimize_pose_quick.yaml`` with fewer starts/iterations at the quick tier,
``optimize_pose_tiny.yaml`` with one height and one controller at the tiny tier:
:func:`_config`) into ``out / "data" / "pose_optimisation"``; its figures (one
function each, :mod:`zmpjax.analysis.pose_figures`) draw the poses, the loss traces and
the surrogate correlation from those results; :func:`write` puts the exact before/after
largest admissible impulses in a table. Verdicts come from the data: the ≥ 15 % target
at 0.7 m for MFC, the CoM and joint-limit constraints, and the surrogates' rank
correlation with the exact value.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from zmpjax.analysis.pose_figures import plot_correlation, plot_loss, plot_poses
from zmpjax.analysis.report.claims import ClaimSpec, Section
from zmpjax.analysis.report.pipeline import Part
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


def _config(tier: str) -> PoseOptConfig:
    """The tier's run: a config file (``full``: optimize_pose.yaml; ``quick`` and ``tiny``:
    optimize_pose_quick.yaml, optimize_pose_tiny.yaml, fewer starts, iterations and
    poses, and ``tiny`` one controller and height)."""
    return load_pose_config(CONFIG if tier == "full" else CONFIGS / f"optimize_pose_{tier}.yaml")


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


def optimise(data, build) -> dict:
    """Measure: :func:`zmpjax.optimize.run.run_optimisation` of the tier's config
    (:func:`_config`) into ``OUT/data/pose_optimisation`` (``folder``): its ``summary``
    (``summary.json``: the records, the Spearman ρ), the per-controller ``results`` and
    the ``correlation`` study the figures draw, and the config ``cfg``. It draws nothing:
    the part's figures do, from these facts."""
    cfg = _config(build.tier)
    folder = build.out / "data" / "pose_optimisation"
    kept: dict = {}

    def keep(results, corr, out) -> list:
        kept.update(results=results, correlation=corr)
        return []

    summary = run_optimisation(cfg, folder, quiet=True, plot=keep)
    return dict(cfg=cfg, summary=summary, folder=folder, **kept)


def _copied(paths: list[Path], figs: Path) -> list[Path]:
    """The PNG of a figure drawn into the data folder, copied into the report's figures
    as ``pose_opt_<name>.png``."""
    figs.mkdir(parents=True, exist_ok=True)
    dst = figs / f"pose_opt_{paths[0].name}"
    shutil.copyfile(paths[0], dst)
    return [dst]


def poses_figure(data, facts, figs: Path) -> list[Path]:
    """Energy-optimised and optimised poses (:func:`.pose_figures.plot_poses`)."""
    return _copied(plot_poses(facts["results"], facts["folder"]), figs)


def loss_figure(data, facts, figs: Path) -> list[Path]:
    """The surrogate's loss per Adam iteration (:func:`.pose_figures.plot_loss`)."""
    return _copied(plot_loss(facts["results"], facts["folder"]), figs)


def correlation_figure(data, facts, figs: Path) -> list[Path]:
    """Surrogates vs the exact impulse (:func:`.pose_figures.plot_correlation`; none
    without a correlation study)."""
    if facts["correlation"] is None:
        return []
    return _copied(plot_correlation(facts["correlation"], facts["folder"]), figs)


def write(data, facts, images, build) -> Section:
    """Judge :data:`OUTLOOK`, :data:`CONSTRAINTS` and :data:`SURROGATE`; the table."""
    cfg, summary = facts["cfg"], facts["summary"]
    poses_img, loss_img = images["poses_before_after"][0], images["loss_trace"][0]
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
                (poses_img, loss_img),
            )
        )
    poses = [(r["com_error_m"], r["within_joint_limits"]) for r in recs]
    ok = [CONSTRAINTS.agrees(dict(poses=[p])) for p in poses]
    claims.append(
        CONSTRAINTS.judge(
            dict(poses=poses),
            f"{sum(ok)}/{len(ok)} poses; largest CoM error "
            f"{max(r['com_error_m'] for r in recs):.1e} m",
            (poses_img,),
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
        rho_facts = dict(configured_rho=[rho[c][cfg.surrogate[c]] for c in rho], best=best)
        claims.append(SURROGATE.judge(rho_facts, text, tuple(images["correlation"])))
    return Section(TITLE, claims, tables=tables, intro=INTRO)


INTRO = (
    "The thesis's outlook suggests optimising the reference pose for robustness. Here the "
    "upper-body angles (φ3, φ4) are optimised with optax Adam on a smooth surrogate (MFC: "
    "linearised ZMP response to a push; ATR: lumped-pendulum capture bound), the legs "
    "solving the CoM constraints in closed form, the joint limits as a penalty; every result "
    "is verified with the exact bisection of the largest admissible impulse on the centre of "
    "body (worst of both directions). The push's ankle angular momentum is −y_torso·p, so "
    "the optimiser lowers the torso CoM (deeper crouch, arms raised) until joint limits bind. "
    "Method: docs/pose_optimisation.md."
)

PART = Part(
    name="pose",
    sweeps={},  # the optimisation is no sweep: it is the part's measure (optimise)
    measures=(optimise,),
    figures={
        "poses_before_after": poses_figure,
        "loss_trace": loss_figure,
        "correlation": correlation_figure,
    },
    claims=(OUTLOOK, CONSTRAINTS, SURROGATE),
    write=write,
)
section = PART.section
