"""``zmpjax reproduce``: every part of the report, run in order and rendered once.

The parts are imported here, statically, in the report's order: thesis
chapter 2 (:mod:`.chapter2`), then :data:`LATER_PARTS` — chapter 3, pose
optimisation, the predictive generator, the frontal plane, the robustness maps
(:data:`PARTS` names them). A part declared as data (:class:`.pipeline.Part`:
its sweeps per grid tier, measures, figures, claims) has its sweeps planned with
every other declared part's and run first, each distinct sweep once, then is built
(:mod:`.runner`); a part not yet declared so is a function
``section(out, *, quick, quiet, tiny=False) -> Section`` that runs its sweeps into
``OUT/data/<name>`` (resumable), draws its figures and judges its claims itself.
``tiny`` is for tests (seconds, not minutes). The report is written to
``OUT/report.md`` and a self-contained ``OUT/report.html``.

With ``progress`` every long step (each part, each sweep in it, the rendering)
names itself on stderr when it starts and says how long it took
(:mod:`.steps`), on a terminal or not.
"""

from __future__ import annotations

import time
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
from zmpjax.analysis.report.render import write_report
from zmpjax.analysis.report.runner import (  # noqa: F401 (COST, run_part, run_parts: tests)
    COST,
    PartRun,
    account,
    name_of,
    run_part,
    run_parts,
    run_pipeline,
)
from zmpjax.analysis.report.steps import STEPS, step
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
    scheduler: str | None = None,
    local_cluster: int | None = None,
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
    after the other in this process. ``scheduler`` (a Dask address) or ``local_cluster``
    (N local workers): the sweeps of the parts declared as data run their chunks there.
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
        todo = [f for f in todo if name_of(f) in parts]
    how = PartRun(out, quick, quiet, tiny, sweeps, sweep_root, progress, scheduler, local_cluster)
    was, STEPS.enabled = STEPS.enabled, progress
    try:
        with use_sweeps(sweep_root):
            clock: dict = {}
            done = run_pipeline(todo, how, jobs, clock)
            return _render(out, quick, tiny, [name_of(f) for f in todo], done, t0, clock)
    finally:
        STEPS.enabled = was


def _render(out: Path, quick: bool, tiny: bool, names, done, t0: float, clock: dict) -> Path:
    sections = [section for section, _ in done]
    first = sections[0] if sections else None
    header = chapter2.HEADER if first is not None and first.title == chapter2.TITLE else ""
    tier = "Tiny (an installation check; verdicts mean nothing)" if tiny else TIERS[quick]
    timing = account(names, done, clock, time.perf_counter() - t0)
    header = f"{tier} run, zmpjax {__version__}; {timing} " + header
    with step("render report.md and report.html"):
        md, _ = write_report(out, header.strip(), sections)
    return md
