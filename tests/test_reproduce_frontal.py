"""Report section of the frontal plane (tiny mode: seconds, not minutes)."""

import pytest

from zmpjax.analysis.report.frontal import TITLE, section


@pytest.mark.slow
def test_frontal_section(tmp_path):
    s = section(tmp_path, quick=True, quiet=True, tiny=True)
    assert s.title == TITLE
    by = {c.figure: c for c in s.claims}
    assert len(by) == 5
    # computed verdicts: the lateral push test reproduces the capture-point basins,
    # the two sides mirror each other, 3-D stability is the conjunction of the planes
    for label in (
        "Eq. 2.25 laterally: capture-point basin",
        "Frontal plane, mirror symmetry",
        "Frontal plane, mid-walk push",
        "cart_walking_3d",
    ):
        assert by[label].agrees, (label, by[label].ours)
    pngs = [p for p in by["§2 intro, §4.2: the frontal plane"].images if p.suffix == ".png"]
    names = {p.stem for p in pngs}
    assert {"frontal_reference", "frontal_pushes"} <= names
    assert {"frontal_map_R1e-06", "frontal_map_R0.003"} <= names
    assert all(p.is_file() and p.stat().st_size > 10_000 for p in pngs)
    assert len(s.tables) == 2 and all("|---" in t for t in s.tables.values())
    assert (tmp_path / "data" / "frontal_map").is_dir()
