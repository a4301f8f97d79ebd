"""The report as a pipeline: a part declared as data, and the plan of every part's sweeps.

A :class:`Part` declares what it needs and what it makes, and computes nothing by
itself: its ``sweeps`` (dataset name → sweep file stem, read from the tier's folder:
``sweeps/``, ``sweeps/quick/`` or ``sweeps/tiny/``, :func:`.sweeps.tier_dir`), its
``measures`` (functions of the datasets → facts), its ``figures`` (functions of the
datasets and facts → image paths; one module each where a figure is the part's own),
its ``claims`` (the :class:`.claims.ClaimSpec` s it judges) and ``write``, which judges
those claims on the facts and writes the section's text. The runner
(:func:`.reproduce.reproduce`) first plans the sweeps of every selected part
(:func:`plan_sweeps`: identical sweeps — same scenario, constants and grid — are one
dataset, whichever parts use them), runs them, then builds each part
(:meth:`Part.build`: measure, draw, judge and write). Every part of the report is declared this
way; the runner still takes a plain ``section()`` function (a user's own part), which
runs whole.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from zmpjax.analysis.report.claims import ClaimSpec, Section
from zmpjax.analysis.report.steps import step
from zmpjax.analysis.report.sweeps import run_dataset, tier_dir

Data = Mapping[str, pd.DataFrame]
Measure = Callable[[Data, "Build"], Mapping[str, Any]]
Figure = Callable[[Data, Mapping[str, Any], Path], list[Path]]


@dataclass(frozen=True)
class Build:
    """What a part's measures, figures and writer are told besides the datasets."""

    out: Path
    tier: str  # "full", "quick" or "tiny"
    folders: Mapping[str, Path]  # {dataset: its folder} (a shared sweep's is its first reader's)
    files: Mapping[str, Path]  # {dataset: the sweep file this part declares for it}

    @property
    def figs(self) -> Path:
        return self.out / "figures"


@dataclass(frozen=True)
class Part:
    """One part of the report as data (module docstring).

    ``name``: the module's name (``--part NAME``); ``sweeps``: {dataset: sweep file stem},
    the dataset written to ``OUT/data/<dataset>``; ``measures``: each returns facts (a
    dict), merged in order; ``figures``: {name: function}, each returns the image paths
    of one figure (``images[name]`` in ``write``); ``claims``: the specs ``write`` judges;
    ``write(data, facts, images, build) -> Section``.
    """

    name: str
    sweeps: Mapping[str, str]
    measures: tuple[Measure, ...]
    figures: Mapping[str, Figure]
    claims: tuple[ClaimSpec, ...]
    write: Callable[..., Section]

    def __post_init__(self) -> None:
        _DECLARED[self.name] = self

    def __reduce__(self):
        # by reference, as pickle sends a function: a worker process imports the module that
        # declares the part (its claims' checks may be lambdas, which do not pickle)
        return _declared, (self.write.__module__, self.name)

    def sweep_files(self, tier: str) -> dict[str, Path]:
        """{dataset: sweep file} of ``tier`` (``full``, ``quick``, ``tiny``)."""
        return {name: tier_dir(tier) / f"{stem}.yaml" for name, stem in self.sweeps.items()}

    def build(self, folders: Mapping[str, Path], out: Path, tier: str) -> Section:
        """Measure, draw, judge and write from the datasets in ``folders`` ({dataset: folder}).

        The section's ``timings`` hold the seconds of its measures and figures."""
        from zmpjax.sweep.storage import load

        how = Build(Path(out), tier, dict(folders), self.sweep_files(tier))
        data = {name: load(folder) for name, folder in folders.items()}
        t0 = time.perf_counter()
        facts: dict[str, Any] = {}
        for measure in self.measures:
            with step(f"measure {self.name}.{measure.__name__}"):
                facts.update(measure(data, how))
        t1 = time.perf_counter()
        images = {}
        for name, figure in self.figures.items():
            with step(f"figure {name}"):
                images[name] = list(figure(data, facts, how.figs))
        t2 = time.perf_counter()
        section = self.write(data, facts, images, how)
        section.timings.update(measures=t1 - t0, figures=t2 - t1)
        return section

    def section(self, out: Path, *, quick: bool, quiet: bool, tiny: bool = False) -> Section:
        """The whole part alone, in this process: its sweeps, then :meth:`build` (the
        ``section()`` signature of a part not declared as data; tests call it)."""
        tier = tier_of(quick, tiny)
        t0 = time.perf_counter()
        folders = {
            name: run_dataset(path, Path(out) / "data" / name, quiet)[0]
            for name, path in self.sweep_files(tier).items()
        }
        seconds = time.perf_counter() - t0
        section = self.build(folders, out, tier)
        section.timings["sweeps"] = seconds
        return section


_DECLARED: dict[str, Part] = {}


def _declared(module: str, name: str) -> Part:
    import importlib

    importlib.import_module(module)
    return _DECLARED[name]


def part_of(section) -> Part | None:
    """The :class:`Part` whose ``section`` is ``section`` (None: a part not declared as data)."""
    part = getattr(section, "__self__", None)
    return part if isinstance(part, Part) else None


def tier_of(quick: bool, tiny: bool) -> str:
    """The grid tier's name: ``tiny`` over ``quick`` over ``full``."""
    return "tiny" if tiny else "quick" if quick else "full"


def sweep_key(path: Path) -> tuple:
    """What decides a sweep's rows: scenario, resolved constants, grid axes (not the file's
    name, comments or chunk size)."""
    from zmpjax.sweep.schema import load_sweep

    sweep = load_sweep(path)
    constants = tuple(sorted((k, repr(v)) for k, v in sweep.constants.items()))
    return sweep.scenario.name, constants, repr(sweep.groups), repr(sweep.overrides)


@dataclass(frozen=True)
class SweepPlan:
    """Every sweep the selected parts need, each once.

    ``runs``: [(sweep file, dataset folder)], one per distinct sweep, in first-use order;
    ``uses``: {part name: {dataset: folder}}, the folder each part reads (a sweep two parts
    share is one folder, the first part's name for it)."""

    runs: list[tuple[Path, Path]]
    uses: dict[str, dict[str, Path]]


def plan_sweeps(parts: list[Part], out: Path, tier: str) -> SweepPlan:
    """The sweeps of ``parts`` (in order), identical ones (:func:`sweep_key`) once."""
    runs: list[tuple[Path, Path]] = []
    by_key: dict[tuple, Path] = {}
    uses: dict[str, dict[str, Path]] = {}
    for part in parts:
        uses[part.name] = {}
        for name, path in part.sweep_files(tier).items():
            key = sweep_key(path)
            if key not in by_key:
                by_key[key] = Path(out) / "data" / name
                runs.append((path, by_key[key]))
            uses[part.name][name] = by_key[key]
    return SweepPlan(runs, uses)
