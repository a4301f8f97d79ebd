"""The report as a document: summary table, counts, contents, anchors, embedded figures.

The HTML is read back with the standard library's parser (not with the
renderer's own code): every summary link must point at a heading id, every
``<img>`` must be a decodable PNG, tables must be ``<table>`` elements (no
``<pre>``) and a figure shared by two claims must be embedded once.
"""

import base64
import re
from html.parser import HTMLParser

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from zmpjax.analysis.report.claims import Claim, ClaimSpec, Section
from zmpjax.analysis.report.render import Slugger, shorten, write_report

PNG = b"\x89PNG\r\n\x1a\n"


class Page(HTMLParser):
    """Ids, links, images, tables and the text of each summary row of an HTML page."""

    def __init__(self) -> None:
        super().__init__()
        self.ids, self.links, self.imgs, self.tags = [], [], [], []
        self.rows, self._row, self._in_row = [], [], False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        if "id" in a:
            self.ids.append(a["id"])
        if tag == "a" and "href" in a:
            self.links.append(a["href"])
        if tag == "img":
            self.imgs.append(a["src"])
        if tag == "tr":
            self._in_row, self._row = True, []

    def handle_endtag(self, tag):
        if tag == "tr":
            self.rows.append(" ".join(" ".join(self._row).split()))
            self._in_row = False

    def handle_data(self, data):
        if self._in_row:
            self._row.append(data.strip())


def _png(path, colour):
    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [0, 1], color=colour)
    fig.savefig(path)
    plt.close(fig)
    return path


def _sections(tmp_path):
    shared, other = _png(tmp_path / "shared.png", "red"), _png(tmp_path / "other.png", "blue")
    ch2 = Section(
        "Thesis chapter 2",
        [
            Claim(
                "Fig. 2.5a", "Lower CoM heights give higher robustness.", "yes", True, "", (shared,)
            ),
            Claim(
                "Fig. 2.5b",
                "A larger support polygon increases the robustness; | a pipe.",
                "no",
                False,
                "not monotone",
                (shared, other),
                mechanism="tests/test_x.py::test_y",
            ),
        ],
        {"Table 2.2": "| a | b |\n|---|---|\n| 1 | 2 |"},
    )
    later = Section("Beyond the thesis", [Claim("Fig. 2.5a", "Again.", "z", False, "unknown")])
    return ch2, later


def test_summary_counts_contents_and_links(tmp_path):
    ch2, later = _sections(tmp_path)
    md, html = write_report(tmp_path, "header", [ch2, later])
    text = md.read_text()
    # title, summary (with counts), contents, then the first section, in this order
    assert (
        text.index("# zmpjax reproduction report")
        < text.index("## Summary")
        < text.index("## Contents")
        < text.index("# Thesis chapter 2")
    )
    assert "3 claims: **1 agree**, **1 differ, explained**" in text
    assert "**1 differ, open**" in text
    assert "**Mechanism: measured** by tests/test_x.py::test_y." in text
    assert "**Mechanism: open**" in text
    page = Page()
    page.feed(html.read_text())
    # every in-page link lands on a heading id; the repeated heading got its own id
    internal = [h[1:] for h in page.links if h.startswith("#")]
    assert internal and set(internal) <= set(page.ids)
    assert "fig-25a" in page.ids and "fig-25a-1" in page.ids
    # one summary table per part: header + claims, rows in claim order
    summary = page.rows[: 1 + 2 + 1 + 1]
    assert summary[0].split() == ["claim", "thesis", "(shortened)", "verdict", "reason"]
    assert summary[1].startswith("Fig. 2.5a") and "agrees" in summary[1]
    assert "differs, explained" in summary[2] and "not monotone" in summary[2]
    assert summary[3] == summary[0] and "differs, open" in summary[4]
    text_md = md.read_text()
    assert text_md.index("**[Thesis chapter 2](#thesis-chapter-2)**") < text_md.index(
        "**[Beyond the thesis](#beyond-the-thesis)**"
    )
    # tables are tables, nothing is preformatted: two summary tables (one per part),
    # one per claim, Table 2.2
    assert "pre" not in page.tags and page.tags.count("table") == 2 + 3 + 1
    assert "| a | b |" not in html.read_text()


def test_figures_embedded_once_and_decodable(tmp_path):
    ch2, later = _sections(tmp_path)
    md, html = write_report(tmp_path, "header", [ch2, later])
    page = Page()
    page.feed(html.read_text())
    assert len(page.imgs) == 2  # shared.png shown under Fig. 2.5a only, other.png once
    for src in page.imgs:
        head, data = src.split(",", 1)
        assert head == "data:image/png;base64"
        assert base64.b64decode(data).startswith(PNG)
    text = md.read_text()
    assert len(re.findall(r"!\[[^]]*\]\(shared\.png\)", text)) == 1
    assert "shown above under [Fig. 2.5a](#fig-25a)" in text


def test_github_slugs_and_shortening():
    slug = Slugger()
    # GitHub: "Fig. 2.8 (z_c 0.5 m)" -> "fig-28-z_c-05-m"; repeats numbered
    assert slug("Fig. 2.8 (z_c 0.5 m)") == "fig-28-z_c-05-m"
    assert slug("Fig. 2.2–2.4") == "fig-2224"
    s2 = Slugger()
    assert [s2("A b"), s2("A b"), s2("A b")] == ["a-b", "a-b-1", "a-b-2"]
    assert shorten("Lower CoM heights give higher robustness. Second.") == (
        "Lower CoM heights give higher robustness."
    )
    long = "word " * 40
    assert len(shorten(long, 50)) <= 50 and shorten(long, 50).endswith(" …")


def test_spec_carries_mechanism_into_claim():
    spec = ClaimSpec("F", "t", {}, lambda f, t: False, "why", mechanism="Fig. 9")
    c = spec.judge({}, "ours")
    assert c.status == "differs-explained" and c.mechanism == "Fig. 9"
    assert c.renamed("G").mechanism == "Fig. 9"
    assert Claim("F", "t", "o", False, "w").status == "differs-unexplained"
