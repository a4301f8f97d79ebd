"""``zmpjax reproduce``: every part of the report, run in order and rendered once.

The parts are imported here, statically, in the report's order: thesis
chapter 2 (:mod:`.chapter2`), then :data:`LATER_PARTS` — chapter 3, pose
optimisation, the predictive generator, the frontal plane, the robustness maps
(:data:`PARTS` names them). Each part is a
function ``section(out, *, quick, quiet, tiny=False) -> Section`` that runs its
sweeps into ``OUT/data/<name>`` (resumable), draws its figures from the data
and judges its claims; ``tiny`` is for tests (seconds, not minutes). The
report is written to ``OUT/report.md`` and a self-contained ``OUT/report.html``.

With ``progress`` every long step (each part, each sweep in it, the rendering)
names itself on stderr when it starts and says how long it took
(:mod:`.steps`), on a terminal or not.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

from zmpjax._version import __version__
from zmpjax.analysis.report import (
    chapter2,
    chapter3,
    frontal,
    generator_comparison,
    pose,
    predictive,
    robustness,
    stepping,
)
from zmpjax.analysis.report.claims import Section
from zmpjax.analysis.report.render import write_report
from zmpjax.analysis.report.steps import STEPS, TURNS, step
from zmpjax.analysis.report.sweeps import use_sweeps

PARTS = {  # the report's parts by name, in the report's order (``--part NAME``)
    "chapter2": chapter2.section,
    "chapter3": chapter3.section,
    "pose": pose.section,
    "predictive": predictive.section,
    "generator_comparison": generator_comparison.section,
    "frontal": frontal.section,
    "robustness": robustness.section,
    "stepping": stepping.section,
}
LATER_PARTS = tuple(PARTS.values())[1:]
TIERS = {False: "Full", True: "Quick (coarse grids)"}


COST = (
    "chapter3",
    "generator_comparison",
    "chapter2",
    "pose",
    "stepping",
    "robustness",
    "predictive",
    "frontal",
)
"""The parts, longest first: the order they are handed to workers (longest processing time
first). Part times of the quick run from empty caches on 2 idle cores (2026-12-25, stop
38's code): chapter3 228 s, generator_comparison 148, chapter2 136, pose 114, stepping
102, robustness 100, predictive 76, frontal 43; in this order two workers end at 485 s
by that count, against 503 s for the order before (the two new parts first, unlisted)."""


def reproduce(
    out: str | Path = "results/reproduce",
    quick: bool = False,
    quiet: bool = True,
    sweeps: str | Path | None = None,
    sections=None,
    progress: bool = False,
    sweep_root: str | Path | None = None,
    tiny: bool = False,
    parts: tuple[str, ...] | None = None,
    jobs: int = 1,
) -> Path:
    """Run every part of the report into ``out``; return the path of ``report.md``.

    ``sweeps``: a folder holding the chapter-2 sweep files named in
    :data:`chapter2.SWEEPS` (default ``sweeps/`` or ``sweeps/quick/``).
    ``sections``: the part functions after chapter 2 (default :data:`LATER_PARTS`).
    ``progress``: name each step and its duration on stderr (``quiet`` is for bars).
    ``sweep_root``: a copy of the packaged sweep folder to read every part's sweep files
    from (:func:`.sweeps.use_sweeps`; default the files shipped with zmpjax).
    ``tiny``: every part on tiny grids (seconds a sweep; a check that an installation
    runs the whole pipeline, its verdicts mean nothing). ``parts``: names of
    :data:`PARTS` to run (default all; ValueError naming the known ones).
    ``jobs``: parts run at once, each in its own process (:func:`run_parts`); 1: one
    after the other in this process.
    """
    unknown = sorted(set(parts or ()) - set(PARTS))
    if unknown:
        raise ValueError(f"--part {unknown[0]}: unknown; known: {', '.join(PARTS)}")
    if jobs < 1:
        raise ValueError(f"--jobs {jobs}: must be >= 1")
    out = Path(out)
    t0 = time.perf_counter()
    if sections is None:
        sections = [f for name, f in PARTS.items() if name != "chapter2"]
    todo = [*([chapter2.section] if parts is None or "chapter2" in parts else []), *sections]
    if parts is not None:
        todo = [f for f in todo if _name(f) in parts]
    how = PartRun(out, quick, quiet, tiny, sweeps, sweep_root, progress)
    was, STEPS.enabled = STEPS.enabled, progress
    try:
        with use_sweeps(sweep_root):
            done = run_parts(todo, how, jobs)
            return _render(out, quick, tiny, done, t0)
    finally:
        STEPS.enabled = was


def _name(part) -> str:
    return part.__module__.rsplit(".", 1)[-1]


@dataclass(frozen=True)
class PartRun:
    """How every part of one report runs (the arguments of :func:`reproduce`)."""

    out: Path
    quick: bool
    quiet: bool
    tiny: bool = False
    sweeps: str | Path | None = None  # chapter 2's sweep folder (tests)
    root: str | Path | None = None  # the sweep folder in use (:func:`.sweeps.use_sweeps`)
    progress: bool = False


def run_part(part, how: PartRun, worker: bool = False) -> tuple[Section, float]:
    """One part (in this process, or a worker's: it then computes under the report's
    :data:`.steps.TURNS`, so that a timing can have the machine alone): its section and
    wall seconds."""
    STEPS.enabled = how.progress
    if worker:
        TURNS.attach(Path(how.out))
    kwargs: dict = dict(quick=how.quick, quiet=how.quiet)
    if part is chapter2.section:
        kwargs["sweeps"] = how.sweeps
    if how.tiny:
        kwargs["tiny"] = True
    t0 = time.perf_counter()
    try:
        with use_sweeps(how.root), step(f"part {_name(part)}"):
            section = part(how.out, **kwargs)
    finally:
        TURNS.detach()
    return section, time.perf_counter() - t0


def run_parts(todo, how: PartRun, jobs: int) -> list[tuple[Section, float]]:
    """Each part's (section, seconds), in ``todo``'s order.

    With ``jobs`` > 1 the parts run in that many worker processes (spawned: JAX is not
    fork-safe), longest first (:data:`COST`): XLA compiles a function on one core, and
    the report is mostly compilation, so two parts compiling at once use both cores.
    Every part writes its own datasets and figures, and each worker has this process's
    CPU devices (``JAX_NUM_CPU_DEVICES`` in its environment: JAX reads it when the worker
    imports it), so the datasets are those of a run in one process. Progress is the step
    lines (each part, each sweep); the sweeps' bars are off.
    """
    if jobs == 1 or len(todo) <= 1:
        return [run_part(part, how) for part in todo]
    import concurrent.futures
    import multiprocessing
    import os

    import jax

    # a part not in COST (a new one) goes first
    order = sorted(todo, key=lambda f: COST.index(_name(f)) if _name(f) in COST else -1)
    how = dataclasses.replace(how, quiet=True)  # two progress bars would garble a terminal
    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=min(jobs, len(todo)), mp_context=multiprocessing.get_context("spawn")
    )
    was = os.environ.get("JAX_NUM_CPU_DEVICES")
    os.environ["JAX_NUM_CPU_DEVICES"] = str(len(jax.devices("cpu")))
    try:
        futures = {part: pool.submit(run_part, part, how, True) for part in order}
        return [futures[part].result() for part in todo]
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        for lock in (".turns.lock", ".quiet.lock"):  # the workers' (steps.Turns)
            (Path(how.out) / lock).unlink(missing_ok=True)
        if was is None:
            os.environ.pop("JAX_NUM_CPU_DEVICES", None)
        else:
            os.environ["JAX_NUM_CPU_DEVICES"] = was


def _render(out: Path, quick: bool, tiny: bool, done, t0: float) -> Path:
    sections = [section for section, _ in done]
    header = ""
    first = sections[0] if sections else None
    if first is not None and first.title == chapter2.TITLE:
        header = (
            f"Chapter 2 took {done[0][1]:.0f} s (its sweeps {first.timings['sweeps']:.0f} s). "
            + chapter2.HEADER
        )
    tier = "Tiny (an installation check; verdicts mean nothing)" if tiny else TIERS[quick]
    header = (
        f"{tier} run, zmpjax {__version__}; whole run {time.perf_counter() - t0:.0f} s. " + header
    )
    with step("render report.md and report.html"):
        md, _ = write_report(out, header, sections)
    return md
