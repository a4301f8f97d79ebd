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

import time
from pathlib import Path

from zmpjax._version import __version__
from zmpjax.analysis.report import chapter2, chapter3, frontal, pose, predictive, robustness
from zmpjax.analysis.report.render import write_report
from zmpjax.analysis.report.steps import STEPS, step
from zmpjax.analysis.report.sweeps import use_sweeps

PARTS = {  # the report's parts by name, in the report's order (``--part NAME``)
    "chapter2": chapter2.section,
    "chapter3": chapter3.section,
    "pose": pose.section,
    "predictive": predictive.section,
    "frontal": frontal.section,
    "robustness": robustness.section,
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
    """
    unknown = sorted(set(parts or ()) - set(PARTS))
    if unknown:
        raise ValueError(f"--part {unknown[0]}: unknown; known: {', '.join(PARTS)}")
    out = Path(out)
    t0 = time.perf_counter()
    was, STEPS.enabled = STEPS.enabled, progress
    try:
        with use_sweeps(sweep_root):
            return _reproduce(out, quick, quiet, sweeps, sections, tiny, parts, t0)
    finally:
        STEPS.enabled = was


def _label(part) -> str:
    return "part " + part.__module__.rsplit(".", 1)[-1]


def _reproduce(out: Path, quick, quiet, sweeps, sections, tiny, parts, t0: float) -> Path:
    if sections is None:
        sections = [f for name, f in PARTS.items() if name != "chapter2"]
    if parts is not None:
        sections = [f for f in sections if f.__module__.rsplit(".", 1)[-1] in parts]
    done, header = [], ""
    if parts is None or "chapter2" in parts:
        with step("part chapter2"):
            done.append(chapter2.section(out, quick=quick, quiet=quiet, sweeps=sweeps, tiny=tiny))
        header = (
            f"Chapter 2 took {time.perf_counter() - t0:.0f} s (its sweeps "
            f"{done[0].timings['sweeps']:.0f} s). " + chapter2.HEADER
        )
    for part in sections:
        with step(_label(part)):
            done.append(part(out, quick=quick, quiet=quiet, **({"tiny": True} if tiny else {})))
    tier = "Tiny (an installation check; verdicts mean nothing)" if tiny else TIERS[quick]
    header = (
        f"{tier} run, zmpjax {__version__}; whole run {time.perf_counter() - t0:.0f} s. " + header
    )
    with step("render report.md and report.html"):
        md, _ = write_report(out, header, done)
    return md
