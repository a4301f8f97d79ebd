"""The Table 2.2 claim: the stable box derived from a sweep against the thesis's bounds.

:data:`TABLE_2_2` holds the thesis's bounds as thresholds; a derived bound
agrees when it equals the thesis's to 1e-6 (relative). For a bound set by
failures the unstable configuration just beyond it is plotted in the time
domain; a bound at the grid edge is shown by the least-margin configuration
inside the box. Those walks are measured (:func:`walks`: ``cart_walking`` in record
mode), drawn (:func:`draw_walks`) and then judged with the claims
(:func:`table_claims`).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pandas as pd

from zmpjax.analysis.report.claims import Claim, ClaimSpec, Facts, Thresholds
from zmpjax.analysis.walking_figures import draw_walking, recorded_walk
from zmpjax.scenarios import get_scenario

THESIS_TABLE = {  # [m], [m/s], [s], fraction
    "z_lo": 0.5,
    "z_hi": 0.9,
    "v_max": 2.5 / 3.6,
    "s_max": 0.45,
    "t_min": 0.5,
    "f_lo": 0.4,
    "f_hi": 0.8,
}
BOUND_OF = {
    "z_lo": ("com_height", "lower"),
    "z_hi": ("com_height", "upper"),
    "v_max": ("speed", "upper"),
    "s_max": ("step_size", "upper"),
    "t_min": ("step_time", "lower"),
    "f_lo": ("double_support", "lower"),
    "f_hi": ("double_support", "upper"),
}
REL_TOL = 1e-6


def differing(box: Facts, t: Thresholds = THESIS_TABLE) -> list[str]:
    """The bounds of ``box`` (same keys as :data:`THESIS_TABLE`) that differ from the thesis's."""
    return [k for k, v in t.items() if abs(box[k] - v) > REL_TOL * max(1.0, abs(v))]


# How the thesis arrived at each bound, in its own words (§2.3.2, Fig. 2.8, Table 2.2).
# "push test": the bound is where its push test starts to fail, so ours must find it
# there; "set": the thesis chose or motivated it otherwise, so the push test only has
# to confirm that every gait inside the box is stable.
ORIGIN = {
    "z_lo": (
        "set",
        'the studied range: Fig. 2.8 shows "the maximum and minimum considered CoM heights"',
    ),
    "z_hi": (
        "set",
        'the studied range: Fig. 2.8 shows "the maximum and minimum considered CoM heights"',
    ),
    "t_min": ("set", '"Assuming a minimum step time of 0.5 [s] ..."'),
    "v_max": (
        "set",
        '"... and setting the maximum admissible CoM velocity to 2.5 [km/h] leads to a stable '
        'walking for all configurations"',
    ),
    "f_hi": (
        "set",
        'motivated by the swing time: "high torques in the joints, used for fast swinging of the '
        'legs ... should therefore be avoided"',
    ),
    "s_max": (
        "push test",
        '"Height larger than this, zCoM > 0.8, required a reduction to a maximum step width to '
        '0.45 [m] to maintain stability for all configurations"',
    ),
    "f_lo": (
        "push test",
        '"remains stable for most walking patterns and for all CoM heights for a range of double '
        'support fraction from 40% up to 80%"; Fig. 2.8: 30 % is unstable at z_c 0.5 m',
    ),
}
SET_BOUNDS = tuple(k for k, (how, _) in ORIGIN.items() if how == "set")
PUSH_BOUNDS = tuple(k for k, (how, _) in ORIGIN.items() if how == "push test")
LABEL = {
    "z_lo": "z_c ≥ 0.5 m",
    "z_hi": "z_c ≤ 0.9 m",
    "t_min": "T_S ≥ 0.5 s",
    "v_max": "speed ≤ 2.5 km/h",
    "f_hi": "f_DS ≤ 80 %",
    "s_max": "d_S ≤ 0.45 m",
    "f_lo": "f_DS ≥ 40 %",
}
EPS = 1e-9

TABLE_2_2 = ClaimSpec(
    "Table 2.2, the bounds the thesis set",
    "; ".join(f"{LABEL[k]}: {ORIGIN[k][1]}" for k in SET_BOUNDS)
    + ". With them, the push test must find every gait stable.",
    thresholds=THESIS_TABLE,
    check=lambda f, t: f["inside"] > 0 and f["failing_inside"] == 0,
    why=lambda f: (
        f"{f['failing_inside']}/{f['inside']} gaits inside the thesis's box fail the push test"
        if f["inside"]
        else "no gait of the grid lies inside the thesis's box"
    ),
)


def _push_bound_spec(key: str) -> ClaimSpec:
    return ClaimSpec(
        f"Table 2.2, {LABEL[key]} (from the push test)",
        ORIGIN[key][1] + ".",
        thresholds={key: THESIS_TABLE[key]},
        check=lambda f, t: not differing(f["box"], t),
        why=lambda f: (
            f"our largest all-stable box puts it at {f['shown']}"
            + (
                " (the grid edge: nothing in the grid fails beyond it)"
                if f["at_edge"]
                else f" (limited by config {f['limit']})"
            )
        ),
    )


PUSH_BOUND_SPECS = {k: _push_bound_spec(k) for k in PUSH_BOUNDS}


def inside_thesis_box(df: pd.DataFrame, t: Thresholds = THESIS_TABLE) -> pd.Series:
    """Rows of a Table 2.2 dataset inside the thesis's box (all seven bounds)."""
    speed = df.step_size / df.step_time
    return (
        (df.com_height >= t["z_lo"] - EPS)
        & (df.com_height <= t["z_hi"] + EPS)
        & (speed <= t["v_max"] + EPS)
        & (df.step_size <= t["s_max"] + EPS)
        & (df.step_time >= t["t_min"] - EPS)
        & (df.double_support >= t["f_lo"] - EPS)
        & (df.double_support <= t["f_hi"] + EPS)
    )


def _shown(key: str, value: float) -> str:
    scale, unit = {"v_max": (3.6, " km/h"), "f_lo": (100, " %"), "f_hi": (100, " %")}.get(
        key, (1, " m" if key != "t_min" else " s")
    )
    return f"{value * scale:.3g}{unit}"


def config_of(df: pd.DataFrame, config_id: int, base: dict) -> dict:
    """cart_walking parameters of one dataset row (over the base config's values)."""
    params = set(get_scenario("cart_walking").param_names)
    row = df[df.config_id == config_id].iloc[0]
    return {
        **base,
        **{k: getattr(row[k], "item", lambda v=row[k]: v)() for k in df.columns if k in params},
    }


def walks(df: pd.DataFrame, bounds, tag: str, config_values: dict) -> dict[str, dict]:
    """Measure: the walks that show a table's bounds in the time domain, each recorded
    (:func:`~zmpjax.analysis.walking_figures.recorded_walk`): the unstable configuration
    just beyond each bound (Bound.*_limit; ``label`` "<column> (<side>)") and the
    least-margin one inside the derived box (``label`` None). {figure name: dict(label,
    title, values, record)}, in the order they are drawn."""
    if bounds.empty:
        return {}
    todo = []
    for key, b in bounds.bounds.items():
        for side, cid in (("lower", b.lower_limit), ("upper", b.upper_limit)):
            if cid is not None:
                title = f"Beyond the {side} bound on {key}: config {cid}"
                name = f"mechanism_{tag}_{key}_{side}_cfg{cid}"
                todo.append((name, f"{key} ({side})", title, cid))
    if bounds.least_margin is not None:
        cid = bounds.least_margin["config_id"]
        title = f"Least-margin configuration inside the derived box (config {cid})"
        todo.append((f"least_margin_{tag}_cfg{cid}", None, title, cid))
    out = {}
    for name, label, title, cid in todo:
        values = config_of(df, cid, config_values)
        out[name] = dict(label=label, title=title, values=values, record=recorded_walk(values))
    return out


def _limit(bounds, key: str):
    """The config id of the unstable configuration just beyond bound ``key`` (None: edge)."""
    column, side = BOUND_OF[key]
    return getattr(bounds.bounds[column], f"{side}_limit")


def draw_walks(walks: dict[str, dict], figs: Path) -> list[Path]:
    """The time-domain plots of :func:`walks` (the PNG of each, in its order)."""
    return [draw_walking(figs, name, w["title"], *w["record"])[0][0] for name, w in walks.items()]


def table_claims(
    title, df, bounds, walked: dict, drawn: list[Path], images, mechanism: str = ""
) -> list[Claim]:
    """Table 2.2 read as the thesis states it (§2.3.2): one claim for the bounds it set
    (:data:`SET_BOUNDS`: every gait inside the box must survive) and one per bound it
    derived from its push test (:data:`PUSH_BOUNDS`: ours must fall at the same value),
    each with the thesis's words and time-domain evidence (``walked``: the table's
    :func:`walks`, ``drawn``: their plots, :func:`draw_walks`). ``mechanism``: the test or
    study that measures why a claim differs, for every claim of this model."""
    if bounds.empty:
        return [Claim(title, "Table 2.2", "no configuration is stable", False, "everything fails")]
    plot = {p.stem: p for p in drawn}
    mech = {w["label"]: plot[name] for name, w in walked.items() if w["label"] is not None}
    plots = [plot[name] for name, w in walked.items() if w["label"] is None]
    inside = inside_thesis_box(df)
    n_in, n_fail = int(inside.sum()), int((inside & ~df.stable.astype(bool)).sum())
    per_bound = "; ".join(
        f"{LABEL[k]}: {ORIGIN[k][0]}, our push test alone gives {_shown(k, bounds.box[k])}"
        for k in SET_BOUNDS
    )
    suffix = title.removeprefix("Table 2.2")
    set_claim = TABLE_2_2.judge(
        {"inside": n_in, "failing_inside": n_fail},
        f"Inside the thesis's box: {n_in - n_fail}/{n_in} gaits survive every push. Per bound "
        f"({per_bound}). Plot: the least-margin gait inside the derived box.",
        tuple(images) + tuple(plots),
        figure=TABLE_2_2.figure + suffix,
    )
    claims = [set_claim]
    for key, spec in PUSH_BOUND_SPECS.items():
        column, side = BOUND_OF[key]
        limit = _limit(bounds, key)
        facts = {
            "box": bounds.box,
            "shown": _shown(key, bounds.box[key]),
            "at_edge": limit is None,
            "limit": limit,
        }
        evidence = [p for label, p in mech.items() if label == f"{column} ({side})"]
        ours = (
            f"Our largest all-stable box: {LABEL[key].split()[0]} {_shown(key, bounds.box[key])} "
            f"(thesis {_shown(key, THESIS_TABLE[key])}); "
            + (
                "nothing in the grid fails beyond it."
                if limit is None
                else f"config {limit}, just beyond it, fails (plot)."
            )
        )
        claims.append(spec.judge(facts, ours, tuple(evidence), figure=spec.figure + suffix))
    return [dataclasses.replace(c, mechanism=mechanism) for c in claims] if mechanism else claims
