"""``zmpjax reproduce``: every chapter-2 sweep, figure and table into one report.

Runs the sweeps of ``sweeps/`` (``sweeps/quick/`` with ``--quick``) into
``OUT/data/<name>`` (resumable: a re-run skips finished chunks), draws the
figures from the datasets (never re-simulating for a map) and writes
``OUT/report.md`` and a self-contained ``OUT/report.html`` (images embedded)
that put the thesis's statement next to ours, with a verdict line each that is
computed from the data.
"""

from __future__ import annotations

import base64
import html
import importlib
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from zmpjax._version import __version__
from zmpjax.scenarios import get_scenario
from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load

SWEEPS = ("fig_2_5", "fig_2_6b", "fig_2_7", "fig_2_8", "fig_2_9", "table_2_2")
VARIANT_SWEEPS = ("fig_2_6b", "fig_2_8", "table_2_2")  # rerun with the thesis-matching config
THESIS_MATCH = Path(__file__).resolve().parents[2] / "configs" / "thesis_match.yaml"
MAP_AXES = {  # dataset -> (x, y, panel) of its stability map
    "fig_2_6b": ("double_support", "lqr_margin", None),
    "fig_2_7": ("step_time", "step_size", "com_height"),
    "fig_2_8": ("double_support", "step_time", "com_height"),
    "table_2_2": ("step_time", "step_size", "com_height"),
}


# Sections beyond chapter 2, one module each, imported lazily. A module exposes
# ``section(out: Path, *, quick: bool, quiet: bool, tiny: bool = False) -> Section``;
# ``tiny`` is for tests (seconds, not minutes). Their order is the report's order.
SECTIONS: tuple[str, ...] = (
    "zmpjax.analysis.reproduce_chapter3",
    "zmpjax.analysis.reproduce_pose",
    "zmpjax.analysis.reproduce_predictive",
    "zmpjax.analysis.reproduce_frontal",
)


def sweep_dir(quick: bool) -> Path:
    """The folder of the chapter-2 sweep files (repository checkout or installed data)."""
    root = Path(__file__).resolve().parents[2] / "sweeps"
    return root / "quick" if quick else root


@dataclass
class Claim:
    """One thesis statement, our measured counterpart and the verdict."""

    figure: str
    thesis: str
    ours: str
    agrees: bool
    why: str = ""
    images: tuple[Path, ...] = ()

    @property
    def verdict(self) -> str:
        return "agrees" if self.agrees else f"differs: {self.why}"


@dataclass
class Section:
    """A part of the report: a heading, its claims and its tables (title -> markdown)."""

    title: str
    claims: list[Claim]
    tables: dict[str, str] = field(default_factory=dict)
    intro: str = ""


def run_sections(
    out: Path, names, *, quick: bool, quiet: bool, tiny: bool = False
) -> list[Section]:
    """Import and run the named section modules (see :data:`SECTIONS`)."""
    return [
        importlib.import_module(name).section(out, quick=quick, quiet=quiet, tiny=tiny)
        for name in names
    ]


def _frac(mask: pd.Series) -> str:
    return f"{int(mask.sum())}/{len(mask)}"


def claims_fig_2_5(df: pd.DataFrame, images) -> list[Claim]:
    by_z = df[np.isclose(df.support_polygon, 0.25)].sort_values("com_height")
    if by_z.empty:
        by_z = df.groupby("com_height", as_index=False).max_impulse.mean()
    dec = bool(np.all(np.diff(by_z.max_impulse.to_numpy()) < 0))
    by_sp = df.groupby("support_polygon").max_impulse.mean()
    inc = bool(np.all(np.diff(by_sp.to_numpy()) > 0))
    err = float(df.sim_rel_error.max())
    return [
        Claim(
            "Fig. 2.5a",
            "Lower CoM heights give higher robustness.",
            f"p_max falls monotonically with z_c: {by_z.max_impulse.iloc[0]:.1f} kg m/s at "
            f"{by_z.com_height.iloc[0]:.2f} m to {by_z.max_impulse.iloc[-1]:.1f} kg m/s at "
            f"{by_z.com_height.iloc[-1]:.2f} m; simulation within {err:.2%} of the closed form.",
            dec and err < 0.01,
            "not monotone or simulation disagrees",
            images,
        ),
        Claim(
            "Fig. 2.5b",
            "A larger support polygon increases the robustness.",
            f"p_max rises monotonically with the support polygon ({by_sp.iloc[0]:.1f} → {by_sp.iloc[-1]:.1f} kg m/s).",
            inc,
            "not monotone",
            images,
        ),
    ]


def claims_fig_2_6b(df: pd.DataFrame, images) -> list[Claim]:
    at20 = df[np.isclose(df.lqr_margin, 0.2)]
    stable_ds = sorted(np.round(at20[at20.stable].double_support, 3).tolist())
    need = df[df.stable].groupby("double_support").lqr_margin.min()
    threshold_ok = bool(at20[at20.double_support >= 0.3 - 1e-9].stable.all()) and bool(
        (~at20[at20.double_support < 0.3 - 1e-9].stable).all()
    )
    at0 = df[np.isclose(df.lqr_margin, 0.0)].set_index("double_support").stable
    margin_needed = bool(
        ((~at0) & at20.set_index("double_support").stable.reindex(at0.index)).any()
    )
    why = []
    if not threshold_ok:
        why.append(
            f"at margin 0.2 the stable double-support fractions are {stable_ds}, not exactly f_DS ≥ 0.3"
        )
    if not margin_needed:
        why.append(
            "no LQR margin is needed: wherever margin 0.2 is stable, margin 0 is too (the region basin already measures from the planned ZMP)"
        )
    return [
        Claim(
            "Fig. 2.6b",
            "A reduction of the trusted region by 20 % leads to stable walking for f_DS ≥ 30 % (and not below); "
            "the margin is needed because of the reference's ZMP overshoot (~20 % at f_DS 0.3).",
            f"At lqr_margin 0.2 stable for f_DS in {stable_ds}; smallest stable margin per f_DS: "
            f"{dict(zip(np.round(need.index, 3).tolist(), np.round(need.to_numpy(), 2).tolist()))}; "
            f"max planned-ZMP overshoot {df.planned_zmp_error.max():.1%} of the RoT half-width.",
            threshold_ok and margin_needed,
            "; ".join(why),
            images,
        )
    ]


def claims_fig_2_7(df: pd.DataFrame, images) -> list[Claim]:
    speed = df.step_size / df.step_time * 3.6
    box = (df.step_time >= 0.5 - 1e-9) & (speed <= 2.5 + 1e-9)
    inside = df[box]
    high = df[
        (df.com_height >= 0.9 - 1e-9)
        & (speed <= 3.25 + 1e-9)
        & (df.step_size <= 0.45 + 1e-9)
        & (df.step_time >= 0.5 - 1e-9)
    ]
    outside_unstable = int((~df[~box].stable).sum())
    return [
        Claim(
            "Fig. 2.7",
            "With step time ≥ 0.5 s and speed ≤ 2.5 km/h every configuration is stable (f_DS 50 %); "
            "at z_c 0.9 m up to 3.25 km/h if d_S ≤ 0.45 m; beyond that, instabilities.",
            f"Stable inside the 2.5 km/h box: {_frac(inside.stable)}; at 0.9 m within 3.25 km/h, d_S ≤ 0.45 m: "
            f"{_frac(high.stable)}; unstable outside the box: {outside_unstable}/{int((~box).sum())}.",
            bool(inside.stable.all() and high.stable.all() and outside_unstable > 0),
            "the bounds hold, but the default model is stable beyond them too (no instability outside the box)"
            if inside.stable.all() and high.stable.all()
            else "configurations inside the thesis's box fail",
            images,
        )
    ]


def claims_fig_2_8(df: pd.DataFrame, images) -> list[Claim]:
    out = []
    for z, f_crit in ((0.5, 0.3), (0.9, 0.2)):
        sub = df[np.isclose(df.com_height, z)]
        crit = sub[np.isclose(sub.double_support, f_crit)]
        out.append(
            Claim(
                f"Fig. 2.8 (z_c {z} m)",
                f"{f_crit:.0%} double support leads to unstable walking at z_c {z} m.",
                f"Unstable at f_DS {f_crit:.0%}: {_frac(~crit.stable)} configurations; "
                f"unstable over all f_DS: {_frac(~sub.stable)}.",
                bool((~crit.stable).any()),
                "the textbook model survives the worst single-support push at this double support",
                images,
            )
        )
    band = (df.double_support >= 0.4 - 1e-9) & (df.double_support <= 0.8 + 1e-9)
    # the thesis's statement holds inside its own domain, step time >= 0.5 s (Table 2.2)
    mid = df[band & (df.step_time >= 0.5 - 1e-9)]
    short = df[band & (df.step_time < 0.5 - 1e-9)]
    extra = (
        f"; at step times below 0.5 s (outside Table 2.2): unstable {_frac(~short.stable)}"
        if len(short)
        else ""
    )
    out.append(
        Claim(
            "Fig. 2.8 (40–80 %)",
            "Stable for all CoM heights for double support 40–80 % (step time ≥ 0.5 s, Table 2.2).",
            f"Stable with f_DS in [0.4, 0.8] and T_S ≥ 0.5 s: {_frac(mid.stable)}{extra}.",
            bool(mid.stable.all()),
            "failures inside 40–80 %",
            images,
        )
    )
    return out


def claims_fig_2_9(df: pd.DataFrame, images) -> list[Claim]:
    fig = df[np.isclose(df.step_time, 1.0)] if np.isclose(df.step_time, 1.0).any() else df
    with_steps = fig[fig.accel_step_time > 0]
    without = fig[fig.accel_step_time == 0]
    others = df[(df.accel_step_time == 0) & ~np.isclose(df.step_time, 1.0)]
    trend = (
        "; without them at other step times: unstable at T_S "
        f"{sorted(np.round(others[~others.stable].step_time, 2).tolist())}, stable at "
        f"{sorted(np.round(others[others.stable].step_time, 2).tolist())}"
        if len(others)
        else ""
    )
    return [
        Claim(
            "Fig. 2.9",
            "With the acceleration and stopping steps the configuration (z_c 0.5 m, f_DS 50 %, d_S 0.3 m, "
            "T_S 1 s) is stable; without them it is unstable at start and end.",
            f"T_S 1 s with: stable {_frac(with_steps.stable)}; without: unstable {_frac(~without.stable)}, first "
            f"failure at t = {without.first_failure_time.min():.2f} s{trend}.",
            bool(with_steps.stable.all() and (~without.stable).all()),
            "see the time-domain plots",
            images,
        )
    ]


def variant_sweep(source: Path, config: Path, folder: Path, suffix: str = "_thesis_match") -> Path:
    """A copy of a sweep file with another base config (and name), written into folder."""
    import yaml

    spec = yaml.safe_load(source.read_text())
    spec["config"] = str(config.resolve())
    spec["name"] = spec["name"] + suffix
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / source.name
    target.write_text(
        f"# {source.name} with base config {config.name} (written by zmpjax reproduce)\n"
        + yaml.safe_dump(spec, sort_keys=False)
    )
    return target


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
    from zmpjax.analysis.walking_figures import plot_walking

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


THESIS_TABLE = {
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


def table_claim(title, df, bounds, figs, tag, config_values, images, mechanism: str = "") -> Claim:
    """Table 2.2 verdict: bounds vs the thesis, with time-domain evidence.

    Every bound is compared with the thesis's; for a bound set by failures the
    unstable configuration just beyond it is plotted (its failing push in
    red); a bound at the grid edge means nothing in the grid fails beyond the
    thesis's value, shown by the least-margin configuration inside the box.
    """
    from zmpjax.analysis.walking_figures import plot_walking

    if bounds.empty:
        return Claim(
            title,
            "Table 2.2",
            "no configuration is stable",
            False,
            "everything fails",
            tuple(images),
        )
    lines, differs, plots = [], [], []
    for key, thesis_value in THESIS_TABLE.items():
        ours = bounds.box[key]
        scale = 3.6 if key == "v_max" else (100 if key.startswith("f_") else 1)
        same = abs(ours - thesis_value) <= 1e-6 * max(1.0, abs(thesis_value))
        lines.append(f"{key} {ours * scale:.3g} (thesis {thesis_value * scale:.3g})")
        if not same:
            differs.append(key)
    mech = mechanism_plots(df, bounds, figs, f"mechanism_{tag}", config_values)
    plots += [p for _, p in mech]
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
    at_edge = [
        k
        for k in differs
        if (BOUND_OF[k][1] == "upper" and bounds.bounds[BOUND_OF[k][0]].upper_limit is None)
        or (BOUND_OF[k][1] == "lower" and bounds.bounds[BOUND_OF[k][0]].lower_limit is None)
    ]
    ours = (
        "; ".join(lines)
        + f". Bounds set by failures: {by_failure} (plots: the unstable configuration just beyond each). "
        + (
            f"Bounds at the grid edge, where nothing in the grid fails: {', '.join(at_edge)} (plot: the least-margin configuration inside the box survives every push). "
            if at_edge
            else ""
        )
        + (f"Mechanism: {mechanism}." if mechanism else "")
    )
    why = f"{', '.join(differs)} differ" + (
        f"; {', '.join(at_edge)} lie at the grid edge: the model survives the worst single-support push beyond the thesis's bound"
        if at_edge
        else ""
    )
    return Claim(
        title,
        "z_c 0.5–0.9 m, speed ≤ 2.5 km/h, step ≤ 0.45 m, step time ≥ 0.5 s, double support 40–80 %.",
        ours,
        not differs,
        why,
        tuple(images) + tuple(plots),
    )


def markdown(df: pd.DataFrame) -> str:
    """A DataFrame as a markdown table (index first)."""
    df = df.reset_index()
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    rule = "|" + "---|" * len(df.columns)
    rows = [
        "| " + " | ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in r) + " |"
        for r in df.itertuples(index=False)
    ]
    return "\n".join([head, rule, *rows])


def _images_markdown(paths, out: Path) -> str:
    return "\n".join(f"![{p.stem}]({p.relative_to(out)})" for p in paths if p.suffix == ".png")


def write_report(
    out: Path,
    claims: list[Claim],
    tables: dict[str, str],
    header: str,
    sections: list[Section] = (),
) -> tuple[Path, Path]:
    parts = [Section("Thesis chapter 2: the cart-on-table walker", claims, tables), *sections]
    md = [f"# zmpjax reproduction report\n\n{header}\n"]
    for part in parts:
        md.append(f"# {part.title}\n" + (f"\n{part.intro}\n" if part.intro else ""))
        for c in part.claims:
            md.append(
                f"## {c.figure}\n\n| | |\n|---|---|\n| thesis | {c.thesis} |\n| zmpjax | {c.ours} |\n\n**Verdict: {c.verdict}**\n"
            )
            if c.images:
                md.append(_images_markdown(c.images, out) + "\n")
        for title, table in part.tables.items():
            md.append(f"## {title}\n\n{table}\n")
    text = "\n".join(md)
    md_path = out / "report.md"
    md_path.write_text(text)

    def img(p: Path) -> str:
        data = base64.b64encode(p.read_bytes()).decode()
        return f'<img alt="{html.escape(p.stem)}" style="max-width:100%" src="data:image/png;base64,{data}"/>'

    body = [f"<h1>zmpjax reproduction report</h1><p>{html.escape(header)}</p>"]
    for part in parts:
        body.append(f"<h1>{html.escape(part.title)}</h1>")
        if part.intro:
            body.append(f"<p>{html.escape(part.intro)}</p>")
        for c in part.claims:
            body.append(
                f"<h2>{html.escape(c.figure)}</h2><table border=1 cellpadding=4><tr><th>thesis</th><td>{html.escape(c.thesis)}</td></tr>"
                f"<tr><th>zmpjax</th><td>{html.escape(c.ours)}</td></tr></table><p><b>Verdict: {html.escape(c.verdict)}</b></p>"
                + "".join(img(p) for p in c.images if p.suffix == ".png")
            )
        for title, table in part.tables.items():
            body.append(f"<h2>{html.escape(title)}</h2><pre>{html.escape(table)}</pre>")
    html_path = out / "report.html"
    html_path.write_text(
        "<!doctype html><meta charset=utf-8><title>zmpjax report</title>" + "".join(body)
    )
    return md_path, html_path


def reproduce(
    out: str | Path = "results/reproduce",
    quick: bool = False,
    quiet: bool = True,
    sweeps: str | Path | None = None,
    sections=None,
) -> Path:
    """Run every chapter-2 sweep, figure and table into ``out``; return the report path.

    ``sweeps``: a folder holding the sweep files named in :data:`SWEEPS`
    (default ``sweeps/`` or ``sweeps/quick/``). ``sections``: the modules of the
    later parts of the report (default :data:`SECTIONS`, all of them).
    """
    folder_of_sweeps = Path(sweeps) if sweeps is not None else sweep_dir(quick)
    from zmpjax.analysis.bounds import derive_bounds
    from zmpjax.analysis.bounds_table import format_table
    from zmpjax.analysis.cart_figures import single_support_figures
    from zmpjax.analysis.maps import plot_map
    from zmpjax.analysis.walking_figures import fig_2_6a, fig_2_9

    out = Path(out)
    figs = out / "figures"
    t0 = time.perf_counter()
    data: dict[str, pd.DataFrame] = {}
    for name in SWEEPS:
        folder = run_sweep(folder_of_sweeps / f"{name}.yaml", out / "data" / name, quiet=quiet)
        data[name] = load(folder)
    sweep_seconds = time.perf_counter() - t0

    single = single_support_figures(figs)
    ref = fig_2_6a(figs)
    pushes = fig_2_9(figs)
    maps = {
        name: plot_map(data[name], x=x, y=y, panel=panel, out_dir=figs, name=f"{name}_map")
        for name, (x, y, panel) in MAP_AXES.items()
    }
    claims = [
        *claims_fig_2_5(data["fig_2_5"], tuple(p for p in single if "fig_2_5" in p.name)),
        Claim(
            "Fig. 2.2–2.4",
            "Basins of attraction of LQR, ZMP-limit force and the combined controller; impulse responses "
            "to 0.2 m/s (LQR) and 0.33 m/s (ZMP limit, combined).",
            "Drawn from the closed-form and explicit polar "
            "basins, each checked against brute-force simulation in tests/test_basins.py.",
            True,
            "",
            tuple(p for p in single if "fig_2_5" not in p.name),
        ),
        *claims_fig_2_6b(data["fig_2_6b"], tuple(ref) + tuple(maps["fig_2_6b"])),
        *claims_fig_2_7(data["fig_2_7"], tuple(maps["fig_2_7"])),
        *claims_fig_2_8(data["fig_2_8"], tuple(maps["fig_2_8"])),
        *claims_fig_2_9(data["fig_2_9"], tuple(pushes)),
    ]
    bounds = derive_bounds(data["table_2_2"])
    table = format_table(bounds, thesis=True)
    (out / "table_2_2.md").write_text(table)
    claims.append(
        table_claim("Table 2.2", data["table_2_2"], bounds, figs, "default", {}, maps["table_2_2"])
    )

    # the thesis-matching variant (docs/thesis_match.md): same sweeps, one config file away
    from zmpjax.config import load_config

    variant: dict[str, pd.DataFrame] = {}
    for name in VARIANT_SWEEPS:
        path = variant_sweep(
            folder_of_sweeps / f"{name}.yaml", THESIS_MATCH, out / "sweeps_thesis_match"
        )
        variant[name] = load(run_sweep(path, out / "data" / f"{name}_thesis_match", quiet=quiet))
    v_maps = {
        name: plot_map(
            variant[name],
            x=MAP_AXES[name][0],
            y=MAP_AXES[name][1],
            panel=MAP_AXES[name][2],
            out_dir=figs,
            name=f"{name}_map_thesis_match",
            note="thesis-matching variant: preview_R 3e-3",
        )
        for name in ("fig_2_8", "table_2_2")
    }
    v_bounds = derive_bounds(variant["table_2_2"])
    v_table = format_table(v_bounds, thesis=True)
    (out / "table_2_2_thesis_match.md").write_text(v_table)
    v_claims = [
        Claim(c.figure + " — thesis-matching variant", c.thesis, c.ours, c.agrees, c.why, c.images)
        for c in [
            *claims_fig_2_6b(variant["fig_2_6b"], ()),
            *claims_fig_2_8(variant["fig_2_8"], tuple(maps["fig_2_8"]) + tuple(v_maps["fig_2_8"])),
        ]
    ]
    v_claims.append(
        table_claim(
            "Table 2.2 — thesis-matching variant",
            variant["table_2_2"],
            v_bounds,
            figs,
            "thesis_match",
            load_config(THESIS_MATCH),
            tuple(maps["table_2_2"]) + tuple(v_maps["table_2_2"]),
            mechanism="with preview_R 3e-3 the reference's capture point lags the stance foot at the end "
            "of short transfers, so a push of 0.99 × the single-support limit against the lag leaves the "
            "capture point behind the RoT (docs/thesis_match.md)",
        )
    )
    claims += v_claims
    header = (
        f"{'Quick (coarse grids)' if quick else 'Full'} run, zmpjax {__version__}; total "
        f"{time.perf_counter() - t0:.0f} s (sweeps {sweep_seconds:.0f} s). Default model: Kajita's standard preview "
        "tuning (T 5 ms, R 1e-6, 1.6 s), LQR basin relative to the current RoT, impulse 0.99 × the worst "
        "single-support push (docs/modelling.md). The thesis-matching variant changes one value, "
        "preview_R 3e-3 (configs/thesis_match.yaml, docs/thesis_match.md); its sections follow the default's."
    )
    tables = {
        "Table 2.2, default model (derived from the table_2_2 sweep)": table,
        "Table 2.2, thesis-matching variant (preview_R 3e-3)": v_table,
    }
    later = run_sections(out, SECTIONS if sections is None else sections, quick=quick, quiet=quiet)
    header += f" Whole run {time.perf_counter() - t0:.0f} s."
    md, _ = write_report(out, claims, tables, header, later)
    return md
