"""Every data file the package reads ships in its wheel (issue 26): each file under
``src/zmpjax/data`` (sweeps of every tier, configs), the report templates and the native
kernels' sources matches a glob of ``[tool.setuptools.package-data]`` in pyproject.toml.
A tier folder added without its glob (sweeps/tiny/ was) makes ``zmpjax reproduce`` fail
from an installed wheel only, where no test of the checkout looks."""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "zmpjax"


def _globs() -> list[str]:
    # the list's strings, read without tomllib (Python 3.11+; the package supports 3.10)
    text = (ROOT / "pyproject.toml").read_text()
    block = re.search(r"\[tool\.setuptools\.package-data\][^\[]*?zmpjax = \[(.*?)\]", text, re.S)
    assert block, "pyproject.toml: no [tool.setuptools.package-data] zmpjax = [...]"
    return re.findall(r'"([^"]+)"', block.group(1))


def _shipped() -> set[Path]:
    return {path for pattern in _globs() for path in PKG.glob(pattern) if path.is_file()}


def test_every_data_file_is_package_data():
    wanted = [p for p in (PKG / "data").rglob("*") if p.is_file() and p.suffix == ".yaml"]
    wanted += [p for p in (PKG / "analysis" / "report" / "templates").iterdir() if p.is_file()]
    wanted += [p for p in PKG.rglob("*") if p.suffix in (".cc", ".h")]
    assert len(wanted) > 50
    missing = sorted(str(p.relative_to(PKG)) for p in set(wanted) - _shipped())
    assert not missing, f"not in [tool.setuptools.package-data]: {missing}"


def test_the_check_sees_a_missing_glob(monkeypatch):
    # without the tiny tier's glob the check above must fail on that tier's files
    globs = [g for g in _globs() if "tiny" not in g]
    monkeypatch.setattr(sys.modules[__name__], "_globs", lambda: globs)
    missing = {p for p in (PKG / "data" / "sweeps" / "tiny").glob("*.yaml")} - _shipped()
    assert missing and all(p.parent.name == "tiny" for p in missing)
