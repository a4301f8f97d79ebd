"""``reproduce`` end to end on tiny grids: every section, a verdict each, embedded images."""

import pickle
import re

import pytest
import yaml

from zmpjax.analysis.report.chapter2 import PART, TITLE, VARIANT, VARIANT_DATASETS
from zmpjax.analysis.report.claims import Claim, Section
from zmpjax.analysis.report.pipeline import plan_sweeps, sweep_key
from zmpjax.analysis.report.render import write_report
from zmpjax.analysis.report.reproduce import reproduce
from zmpjax.analysis.report.runner import PartRun
from zmpjax.analysis.report.sweeps import THESIS_MATCH, tier_dir
from zmpjax.config import read_yaml


@pytest.mark.slow
def test_reproduce_writes_every_section(tmp_path, capfd):
    # chapter 2 on tiny grids (zmpjax reproduce --tiny --part chapter2: sweeps/tiny/, the
    # quick sweep files with every axis cut to two values and one-step walks)
    report = reproduce(tmp_path / "out", quick=True, tiny=True, parts=("chapter2",), progress=True)
    # off a terminal (captured stderr), each long step names itself and its duration
    err = capfd.readouterr().err.splitlines()
    steps = (
        "sweep fig_2_5",
        "sweep table_2_2_thesis_match",
        "part chapter2",
        "  measure chapter2.single_support",
        "  figure fig_2_9",
        "render report.md and report.html",
    )
    for name in steps:
        assert f"[reproduce] {name} ..." in err, (name, err)
        assert any(re.fullmatch(rf"\[reproduce\] {name}: done in \d+\.\d s", e) for e in err)
    # the part's sweeps run first (planned with every part's), then it is built
    assert err.index("[reproduce] sweep table_2_2_thesis_match ...") < err.index(
        "[reproduce] part chapter2 ..."
    )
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


@pytest.mark.parametrize("tier", ["full", "quick", "tiny"])
def test_the_thesis_matching_sweeps_are_the_default_grids_with_its_config(tmp_path, tier):
    # each *_thesis_match.yaml of a tier is that tier's default sweep file with base config
    # configs/thesis_match.yaml: the same runs as the copy reproduce wrote at run time
    # before they were files, so the planner sees them
    folder = tier_dir(tier)
    for name in VARIANT_DATASETS:
        spec = {**read_yaml(folder / f"{name}.yaml"), "config": str(THESIS_MATCH)}
        written = tmp_path / f"{name}.yaml"
        written.write_text(yaml.safe_dump(spec, sort_keys=False))  # the grid axes in order
        assert sweep_key(folder / f"{name}{VARIANT}.yaml") == sweep_key(written), name
        assert sweep_key(folder / f"{name}{VARIANT}.yaml") != sweep_key(folder / f"{name}.yaml")
    # the planner runs every chapter-2 sweep, the variants apart from the defaults
    plan = plan_sweeps([PART], tmp_path / "out", tier)
    assert sorted(folder.name for _, folder in plan.runs) == sorted(PART.sweeps)
    assert all(path.parent == folder for path, _ in plan.runs)


def test_chapter_2_is_declared_as_data_and_travels_by_reference():
    # reproduce's runner plans a declared part's sweeps with the others' and builds it in
    # a worker (jobs > 1), which gets the part by reference (its checks are lambdas)
    from zmpjax.analysis.report import chapter2
    from zmpjax.analysis.report.pipeline import part_of

    assert part_of(chapter2.section) is PART
    assert pickle.loads(pickle.dumps(chapter2.section)).__self__ is PART


def test_chapter_2_has_no_sweep_folder_of_its_own(tmp_path):
    # reproduce(sweeps=DIR) read chapter 2's files from DIR; every part now reads the tier
    # folders (sweep_root / --sweeps DIR: a copy of sweeps/), so DIR is refused, not ignored
    with pytest.raises(ValueError, match="sweep_root"):
        PartRun(tmp_path, quick=True, quiet=True, sweeps=tmp_path)
    with pytest.raises(ValueError, match="sweep_root"):
        reproduce(tmp_path / "out", quick=True, tiny=True, sweeps=tmp_path, parts=("chapter2",))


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
