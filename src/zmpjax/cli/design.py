"""``zmpjax design CONFIG|SWEEP (--level RHO | --push P) [--generator NAME ...]
[--controller NAME ...] [--speed
MIN,MAX] [--max-step-length L[,L...] [--max-steps N] [--min-step-time S]] [--out DIR]``: a
thin shell over :func:`zmpjax.optimize.design.design` (one generator),
:func:`~zmpjax.optimize.design.design_generators` (several) and, with a step-length
limit axis, :func:`zmpjax.optimize.design_stepping.design_stepping` (one design per
ℓ_max, 0 the fixed footholds; issue 32), with its table, Pareto plot(s) and parquet of
the evaluated gaits; several stabilisers (``--controller``, or a sweep file's
``controller`` axis) give one design per generator and stabiliser. A robustness sweep
file in place of CONFIG gives the robot, the generators, the stabilisers, the box and its
stepping axes
(:func:`~zmpjax.optimize.design.from_sweep`,
:func:`~zmpjax.optimize.design.controllers_from_sweep`,
:func:`~zmpjax.optimize.design_stepping.stepping_from_sweep`); the command line's
options win."""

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
    d.add_argument(
        "--controller",
        action="append",
        default=[],
        metavar="NAME[,NAME...]",
        help="cart stabiliser(s) to design with (repeatable; one design each; default: the "
        "sweep file's controller axis, else the config's, combined)",
    )
    d.add_argument(
        "--max-step-length",
        default=None,
        metavar="L[,L...]",
        help="step-length limits ℓ_max [m] to design for, one design each, 0 = fixed "
        "footholds (e.g. 0,0.2,0.4: the fronts with and without stepping in one figure, "
        "pareto_stepping.png); default: the sweep file's stepping axes, else none",
    )
    d.add_argument(
        "--max-steps",
        type=int,
        default=None,
        metavar="N",
        help="capture steps allowed after a push with ℓ_max > 0 (default 1; 0 = fixed "
        "footholds only; static: one compile per value)",
    )
    d.add_argument(
        "--min-step-time",
        type=float,
        default=None,
        metavar="S",
        help="least time [s] from lift-off to touchdown of a capture step (default 0.3)",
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
    from zmpjax.optimize.design import (
        AXES,
        check_request,
        controllers_from_sweep,
        design_generators,
        from_sweep,
    )
    from zmpjax.optimize.design_stepping import (
        check_stepping,
        design_stepping,
        stepping_from_sweep,
        stepping_label,
    )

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
    controllers = [c.strip() for text in args.controller for c in text.split(",") if c.strip()]
    if any(v is not None for v in (args.max_step_length, args.max_steps, args.min_step_time)):
        n = 1 if args.max_steps is None else args.max_steps  # one line before any work
        check_stepping(_lengths(args.max_step_length) or [0.0], n, args.min_step_time)
    spec = read_yaml(args.config)
    swept_steps = None
    if isinstance(spec, dict) and "scenario" in spec:
        config, from_file, swept = from_sweep(args.config)
        box = {**swept, **box}
        generators = generators or from_file
        controllers = controllers or controllers_from_sweep(args.config)
        swept_steps = stepping_from_sweep(args.config)
    else:
        config = load_config(args.config)
    if not generators:
        generators = [str(config.get("generator", "preview"))]
    steps = _stepping_request(args, swept_steps, config)
    kwargs = dict(
        level=args.level,
        push=args.push,
        speed=speed,
        box=box,
        rounds=args.rounds,
        log=lambda m: print(m, file=sys.stderr),
    )
    controllers = list(dict.fromkeys(controllers))
    if len(controllers) == 1:
        config = {**config, "controller": controllers[0]}
    if steps is not None and len(controllers) > 1:
        raise ValueError(
            "--controller: step adjustment runs with the combined stabiliser only; "
            "give one --controller with --max-step-length"
        )
    if steps is None:  # no step-length axis: the designs as before issue 32
        results, tags, files = {}, {}, {}
        for c in controllers if len(controllers) > 1 else [None]:
            per = design_generators(config if c is None else {**config, "controller": c},
                                    generators, **kwargs)  # fmt: skip
            for g, r in per.items():
                key = g if c is None else f"{g}, stabiliser {c}"
                results[key] = r
                files[key] = g if c is None else f"{g}_{c}"
                tags[key] = dict(generator=g) if c is None else dict(generator=g, controller=c)
    else:
        results, tags, files = {}, {}, {}
        lengths, n, dt = steps
        for g in dict.fromkeys(generators):
            per = design_stepping({**config, "generator": g}, lengths, max_steps=n,
                                  min_step_time=dt, **kwargs)  # fmt: skip
            for v, r in per.items():
                key = (
                    f"{g}, {stepping_label(v, r)}" if len(generators) > 1 else stepping_label(v, r)
                )
                results[key] = r
                files[key] = f"{g}_" * (len(generators) > 1) + (f"l{v:g}" if v else "fixed")
                tags[key] = dict(generator=g, max_steps=r.info["max_steps"], max_step_length=v)
    args.out.mkdir(parents=True, exist_ok=True)
    import pandas as pd

    several = len(results) > 1
    gaits = pd.concat([r.gaits.assign(**tags[k]) for k, r in results.items()], ignore_index=True)
    (gaits if several else next(iter(results.values())).gaits).to_parquet(
        args.out / "gaits.parquet", index=False
    )
    texts, plots = [], []
    titles = {g: (f"generator {g}" if steps is None else g) for g in results}
    for g, result in results.items():
        plots.append(
            _plot(result, args.out, *((f"pareto_{files[g]}", f", {titles[g]}") if several else ()))
        )
        head = (f"Generator {g}: " if steps is None else f"{g[0].upper()}{g[1:]}: ") * several
        if result.message:
            texts.append(head + result.message + "\n")
            continue
        cols = ["speed", "robustness", "robustness_push", *AXES, "verified"]
        table = _markdown(result.best[cols])
        front_cols = ["speed", "robustness", *AXES] + ["verified"] * (steps is not None)
        front = _markdown(result.pareto[front_cols])
        texts.append(
            f"{head}Fastest gaits with {result.requirement} ({result.info['n_evaluated']} gaits "
            f"evaluated; speed km/h, push kg m/s):\n\n{table}\n\nPareto front (speed vs "
            f"robustness):\n\n{front}\n"
        )
    if steps is not None:
        plots += _plot_fronts(results, tags, args.out)
    text = "\n".join(texts)
    if all(r.message for r in results.values()) and not several:
        print(text, end="")
        return 0
    (args.out / "design.md").write_text(text)
    print(text, end="")
    print(f"wrote {args.out / 'design.md'}, {args.out / 'gaits.parquet'}, " + ", ".join(plots))
    return 0


def _lengths(text) -> list[float]:
    if text is None:
        return []
    try:
        values = [float(v) for v in str(text).split(",") if v.strip()]
    except ValueError:
        raise ValueError(
            f"--max-step-length {text!r}: expected L[,L...] (numbers [m], 0 = fixed footholds)"
        ) from None
    if not values:
        raise ValueError("--max-step-length: give at least one value [m] (0: fixed footholds)")
    return values


def _stepping_request(args, swept, config):
    """(ℓ_max values, max_steps, min_step_time) of the command line, else of the sweep file
    (``swept``), else None: no stepping axis. Options alone without --max-step-length: ℓ_max
    0 and the config's (default 0.4 m), the fronts with and without stepping."""
    if args.max_step_length is None and args.max_steps is None and args.min_step_time is None:
        if swept is None:
            return None
        lengths, n = swept
        return lengths, n, None
    lengths = _lengths(args.max_step_length)
    if not lengths:
        lengths = list(swept[0]) if swept else [0.0, float(config.get("max_step_length", 0.4))]
    n = args.max_steps if args.max_steps is not None else (swept[1] if swept else 1)
    return lengths, n, args.min_step_time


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


def _plot_fronts(results, tags, out: Path) -> list[str]:
    """One figure per generator: every design's evaluated gaits (faint) and Pareto front,
    fixed footholds and each ℓ_max, on one speed-robustness plane."""
    import matplotlib.pyplot as plt

    from zmpjax.analysis.plotting import save_figure

    names = list(dict.fromkeys(t["generator"] for t in tags.values()))
    paths = []
    for g in names:
        keys = [k for k in results if tags[k]["generator"] == g]
        fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
        for i, k in enumerate(keys):
            r, colour = results[k], f"C{i}"
            ax.scatter(r.gaits.speed, r.gaits.robustness, s=8, color=colour, alpha=0.3, lw=0)
            if len(r.pareto):
                ax.plot(r.pareto.speed, r.pareto.robustness, "-o", ms=3, color=colour, lw=1.8,
                        label=f"{k.split(', ', 1)[-1] if len(names) > 1 else k}: front")  # fmt: skip
            if len(r.best):
                ax.scatter(r.best.speed, r.best.robustness, s=70, facecolors="none",
                           edgecolors=colour, lw=1.6)  # fmt: skip
        need = next(iter(results.values())).requirement
        ax.set_xlabel("walking speed [km/h]")
        ax.set_ylabel("robustness (largest push / m ω r)")
        ax.legend(fontsize=8, loc="best", title=f"circles: fastest with {need}", title_fontsize=8)
        ax.set_title(f"Speed vs robustness with and without stepping, generator {g}", fontsize=10)
        name = "pareto_stepping" if len(names) == 1 else f"pareto_stepping_{g}"
        save_figure(fig, out, name)
        paths.append(str(out / f"{name}.png"))
    return paths
