"""The report's runner: the declared parts' sweeps first, each once, then every part.

:func:`run_pipeline` plans the sweeps of the parts declared as data
(:func:`.pipeline.plan_sweeps`: a sweep two parts share is one dataset), runs them (in
this process, on Dask with ``--scheduler`` / ``--local-cluster``, or as tasks of the
worker pool with ``jobs`` > 1), then builds those parts (measures, figures, claims,
text: :meth:`.pipeline.Part.build`). A part not yet declared as data is a
``section()`` function and runs whole (:func:`run_part`), in the same pool.
"""

from __future__ import annotations

import contextlib
import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

from zmpjax.analysis.report.claims import Section
from zmpjax.analysis.report.pipeline import part_of, plan_sweeps, tier_of
from zmpjax.analysis.report.steps import STEPS, TURNS, step
from zmpjax.analysis.report.sweeps import use_sweeps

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


def name_of(part) -> str:
    """A part's name (``--part NAME``): its :class:`.pipeline.Part`'s, or its module's."""
    declared = part_of(part)
    return declared.name if declared else part.__module__.rsplit(".", 1)[-1]


def _cost(name: str) -> int:
    return COST.index(name) if name in COST else -1  # a part not in COST (a new one) first


BUILD_COST = ("pose", "chapter3", "chapter2", "robustness", "predictive", "stepping")
"""The declared parts' builds (measures, figures, claims), longest first: pose's build is
its whole optimisation; chapter 3's its time-domain runs and Table 3.2's timed runs;
chapter 2's its record runs and figures. Parts not listed are built after these."""


def _build_cost(name: str) -> int:
    return BUILD_COST.index(name) if name in BUILD_COST else len(BUILD_COST)


@dataclass(frozen=True)
class PartRun:
    """How every part of one report runs (the arguments of :func:`.reproduce.reproduce`)."""

    out: Path
    quick: bool
    quiet: bool
    tiny: bool = False
    sweeps: str | Path | None = None  # no longer read: ValueError unless None (__post_init__)
    root: str | Path | None = None  # the sweep folder in use (:func:`.sweeps.use_sweeps`)
    progress: bool = False
    scheduler: str | None = None  # Dask: the planned sweeps' chunks run there
    local_cluster: int | None = None

    def __post_init__(self) -> None:
        # chapter 2's own sweep folder (reproduce(sweeps=DIR)) is gone: its sweep files,
        # thesis-matching variants included, are tier files like every part's
        if self.sweeps is not None:
            raise ValueError(
                f"sweeps={self.sweeps}: chapter 2 reads the tier folders; pass sweep_root, "
                "a copy of sweeps/ (--sweeps DIR)"
            )

    @property
    def tier(self) -> str:
        return tier_of(self.quick, self.tiny)


def run_part(part, how: PartRun, worker: bool = False) -> tuple[Section, float]:
    """One part (in this process, or a worker's: it then computes under the report's
    :data:`.steps.TURNS`, so that a timing can have the machine alone): its section and
    wall seconds."""
    STEPS.enabled = how.progress
    if worker:
        TURNS.attach(Path(how.out))
    kwargs: dict = dict(quick=how.quick, quiet=how.quiet)
    if how.tiny:
        kwargs["tiny"] = True
    t0 = time.perf_counter()
    try:
        with use_sweeps(how.root), step(f"part {name_of(part)}"):
            section = part(how.out, **kwargs)
    finally:
        TURNS.detach()
    return section, time.perf_counter() - t0


@contextlib.contextmanager
def worker_pool(how: PartRun, workers: int):
    """``workers`` spawned processes (JAX is not fork-safe), each with this process's CPU
    devices (``JAX_NUM_CPU_DEVICES`` in its environment: JAX reads it when the worker
    imports it), so the datasets are those of a run in one process; the workers' locks
    (:class:`.steps.Turns`) are removed after."""
    import concurrent.futures
    import multiprocessing
    import os

    import jax

    pool = concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("spawn")
    )
    was = os.environ.get("JAX_NUM_CPU_DEVICES")
    os.environ["JAX_NUM_CPU_DEVICES"] = str(len(jax.devices("cpu")))
    try:
        yield pool
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        for lock in (".turns.lock", ".quiet.lock"):
            (Path(how.out) / lock).unlink(missing_ok=True)
        if was is None:
            os.environ.pop("JAX_NUM_CPU_DEVICES", None)
        else:
            os.environ["JAX_NUM_CPU_DEVICES"] = was


def run_parts(todo, how: PartRun, jobs: int) -> list[tuple[Section, float]]:
    """Each part's (section, seconds), in ``todo``'s order, every part run whole.

    With ``jobs`` > 1 the parts run in that many worker processes (:func:`worker_pool`),
    longest first (:data:`COST`): XLA compiles a function on one core, and the report is
    mostly compilation, so two parts compiling at once use both cores. Every part writes
    its own datasets and figures. Progress is the step lines (each part, each sweep); the
    sweeps' bars are off.
    """
    if jobs == 1 or len(todo) <= 1:
        return [run_part(part, how) for part in todo]
    how = dataclasses.replace(how, quiet=True)  # two progress bars would garble a terminal
    with worker_pool(how, min(jobs, len(todo))) as pool:
        futures = {
            part: pool.submit(run_part, part, how, True)
            for part in sorted(todo, key=lambda f: _cost(name_of(f)))
        }
        return [futures[part].result() for part in todo]


def run_planned_sweep(sweep: Path, folder: Path, how: PartRun, worker: bool = False) -> float:
    """Run (or resume) one planned sweep into ``folder``; its wall seconds."""
    from zmpjax.sweep.engine import run_sweep

    STEPS.enabled = how.progress
    if worker:
        TURNS.attach(Path(how.out))
    t0 = time.perf_counter()
    try:
        with step(f"sweep {Path(sweep).stem}"):
            run_sweep(
                sweep,
                folder,
                quiet=how.quiet,
                scheduler=how.scheduler,
                local_cluster=how.local_cluster,
            )
    finally:
        TURNS.detach()
    return time.perf_counter() - t0


def build_part(part, folders: dict, how: PartRun, worker: bool = False) -> tuple[Section, float]:
    """Build one declared part from its planned datasets; its section and wall seconds."""
    STEPS.enabled = how.progress
    if worker:
        TURNS.attach(Path(how.out))
    t0 = time.perf_counter()
    try:
        with use_sweeps(how.root), step(f"part {part.name}"):
            section = part.build(folders, how.out, how.tier)
    finally:
        TURNS.detach()
    return section, time.perf_counter() - t0


def run_pipeline(
    todo, how: PartRun, jobs: int, clock: dict | None = None
) -> list[tuple[Section, float]]:
    """Each part's (section, seconds) in ``todo``'s order (module docstring).

    Stage 1: the planned sweeps and the parts not declared as data, longest part first
    (:data:`COST`; a sweep counts as its first reader), and, with a worker pool, the
    build of each declared part whose sweeps are done (:func:`_sweeps_and_builds`);
    stage 2: from the last sweep's end, the builds left. A declared part's seconds are its build's; its ``timings["sweeps"]`` the
    seconds of the planned sweeps it reads (one two parts share counts for both).
    With a Dask cluster the sweeps run one after the other here, their chunks there.
    ``clock`` (a dict) gets the wall seconds of the stages (``stage1``, ``stage2``) and the
    seconds of the planned sweeps (``sweeps``: {folder: seconds}).
    """
    clock = {} if clock is None else clock
    t0 = time.perf_counter()
    declared = [p for f in todo if (p := part_of(f))]
    with use_sweeps(how.root):
        plan = plan_sweeps(declared, how.out, how.tier)
    owner = {}
    for name, uses in plan.uses.items():
        for folder in uses.values():
            owner.setdefault(folder, name)
    legacy = [f for f in todo if not part_of(f)]
    stage1 = [(_cost(name_of(f)), "part", f) for f in legacy]
    stage1 += [(_cost(owner[folder]), "sweep", (sweep, folder)) for sweep, folder in plan.runs]
    stage1.sort(key=lambda task: task[0])
    dask = how.scheduler is not None or how.local_cluster is not None
    workers = min(jobs, len(stage1), len(legacy) + 1) if dask else min(jobs, len(stage1))
    seconds, done = {}, {}
    if workers <= 1:
        for _, kind, task in stage1:
            if kind == "sweep":
                seconds[task[1]] = run_planned_sweep(*task, how)
            else:
                done[task] = run_part(task, how)
        clock["stage1"] = time.perf_counter() - t0
        for part in declared:
            done[part.section] = build_part(part, plan.uses[part.name], how)
    else:
        how = dataclasses.replace(how, quiet=True)  # two progress bars would garble a terminal
        with worker_pool(how, workers) as pool:
            futures = {
                task: pool.submit(run_part, task, how, True)
                for _, kind, task in stage1
                if kind == "part"
            }
            if dask:  # here, one after the other; the cluster runs the chunks
                seconds = {
                    task[1]: run_planned_sweep(*task, how) for _, k, task in stage1 if k == "sweep"
                }
                t1 = time.perf_counter()  # the planned sweeps' end; parts run whole may go on
                for part in declared:
                    futures[part.section] = pool.submit(
                        build_part, part, plan.uses[part.name], how, True
                    )
            else:  # a part is built as soon as its sweeps are done, beside the other sweeps
                sweeps = [task for _, kind, task in stage1 if kind == "sweep"]
                seconds, built, t1 = _sweeps_and_builds(pool, workers, sweeps, declared, plan, how)
                futures.update(built)
            done = {f: futures[f].result() for f in todo}
            clock["stage1"] = t1 - t0
    clock["stage2"] = time.perf_counter() - t0 - clock["stage1"]
    clock["sweeps"] = seconds
    for part in declared:
        section = done[part.section][0]
        section.timings["sweeps"] = sum(seconds[d] for d in plan.uses[part.name].values())
    return [done[f] for f in todo]


def _sweeps_and_builds(pool, workers: int, sweeps: list, declared: list, plan, how: PartRun):
    """The planned ``sweeps`` ([(file, folder)], longest part's first) and the builds of the
    ``declared`` parts on ``pool``, at most ``workers`` at a time: a part whose sweeps are
    all done (pose has none) is built next, longest first (:data:`BUILD_COST`), before
    the next sweep starts, so no worker waits for the last sweep. Returns ({folder:
    sweep seconds}, {part.section: its build's future}, the time the last sweep ended)."""
    import concurrent.futures

    waiting = sorted(declared, key=lambda part: _build_cost(part.name))
    queue, running, seconds, built, last = list(sweeps), {}, {}, {}, time.perf_counter()
    while queue or waiting or running:
        while len(running) < workers:
            ready = [p for p in waiting if set(plan.uses[p.name].values()) <= set(seconds)]
            if ready:
                waiting.remove(ready[0])
                task = pool.submit(build_part, ready[0], plan.uses[ready[0].name], how, True)
                running[task] = ("build", ready[0])
            elif queue:
                sweep, folder = queue.pop(0)
                running[pool.submit(run_planned_sweep, sweep, folder, how, True)] = (
                    "sweep",
                    folder,
                )
            else:
                break
        finished, _ = concurrent.futures.wait(running, return_when="FIRST_COMPLETED")
        for task in finished:
            kind, item = running.pop(task)
            if kind == "sweep":
                seconds[item], last = task.result(), time.perf_counter()
            else:
                built[item.section] = task
    return seconds, built, last


def account(names, done, clock: dict, whole: float) -> str:
    """The header's one account of the run's time: the wall clock up to the rendering
    (``whole``), its stages (``clock`` of :func:`run_pipeline`), and the seconds summed over the workers by kind (planned
    sweeps, measures, figures, parts run whole, each of those with its own seconds)."""
    declared = [s for s, _ in done if "measures" in s.timings]
    whole_parts = [(n, t) for n, (s, t) in zip(names, done) if "measures" not in s.timings]
    sweeps = sum(clock.get("sweeps", {}).values())
    measures = sum(s.timings["measures"] for s in declared)
    figures = sum(s.timings["figures"] for s in declared)
    rest = whole - clock.get("stage1", 0.0) - clock.get("stage2", 0.0)
    return (
        f"{whole:.0f} s wall before rendering = stage 1 (the declared parts' sweeps, each "
        "once, the parts whose sweeps were done built beside them, and the parts run whole) "
        f"{clock.get('stage1', 0.0):.0f} s + stage 2 (the declared parts' builds left: "
        f"measures, figures and claims) {clock.get('stage2', 0.0):.0f} s + planning "
        f"{rest:.0f} s. Summed over the workers: planned sweeps "
        f"{sweeps:.0f} s, measures {measures:.0f} s, figures {figures:.0f} s, parts run "
        f"whole {sum(t for _, t in whole_parts):.0f} s ("
        + ", ".join(f"{n} {t:.0f} s" for n, t in whole_parts)
        + ")."
    )
