"""``zmpjax optimize-pose CONFIG.yaml [--out DIR]``: a thin shell over
:func:`zmpjax.optimize.run.run_optimisation`, drawing with the analysis figures.

Exit status: 0 when every (controller, height) result is feasible; 1 when one is not
(its optimised pose outside the joint limits, its CoM off the target, a non-finite
impulse): its line says ``INFEASIBLE`` and why instead of an improvement, and a last
line on stderr counts them (the files are written all the same: ``summary.json`` has
``feasible`` and ``problems`` per record); 2 for a user error (a bad config)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``optimize-pose`` verb."""
    s = sub.add_parser(
        "optimize-pose",
        help="optimise the four-link standing pose for push robustness (MFC/ATR), "
        "verified by the exact largest admissible impulse",
        epilog="exit status: 0 every result feasible; 1 a result infeasible (outside the "
        "joint limits, CoM off target, non-finite impulse: its line says INFEASIBLE); "
        "2 a bad config",
    )
    s.add_argument("config", type=Path, help="pose-optimisation YAML (configs/optimize_pose.yaml)")
    s.add_argument("--out", type=Path, default=Path("results/optimize_pose"), help="output folder")
    s.add_argument("--quiet", action="store_true", help="no progress lines")
    s.set_defaults(func=_optimize_pose)


def _optimize_pose(args: argparse.Namespace) -> int:
    from zmpjax.optimize.config import load_pose_config

    cfg = load_pose_config(args.config)  # validated before anything is traced
    from zmpjax.analysis.pose_figures import save_pose_figures
    from zmpjax.optimize.run import run_optimisation

    summary = run_optimisation(cfg, args.out, quiet=args.quiet, plot=save_pose_figures)
    bad = 0
    for r in summary["records"]:
        head = f"{r['controller']} y_c {r['com_height']:.2f} m:"
        if r["problems"]:
            bad += 1
            print(f"{head} INFEASIBLE: {'; '.join(r['problems'])} (no improvement claimed)")
            continue
        note = " (saturated at verify.impulse_max: a lower bound)" if r["saturated"] else ""
        print(
            f"{head} max impulse {r['max_impulse_before']:.2f} -> "
            f"{r['max_impulse_after']:.2f} kg m/s ({100 * r['improvement']:+.1f} %){note}"
        )
    print(f"wrote {args.out / 'summary.json'}")
    if bad:
        print(
            f"zmpjax optimize-pose: {bad} of {len(summary['records'])} results infeasible "
            "(see above and summary.json: feasible, problems); widen joint_limits or change "
            "com_heights",
            file=sys.stderr,
        )
        return 1
    return 0
