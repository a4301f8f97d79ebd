"""Report part "which pattern generator takes the largest push" (issue 28; tiny mode: two
generators, two short walks each). The tables are checked against the dataset's rows by
brute force here (plain NumPy over the rows, not the part's functions)."""

import re

import numpy as np
import pytest

from zmpjax.analysis.report.generator_comparison import LEVELS, TITLE, section
from zmpjax.analysis.report.reproduce import PARTS
from zmpjax.sweep.storage import load


def _rows(table: str) -> list[list[str]]:
    return [
        [c.strip() for c in line.strip("|").split("|")]
        for line in table.splitlines()
        if line.startswith("|") and "---" not in line
    ][1:]


@pytest.mark.slow
def test_generator_comparison_section_tiny(tmp_path):
    assert PARTS["generator_comparison"] is section
    s = section(tmp_path, quick=True, quiet=True, tiny=True)
    assert s.title == TITLE and s.claims == []  # beyond the thesis: no verdicts
    assert "beyond the thesis" in s.intro.lower() and "has one stabiliser" in s.intro
    assert not any(k.startswith("Robustness per generator × stabiliser") for k in s.tables)
    df = load(tmp_path / "data" / "generator_comparison")
    gens = sorted(set(df.generator.astype(str)))
    assert gens == ["dcm", "preview"] and len(df) == 4

    (maps,) = (t for k, t in s.tables.items() if k.startswith("Robustness maps"))
    png = tmp_path / re.search(r"\]\((.+?\.png)\)", maps).group(1)
    assert png.is_file() and png.stat().st_size > 10_000

    tables = {k.split(" ")[0]: t for k, t in s.tables.items()}
    weakest = {r[0]: r for r in _rows(tables["Where"])}
    fastest = {(r[0], float(r[1])): r for r in _rows(tables["Fastest"])}
    boxes = {(r[0], float(r[1])): r for r in _rows(tables["Table"])}
    for g in gens:
        mine = df[df.generator.astype(str) == g]
        rob = mine.robustness.to_numpy(float)
        assert float(weakest[g][1]) == pytest.approx(rob.min(), abs=5e-5)
        i = int(np.argmin(rob))
        phase, sign = str(mine.weakest_phase.iloc[i]), int(mine.weakest_sign.iloc[i])
        assert weakest[g][3].startswith(f"{phase}, push {'+' if sign > 0 else '−'}")
        speed = 3.6 * mine.step_size.to_numpy(float) / mine.step_time.to_numpy(float)
        for level in LEVELS:
            ok = rob >= level
            row = fastest[(g, level)]
            assert int(row[2]) == int(ok.sum())
            if ok.any():
                assert float(row[4]) == pytest.approx(speed[ok].max(), abs=1e-3)
            else:
                assert row[4] == "nan"
            # the box holds only gaits at or above the level; all of them when all are
            inside = int(boxes[(g, level)][7])
            assert inside <= int(ok.sum())
            assert inside == len(mine) if ok.all() else True
            assert inside == 0 if not ok.any() else True
            assert int(boxes[(g, level)][8]) == int(ok.sum())
    (cost,) = (t for k, t in s.tables.items() if k.startswith("Cost"))
    for r in _rows(cost):
        mine = df[df.generator.astype(str) == r[0]]
        assert float(r[2]) == pytest.approx(mine.evaluations.mean(), abs=0.05)
    assert "2 compiles" in cost  # one per generator (a static parameter)


def test_the_comparison_sweeps_cover_every_built_in_generator():
    import yaml

    from zmpjax.config import SWEEPS
    from zmpjax.control import generators

    for path in (
        SWEEPS / "generator_comparison.yaml",
        SWEEPS / "quick" / "generator_comparison.yaml",
    ):
        spec = yaml.safe_load(path.read_text())
        assert spec["scenario"] == "cart_walking_robustness"
        built_in = generators.REGISTRY.names(lambda s: s.source.startswith("zmpjax."))
        assert sorted(spec["grid"]["generator"]["values"]) == sorted(built_in), path
