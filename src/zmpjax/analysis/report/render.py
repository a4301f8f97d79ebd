"""Rendering the report: Markdown (``report.md``) and self-contained HTML (``report.html``).

Only formatting: the sections arrive judged (:mod:`.claims`). The Markdown is
the document: a title, the run's header, a summary table of every claim (its
section linked, the thesis statement shortened, the verdict, a one-line
reason), the verdict counts, a table of contents, then the sections. The HTML
is that same Markdown rendered by markdown-it-py (CommonMark with tables) into
a Jinja2 template (``templates/report.html.j2``) with its stylesheet
(``templates/report.css``) inlined and every PNG embedded as base64, so the
file stands alone. Heading anchors follow GitHub's rule (:class:`Slugger`), so
the links of ``report.md`` work on GitHub as in the HTML. A figure is embedded
once; a later claim showing the same file links to where it is.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import pandas as pd

from zmpjax.analysis.report.claims import Claim, Section

TITLE = "zmpjax reproduction report"
STATUSES = ("agrees", "differs-explained", "differs-unexplained")
# bold text -> CSS class (verdict colours); matched on the start of the text
_CLASSES = {
    "Verdict: agrees": "v-agrees",
    "Verdict: differs": "v-differs",
    "agrees": "v-agrees",
    "differs, explained": "v-explained",
    "differs, open": "v-open",
    "Mechanism: measured": "v-explained",
    "Mechanism: open": "v-open",
}
_SHORT = {"agrees": "agrees", "differs-explained": "differs, explained"}
SUMMARY_HEAD = "| claim | thesis (shortened) | verdict | reason |\n|---|---|---|---|"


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


class Slugger:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces to ``-``;
    a repeated anchor gets ``-1``, ``-2``, ... in document order."""

    def __init__(self) -> None:
        self.seen: dict[str, int] = {}

    def __call__(self, text: str) -> str:
        base = re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")
        n = self.seen.get(base, 0)
        self.seen[base] = n + 1
        return base if n == 0 else f"{base}-{n}"


def shorten(text: str, width: int = 90) -> str:
    """The first sentence (or clause before ``;``) of ``text``, cut at a word boundary to
    ``width`` characters."""
    text = " ".join(text.split())
    # a sentence ends at . ! ? before a capital (not "eq. 10", "e.g. x") or at "; "
    m = re.search(r"(?<=[A-Za-z0-9)%\]])([.!?](?=\s+[A-Z(\[]|$)|;(?=\s))", text)
    first = text[: m.start()] + "." if m else text
    if len(first) <= width:
        return first
    return first[: first.rfind(" ", 0, width - 1)].rstrip(",;: ") + " …"


def _cell(text: str) -> str:
    """Text safe inside a Markdown table cell (one line, pipes escaped)."""
    return " ".join(str(text).split()).replace("|", "\\|")


def _verdict_label(c: Claim) -> str:
    return _SHORT.get(c.status, "differs, open")


def _reason(c: Claim) -> str:
    return shorten(c.ours if c.agrees else c.why or c.ours, 120)


def _claim_markdown(c: Claim, anchor: str, out: Path, shown: dict[Path, tuple[str, str]]) -> str:
    md = [
        f"## {c.figure}\n\n| | |\n|---|---|\n| thesis | {_cell(c.thesis)} |\n"
        f"| zmpjax | {_cell(c.ours)} |\n\n**Verdict: {c.verdict}**\n"
    ]
    if not c.agrees:
        md.append(
            f"**Mechanism: measured** by {c.mechanism}.\n"
            if c.mechanism
            else "**Mechanism: open** (no test or figure measures it yet).\n"
        )
    for p in (p for p in c.images if p.suffix == ".png"):
        if p in shown:
            figure, where = shown[p]
            md.append(f"*Figure {p.stem}: shown above under [{figure}](#{where}).*\n")
        else:
            shown[p] = (c.figure, anchor)
            md.append(f"![{c.figure}: {p.stem}]({p.relative_to(out).as_posix()})\n")
    return "\n".join(md)


def counts(sections: Sequence[Section]) -> dict[str, int]:
    """How many claims agree, differ with a measured mechanism, differ with an open one."""
    n = dict.fromkeys(STATUSES, 0)
    for part in sections:
        for c in part.claims:
            n[c.status] += 1
    return n


def report_markdown(out: Path, header: str, sections: Sequence[Section]) -> str:
    """The report's Markdown text (image paths relative to ``out``)."""
    slug = Slugger()
    slug(TITLE)
    summary_a, contents_a = slug("Summary"), slug("Contents")
    body, toc, rows, shown = [], [], [], {}
    for part in sections:
        a = slug(part.title)
        toc.append(f"- [{part.title}](#{a})")
        body.append(f"# {part.title}\n" + (f"\n{part.intro}\n" if part.intro else ""))
        if part.claims:
            rows += [f"\n**[{part.title}](#{a})**\n", SUMMARY_HEAD]
        for c in part.claims:
            a = slug(c.figure)
            toc.append(f"  - [{c.figure}](#{a}) — {_verdict_label(c)}")
            rows.append(
                f"| [{_cell(c.figure)}](#{a}) | {_cell(shorten(c.thesis))} "
                f"| **{_verdict_label(c)}** | {_cell(_reason(c))} |"
            )
            body.append(_claim_markdown(c, a, out, shown))
        for title, table in part.tables.items():
            toc.append(f"  - [{title}](#{slug(title)})")
            body.append(f"## {title}\n\n{table}\n")
    n = counts(sections)
    head = [
        f"# {TITLE}\n\n{header}\n",
        f"## Summary\n\n{sum(n.values())} claims: **{n['agrees']} agree**, "
        f"**{n['differs-explained']} differ, explained** (mechanism measured), "
        f"**{n['differs-unexplained']} differ, open** (mechanism not measured). "
        f"[Contents](#{contents_a}) below. One table per part:",
        *rows,
        f"\n## Contents\n\n[Summary](#{summary_a})\n",
        *toc,
        "",
    ]
    return "\n".join(head + body)


def _parser():
    from markdown_it import MarkdownIt

    md = MarkdownIt("commonmark", {"html": False}).enable("table")

    def anchors_and_classes(state) -> None:
        slug = Slugger()
        for i, tok in enumerate(state.tokens):
            if tok.type == "heading_open":
                tok.attrSet("id", slug(state.tokens[i + 1].content))
            for j, child in enumerate(state.tokens[i].children or ()):
                kids = state.tokens[i].children
                if child.type == "strong_open" and j + 1 < len(kids):
                    text = kids[j + 1].content
                    for prefix, cls in _CLASSES.items():
                        if text.startswith(prefix):
                            child.attrSet("class", cls)
                            break

    md.core.ruler.push("zmpjax_anchors", anchors_and_classes)
    return md


def _embed(out: Path):
    """An image rule for markdown-it: the PNG inlined, its alt text as the caption."""

    def image(self, tokens, idx, options, env) -> str:
        tok = tokens[idx]
        alt = html.escape(self.renderInlineAsText(tok.children or [], options, env))
        data = base64.b64encode((out / tok.attrGet("src")).read_bytes()).decode()
        return (
            f'<span class="figure"><img alt="{alt}" src="data:image/png;base64,{data}"/>'
            f'<span class="caption">{alt}</span></span>'
        )

    return image


def _wrap_tables(body: str) -> str:
    """Wide tables scroll inside their own box instead of widening the page."""
    return body.replace("<table>", '<div class="table"><table>').replace(
        "</table>", "</table></div>"
    )


def _template(name: str) -> str:
    return resources.files("zmpjax.analysis.report").joinpath("templates", name).read_text()


def report_html(out: Path, text: str) -> str:
    """``report.md``'s text as one standalone HTML page (images under ``out`` embedded)."""
    import jinja2

    md = _parser()
    md.add_render_rule("image", _embed(out))
    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)
    page = env.from_string(_template("report.html.j2"))
    return page.render(title=TITLE, css=_template("report.css"), body=_wrap_tables(md.render(text)))


def write_report(out: Path, header: str, sections: Sequence[Section]) -> tuple[Path, Path]:
    """Write ``out/report.md`` and ``out/report.html``; return both paths."""
    md_path, html_path = out / "report.md", out / "report.html"
    text = report_markdown(out, header, sections)
    md_path.write_text(text)
    html_path.write_text(report_html(out, text))
    return md_path, html_path
