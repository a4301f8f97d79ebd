"""The Table 2.2 claim: the stable box derived from a sweep against the thesis's bounds.

:data:`TABLE_2_2` holds the thesis's bounds as thresholds; a derived bound
agrees when it equals the thesis's to 1e-6 (relative). For a bound set by
failures the unstable configuration just beyond it is plotted in the time
domain; a bound at the grid edge is shown by the least-margin configuration
inside the box.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from zmpjax.analysis.report.claims import Claim, ClaimSpec, Facts, Thresholds
from zmpjax.analysis.walking_figures import plot_walking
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
MECHANISM_THESIS_MATCH = (
    "with preview_R 3e-3 the reference's capture point lags the stance foot at the end "
    "of short transfers, so a push of 0.99 × the single-support limit against the lag leaves the "
    "capture point behind the RoT (docs/thesis_match.md)"
)


def differing(box: Facts, t: Thresholds = THESIS_TABLE) -> list[str]:
    """The bounds of ``box`` (same keys as :data:`THESIS_TABLE`) that differ from the thesis's."""
    return [k for k, v in t.items() if abs(box[k] - v) > REL_TOL * max(1.0, abs(v))]


TABLE_2_2 = ClaimSpec(
    "Table 2.2",
    "z_c 0.5–0.9 m, speed ≤ 2.5 km/h, step ≤ 0.45 m, step time ≥ 0.5 s, double support 40–80 %.",
    thresholds=THESIS_TABLE,
    check=lambda f, t: not differing(f["box"], t),
    why=lambda f: (
        f"{', '.join(differing(f['box']))} differ"
        + (
            f"; {', '.join(f['at_edge'])} lie at the grid edge: the model survives the worst "
            "single-support push beyond the thesis's bound"
            if f["at_edge"]
            else ""
        )
    ),
    mechanism=(
        "the time-domain plots of this section (the least-margin configuration inside the box "
        "survives every push) and "
        "tests/test_basins.py::test_max_single_support_impulse_closed_form_and_simulation (the "
        "single-support bound, closed form)"
    ),
)


def config_of(df: pd.DataFrame, config_id: int, base: dict) -> dict:
    """cart_walking parameters of one dataset row (over the base config's values)."""
    params = set(get_scenario("cart_walking").param_names)
    row = df[df.config_id == config_id].iloc[0]
    return {
        **base,
        **{k: getattr(row[k], "item", lambda v=row[k]: v)() for k in df.columns if k in params},
    }


def mechanism_plots(
    df: pd.DataFrame, bounds, figs: Path, tag: str, config_values: dict
) -> list[tuple[str, Path]]:
    """Time-domain plot of the unstable configuration just beyond each bound (Bound.*_limit)."""
    out = []
    for key, b in bounds.bounds.items():
        for side, cid in (("lower", b.lower_limit), ("upper", b.upper_limit)):
            if cid is None:
                continue
            values = config_of(df, cid, config_values)
            name = f"{tag}_{key}_{side}_cfg{cid}"
            paths, _ = plot_walking(
                figs, name, f"Beyond the {side} bound on {key}: config {cid}", **values
            )
            out.append((f"{key} ({side})", paths[0]))
    return out


def _at_edge(bounds, keys) -> list[str]:
    """The bounds among ``keys`` with no failing configuration beyond them in the grid."""

    def limit(key):
        column, side = BOUND_OF[key]
        return getattr(bounds.bounds[column], f"{side}_limit")

    return [k for k in keys if limit(k) is None]


def table_claim(title, df, bounds, figs, tag, config_values, images, mechanism: str = "") -> Claim:
    """Table 2.2 verdict: bounds vs the thesis's (:data:`TABLE_2_2`), with time-domain evidence."""
    if bounds.empty:
        return Claim(
            title,
            "Table 2.2",
            "no configuration is stable",
            False,
            "everything fails",
            tuple(images),
        )
    lines = []
    for key, thesis_value in THESIS_TABLE.items():
        scale = 3.6 if key == "v_max" else (100 if key.startswith("f_") else 1)
        lines.append(f"{key} {bounds.box[key] * scale:.3g} (thesis {thesis_value * scale:.3g})")
    mech = mechanism_plots(df, bounds, figs, f"mechanism_{tag}", config_values)
    plots = [p for _, p in mech]
    if bounds.least_margin is not None:
        cid = bounds.least_margin["config_id"]
        values = config_of(df, cid, config_values)
        paths, _ = plot_walking(
            figs,
            f"least_margin_{tag}_cfg{cid}",
            f"Least-margin configuration inside the box (config {cid})",
            **values,
        )
        plots.append(paths[0])
    by_failure = ", ".join(label for label, _ in mech) or "none"
    facts = dict(box=bounds.box, at_edge=_at_edge(bounds, differing(bounds.box)))
    ours = (
        "; ".join(lines)
        + f". Bounds set by failures: {by_failure} (plots: the unstable configuration just beyond "
        "each). "
        + (
            f"Bounds at the grid edge, where nothing in the grid fails: {', '.join(facts['at_edge'])}"
            " (plot: the least-margin configuration inside the box survives every push). "
            if facts["at_edge"]
            else ""
        )
        + (f"Mechanism: {mechanism}." if mechanism else "")
    )
    return TABLE_2_2.judge(facts, ours, tuple(images) + tuple(plots), figure=title)
