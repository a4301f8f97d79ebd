"""The report as a pipeline (issue 29, point 3): parts declared as data, every part's sweeps
planned first, identical sweeps (same scenario, constants and grid, whatever their file's
name, comments or chunk size) computed once whichever parts read them, then each part
measured and written. Toy sweeps (toy_oscillator, 4 runs a sweep): seconds."""

import pickle
import re
import time

import pandas as pd
import pytest

from zmpjax.analysis.report import runner
from zmpjax.analysis.report.claims import ClaimSpec, Section
from zmpjax.analysis.report.pipeline import Part, part_of, plan_sweeps
from zmpjax.analysis.report.reproduce import PARTS
from zmpjax.analysis.report.runner import PartRun, _sweeps_and_builds, account, run_pipeline
from zmpjax.analysis.report.sweeps import tier_dir, use_sweeps
from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load
from zmpjax.testing import toy_scenario  # noqa: F401  (registers toy_oscillator)

SWEEP = """\
# {comment}
name: {name}
scenario: toy_oscillator
fixed: {{x0: {x0}, t_end: 0.5}}
grid:
  omega: {{values: [1.0, 2.0]}}
  zeta: {{values: [0.0, 0.2]}}
chunk: {chunk}
"""
ROWS = dict(a=("first", 0.5, 2), b=("the same sweep again", 0.5, 4), c=("another x0", 0.25, 2))


def _tiers(root):
    for tier in ("quick", "tiny"):
        (root / tier).mkdir(parents=True)
        for name, (comment, x0, chunk) in ROWS.items():
            text = SWEEP.format(comment=comment, name=f"toy_{name}", x0=x0, chunk=chunk)
            (root / tier / f"toy_{name}.yaml").write_text(text)
    return root


def _rows(data, how):
    return {f"rows_{name}": len(df) for name, df in data.items()}


def _write(data, facts, images, how):
    claim = RUNS.judge(facts, repr(sorted(data)))
    return Section(f"toy {sorted(data)}", [claim], {k: str(v) for k, v in facts.items()})


RUNS = ClaimSpec(
    "toy", "every dataset has 4 rows", {"rows": 4}, lambda f, t: set(f.values()) == {t["rows"]}
)
FIRST = Part("toy_first", {"a": "toy_a"}, (_rows,), {}, (RUNS,), _write)
SECOND = Part("toy_second", {"b": "toy_b", "c": "toy_c"}, (_rows,), {}, (RUNS,), _write)


def test_identical_sweeps_are_planned_once_under_the_first_readers_name(tmp_path):
    with use_sweeps(_tiers(tmp_path / "sweeps")):
        assert tier_dir("tiny") == tmp_path / "sweeps" / "tiny"
        plan = plan_sweeps([FIRST, SECOND], tmp_path / "out", "tiny")
    data = tmp_path / "out" / "data"
    assert [(p.name, f.name) for p, f in plan.runs] == [("toy_a.yaml", "a"), ("toy_c.yaml", "c")]
    assert plan.uses == {
        "toy_first": {"a": data / "a"},
        "toy_second": {"b": data / "a", "c": data / "c"},
    }


def test_the_runner_computes_each_sweep_once_and_builds_every_part(tmp_path, capfd):
    root = _tiers(tmp_path / "sweeps")
    how = PartRun(tmp_path / "out", quick=True, quiet=True, tiny=True, root=root, progress=True)

    def legacy(out, *, quick, quiet, tiny=False):
        return Section("legacy", [], {"tiny": str(tiny)})

    clock, t0 = {}, time.perf_counter()
    done = run_pipeline([FIRST.section, legacy, SECOND.section], how, jobs=1, clock=clock)
    wall = time.perf_counter() - t0
    err = capfd.readouterr().err
    assert [s.title for s, _ in done] == ["toy ['a']", "legacy", "toy ['b', 'c']"]
    assert err.count("sweep toy_a ...") == 1 and err.count("sweep toy_c ...") == 1
    assert "sweep toy_b" not in err  # the same sweep as toy_a: not run again
    assert sorted(p.name for p in (tmp_path / "out" / "data").iterdir()) == ["a", "c"]
    assert done[2][0].tables == {"rows_b": "4", "rows_c": "4"}
    assert done[0][0].claims[0].agrees and done[2][0].claims[0].agrees
    # the datasets are those of the engine run on each file alone
    for name in ("b", "c"):
        alone = load(run_sweep(root / "tiny" / f"toy_{name}.yaml", tmp_path / name))
        got = load(tmp_path / "out" / "data" / ("a" if name == "b" else name))
        pd.testing.assert_frame_equal(got, alone, check_exact=True)
    assert set(done[0][0].timings) == {"measures", "figures", "sweeps"}
    assert done[1][0].tables == {"tiny": "True"}
    # the header's account: its stages add up to the whole; the sweeps are the two run once
    assert sorted(p.name for p in clock["sweeps"]) == ["a", "c"]
    assert 0 < clock["stage1"] + clock["stage2"] <= wall
    text = account(["toy_first", "legacy", "toy_second"], done, clock, wall)
    whole, s1, s2, planning = (float(x) for x in re.findall(r"(-?\d+) s(?: wall|\.| \+)", text)[:4])
    assert abs(s1 + s2 + planning - whole) <= 1.5  # each rounded to 1 s
    assert text.endswith("parts run whole 0 s (legacy 0 s).")


@pytest.mark.spawns
def test_planned_sweeps_on_a_local_dask_cluster_give_the_same_datasets(tmp_path):
    """``reproduce --local-cluster 1``: the planned sweeps' chunks run on a Dask worker; the
    datasets are those of the engine run in this process."""
    root = _tiers(tmp_path / "sweeps")
    how = PartRun(tmp_path / "out", True, True, tiny=True, root=root, local_cluster=1)
    done = run_pipeline([FIRST.section, SECOND.section], how, jobs=2)
    assert [s.tables for s, _ in done] == [{"rows_a": "4"}, {"rows_b": "4", "rows_c": "4"}]
    for name in ("a", "c"):
        alone = load(run_sweep(root / "tiny" / f"toy_{name}.yaml", tmp_path / name))
        pd.testing.assert_frame_equal(
            load(tmp_path / "out" / "data" / name), alone, check_exact=True
        )


DECLARED = [part_of(section) for section in PARTS.values()]


def test_every_part_of_the_report_is_declared_as_data():
    """Issue 29.3: no part of the report runs whole any more (pose alone has no sweep: its
    measure is the optimisation)."""
    assert all(isinstance(part, Part) for part in DECLARED), dict(zip(PARTS, DECLARED))
    assert [part.name for part in DECLARED] == list(PARTS)
    assert [part.name for part in DECLARED if not part.sweeps] == ["pose"]


@pytest.mark.parametrize("part", [p for p in DECLARED if p], ids=lambda p: p.name)
def test_a_declared_part_travels_to_a_worker_by_reference(part):
    """A worker process gets the part its module declares (claim checks are lambdas)."""
    assert pickle.loads(pickle.dumps(part)) is part
    assert pickle.loads(pickle.dumps(part.section)).__self__ is part
    assert part_of(lambda out: None) is None


@pytest.mark.parametrize("tier", ["full", "quick", "tiny"])
@pytest.mark.parametrize("part", [p for p in DECLARED if p and p.sweeps], ids=lambda p: p.name)
def test_a_declared_parts_sweep_files_exist_in_every_tier(part, tier):
    files = part.sweep_files(tier)
    assert files and all(path.is_file() for path in files.values()), files
    assert all(path.parent.name == {"full": "sweeps"}.get(tier, tier) for path in files.values())


class _Inline:
    """A pool that runs each task when it is submitted, in order (``log``: what it ran)."""

    def __init__(self):
        self.log = []

    def submit(self, fn, *args):
        import concurrent.futures

        self.log.append(fn(*args))
        future = concurrent.futures.Future()
        future.set_result(1.0)
        return future


def test_a_part_is_built_as_soon_as_its_sweeps_are_done(tmp_path, monkeypatch):
    """With a worker pool a part's build does not wait for the other parts' sweeps, and a
    part without sweeps (as pose) is built first: no worker idles while the last sweep runs."""
    monkeypatch.setattr(runner, "build_part", lambda part, *a: f"build {part.name}")
    monkeypatch.setattr(runner, "run_planned_sweep", lambda sweep, *a: f"sweep {sweep.stem}")
    # no sweeps: ready at once, built first (a Part registers its name: never a real part's)
    none = Part("toy_none", {}, (_rows,), {}, (RUNS,), _write)
    parts = [FIRST, SECOND, none]
    with use_sweeps(_tiers(tmp_path / "sweeps")):
        plan = plan_sweeps(parts, tmp_path / "out", "tiny")
    pool = _Inline()
    how = PartRun(tmp_path / "out", quick=True, quiet=True, tiny=True)
    seconds, built, _ = _sweeps_and_builds(pool, 2, plan.runs, parts, plan, how)
    assert pool.log == [
        "build toy_none",
        "sweep toy_a",
        "build toy_first",  # its one sweep is done: built before toy_c runs
        "sweep toy_c",
        "build toy_second",
    ]
    assert sorted(p.name for p in seconds) == ["a", "c"]
    assert set(built) == {p.section for p in parts}
