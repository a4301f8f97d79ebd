"""The chapter-3 report section (tiny grids): claims computed, images and tables written."""

import pytest

from zmpjax.analysis.report import chapter3 as r3
from zmpjax.analysis.report.reproduce import LATER_PARTS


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
