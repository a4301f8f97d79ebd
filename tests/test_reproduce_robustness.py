"""Report section "how much push each gait takes" (issue 15; tiny mode: a 16-gait grid)."""

import pytest

from zmpjax.analysis.report.robustness import TITLE, section


@pytest.mark.slow
def test_robustness_section(tmp_path):
    s = section(tmp_path, quick=True, quiet=True, tiny=True)
    assert s.title == TITLE
    by = {c.figure: c for c in s.claims}
    assert len(by) == 2
    higher = by["§2.3.2 (Table 2.2): higher disturbances"]
    names = {p.stem for p in higher.images if p.suffix == ".png"}
    assert {"robustness_profile_fig_2_9a", "robustness_pareto"} <= names
    assert {"robustness_map_standard", "robustness_map_thesis"} <= names
    assert all(p.is_file() and p.stat().st_size > 10_000 for p in higher.images)
    assert len(s.tables) == 3 and all("|---" in t for t in s.tables.values())
    assert "| 0.99 |" in next(iter(s.tables.values()))
