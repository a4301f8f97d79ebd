"""``zmpjax reproduce``: every part of the report, run in order and rendered once.

The parts are imported here, statically, in the report's order: thesis
chapter 2 (:mod:`.chapter2`), then :data:`LATER_PARTS` — chapter 3, pose
optimisation, the predictive generator, the frontal plane. Each part is a
function ``section(out, *, quick, quiet, tiny=False) -> Section`` that runs its
sweeps into ``OUT/data/<name>`` (resumable), draws its figures from the data
and judges its claims; ``tiny`` is for tests (seconds, not minutes). The
report is written to ``OUT/report.md`` and a self-contained ``OUT/report.html``.

With ``progress`` every long step (each part, each sweep in it, the rendering)
names itself on stderr when it starts and says how long it took
(:mod:`.steps`), on a terminal or not.
"""

from __future__ import annotations

import time
from pathlib import Path

from zmpjax._version import __version__
from zmpjax.analysis.report import chapter2, chapter3, frontal, pose, predictive, robustness
from zmpjax.analysis.report.render import write_report
from zmpjax.analysis.report.steps import STEPS, step
from zmpjax.analysis.report.sweeps import use_sweeps

LATER_PARTS = (
    chapter3.section,
    pose.section,
    predictive.section,
    frontal.section,
    robustness.section,
)


def reproduce(
    out: str | Path = "results/reproduce",
    quick: bool = False,
    quiet: bool = True,
    sweeps: str | Path | None = None,
    sections=None,
    progress: bool = False,
    sweep_root: str | Path | None = None,
) -> Path:
    """Run every part of the report into ``out``; return the path of ``report.md``.

    ``sweeps``: a folder holding the chapter-2 sweep files named in
    :data:`chapter2.SWEEPS` (default ``sweeps/`` or ``sweeps/quick/``).
    ``sections``: the part functions after chapter 2 (default :data:`LATER_PARTS`).
    ``progress``: name each step and its duration on stderr (``quiet`` is for bars).
    ``sweep_root``: a copy of the packaged sweep folder to read every part's sweep files
    from (:func:`.sweeps.use_sweeps`; default the files shipped with zmpjax).
    """
    out = Path(out)
    t0 = time.perf_counter()
    was, STEPS.enabled = STEPS.enabled, progress
    try:
        with use_sweeps(sweep_root):
            return _reproduce(out, quick, quiet, sweeps, sections, t0)
    finally:
        STEPS.enabled = was


def _label(part) -> str:
    return "part " + part.__module__.rsplit(".", 1)[-1]


def _reproduce(out: Path, quick: bool, quiet: bool, sweeps, sections, t0: float) -> Path:
    with step("part chapter2"):
        first = chapter2.section(out, quick=quick, quiet=quiet, sweeps=sweeps)
    header = (
        f"{'Quick (coarse grids)' if quick else 'Full'} run, zmpjax {__version__}; total "
        f"{time.perf_counter() - t0:.0f} s (sweeps {first.timings['sweeps']:.0f} s). "
        + chapter2.HEADER
    )
    parts = LATER_PARTS if sections is None else sections
    later = []
    for part in parts:
        with step(_label(part)):
            later.append(part(out, quick=quick, quiet=quiet))
    header += f" Whole run {time.perf_counter() - t0:.0f} s."
    with step("render report.md and report.html"):
        md, _ = write_report(out, header, [first, *later])
    return md
