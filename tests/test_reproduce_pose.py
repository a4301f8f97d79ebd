"""The "Beyond the thesis: pose optimisation" report section (tiny mode): claims, images, table."""

import pytest

from zmpjax.analysis.report import pose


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
