"""``report.html`` in a real browser: headless Chromium at 1280 px.

Checks, measured by the browser itself (a copy of the page with one script
appended reports them into the DOM, read back with ``--dump-dom``): the
summary tables (one per part) are there with one row per claim in all, the
first within the first screen, every ``<img>`` has loaded (``naturalWidth > 0``) and the page does not
scroll sideways (``scrollWidth <= clientWidth``), nor does a summary table
inside its box. A screenshot of the top of
the page is written next to the report.

Chromium comes from the system (``apt-get install -y chromium``; ``.ci/run``
installs it where it can). Without it this test fails, it does not skip.
Run as a script to check any report: ``python tests/test_report_browser.py
results/reproduce_quick/report.html`` (prints the measurements, writes
``report_screenshot.png``).
"""

from __future__ import annotations

import json
import re
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

WIDTH, HEIGHT = 1280, 900
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", f"--window-size={WIDTH},{HEIGHT}"]
PROBE = """<script>
window.addEventListener("load", () => {
  const imgs = [...document.images];
  const doc = document.documentElement;
  const tables = [];
  let t = document.getElementById("summary");
  while (t && (t = t.nextElementSibling) && t.id !== "contents") {
    tables.push(...(t.tagName === "TABLE" ? [t] : t.querySelectorAll("table")));
  }
  const table = tables[0];
  const r = {
    images: imgs.length,
    broken: imgs.filter(i => !i.complete || i.naturalWidth === 0).map(i => i.alt),
    scrollWidth: doc.scrollWidth, clientWidth: doc.clientWidth,
    summaryRows: tables.reduce((n, x) => n + x.tBodies[0].rows.length, 0),
    summaryTables: tables.length,
    summaryFits: tables.every(x => x.getBoundingClientRect().width <= x.parentElement.clientWidth + 0.5),
    summaryHead: table ? table.tHead.innerText : "",
    summaryTop: table ? table.getBoundingClientRect().top : -1,
    title: (document.querySelector("h1") || {}).innerText || "",
  };
  const out = document.createElement("pre");
  out.id = "zmpjax-probe";
  out.textContent = JSON.stringify(r);
  document.body.appendChild(out);
});
</script>"""


def browser() -> str:
    """The Chromium executable; a clear failure when there is none."""
    for name in BROWSERS:
        if path := shutil.which(name):
            return path
    raise AssertionError(
        "no Chromium found (tried " + ", ".join(BROWSERS) + "): apt-get install -y chromium"
    )


def measure(report: Path, screenshot: Path) -> dict:
    """Open ``report`` in headless Chromium: the probe's measurements; a screenshot of the top."""
    exe = browser()
    with tempfile.TemporaryDirectory() as tmp:
        probe = Path(tmp) / "probe.html"
        probe.write_text(report.read_text().replace("</body>", PROBE + "</body>"))
        dom = subprocess.run(
            [exe, *FLAGS, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
            capture_output=True,
            text=True,
            timeout=120,
            check=True,
        ).stdout
        subprocess.run(
            [exe, *FLAGS, "--hide-scrollbars", f"--screenshot={screenshot}", report.as_uri()],
            capture_output=True,
            timeout=120,
            check=True,
            cwd=tmp,
        )
    m = re.search(r'<pre id="zmpjax-probe">(.*?)</pre>', dom, re.S)
    assert m, "the probe script did not run (no result in the dumped DOM)"
    return json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))


def png_size(path: Path) -> tuple[int, int]:
    """Width and height from a PNG's IHDR chunk."""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    return struct.unpack(">II", head[16:24])


def _wide_report(tmp_path: Path) -> Path:
    """A report with what widens pages: a 14-column table, a 1500 px figure, long words."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from zmpjax.analysis.report.claims import Claim, Section
    from zmpjax.analysis.report.render import markdown, write_report

    figs = []
    for i, size in enumerate(((10, 4), (5, 4))):
        fig, ax = plt.subplots(figsize=size, dpi=150)
        ax.plot(range(10), [v * (i + 1) for v in range(10)])
        figs.append(tmp_path / f"fig_{i}.png")
        fig.savefig(figs[-1])
        plt.close(fig)
    wide = pd.DataFrame(
        {f"column_with_a_long_name_{j}": [1.23456789 * j, 2.5e-7 * j] for j in range(14)}
    )
    long_word = "tests/test_some_module_with_a_long_name.py::test_a_long_function_name" * 2
    claims = [
        Claim(
            "Fig. 2.5a", "Lower CoM heights give higher robustness.", "yes", True, "", (figs[0],)
        ),
        Claim("Fig. 2.5b", "A larger support polygon.", long_word, False, "no", tuple(figs)),
        Claim("Fig. 3.7b", "Basin.", "smaller", False, "Jaccard 0.5", (), mechanism=long_word),
    ]
    _, html = write_report(
        tmp_path, "header", [Section("Thesis chapter 2", claims, {"Wide": markdown(wide)})]
    )
    return html


@pytest.mark.browser
def test_report_in_headless_chromium(tmp_path):
    html = _wide_report(tmp_path)
    shot = tmp_path / "report_screenshot.png"
    r = measure(html, shot)
    assert r["title"] == "zmpjax reproduction report"
    assert r["summaryRows"] == 3 and r["summaryTables"] == 1 and "verdict" in r["summaryHead"]
    assert 0 <= r["summaryTop"] < HEIGHT  # in the first screen
    assert r["summaryFits"]  # no summary table scrolls inside its box either
    assert r["images"] == 2 and r["broken"] == []  # fig_0 is shown once, under Fig. 2.5a
    assert r["scrollWidth"] <= r["clientWidth"] <= WIDTH, r
    assert png_size(shot) == (WIDTH, HEIGHT) and shot.stat().st_size > 20_000


if __name__ == "__main__":
    report = Path(sys.argv[1])
    shot = report.with_name("report_screenshot.png")
    print(json.dumps(measure(report, shot), indent=1), f"\nscreenshot: {shot}")
