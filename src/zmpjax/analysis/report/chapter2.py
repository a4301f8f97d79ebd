"""Report part "Thesis chapter 2: the cart-on-table walker" (thesis §2, Fig. 2.2–2.9, Table 2.2).

Declared as data (:data:`PART`, a :class:`.pipeline.Part`), so the report's runner plans
its sweeps with every other part's, then builds it:

* sweeps (:data:`SWEEPS`, files of the tier's folder ``sweeps/``, ``sweeps/quick/`` or
  ``sweeps/tiny/``): the chapter's grids with the default model and, for Fig. 2.6b, 2.8
  and Table 2.2, the same grids with ``configs/thesis_match.yaml`` as base config (the
  thesis-matching variant, ``*_thesis_match.yaml``);
* measures: the record runs of Fig. 2.2–2.4 (:mod:`.single_support`), the walks of
  Fig. 2.6a and 2.9 (:func:`walks`, ``cart_walking`` in record mode), the facts of each
  dataset's claims (:func:`findings`, :mod:`.chapter2_claims`), each model's Table 2.2
  box and the walks that show its bounds (:func:`tables`, :mod:`.table_2_2`);
* figures (:data:`FIGURES`, one entry each), and :func:`write`, which judges every claim
  with the figures that show it and writes the two Table 2.2's.
"""

from __future__ import annotations

from pathlib import Path

from zmpjax.analysis.bounds import derive_bounds
from zmpjax.analysis.bounds_table import format_table
from zmpjax.analysis.maps import plot_map
from zmpjax.analysis.report.chapter2_claims import (  # noqa: F401 (the specs and measures: tests)
    FIG_2_5A,
    FIG_2_5B,
    FIG_2_6B,
    FIG_2_7,
    FIG_2_8_BAND,
    FIG_2_8_CRITICAL,
    FIG_2_9,
    MECHANISM_STANDARD_TUNING,
    READ,
    measure_fig_2_6b,
    measure_fig_2_7,
    measure_fig_2_8_band,
)
from zmpjax.analysis.report.claims import Section
from zmpjax.analysis.report.pipeline import Part
from zmpjax.analysis.report.single_support import (
    FIG_2_2,
    claim_fig_2_2,
    single_support,
    single_support_figure,
)
from zmpjax.analysis.report.sweeps import THESIS_MATCH
from zmpjax.analysis.report.table_2_2 import (
    PUSH_BOUND_SPECS,
    TABLE_2_2,
    draw_walks,
    table_claims,
)
from zmpjax.analysis.report.table_2_2 import walks as table_walks
from zmpjax.analysis.walking_figures import (
    FIG_2_6A,
    FIG_2_9_WALKS,
    draw_fig_2_6a,
    draw_walking,
    recorded_walk,
)
from zmpjax.config import load_config

TITLE = "Thesis chapter 2: the cart-on-table walker"
HEADER = (
    "Default model: Kajita's standard preview tuning (T 5 ms, R 1e-6, 1.6 s), LQR basin relative "
    "to the current RoT, impulse 0.99 × the worst single-support push (docs/modelling.md). The "
    "thesis-matching variant changes one value, preview_R 3e-3 (configs/thesis_match.yaml, "
    "docs/thesis_match.md); its sections follow the default's."
)
VARIANT = "_thesis_match"  # the thesis-matching variant's datasets and sweep files
DATASETS = ("fig_2_5", "fig_2_6b", "fig_2_7", "fig_2_8", "fig_2_9", "table_2_2")
VARIANT_DATASETS = ("fig_2_6b", "fig_2_8", "table_2_2")
SWEEPS = {  # dataset -> sweep file stem (sweeps/{,quick/,tiny/}<stem>.yaml)
    **{name: name for name in DATASETS},
    **{name + VARIANT: name + VARIANT for name in VARIANT_DATASETS},
}
MODELS = {"default": "", "thesis_match": VARIANT}  # Table 2.2's tag -> its datasets' suffix
MAP_AXES = {  # dataset -> (x, y, panel) of its stability map
    "fig_2_6b": ("double_support", "lqr_margin", None),
    "fig_2_7": ("step_time", "step_size", "com_height"),
    "fig_2_8": ("double_support", "step_time", "com_height"),
    "table_2_2": ("step_time", "step_size", "com_height"),
}
VARIANT_CLAIMS = ("fig_2_6b", "fig_2_8")  # the variant's dataset claims (Table 2.2's: tables)
VARIANT_MAPS = ("fig_2_8", "table_2_2")
VARIANT_NOTE = "thesis-matching variant: preview_R 3e-3"


def walks(data, build) -> dict:
    """Measure: Fig. 2.6a's walk (``fig_2_6a``) and Fig. 2.9's two (``fig_2_9``: {figure
    name: (title, record)}), each (values, record) of ``cart_walking`` in record mode."""
    return dict(
        fig_2_6a=recorded_walk(FIG_2_6A),
        fig_2_9={
            name: (title, recorded_walk(config)) for name, (title, config) in FIG_2_9_WALKS.items()
        },
    )


def findings(data, build) -> dict:
    """Measure: every dataset claim as a finding (spec, facts, text; :data:`.chapter2_claims.READ`),
    by dataset: the default model's, and the thesis-matching variant's of Fig. 2.6b and 2.8."""
    return dict(
        findings={
            **{name: read(data[name]) for name, read in READ.items()},
            **{name + VARIANT: READ[name](data[name + VARIANT]) for name in VARIANT_CLAIMS},
        }
    )


def tables(data, build) -> dict:
    """Measure: each model's Table 2.2 box (``bounds``: {tag: Bounds}) and the walks that show
    its bounds (``walks``: {tag: :func:`.table_2_2.walks`}), in record mode."""
    base = {"default": {}, "thesis_match": load_config(THESIS_MATCH)}
    bounds, shown = {}, {}
    for tag, suffix in MODELS.items():
        df = data["table_2_2" + suffix]
        bounds[tag] = derive_bounds(df)
        shown[tag] = table_walks(df, bounds[tag], tag, base[tag])
    return dict(bounds=bounds, walks=shown)


def fig_2_6a_figure(data, facts, figs: Path) -> list[Path]:
    """Fig. 2.6a: desired vs planned ZMP and the CoM reference of its walk."""
    return draw_fig_2_6a(figs, *facts["fig_2_6a"])


def fig_2_9_figure(data, facts, figs: Path) -> list[Path]:
    """Fig. 2.9a/b: every pushed run of the walk with and without the acceleration and
    stopping steps."""
    return [
        path
        for name, (title, record) in facts["fig_2_9"].items()
        for path in draw_walking(figs, name, title, *record)[0]
    ]


def _map(name: str, suffix: str = "", note: str | None = None):
    """The figure: the stability map of dataset ``name + suffix`` (:data:`MAP_AXES`)."""
    x, y, panel = MAP_AXES[name]

    def figure(data, facts, figs: Path) -> list[Path]:
        extra = {"note": note} if note else {}
        df = data[name + suffix]
        return plot_map(
            df, x=x, y=y, panel=panel, out_dir=figs, name=f"{name}_map{suffix}", **extra
        )

    return figure


def _table_walks(tag: str):
    """The figure: the time-domain plots that show model ``tag``'s Table 2.2 bounds."""

    def figure(data, facts, figs: Path) -> list[Path]:
        return draw_walks(facts["walks"][tag], figs)

    return figure


FIGURES = {
    "single_support": single_support_figure,
    "fig_2_6a": fig_2_6a_figure,
    "fig_2_9": fig_2_9_figure,
    **{f"{name}_map": _map(name) for name in MAP_AXES},
    "table_2_2_walks": _table_walks("default"),
    **{f"{name}_map{VARIANT}": _map(name, VARIANT, VARIANT_NOTE) for name in VARIANT_MAPS},
    f"table_2_2_walks{VARIANT}": _table_walks("thesis_match"),
}


def write(data, facts, images, build) -> Section:
    """Judge every claim on the measured facts with the figures that show it; write
    ``OUT/table_2_2.md`` and ``OUT/table_2_2_thesis_match.md``."""
    found, bounds, shown = facts["findings"], facts["bounds"], facts["walks"]

    def judged(name: str, pictures) -> list:
        pictures = tuple(pictures)
        return [spec.judge(f, ours, pictures) for spec, f, ours in found[name]]

    def maps(name: str, suffix: str = "") -> tuple[Path, ...]:
        return tuple(images[f"{name}_map{suffix}"])

    single = images["single_support"]
    claims = [
        *judged("fig_2_5", (p for p in single if "fig_2_5" in p.name)),
        claim_fig_2_2(facts["fig_2_2"], tuple(p for p in single if "fig_2_5" not in p.name)),
        *judged("fig_2_6b", (*images["fig_2_6a"], *maps("fig_2_6b"))),
        *judged("fig_2_7", maps("fig_2_7")),
        *judged("fig_2_8", maps("fig_2_8")),
        *judged("fig_2_9", images["fig_2_9"]),
    ]
    table = format_table(bounds["default"], thesis=True)
    (build.out / "table_2_2.md").write_text(table)
    claims += table_claims(
        "Table 2.2",
        data["table_2_2"],
        bounds["default"],
        shown["default"],
        images["table_2_2_walks"],
        maps("table_2_2"),
        mechanism=MECHANISM_STANDARD_TUNING,
    )
    v_table = format_table(bounds["thesis_match"], thesis=True)
    (build.out / "table_2_2_thesis_match.md").write_text(v_table)
    claims += [
        c.renamed(c.figure + " — thesis-matching variant")
        for c in [
            *judged("fig_2_6b" + VARIANT, ()),
            *judged("fig_2_8" + VARIANT, (*maps("fig_2_8"), *maps("fig_2_8", VARIANT))),
        ]
    ]
    claims += table_claims(
        "Table 2.2 — thesis-matching variant",
        data["table_2_2" + VARIANT],
        bounds["thesis_match"],
        shown["thesis_match"],
        images["table_2_2_walks" + VARIANT],
        (*maps("table_2_2"), *maps("table_2_2", VARIANT)),
        # open: why the thesis-matching model survives 0.5 m steps at z_c 0.9 m is not measured
    )
    tables = {
        "Table 2.2, default model (derived from the table_2_2 sweep)": table,
        "Table 2.2, thesis-matching variant (preview_R 3e-3)": v_table,
    }
    return Section(TITLE, claims, tables)


PART = Part(
    name="chapter2",
    sweeps=SWEEPS,
    measures=(single_support, walks, findings, tables),
    figures=FIGURES,
    claims=(
        FIG_2_2,
        FIG_2_5A,
        FIG_2_5B,
        FIG_2_6B,
        FIG_2_7,
        *FIG_2_8_CRITICAL,
        FIG_2_8_BAND,
        FIG_2_9,
        TABLE_2_2,
        *PUSH_BOUND_SPECS.values(),
    ),
    write=write,
)
section = PART.section
