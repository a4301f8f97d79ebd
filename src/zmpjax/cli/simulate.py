"""``zmpjax simulate [CONFIG.yaml] [--scenario NAME]``: one configuration of any scenario with
a record mode, in the time domain.

``cart_walking`` (the default): the walking push test with its plot (a thin shell over
:func:`zmpjax.analysis.walking_figures.plot_walking`). Any other scenario with a record
mode: its ``record`` (:func:`zmpjax.sweep.execute.run_one`) written as
``OUT/<name>_record.npz`` (every recorded array; nested records as ``part.key``) and its
scalars as ``OUT/<name>_metrics.json``, printed too. CONFIG (optional there): a
parameter file, flat or in sections; ``--set KEY=VALUE`` overrides one parameter.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

WALKING = "cart_walking"


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` verb."""
    s = sub.add_parser(
        "simulate", help="one configuration of a scenario with a record mode, in the time domain"
    )
    s.add_argument(
        "config", type=Path, nargs="?", help="config YAML (e.g. configs/atlas_cart.yaml)"
    )
    s.add_argument(
        "--scenario",
        default=WALKING,
        help=f"a scenario with a record mode (default {WALKING}: the walking test and its plot)",
    )
    s.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a parameter"
    )
    s.add_argument("--out", type=Path, default=Path("results/simulate"), help="output folder")
    s.set_defaults(func=_simulate)


def _overrides(scenario_name: str, config: Path | None, sets: list[str]) -> dict:
    """The parameter values of CONFIG and ``--set``, each checked to be a parameter of the
    scenario (ValueError naming the first that is not)."""
    from zmpjax.config import load_config, parse_yaml
    from zmpjax.scenarios import get_scenario

    scenario = get_scenario(scenario_name)
    values = load_config(config) if config is not None else {}
    origin = dict.fromkeys(values, str(config))  # where each value was given
    for item in sets:
        if "=" not in item:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE")
        key, raw = item.split("=", 1)
        value = parse_yaml(raw, f"--set {item!r}")
        if isinstance(value, list | dict):
            raise ValueError(
                f"--set {item!r}: one value expected (simulate runs one configuration; "
                "sweep several values with a sweep file)"
            )
        values[key.strip()] = value
        origin[key.strip()] = f"--set {item}"
    for key in values:
        try:
            scenario.param(key)
        except KeyError as err:  # named where it was given: the file or the --set
            raise ValueError(f"{origin[key]}: {err.args[0]}") from None
    return values


def _named(scenario_name: str, scalars: dict[str, Any]) -> dict[str, Any]:
    """The scalars to print, a category metric (``failure_mode``) by its name, not its
    code; the metrics file keeps the codes, as the datasets do."""
    from zmpjax.scenarios import get_scenario

    choices = get_scenario(scenario_name).metric_choices
    out = dict(scalars)
    for key, names in choices.items():
        code = out.get(key)
        if code is not None and float(code).is_integer() and 0 <= int(code) < len(names):
            out[key] = names[int(code)]
    return out


def _flat(record: dict[str, Any], prefix: str = "") -> dict[str, np.ndarray]:
    """A record's arrays by name, nested dictionaries as ``part.key``."""
    out: dict[str, np.ndarray] = {}
    for key, value in record.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = np.asarray(value)
    return out


def simulate_record(scenario_name: str, values: dict, out: Path, name: str) -> dict[str, Any]:
    """Run the record mode of one configuration (defaults + ``values``) of scenario
    ``scenario_name``; write ``out/<name>_record.npz`` and ``out/<name>_metrics.json``.
    Returns the scalars {name: value}."""
    from zmpjax.scenarios import get_scenario
    from zmpjax.sweep.execute import run_one

    scenario = get_scenario(scenario_name)
    if scenario.record is None:
        from zmpjax.scenarios import MODULES

        have = [n for n in sorted(MODULES) if get_scenario(n).record is not None]
        raise ValueError(
            f"scenario {scenario_name!r} has no record mode; these have one: {', '.join(have)}"
        )
    arrays = _flat(run_one(scenario, values, record=True))
    scalars = {k: v.item() for k, v in arrays.items() if v.ndim == 0}
    out.mkdir(parents=True, exist_ok=True)
    np.savez(out / f"{name}_record.npz", **arrays)
    (out / f"{name}_metrics.json").write_text(json.dumps(scalars, indent=2, default=float))
    return scalars


def _simulate(args: argparse.Namespace) -> int:
    if args.scenario == WALKING and args.config is None:
        raise ValueError(f"scenario {WALKING} needs a CONFIG file (e.g. configs/atlas_cart.yaml)")
    values = _overrides(args.scenario, args.config, args.set)
    name = args.config.stem if args.config is not None else args.scenario
    if args.scenario != WALKING:
        scalars = simulate_record(args.scenario, values, args.out, name)
        for key, value in _named(args.scenario, scalars).items():
            print(f"{key:>22}: {value}")
        print(f"record: {args.out / f'{name}_record.npz'}")
        return 0
    from zmpjax.analysis.walking_figures import plot_walking

    paths, metrics = plot_walking(args.out, name, **values)
    (args.out / f"{name}_metrics.json").write_text(json.dumps(metrics, indent=2, default=float))
    for key, value in _named(args.scenario, metrics).items():
        print(f"{key:>22}: {value}")
    print(f"figure: {paths[0]}")
    return 0
