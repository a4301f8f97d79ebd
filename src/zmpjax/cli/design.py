"""``zmpjax design CONFIG|SWEEP (--level RHO | --push P) [--generator NAME ...] [--speed
MIN,MAX] [--out DIR]``: a thin shell over :func:`zmpjax.optimize.design.design` (one
generator) and :func:`~zmpjax.optimize.design.design_generators` (several), with its
table, Pareto plot and parquet of the evaluated gaits. A robustness sweep file in place
of CONFIG gives the robot, the generators and the box
(:func:`~zmpjax.optimize.design.from_sweep`); the command line's options win."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``design`` verb."""
    d = sub.add_parser(
        "design",
        help="fastest gaits that survive a required push, and the speed-robustness "
        "Pareto front (nested grids, each result verified by the exact push test)",
    )
    d.add_argument(
        "config",
        type=Path,
        help="robot config YAML (e.g. configs/atlas_cart.yaml) or a cart_walking_robustness "
        "sweep file (its config, fixed values, generators and axis ranges)",
    )
    d.add_argument("--level", type=float, default=None, help="required robustness (x m ω r)")
    d.add_argument("--push", type=float, default=None, help="required push [kg m/s]")
    d.add_argument("--speed", default="0,inf", help="walking-speed range MIN,MAX [km/h]")
    for axis in ("com-height", "step-size", "step-time", "double-support"):
        d.add_argument(f"--{axis}", default=None, metavar="MIN,MAX", help=f"{axis} range")
    d.add_argument(
        "--generator",
        action="append",
        default=[],
        metavar="NAME[,NAME...]",
        help="pattern generator(s) to design for (repeatable; one design each)",
    )
    d.add_argument("--rounds", type=int, default=3, help="refinement rounds (default 3)")
    d.add_argument("--out", type=Path, default=Path("results/design"), help="output folder")
    d.set_defaults(func=_design)


def _pair(text: str, name: str) -> tuple[float, float]:
    parts = str(text).split(",")
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"--{name} {text!r}: expected MIN,MAX (two numbers)") from None
    return lo, hi


def _design(args: argparse.Namespace) -> int:
    from zmpjax.config import load_config, read_yaml
    from zmpjax.optimize.design import AXES, check_request, design_generators, from_sweep

    box = {}
    for a in AXES:
        text = getattr(args, a)
        if text is not None:
            box[a] = _pair(text, a.replace("_", "-"))
    speed = _pair(args.speed, "speed")
    check_request(args.level, args.push, speed, {**box})
    if args.rounds < 0:
        raise ValueError(f"--rounds {args.rounds}: must be >= 0")
    generators = [g.strip() for text in args.generator for g in text.split(",") if g.strip()]
    spec = read_yaml(args.config)
    if isinstance(spec, dict) and "scenario" in spec:
        config, from_file, swept = from_sweep(args.config)
        box = {**swept, **box}
        generators = generators or from_file
    else:
        config = load_config(args.config)
    if not generators:
        generators = [str(config.get("generator", "preview"))]
    results = design_generators(
        config,
        generators,
        level=args.level,
        push=args.push,
        speed=speed,
        box=box,
        rounds=args.rounds,
        log=lambda m: print(m, file=sys.stderr),
    )
    args.out.mkdir(parents=True, exist_ok=True)
    import pandas as pd

    several = len(results) > 1
    gaits = pd.concat([r.gaits.assign(generator=g) for g, r in results.items()], ignore_index=True)
    (gaits if several else next(iter(results.values())).gaits).to_parquet(
        args.out / "gaits.parquet", index=False
    )
    texts, plots = [], []
    for g, result in results.items():
        plots.append(
            _plot(result, args.out, *((f"pareto_{g}", f", generator {g}") if several else ()))
        )
        head = f"Generator {g}: " if several else ""
        if result.message:
            texts.append(head + result.message + "\n")
            continue
        cols = ["speed", "robustness", "robustness_push", *AXES, "verified"]
        table = _markdown(result.best[cols])
        front = _markdown(result.pareto[["speed", "robustness", *AXES]])
        texts.append(
            f"{head}Fastest gaits with {result.requirement} ({result.info['n_evaluated']} gaits "
            f"evaluated; speed km/h, push kg m/s):\n\n{table}\n\nPareto front (speed vs "
            f"robustness):\n\n{front}\n"
        )
    text = "\n".join(texts)
    if all(r.message for r in results.values()) and not several:
        print(text, end="")
        return 0
    (args.out / "design.md").write_text(text)
    print(text, end="")
    print(f"wrote {args.out / 'design.md'}, {args.out / 'gaits.parquet'}, " + ", ".join(plots))
    return 0


def _markdown(df) -> str:
    def cell(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(False)]
    return "\n".join(lines)


def _plot(result, out: Path, name: str = "pareto", label: str = "") -> str:
    import matplotlib.pyplot as plt

    from zmpjax.analysis.plotting import save_figure

    g = result.gaits
    fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    sc = ax.scatter(g.speed, g.robustness, c=g.double_support * 100, s=12, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="double support $f_{DS}$ [%]")
    if len(result.pareto):
        ax.plot(result.pareto.speed, result.pareto.robustness, "k-", lw=1.8, label="Pareto front")
    if len(result.best):
        ax.scatter(
            result.best.speed, result.best.robustness, s=60, facecolors="none",
            edgecolors="red", lw=1.6, label=f"fastest with {result.requirement}",
        )  # fmt: skip
    ax.set_xlabel("walking speed [km/h]")
    ax.set_ylabel("robustness (largest push / m ω r)")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, loc="best")
    ax.set_title(f"Gait design{label}: {len(g)} gaits evaluated", fontsize=10)
    save_figure(fig, out, name)
    return str(out / f"{name}.png")
