"""The chapter-3 report section (tiny grids): claims computed, images and tables written;
the part declared as data (its sweep files per tier, the thesis-matching variant's among them)."""

import pickle

import pytest
import yaml

from zmpjax.analysis.report import chapter3 as r3
from zmpjax.analysis.report.pipeline import part_of, plan_sweeps, sweep_key
from zmpjax.analysis.report.reproduce import LATER_PARTS
from zmpjax.analysis.report.sweeps import tier_dir
from zmpjax.config import CONFIGS, read_yaml
from zmpjax.sweep.schema import load_sweep

TIERS = ["full", "quick", "tiny"]


def test_chapter3_is_a_declared_part_that_travels_by_reference():
    assert part_of(r3.section) is r3.PART and r3.PART.name == "chapter3"
    assert pickle.loads(pickle.dumps(r3.PART)) is r3.PART
    assert pickle.loads(pickle.dumps(r3.section)).__self__ is r3.PART


@pytest.mark.parametrize("tier", TIERS)
def test_chapter3_sweeps_are_files_of_every_tier(tier, tmp_path):
    files = r3.PART.sweep_files(tier)
    assert set(files) == {
        "four_link_max_impulse",
        "four_link_max_impulse_thesis_match",
        "four_link_basin_mfc",
        "four_link_basin_mpc",
    }
    for path in files.values():
        assert path.is_file() and path.parent == tier_dir(tier), path
    # planned as four distinct datasets: the variant is not the default sweep
    plan = plan_sweeps([r3.PART], tmp_path, tier)
    assert len(plan.runs) == 4 and set(plan.uses["chapter3"]) == set(files)


@pytest.mark.parametrize("tier", TIERS)
def test_the_thesis_matching_sweep_is_the_default_with_the_variants_config(tier, tmp_path):
    """The variant's file resolves to the sweep that the tier's default file with the base
    config configs/thesis_match_four_link.yaml resolves to (the one the report wrote at run
    time before): the same scenario, constants and grid, so the same rows."""
    files = r3.PART.sweep_files(tier)
    spec = read_yaml(files["four_link_max_impulse"])
    spec["config"] = str(CONFIGS / "thesis_match_four_link.yaml")
    made = tmp_path / "made.yaml"
    made.write_text(yaml.safe_dump(spec, sort_keys=False))
    variant = load_sweep(files["four_link_max_impulse_thesis_match"])
    assert sweep_key(files["four_link_max_impulse_thesis_match"]) == sweep_key(made)
    assert variant.constants["impulse_point"] == "com"
    assert sweep_key(files["four_link_max_impulse"]) != sweep_key(made)


@pytest.mark.slow
def test_chapter3_section_tiny(tmp_path):
    assert r3.section in LATER_PARTS
    s = r3.section(tmp_path, quick=True, quiet=True, tiny=True)
    assert s.title == r3.TITLE
    figures = [c.figure for c in s.claims]
    for f in ("Fig. 3.5b", "Fig. 3.7a", "Fig. 3.7b", "Fig. 3.8a ranking", "Fig. 3.8b", "Table 3.2"):
        assert f in figures
    for c in s.claims:
        assert isinstance(c.agrees, bool) and c.ours
        assert c.agrees or c.why
        for p in c.images:
            assert p.exists() and p.stat().st_size > 10_000
    assert {p.name for c in s.claims for p in c.images} >= {
        "fig3_5b_mpc_tracking.png",
        "fig3_7a_basin_example.png",
        "fig3_7b_basin.png",
        "fig3_8a_max_impulse.png",
        "fig3_8b_push_response.png",
        "fig3_8a_max_impulse_thesis_match.png",
        "fig3_8b_push_response_thesis_match.png",
    }
    # the thesis-matching variant (configs/thesis_match_four_link.yaml) beside the default
    variant = {c.figure: c for c in s.claims if c.figure.endswith("thesis-matching variant")}
    assert set(variant) == {
        f"{f} — thesis-matching variant"
        for f in (
            "Fig. 3.8a ranking",
            "Fig. 3.8a ratios",
            "Fig. 3.8a vs the cart line",
            "Fig. 3.8b",
        )
    }
    manifest = (
        tmp_path / "data" / "four_link_max_impulse_thesis_match" / "manifest.json"
    ).read_text()
    assert '"impulse_point": "com"' in manifest
    # a point-mass push is easier than the torso push (ankle momentum −p y_CoM vs −p y_torso)
    default = next(c for c in s.claims if c.figure == "Fig. 3.8a ranking")
    assert default.ours != variant["Fig. 3.8a ranking — thesis-matching variant"].ours
    # every differing chapter-3 claim names the study that measures why
    for c in s.claims:
        assert c.agrees or c.mechanism, c.figure
    assert "Jaccard" in s.tables["Fig. 3.7b basin overlap (grid points)"]
    assert "10.3" in s.tables["Table 3.2 run time per scenario"]
    # the ranking is computed from the data (tiny grid: 0.7 m, resolution 2 kg m/s)
    ranking = next(c for c in s.claims if c.figure == "Fig. 3.8a ranking")
    assert ranking.agrees
    # resumable: the sweep datasets are reused, nothing else is cached
    assert (tmp_path / "data" / "four_link_max_impulse" / "manifest.json").exists()


def test_table_3_2_times_its_runs_in_one_quiet_window(tmp_path, monkeypatch):
    """The times measure: every timed run inside one quiet window (no other report part
    computing, steps.quiet), each configuration run once before it (compiled), and the
    amortised times from the basin sweeps' manifests (Build.folders)."""
    import contextlib
    import json

    from zmpjax.analysis.report import chapter3_runs as runs
    from zmpjax.analysis.report.pipeline import Build

    calls, inside = [], []

    @contextlib.contextmanager
    def window():
        inside.append(True)
        yield
        inside.pop()

    monkeypatch.setattr(runs, "quiet", window)
    monkeypatch.setattr(runs, "run_one", lambda s, o: calls.append((s.name, dict(o), bool(inside))))
    folders = {}
    for c, (seconds, rows, batch) in {"mfc": (2.0, 25, 25), "mpc": (9.0, 3, 4)}.items():
        folders[f"four_link_basin_{c}"] = tmp_path / c
        (tmp_path / c).mkdir()
        chunks = [dict(status="done", rows=rows, seconds=seconds), dict(status="todo", rows=9)]
        (tmp_path / c / "manifest.json").write_text(json.dumps(dict(chunks=chunks, batch=batch)))
    facts = runs.times({}, Build(tmp_path, "tiny", folders, {}))
    timed = {("track", "mfc"), ("track", "mpc"), ("push", "mfc"), ("push", "mpc")}
    assert set(facts["single"]) == timed
    assert facts["amortised"] == {"mfc": (2.0 / 25, 25), "mpc": (3.0, 4)}
    warm = [c for c in calls if not c[2]]
    assert len(warm) == 4 and len(calls) == 4 + 4 * 3  # once each before, 3 repeats inside
    assert {(name, o["controller"]) for name, o, _ in calls} == {
        ("four_link_tracking", "mfc"),
        ("four_link_tracking", "mpc"),
        ("four_link_impulse", "mfc"),
        ("four_link_impulse", "mpc"),
    }
    assert all(o["sim_time"] == runs.T_SIM for _, o, _ in calls)
