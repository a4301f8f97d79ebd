"""Report section of the second paper's predictive generator (tiny mode: seconds, not minutes)."""

import pytest

from zmpjax.analysis.report.predictive import TITLE, section


@pytest.mark.slow
def test_predictive_section(tmp_path):
    s = section(tmp_path, quick=True, quiet=True, tiny=True)
    assert s.title == TITLE
    figures = [c.figure for c in s.claims]
    assert {"Seed 2, Fig. 2", "Seed 2, Fig. 3", "Seed 2, Fig. 4"} <= set(figures)
    by = {c.figure: c for c in s.claims}
    # computed verdicts: the QP keeps its bounds, eq. 10 diverges for short horizons
    assert by["Seed 2, Fig. 4"].agrees and by["Seed 2, eq. 12 over the sweep"].agrees
    assert not by["Seed 2, eq. 10 receding horizon"].agrees
    for label in ("Seed 2, Fig. 2", "Seed 2, Fig. 3", "Seed 2, Fig. 4", "Seed 2, robustness"):
        pngs = [p for p in by[label].images if p.suffix == ".png"]
        assert pngs and all(p.is_file() and p.stat().st_size > 10_000 for p in pngs), label
    assert len(s.tables) == 2 and all("|---" in t for t in s.tables.values())
    assert (tmp_path / "data" / "predictive_generators").is_dir()
