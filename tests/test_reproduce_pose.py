"""The "Beyond the thesis: pose optimisation" report section (tiny mode): claims, images, table;
the part declared as data (no sweep: the optimisation is its measure)."""

import pickle

import pytest

from zmpjax.analysis.report import pose
from zmpjax.analysis.report.pipeline import part_of, plan_sweeps


def test_the_part_is_declared_without_sweeps(tmp_path):
    assert part_of(pose.section) is pose.PART
    assert pickle.loads(pickle.dumps(pose.PART)) is pose.PART  # to a worker, by name
    assert plan_sweeps([pose.PART], tmp_path, "tiny").runs == []
    assert set(pose.PART.figures) == {"poses_before_after", "loss_trace", "correlation"}
    assert [p.__name__ for p in pose.PART.measures] == ["optimise"]


@pytest.mark.slow
def test_section_has_claims_images_and_table(tmp_path):
    s = pose.section(tmp_path, quick=True, quiet=True, tiny=True)
    assert s.title == "Beyond the thesis: pose optimisation"
    figures = {c.figure: c for c in s.claims}
    assert {"Outlook §4.2 (MFC, y_c 0.7 m)", "Constraints", "Surrogate"} <= set(figures)
    for c in s.claims:
        assert c.images and all(p.is_file() and p.stat().st_size > 1000 for p in c.images)
    assert figures["Constraints"].agrees  # CoM to 1 mm and joint limits, computed from the poses
    (table,) = s.tables.values()
    assert "| MFC | 0.70 |" in table
    assert (tmp_path / "data" / "pose_optimisation" / "summary.json").is_file()
    assert {p.name for p in (tmp_path / "figures").iterdir()} == {
        "pose_opt_poses_before_after.png", "pose_opt_loss_trace.png", "pose_opt_correlation.png"
    }  # fmt: skip
