"""How much stepping buys (issue 32): the analysis of a max_steps sweep and its report part.

The analysis tests use hand-built tables whose ratios and boxes are known by
construction; the part's sweep files are checked against the file they split
(``table_2_2_stepping.yaml``: the same gaits, max_steps 0 and 1) and, at the tiny tier,
against the robustness part's sweep (one dataset for both); its cost measure reads
hand-written manifests. The report part runs on its tiny tier (the robustness part's
tiny gaits, 5 ms, one capture step) and is judged on physics that holds at any
resolution: with fixed footholds no gait takes 1.5 × m ω r at every moment (the
capture-point bound of eq. 2.25 caps it near 1), and the standing robot's column lies
within 1 % above Koolen's d_1 / r.
"""

import itertools
import json
import pickle

import numpy as np
import pandas as pd
import pytest

from zmpjax.analysis.report import robustness, stepping
from zmpjax.analysis.report.pipeline import Build, part_of, plan_sweeps
from zmpjax.analysis.stepping import format_boxes, stepping_boxes, stepping_ratio
from zmpjax.config import SWEEPS
from zmpjax.sweep.schema import load_sweep

GAITS = list(itertools.product([0.5, 0.9], [0.2, 0.45], [0.6, 1.0], [0.2, 0.5]))


def _table(fixed, stepped, n=2):
    """A robustness table of the 16 gaits at max_steps 0 and n: robustness from the
    functions ``fixed`` / ``stepped`` of (z, d, T, f)."""
    rows = []
    for k, fn in ((0, fixed), (n, stepped)):
        for z, d, t, f in GAITS:
            rows.append(
                dict(com_height=z, step_size=d, step_time=t, double_support=f, max_steps=k,
                     robustness=fn(z, d, t, f), worst_zmp_margin=0.01,
                     weakest_phase="single_support", robustness_capped=False)
            )  # fmt: skip
    df = pd.DataFrame(rows)
    return df.assign(config_id=np.arange(len(df)))


def test_ratio_per_gait():
    df = _table(lambda z, d, t, f: 0.5 if d == 0.2 else 1.0, lambda z, d, t, f: 1.5)
    r = stepping_ratio(df)
    assert len(r) == 16 and (r.max_steps == 2).all()
    short = r.step_size == 0.2
    np.testing.assert_allclose(r.ratio[short], 3.0)
    np.testing.assert_allclose(r.ratio[~short], 1.5)
    np.testing.assert_allclose(r.gain[short], 1.0)
    np.testing.assert_allclose(r.gain[~short], 0.5)
    # gaits present at one max_steps only are left out
    assert len(stepping_ratio(df.drop(index=[0]))) == 15


def test_ratio_needs_both_maps_and_one_row_per_gait():
    df = _table(lambda *g: 1.0, lambda *g: 2.0)
    with pytest.raises(ValueError, match="max_steps 0"):
        stepping_ratio(df[df.max_steps > 0])
    with pytest.raises(ValueError, match="several rows per gait"):
        stepping_ratio(pd.concat([df, df.iloc[:1]]))
    with pytest.raises(ValueError, match="max_steps"):
        stepping_ratio(df.drop(columns="max_steps"))


def test_boxes_with_and_without_stepping():
    """Fixed footholds 1.0 everywhere; stepping 2.0 at d_S 0.2 m, 1.2 at 0.45 m: at 0.99
    both boxes are the whole grid, at 1.5 the fixed walk has none and stepping's is
    d_S <= 0.2 m (8 of 16 gaits), at 2.5 neither."""
    df = _table(lambda *g: 1.0, lambda z, d, t, f: 2.0 if d == 0.2 else 1.2)
    b = stepping_boxes(df, levels=(0.99, 1.5, 2.5)).set_index(["level", "max_steps"])
    assert b.loc[(0.99, 0), "n_inside"] == b.loc[(0.99, 2), "n_inside"] == 16
    assert b.loc[(0.99, 2), "s_max"] == 0.45
    assert b.loc[(1.5, 0), "n_inside"] == 0 and np.isnan(b.loc[(1.5, 0), "z_lo"])
    assert b.loc[(1.5, 2), "n_inside"] == 8 and b.loc[(1.5, 2), "s_max"] == 0.2
    assert (b.loc[(1.5, 2), ["z_lo", "z_hi", "t_min"]].to_numpy() == [0.5, 0.9, 0.6]).all()
    assert b.loc[(2.5, 0), "n_inside"] == b.loc[(2.5, 2), "n_inside"] == 0
    text = format_boxes(b.reset_index())
    assert "| 1.5 | 0 | no all-stable box (0 of 16 gaits reach ρ)" in text
    assert "| 1.5 | 2 | 0.5–0.9 |" in text and "8 of 16" in text


@pytest.mark.parametrize("tier", ["", "quick"])
def test_the_two_maps_split_the_design_sweep(tier):
    """table_2_2_stepping_m0 / _m1 are table_2_2_stepping.yaml (the file `zmpjax design`
    reads) at max_steps 0 and 1: the same scenario, constants and gaits."""
    both = load_sweep(SWEEPS / tier / "table_2_2_stepping.yaml")
    (steps,) = [g for g in both.groups if g.names == ("max_steps",)]
    gaits = [repr(g) for g in both.groups if g.names != ("max_steps",)]
    halves = [load_sweep(SWEEPS / tier / f"table_2_2_stepping_m{n}.yaml") for n in (0, 1)]
    assert [h.constants["max_steps"] for h in halves] == list(steps.columns["max_steps"])
    for half in halves:
        assert half.scenario.name == both.scenario.name
        assert [repr(g) for g in half.groups] == gaits
        assert {k: v for k, v in half.constants.items() if k != "max_steps"} == both.constants


@pytest.mark.parametrize("tier", ["full", "quick", "tiny"])
def test_the_parts_sweep_files_exist_in_every_tier(tier):
    files = stepping.PART.sweep_files(tier)
    assert sorted(files) == sorted([stepping.FIXED, stepping.STEPPED, stepping.STANDING])
    assert all(path.is_file() for path in files.values()), files


def test_tiny_fixed_map_is_the_robustness_sweep(tmp_path):
    """At the tiny tier the planner runs the fixed-foothold map once, for both parts."""
    plan = plan_sweeps([robustness.PART, stepping.PART], tmp_path, "tiny")
    assert len(plan.runs) == 4  # robustness's two, stepping's m1 and standing robot
    uses = plan.uses["stepping"]
    assert uses[stepping.FIXED] == plan.uses["robustness"]["table_2_2_robustness"]
    assert uses[stepping.STEPPED] == tmp_path / "data" / stepping.STEPPED
    assert part_of(stepping.section) is stepping.PART
    assert pickle.loads(pickle.dumps(stepping.PART)) is stepping.PART  # to a worker, by name


def _dataset(folder, runs, constants):
    folder.mkdir(parents=True)
    (folder / "manifest.json").write_text(json.dumps(dict(runs=runs, constants=constants)))
    return folder


def _run(exec_s, compile_s, backend="in-process"):
    return dict(exec_seconds=exec_s, compile_seconds=compile_s, backend=backend)


def test_cost_reads_every_run_of_both_manifests(tmp_path):
    """Run seconds (wall − compile) summed over a dataset's runs (a resumed sweep has
    several), compile apart; push evaluations per lane from the rows."""
    folders = {
        stepping.FIXED: _dataset(tmp_path / "m0", [_run(1.5, 20.0), _run(0.5, 0.0)], {}),
        stepping.STEPPED: _dataset(tmp_path / "m1", [_run(7.0, 24.0)], {}),
    }
    data = {
        stepping.FIXED: pd.DataFrame(dict(evaluations=[14, 14])),  # no max_steps column
        stepping.STEPPED: pd.DataFrame(dict(max_steps=[1, 1], evaluations=[20, 22])),
    }
    f = stepping.cost(data, Build(tmp_path, "tiny", folders, {}))
    assert f["run_seconds"] == {0: 2.0, 1: 7.0} and f["compile_seconds"] == {0: 20.0, 1: 24.0}
    assert f["cost_ratio"] == pytest.approx(3.5) and f["evaluations"] == {0: 14.0, 1: 21.0}
    assert f["backends"] == ["in-process"]
    claim = stepping.COST.judge(f, stepping._cost_text(f, 1))
    assert not claim.agrees and "3.50×" in claim.why
    assert "Dask) fixed 2.0 s, stepping 7.0 s" in claim.ours and "20.0 s vs 24.0 s" in claim.ours


def test_maps_take_max_steps_from_a_manifest_without_the_column(tmp_path):
    """The fixed map may be another part's identical sweep, whose rows do not name
    max_steps: its manifest's constants do."""
    df = _table(lambda *g: 1.0, lambda z, d, t, f: 2.0 if d == 0.2 else 1.2, n=1)
    limits = dict(max_step_length=0.4, min_step_time=0.3)
    folders = {
        stepping.FIXED: _dataset(tmp_path / "m0", [], dict(max_steps=0)),
        stepping.STEPPED: _dataset(tmp_path / "m1", [], dict(max_steps=1, **limits)),
    }
    data = {
        stepping.FIXED: df[df.max_steps == 0].drop(columns="max_steps"),
        stepping.STEPPED: df[df.max_steps == 1],
    }
    f = stepping.maps(data, Build(tmp_path, "tiny", folders, {}))
    assert f["n"] == 1 and len(f["ratio"]) == 16 and f["limits"] == "ℓ_max 0.4 m, Δt_s 0.3 s"
    np.testing.assert_allclose(sorted(set(f["ratio"].ratio)), [1.2, 2.0])
    assert f["worst_loss"] == pytest.approx(-0.2) and f["fixed_at_worst"] == 1.0


@pytest.mark.slow
def test_stepping_section_tiny(tmp_path):
    from zmpjax.analysis.report.stepping import TITLE, section

    s = section(tmp_path, quick=True, quiet=True, tiny=True)
    assert s.title == TITLE
    by = {c.figure: c for c in s.claims}
    assert len(by) == 3
    koolen = by["Koolen et al. 2012: N-step capturability (standing robot)"]
    assert koolen.agrees, koolen.ours  # within +1 % of d_1 / r at 1 ms
    never = by["Issue 32: stepping never costs robustness"]
    assert never.agrees, never.ours
    cost = by["Issue 32: the cost of stepping"].ours
    manifests = [
        tmp_path / "data" / n / "manifest.json" for n in (stepping.FIXED, stepping.STEPPED)
    ]
    run = [sum(r["exec_seconds"] for r in json.loads(m.read_text())["runs"]) for m in manifests]
    assert f"the wall on Dask) fixed {run[0]:.1f} s, stepping {run[1]:.1f} s" in cost, cost
    assert "push evaluations per lane" in cost
    pngs = [p for p in never.images if p.suffix == ".png"]
    assert [p.stem for p in pngs] == ["stepping_ratio"]
    assert all(p.is_file() and p.stat().st_size > 10_000 for p in never.images)
    boxes = next(t for k, t in s.tables.items() if k.startswith("Table 2.2 box"))
    assert "| 1.5 | 0 | no all-stable box" in boxes  # fixed footholds cap robustness near 1
    assert "| 1.5 | 1 | 0.5–0.9 |" in boxes  # one capture step lifts the short-step gaits
    standing = next(t for k, t in s.tables.items() if k.startswith("The standing robot"))
    assert standing.count("\n| 1 |") == 3
