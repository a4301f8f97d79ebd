"""Rendering the report: Markdown (``report.md``) and self-contained HTML (``report.html``).

Only formatting: the sections arrive judged (:mod:`.claims`); images are
linked relative to the output folder in Markdown and embedded (base64) in HTML.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from zmpjax.analysis.report.claims import Claim, Section

TITLE = "zmpjax reproduction report"


def markdown(df: pd.DataFrame) -> str:
    """A DataFrame as a markdown table (index first; floats with ``:g``)."""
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


def _claim_markdown(c: Claim, out: Path) -> list[str]:
    md = [
        f"## {c.figure}\n\n| | |\n|---|---|\n| thesis | {c.thesis} |\n| zmpjax | {c.ours} |\n\n"
        f"**Verdict: {c.verdict}**\n"
    ]
    if c.images:
        md.append(_images_markdown(c.images, out) + "\n")
    return md


def report_markdown(out: Path, header: str, sections: Sequence[Section]) -> str:
    """The report's Markdown text (image paths relative to ``out``)."""
    md = [f"# {TITLE}\n\n{header}\n"]
    for part in sections:
        md.append(f"# {part.title}\n" + (f"\n{part.intro}\n" if part.intro else ""))
        for c in part.claims:
            md += _claim_markdown(c, out)
        for title, table in part.tables.items():
            md.append(f"## {title}\n\n{table}\n")
    return "\n".join(md)


def _img(p: Path) -> str:
    data = base64.b64encode(p.read_bytes()).decode()
    return (
        f'<img alt="{html.escape(p.stem)}" style="max-width:100%" '
        f'src="data:image/png;base64,{data}"/>'
    )


def report_html(header: str, sections: Sequence[Section]) -> str:
    """The report as one HTML page with its PNG images embedded."""
    body = [f"<h1>{TITLE}</h1><p>{html.escape(header)}</p>"]
    for part in sections:
        body.append(f"<h1>{html.escape(part.title)}</h1>")
        if part.intro:
            body.append(f"<p>{html.escape(part.intro)}</p>")
        for c in part.claims:
            body.append(
                f"<h2>{html.escape(c.figure)}</h2><table border=1 cellpadding=4><tr><th>thesis</th>"
                f"<td>{html.escape(c.thesis)}</td></tr><tr><th>zmpjax</th>"
                f"<td>{html.escape(c.ours)}</td></tr></table>"
                f"<p><b>Verdict: {html.escape(c.verdict)}</b></p>"
                + "".join(_img(p) for p in c.images if p.suffix == ".png")
            )
        for title, table in part.tables.items():
            body.append(f"<h2>{html.escape(title)}</h2><pre>{html.escape(table)}</pre>")
    return "<!doctype html><meta charset=utf-8><title>zmpjax report</title>" + "".join(body)


def write_report(out: Path, header: str, sections: Sequence[Section]) -> tuple[Path, Path]:
    """Write ``out/report.md`` and ``out/report.html``; return both paths."""
    md_path, html_path = out / "report.md", out / "report.html"
    md_path.write_text(report_markdown(out, header, sections))
    html_path.write_text(report_html(header, sections))
    return md_path, html_path
