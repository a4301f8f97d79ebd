"""``reproduce`` end to end on tiny grids: every section, a verdict each, embedded images."""

import re

import pytest

from zmpjax.analysis.report.chapter2 import TITLE
from zmpjax.analysis.report.claims import Claim, Section
from zmpjax.analysis.report.render import write_report
from zmpjax.analysis.report.reproduce import reproduce


@pytest.mark.slow
def test_reproduce_writes_every_section(tmp_path, capfd):
    # chapter 2 on tiny grids (zmpjax reproduce --tiny --part chapter2: sweeps/tiny/, the
    # quick sweep files with every axis cut to two values and one-step walks)
    report = reproduce(tmp_path / "out", quick=True, tiny=True, parts=("chapter2",), progress=True)
    # off a terminal (captured stderr), each long step names itself and its duration
    err = capfd.readouterr().err.splitlines()
    for name in ("part chapter2", "  sweep fig_2_5", "render report.md and report.html"):
        assert f"[reproduce] {name} ..." in err, (name, err)
        assert any(re.fullmatch(rf"\[reproduce\] {name}: done in \d+\.\d s", e) for e in err)
    text = report.read_text()
    for section in (
        "Fig. 2.2",
        "Fig. 2.5a",
        "Fig. 2.5b",
        "Fig. 2.6b",
        "Fig. 2.7",
        "Fig. 2.8",
        "Fig. 2.9",
        "Table 2.2",
    ):
        assert f"## {section}" in text, section
    verdicts = re.findall(r"\*\*Verdict: (agrees|differs: .+)\*\*", text)
    assert len(verdicts) == text.count("| thesis |") >= 9
    images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", text)
    assert images and all((report.parent / i).stat().st_size > 10_000 for i in images)
    html = report.with_suffix(".html").read_text()
    assert html.count("data:image/png;base64,") == len(images)
    assert "| Center of mass height" in (report.parent / "table_2_2.md").read_text()


def test_later_sections_follow_chapter_2(tmp_path):
    ch2 = [Claim("Fig. 2.2", "a", "b", True)]
    later = [
        Section("Beyond the thesis", [Claim("Fig. X", "c", "d", False, "why not")], {"T": "| x |"})
    ]
    md, html = write_report(tmp_path, "header", [Section(TITLE, ch2), *later])
    text = md.read_text()
    assert (
        text.index("# Thesis chapter 2")
        < text.index("## Fig. 2.2")
        < text.index("# Beyond the thesis")
    )
    assert "**Verdict: differs: why not**" in text and "## T\n\n| x |" in text
    assert html.read_text().count("<h1 ") == 3  # title and two parts


def test_steps_quiet_and_failed(capfd):
    from zmpjax.analysis.report.steps import Steps

    steps = Steps()
    with steps.step("silent"):
        pass
    assert capfd.readouterr().err == ""  # off unless enabled (``--quiet``)
    steps.enabled = True
    try:
        with steps.step("boom"):
            raise RuntimeError
    except RuntimeError:
        pass
    assert re.search(r"\[reproduce\] boom: FAILED in \d", capfd.readouterr().err)
