"""Every import is declared (issue 26): a package that the library, a test or a benchmark
imports must be a requirement of the extra that installs it, or a fresh machine fails.

CI installs ``.[dev]`` into a fresh virtualenv, so an undeclared import already fails
there; this test also fails on a machine where the package was installed by hand. The
import statements are read with :mod:`ast` (every ``import`` anywhere in a file, inside
functions too), their top-level modules mapped to distributions by
:func:`importlib.metadata.packages_distributions`, and a distribution counts as declared
when the extra's requirements (``pyproject.toml``) or their own requirements, followed
recursively, name it.
"""

from __future__ import annotations

import ast
import importlib.metadata as md
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _name(requirement: str) -> str:
    return re.split(r"[\s<>=!~;\[(]", requirement.strip(), maxsplit=1)[0].lower().replace("_", "-")


def _extras(requirement: str) -> tuple[str, ...]:
    """The extras a requirement asks for: ``dask[distributed]>=1`` -> ``("distributed",)``."""
    m = re.match(r"[^\[;]*\[([^\]]*)\]", requirement)
    return tuple(e.strip() for e in m.group(1).split(",")) if m else ()


def _declared(extras: tuple[str, ...]) -> list[str]:
    """The base requirements and those of ``extras``: from ``pyproject.toml`` (Python 3.11's
    tomllib), else from the installed metadata (Python 3.10)."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10: the metadata written by pip install
        reqs = md.requires("zmpjax") or []
        keep = [r for r in reqs if "extra ==" not in r]
        keep += [r for r in reqs if any(f'extra == "{e}"' in r for e in extras)]
        return [r.split(";")[0] for r in keep]
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return [
        *project["dependencies"],
        *(r for e in extras for r in project["optional-dependencies"][e]),
    ]


def _closure(requirements: list[str]) -> set[str]:
    """The distributions ``requirements`` name and every one they require, recursively, with
    the extras asked for (other markers ignored: over-inclusive, so a transitive import is
    allowed where its parent is declared)."""
    seen, todo = set(), [(_name(r), _extras(r)) for r in requirements]
    while todo:
        name, extras = todo.pop()
        if (name, extras) in seen:
            continue
        seen.add((name, extras))
        try:
            reqs = md.requires(name) or ()
        except md.PackageNotFoundError:
            continue
        for r in reqs:
            marker = re.search(r'extra\s*==\s*["\']([^"\']+)', r)
            if marker is None or marker.group(1) in extras:
                todo.append((_name(r), _extras(r)))
    return {name for name, _ in seen}


def _imports(files) -> dict[str, list[str]]:
    """Top-level module -> where it is imported, for absolute imports in ``files``."""
    found: dict[str, list[str]] = {}
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods = [node.module]
            else:
                continue
            for mod in mods:
                where = f"{path.relative_to(ROOT)}:{node.lineno}"
                found.setdefault(mod.split(".")[0], []).append(where)
    return found


def _undeclared(files, extras: tuple[str, ...], local: set[str]) -> list[str]:
    allowed = _closure(_declared(extras))
    dists = md.packages_distributions()
    bad = []
    for mod, where in sorted(_imports(files).items()):
        if mod in sys.stdlib_module_names or mod in local or mod == "__future__":
            continue
        names = {_name(d) for d in dists.get(mod, ())}
        if not names & allowed:
            got = ", ".join(sorted(names)) or "not installed here"
            bad.append(f"{mod} ({got}) imported at {where[0]}")
    return bad


def test_the_library_imports_only_its_dependencies():
    files = sorted((ROOT / "src" / "zmpjax").rglob("*.py"))
    assert _undeclared(files, (), {"zmpjax"}) == []


def test_tests_import_only_what_the_dev_extra_installs():
    files = sorted((ROOT / "tests").rglob("*.py"))
    local = {p.stem for p in files}  # a test module may import a sibling's helpers
    assert _undeclared(files, ("dev",), {"zmpjax", "tests", *local}) == []


def test_benchmarks_import_only_declared_packages():
    """The benchmarks' --smoke modes run in CI (tests/test_benchmarks_smoke.py) with the
    dev extra; a baseline from the bench extra only must be optional there."""
    files = sorted((ROOT / "benchmarks").rglob("*.py"))
    local = {p.stem for p in [*files, *(ROOT / "tests").glob("*.py")]}  # and tests' helpers
    assert _undeclared(files, ("dev", "bench"), {"zmpjax", *local}) == []


def test_the_check_sees_an_undeclared_import(tmp_path, monkeypatch):
    """The check itself can fail: a planted import of an installed but undeclared package."""
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    (tmp_path / "pyproject.toml").write_text(
        '[project]\ndependencies = ["numpy"]\n[project.optional-dependencies]\ndev = []\n'
    )
    planted = tmp_path / "test_planted.py"
    planted.write_text("import numpy\n\n\ndef f():\n    import pytest\n")
    assert _undeclared([planted], ("dev",), set()) == [
        "pytest (pytest) imported at test_planted.py:5"
    ]
