"""derive_bounds (Table 2.2) on synthetic tables with known answers.

Expected boxes are worked out by hand in the comments, or by a brute-force
enumeration written here independently of ``zmpjax.analysis.bounds``: every
combination of grid values for the seven bounds, membership by direct
comparison, tightening by the extremes of the selected rows.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from zmpjax.analysis.bounds import derive_bounds
from zmpjax.analysis.bounds_table import format_csv, format_table, to_frame, write_csv

KEYS = ("z_lo", "z_hi", "v_max", "s_max", "t_min", "f_lo", "f_hi")


def grid(z, s, t, f, stable, margin=None, **extra) -> pd.DataFrame:
    """Cartesian table over the four walking axes; ``stable(z, s, t, f) -> bool``."""
    rows = [
        {"com_height": a, "step_size": b, "step_time": c, "double_support": d, **extra}
        for a, b, c, d in itertools.product(z, s, t, f)
    ]
    df = pd.DataFrame(rows)
    df["stable"] = [
        bool(stable(*r))
        for r in df[["com_height", "step_size", "step_time", "double_support"]].to_numpy()
    ]
    if margin is not None:
        df["worst_zmp_margin"] = [
            float(margin(*r))
            for r in df[["com_height", "step_size", "step_time", "double_support"]].to_numpy()
        ]
    df.insert(0, "config_id", np.arange(len(df)))
    return df


def inside(df: pd.DataFrame, box: dict) -> pd.Series:
    v = df.step_size / df.step_time
    return (
        (df.com_height >= box["z_lo"])
        & (df.com_height <= box["z_hi"])
        & (v <= box["v_max"] + 1e-9)
        & (df.step_size <= box["s_max"])
        & (df.step_time >= box["t_min"])
        & (df.double_support >= box["f_lo"])
        & (df.double_support <= box["f_hi"])
    )


def brute_force(df: pd.DataFrame, use_margin: bool = True):
    """(max count, list of tight all-stable boxes of that count, chosen by the documented rule)."""
    z = np.sort(df.com_height.unique())
    s = np.sort(df.step_size.unique())
    t = np.sort(df.step_time.unique())
    f = np.sort(df.double_support.unique())
    v = np.unique(np.round(np.outer(s, 1 / t), 12))
    Z, S, T, F = (
        df[c].to_numpy() for c in ("com_height", "step_size", "step_time", "double_support")
    )
    V = S / T
    ok = df.stable.to_numpy()
    best, sets = 0, {}
    for zl, zh in itertools.combinations_with_replacement(z, 2):
        for fl, fh in itertools.combinations_with_replacement(f, 2):
            for vm, sm, tm in itertools.product(v, s, t):
                m = (
                    (Z >= zl)
                    & (Z <= zh)
                    & (F >= fl)
                    & (F <= fh)
                    & (V <= vm + 1e-9)
                    & (S <= sm)
                    & (T >= tm)
                )
                n = int(m.sum())
                if n == 0 or not ok[m].all() or n < best:
                    continue
                if n > best:
                    best, sets = n, {}
                sets[tuple(np.flatnonzero(m))] = m
    boxes = []
    for m in sets.values():
        box = {
            "z_lo": Z[m].min(),
            "z_hi": Z[m].max(),
            "v_max": V[m].max(),
            "s_max": S[m].max(),
            "t_min": T[m].min(),
            "f_lo": F[m].min(),
            "f_hi": F[m].max(),
        }
        least = (
            df.worst_zmp_margin.to_numpy()[m].min()
            if use_margin and "worst_zmp_margin" in df
            else 0.0
        )
        rank = lambda a, x: int(np.searchsorted(a, x))  # noqa: E731
        key = (
            -least,
            -box["v_max"],
            -box["s_max"],
            box["t_min"],
            -(rank(z, box["z_hi"]) - rank(z, box["z_lo"])),
            -(rank(f, box["f_hi"]) - rank(f, box["f_lo"])),
            box["z_lo"],
            box["f_lo"],
        )
        boxes.append((key, box))
    boxes.sort(key=lambda kb: kb[0])
    return best, [b for _, b in boxes]


def assert_box(got: dict, want: dict):
    assert set(got) == set(KEYS)
    for k in KEYS:
        assert got[k] == pytest.approx(want[k], abs=1e-12), k


# Table 2.2-like axes: z 0.5..0.9, s 0.1..0.5, t 0.4..1.0, f 0.1..0.9 (steps of 0.1).
Z = np.round(np.arange(0.5, 0.91, 0.1), 10)
S = np.round(np.arange(0.1, 0.51, 0.1), 10)
T = np.round(np.arange(0.4, 1.01, 0.1), 10)
F = np.round(np.arange(0.1, 0.91, 0.1), 10)


def test_box_shaped_region_is_recovered_exactly():
    # stable iff 0.6<=z<=0.8, s<=0.4, t>=0.6, 0.3<=f<=0.7: 3*4*5*5 = 300 rows, unique answer.
    def stable(z, s, t, f):
        return (
            0.6 - 1e-9 <= z <= 0.8 + 1e-9
            and s <= 0.4 + 1e-9
            and t >= 0.6 - 1e-9
            and 0.3 - 1e-9 <= f <= 0.7 + 1e-9
        )

    df = grid(Z, S, T, F, stable, margin=lambda z, s, t, f: 0.1 - s * 0.1 + t * 0.01)
    b = derive_bounds(df)
    assert_box(
        b.box,
        {
            "z_lo": 0.6,
            "z_hi": 0.8,
            "v_max": 0.4 / 0.6,
            "s_max": 0.4,
            "t_min": 0.6,
            "f_lo": 0.3,
            "f_hi": 0.7,
        },
    )
    assert b.n_inside == b.n_points == 300 and b.n_tied == 1
    assert b.n_stable == 300 and b.n_rows == 5 * 5 * 7 * 9
    # every bound is one grid step (0.1) from the next swept value; one step
    # outward admits a full unstable slab: z_lo -> 0.5 admits 1*4*5*5 = 100 rows.
    for key in ("com_height", "step_size", "step_time", "double_support"):
        bd = b.bounds[key]
        for side in ("lower", "upper"):
            if getattr(bd, side) is not None:
                assert getattr(bd, f"{side}_resolution") == pytest.approx(0.1)
    assert b.bounds["com_height"].lower_unstable == 100
    assert (
        b.bounds["step_size"].upper_unstable == 3 * 3 * 5
    )  # s = 0.5 needs t >= 0.75 under v <= 0.4/0.6
    # least margin 0.1 - 0.04 + 0.006 at s = 0.4, t = 0.6
    assert b.least_margin["worst_zmp_margin"] == pytest.approx(0.1 - 0.04 + 0.006)
    assert b.least_margin["step_size"] == pytest.approx(0.4) and b.least_margin[
        "step_time"
    ] == pytest.approx(0.6)


def test_step_size_upper_unstable_count_by_enumeration():
    # The count used above, recomputed by filtering: rows admitted by s_max 0.4 -> 0.5.
    def stable(z, s, t, f):
        return (
            0.6 - 1e-9 <= z <= 0.8 + 1e-9
            and s <= 0.4 + 1e-9
            and t >= 0.6 - 1e-9
            and 0.3 - 1e-9 <= f <= 0.7 + 1e-9
        )

    df = grid(Z, S, T, F, stable)
    b = derive_bounds(df)
    wider = inside(df, {**b.box, "s_max": 0.5}) & ~inside(df, b.box)
    assert int((wider & ~df.stable).sum()) == b.bounds["step_size"].upper_unstable == 45


def test_speed_limit_depending_on_com_height():
    # stable iff speed <= g(z), g = 0.4, 0.5, 0.6 m/s at z = 0.5, 0.7, 0.9; a diagonal
    # boundary in (s, t). Speeds s/t: 0.2/1=0.2 0.2/.75=.267 0.2/.5=.4 0.3/1=.3 0.3/.75=.4
    # 0.3/.5=.6 0.4/1=.4 0.4/.75=.533 0.4/.5=.8. v<=0.4 holds 6 pairs at every z -> 18 rows;
    # z=0.9 alone with v<=0.6 holds 8; nothing else reaches 18.
    g = {0.5: 0.4, 0.7: 0.5, 0.9: 0.6}
    df = grid(
        [0.5, 0.7, 0.9],
        [0.2, 0.3, 0.4],
        [0.5, 0.75, 1.0],
        [0.5],
        lambda z, s, t, f: s / t <= g[z] + 1e-9,
    )
    b = derive_bounds(df)
    assert_box(
        b.box,
        {
            "z_lo": 0.5,
            "z_hi": 0.9,
            "v_max": 0.4,
            "s_max": 0.4,
            "t_min": 0.5,
            "f_lo": 0.5,
            "f_hi": 0.5,
        },
    )
    assert b.n_inside == 18 and b.n_tied == 1
    sp = b.bounds["speed"]
    assert sp.upper_resolution == pytest.approx(0.4 / 0.75 - 0.4)  # next reachable speed 0.533
    assert sp.upper_unstable == 2  # (0.4, 0.75) at z = 0.5 and 0.7
    assert b.bounds["double_support"].fixed and b.bounds["double_support"].lower_resolution is None
    assert "(fixed)" in format_table(b)


def test_unstable_hole_is_cut_by_the_cheapest_bound():
    # All stable except (z .6, s .2, t .5, f .3) (speed 0.4). Cutting z to [.7,.9]
    # keeps 3*8=24, s<=.1 / t>=1 / f=.5 keep 20 each, v<=.2 keeps 5*3*2 = 30.
    def stable(z, s, t, f):
        return not (
            abs(z - 0.6) < 1e-9
            and abs(s - 0.2) < 1e-9
            and abs(t - 0.5) < 1e-9
            and abs(f - 0.3) < 1e-9
        )

    df = grid([0.5, 0.6, 0.7, 0.8, 0.9], [0.1, 0.2], [0.5, 1.0], [0.3, 0.5], stable)
    b = derive_bounds(df)
    assert_box(
        b.box,
        {
            "z_lo": 0.5,
            "z_hi": 0.9,
            "v_max": 0.2,
            "s_max": 0.2,
            "t_min": 0.5,
            "f_lo": 0.3,
            "f_hi": 0.5,
        },
    )
    assert b.n_inside == 30
    assert b.bounds["speed"].upper_unstable == 1
    assert b.bounds["speed"].upper_limit == int(df.config_id[~df.stable].iloc[0])


def _tie_table(margins):
    # z in {.5,.9}, f in {.3,.5,.7}; unstable at (z .5, f .7) and (z .9, f .3). Three
    # all-stable boxes of 2 rows: A = z .5, f .3-.5; B = z .9, f .5-.7; C = z .5-.9, f .5.
    return grid(
        [0.5, 0.9],
        [0.2],
        [1.0],
        [0.3, 0.5, 0.7],
        lambda z, s, t, f: (z, f) not in {(0.5, 0.7), (0.9, 0.3)},
        margin=None if margins is None else (lambda z, s, t, f: margins.get((z, f), -1.0)),
    )


@pytest.mark.parametrize(
    ("margins", "want"),
    [
        # least margins A .01, B .02, C .02: B and C tie on margin, C has the wider z range
        ({(0.5, 0.3): 0.01, (0.5, 0.5): 0.03, (0.9, 0.5): 0.02, (0.9, 0.7): 0.02}, "C"),
        # least margins A .01, B .04, C .03: B is the safest
        ({(0.5, 0.3): 0.01, (0.5, 0.5): 0.03, (0.9, 0.5): 0.04, (0.9, 0.7): 0.05}, "B"),
        # least margins A .06, B .04, C .03
        ({(0.5, 0.3): 0.06, (0.5, 0.5): 0.07, (0.9, 0.5): 0.04, (0.9, 0.7): 0.05}, "A"),
        # no margin column: C by the wider CoM-height range
        (None, "C"),
    ],
)
def test_ties(margins, want):
    boxes = {
        "A": {"z_lo": 0.5, "z_hi": 0.5, "f_lo": 0.3, "f_hi": 0.5},
        "B": {"z_lo": 0.9, "z_hi": 0.9, "f_lo": 0.5, "f_hi": 0.7},
        "C": {"z_lo": 0.5, "z_hi": 0.9, "f_lo": 0.5, "f_hi": 0.5},
    }
    b = derive_bounds(_tie_table(margins))
    assert b.n_inside == 2 and b.n_tied == 3
    assert_box(b.box, {"v_max": 0.2, "s_max": 0.2, "t_min": 1.0, **boxes[want]})


def test_tie_on_speed_prefers_the_faster_box():
    # s = 0.2 fixed, t in {.5, 1} (speeds .4, .2), f in {.3, .7}; unstable only at
    # (t .5, f .7). Two all-stable 2-row boxes: f = .3 (v_max .4) and t >= 1 with
    # f .3-.7 (v_max .2, wider f range). Speed ranks before width: f = .3 wins.
    df = grid([0.8], [0.2], [0.5, 1.0], [0.3, 0.7], lambda z, s, t, f: not (t == 0.5 and f == 0.7))
    b = derive_bounds(df)
    assert b.n_inside == 2 and b.n_tied == 2
    assert_box(
        b.box,
        {
            "z_lo": 0.8,
            "z_hi": 0.8,
            "v_max": 0.4,
            "s_max": 0.2,
            "t_min": 0.5,
            "f_lo": 0.3,
            "f_hi": 0.3,
        },
    )


def test_tie_speed_ranks_before_step_size():
    # s in {.2,.4}, t in {.5, 2} (speeds .4 .1 / .8 .2), z in {.5, .9}. Stable:
    # z .5: (.2,.5), (.2,2); z .9: (.2,2), (.4,2). Three 2-row boxes: P = z .5, s <= .2
    # (v .4, s .2); Q = z .9, t >= 2 (v .2, s .4); R = both z, s .2, t 2 (v .1).
    good = {(0.5, 0.2, 0.5), (0.5, 0.2, 2.0), (0.9, 0.2, 2.0), (0.9, 0.4, 2.0)}
    df = grid([0.5, 0.9], [0.2, 0.4], [0.5, 2.0], [0.5], lambda z, s, t, f: (z, s, t) in good)
    b = derive_bounds(df)
    assert b.n_inside == 2 and b.n_tied == 3
    assert_box(
        b.box,
        {
            "z_lo": 0.5,
            "z_hi": 0.5,
            "v_max": 0.4,
            "s_max": 0.2,
            "t_min": 0.5,
            "f_lo": 0.5,
            "f_hi": 0.5,
        },
    )


def test_all_stable_grid_gives_the_whole_grid_at_its_edges():
    df = grid(Z, S, T, F, lambda *r: True, margin=lambda z, s, t, f: z)
    b = derive_bounds(df)
    assert_box(
        b.box,
        {
            "z_lo": 0.5,
            "z_hi": 0.9,
            "v_max": 0.5 / 0.4,
            "s_max": 0.5,
            "t_min": 0.4,
            "f_lo": 0.1,
            "f_hi": 0.9,
        },
    )
    assert b.n_inside == len(df) and b.n_tied == 1
    for bd in b.bounds.values():
        assert bd.lower_resolution is None and bd.upper_resolution is None
    assert b.least_margin["com_height"] == pytest.approx(0.5)
    assert "grid edge" in format_table(b)


def test_all_unstable_grid_gives_no_box():
    df = grid([0.5, 0.9], [0.2], [1.0], [0.5], lambda *r: False)
    b = derive_bounds(df)
    assert b.empty and b.box == {} and b.n_stable == 0 and b.least_margin is None
    assert "No all-stable box" in format_table(b)
    assert to_frame(b)["lower"].isna().all()


def test_other_swept_axes_must_all_be_stable():
    # Two impulse scales; at (z .9, s .4) the large one fails: that point is out.
    z, s = [0.5, 0.9], [0.2, 0.4]
    a = grid(z, s, [1.0], [0.5], lambda *r: True, impulse_scale=0.5)
    b = grid(z, s, [1.0], [0.5], lambda z, s, t, f: not (z == 0.9 and s == 0.4), impulse_scale=1.0)
    df = pd.concat([a, b], ignore_index=True)
    df["config_id"] = np.arange(len(df))
    out = derive_bounds(df)
    # best: z .5-.9 with s <= .2 (4 rows) or z = .5 (4 rows); tie -> larger v_max: z = .5, s .4
    assert out.n_inside == 4 and out.n_points == 2 and out.n_tied == 2
    assert_box(
        out.box,
        {
            "z_lo": 0.5,
            "z_hi": 0.5,
            "v_max": 0.4,
            "s_max": 0.4,
            "t_min": 1.0,
            "f_lo": 0.5,
            "f_hi": 0.5,
        },
    )
    assert out.other_axes == {"impulse_scale": [0.5, 1.0]}
    assert "impulse_scale" in format_table(out)


def test_missing_columns_and_empty_table_are_user_errors():
    with pytest.raises(ValueError, match="step_time"):
        derive_bounds(
            pd.DataFrame(
                {"com_height": [0.5], "step_size": [0.1], "double_support": [0.5], "stable": [True]}
            )
        )
    with pytest.raises(ValueError, match="no rows"):
        derive_bounds(grid([0.5], [0.1], [1.0], [0.5], lambda *r: True).iloc[:0])


def test_table_layout_and_csv(tmp_path):
    df = grid(
        [0.5, 0.7, 0.9],
        [0.2, 0.3, 0.4],
        [0.5, 0.75, 1.0],
        [0.4, 0.8],
        lambda z, s, t, f: s / t <= 0.6 + 1e-9,
    )
    b = derive_bounds(df)
    text = format_table(b)
    lines = text.splitlines()
    assert lines[0].startswith(
        "| Parameter | Lower Bound | Upper Bound | Unit | Thesis lower | Thesis upper"
    )
    speed = next(line for line in lines if line.startswith("| Walking speed"))
    assert "| 2.16 (+0.72) | km/h | - | 2.5 |" in speed  # 0.6 m/s; next reachable 0.8 m/s
    ds = next(line for line in lines if line.startswith("| Double support"))
    assert "| 40 (grid edge) | 80 (grid edge) | % | 40 | 80 |" in ds
    assert "Thesis" not in format_table(b, thesis=False)
    path = write_csv(b, tmp_path / "t" / "bounds.csv")
    back = pd.read_csv(path)
    assert list(back.key) == ["com_height", "speed", "step_size", "step_time", "double_support"]
    assert back.set_index("key").loc["speed", "upper"] == pytest.approx(0.6 * 3.6)
    assert back.set_index("key").loc["step_time", "thesis_lower"] == pytest.approx(0.5)
    assert format_csv(b).splitlines()[0] == path.read_text().splitlines()[0]


@st.composite
def tables(draw):
    z = sorted(draw(st.sets(st.sampled_from([0.5, 0.6, 0.7, 0.8, 0.9]), min_size=1, max_size=3)))
    s = sorted(draw(st.sets(st.sampled_from([0.1, 0.2, 0.3, 0.4, 0.5]), min_size=1, max_size=3)))
    t = sorted(draw(st.sets(st.sampled_from([0.4, 0.5, 0.6, 0.8, 1.0]), min_size=1, max_size=3)))
    f = sorted(draw(st.sets(st.sampled_from([0.1, 0.3, 0.5, 0.7, 0.9]), min_size=1, max_size=3)))
    reps = draw(st.integers(1, 2))
    pts = list(itertools.product(z, s, t, f)) * reps
    keep = draw(st.lists(st.booleans(), min_size=len(pts), max_size=len(pts)))
    pts = [p for p, k in zip(pts, keep) if k] or pts[:1]
    n = len(pts)
    stable = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    margin = draw(st.lists(st.sampled_from([0.0, 0.01, 0.02]), min_size=n, max_size=n))
    df = pd.DataFrame(pts, columns=["com_height", "step_size", "step_time", "double_support"])
    df["stable"] = stable
    df["worst_zmp_margin"] = margin
    df.insert(0, "config_id", np.arange(n))
    return df


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tables())
def test_matches_brute_force_enumeration(df):
    b = derive_bounds(df)
    best, boxes = brute_force(df)
    assert b.n_inside == best
    if best == 0:
        assert b.empty
        return
    m = inside(df, b.box)
    assert int(m.sum()) == b.n_inside
    assert df.stable[m].all()  # every configuration inside is stable
    assert b.n_tied == len(boxes)  # no strictly larger all-stable box; same number of equal ones
    assert_box(b.box, boxes[0])  # the documented tie rule
    assert b.least_margin["worst_zmp_margin"] == pytest.approx(df.worst_zmp_margin[m].min())


@settings(max_examples=50, deadline=None)
@given(tables())
def test_unstable_beyond_counts_match_filtering(df):
    b = derive_bounds(df)
    if b.empty:
        return
    base = inside(df, b.box)
    names = {
        "com_height": ("z_lo", "z_hi"),
        "step_size": (None, "s_max"),
        "step_time": ("t_min", None),
        "double_support": ("f_lo", "f_hi"),
    }
    cols = {
        "com_height": "com_height",
        "step_size": "step_size",
        "step_time": "step_time",
        "double_support": "double_support",
    }
    for key, (lo, hi) in names.items():
        values = np.sort(df[cols[key]].unique())
        for side, name, step in (("lower", lo, -1), ("upper", hi, +1)):
            if name is None:
                continue
            bd = b.bounds[key]
            i = int(np.searchsorted(values, b.box[name])) + step
            if not 0 <= i < len(values):
                assert getattr(bd, f"{side}_resolution") is None
                continue
            assert getattr(bd, f"{side}_resolution") == pytest.approx(abs(values[i] - b.box[name]))
            wider = inside(df, {**b.box, name: values[i]}) & ~base & ~df.stable
            assert getattr(bd, f"{side}_unstable") == int(wider.sum())
