"""``zmpjax reproduce``: every part of the report, run in order and rendered once.

The parts are imported here, statically, in the report's order: thesis
chapter 2 (:mod:`.chapter2`), then :data:`LATER_PARTS` — chapter 3, pose
optimisation, the predictive generator, the frontal plane. Each part is a
function ``section(out, *, quick, quiet, tiny=False) -> Section`` that runs its
sweeps into ``OUT/data/<name>`` (resumable), draws its figures from the data
and judges its claims; ``tiny`` is for tests (seconds, not minutes). The
report is written to ``OUT/report.md`` and a self-contained ``OUT/report.html``.
"""

from __future__ import annotations

import time
from pathlib import Path

from zmpjax._version import __version__
from zmpjax.analysis.report import chapter2, chapter3, frontal, pose, predictive, robustness
from zmpjax.analysis.report.render import write_report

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
) -> Path:
    """Run every part of the report into ``out``; return the path of ``report.md``.

    ``sweeps``: a folder holding the chapter-2 sweep files named in
    :data:`chapter2.SWEEPS` (default ``sweeps/`` or ``sweeps/quick/``).
    ``sections``: the part functions after chapter 2 (default :data:`LATER_PARTS`).
    """
    out = Path(out)
    t0 = time.perf_counter()
    first = chapter2.section(out, quick=quick, quiet=quiet, sweeps=sweeps)
    header = (
        f"{'Quick (coarse grids)' if quick else 'Full'} run, zmpjax {__version__}; total "
        f"{time.perf_counter() - t0:.0f} s (sweeps {first.timings['sweeps']:.0f} s). "
        + chapter2.HEADER
    )
    parts = LATER_PARTS if sections is None else sections
    later = [part(out, quick=quick, quiet=quiet) for part in parts]
    header += f" Whole run {time.perf_counter() - t0:.0f} s."
    md, _ = write_report(out, header, [first, *later])
    return md
