"""How much stepping buys (issue 32): the analysis of a max_steps sweep and its report part.

The analysis tests use hand-built tables whose ratios and boxes are known by
construction; the report part runs on its tiny tier (the robustness part's tiny gaits,
5 ms, one capture step) and is judged on physics that holds at any resolution: with
fixed footholds no gait takes 1.5 × m ω r at every moment (the capture-point bound of
eq. 2.25 caps it near 1), and the standing robot's column lies within 1 % above
Koolen's d_1 / r.
"""

import itertools

import numpy as np
import pandas as pd
import pytest

from zmpjax.analysis.stepping import format_boxes, stepping_boxes, stepping_ratio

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
    assert "push evaluations per lane" in by["Issue 32: the cost of stepping"].ours
    pngs = [p for p in never.images if p.suffix == ".png"]
    assert [p.stem for p in pngs] == ["stepping_ratio"]
    assert all(p.is_file() and p.stat().st_size > 10_000 for p in never.images)
    boxes = next(t for k, t in s.tables.items() if k.startswith("Table 2.2 box"))
    assert "| 1.5 | 0 | no all-stable box" in boxes  # fixed footholds cap robustness near 1
    assert "| 1.5 | 1 | 0.5–0.9 |" in boxes  # one capture step lifts the short-step gaits
    standing = next(t for k, t in s.tables.items() if k.startswith("The standing robot"))
    assert standing.count("\n| 1 |") == 3
