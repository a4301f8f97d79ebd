"""The import layers of zmpjax (``src/zmpjax/layers.py``): no import points up a layer, no cycle.

Every module of the package is parsed with ``ast``; an import is any
``import``/``from ... import`` (absolute or relative, at module level, inside
a function or under ``TYPE_CHECKING``) or ``importlib.import_module`` of a
literal name, whose target is a module of the package. ``from pkg.a import b``
targets ``pkg.a.b`` when that is a module, else ``pkg.a``. The implicit import
of a target's parent packages is not an edge (every module would otherwise
depend on ``src/zmpjax/__init__``). The checker is proved on a synthetic package
with planted bad imports.
"""

from __future__ import annotations

import ast
import itertools
from collections import deque
from pathlib import Path

import pytest

from zmpjax.layers import LAYERS, TOP, is_command_module, layer_of

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"  # the package lives in src/zmpjax (issue 31 item 11)

Edge = tuple[str, str, int]  # (importing module, imported module, line)


def package_modules(root: Path, package: str) -> dict[str, Path]:
    """Dotted name -> file of every module of ``root/package`` (packages by __init__; the
    package data under ``data/`` holds sweep files and the study screens' scripts, no
    modules)."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[1:2] == ["data"]:
            continue
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _resolve(name: str, known: dict[str, Path]) -> str | None:
    """The longest prefix of dotted ``name`` that is a known module."""
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        if ".".join(parts[:k]) in known:
            return ".".join(parts[:k])
    return None


def module_imports(module: str, path: Path, known: dict[str, Path]) -> list[Edge]:
    """In-package imports of one module, wherever they stand in it."""
    tree = ast.parse(path.read_text(), filename=str(path))
    here = module if path.name == "__init__.py" else module.rpartition(".")[0]
    edges = []

    def add(target: str | None, line: int) -> None:
        if target is not None and target != module:
            edges.append((module, target, line))

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(_resolve(alias.name, known), node.lineno)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base_parts = here.split(".")[: len(here.split(".")) - (node.level - 1)]
                base = ".".join([*base_parts, *([node.module] if node.module else [])])
            else:
                base = node.module or ""
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                add(sub if sub in known else _resolve(base, known), node.lineno)
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            add(_resolve(node.args[0].value, known), node.lineno)
    return edges


def _label(module: str, package: str, top: tuple[str, ...]) -> str:
    if module in top:
        return "top"
    if is_command_module(module):
        return "cli"
    return module.removeprefix(package + ".").split(".", 1)[0]


def _cycles(edges: list[Edge]) -> list[list[Edge]]:
    """One shortest cycle through each strongly connected component of more than one module."""
    graph: dict[str, dict[str, int]] = {}
    for a, b, line in edges:
        graph.setdefault(a, {}).setdefault(b, line)
        graph.setdefault(b, {})
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    comps: list[list[str]] = []

    def strong(v: str) -> None:  # Tarjan
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    cycles = []
    for comp in comps:
        start, inside = comp[0], set(comp)
        prev: dict[str, str] = {}
        queue, last = deque([start]), None
        while last is None:  # BFS back to start: a shortest cycle through it
            v = queue.popleft()
            for w in sorted(graph[v]):
                if w == start:
                    last = v
                    break
                if w in inside and w not in prev:
                    prev[w] = v
                    queue.append(w)
        path = [last]
        while path[-1] != start:
            path.append(prev[path[-1]])
        nodes = [*reversed(path), start]
        cycles.append([(a, b, graph[a][b]) for a, b in itertools.pairwise(nodes)])
    return cycles


def check(
    root: Path,
    package: str = "zmpjax",
    layers: tuple[tuple[str, ...], ...] = LAYERS,
    top: tuple[str, ...] = TOP,
) -> list[str]:
    """Violations (one line each) of the layer order and of acyclicity in ``root/package``."""
    known = package_modules(root, package)
    problems, edges = [], []
    for module, path in known.items():
        try:
            layer_of(module, package, layers, top)
        except KeyError as err:
            problems.append(f"{path.relative_to(root)}: {err.args[0]}")
            continue
        edges += module_imports(module, path, known)

    def where(module: str, line: int) -> str:
        return f"{known[module].relative_to(root)}:{line}"

    for a, b, line in edges:
        try:
            up = layer_of(a, package, layers, top) < layer_of(b, package, layers, top)
        except KeyError:
            continue  # reported above
        if up and a not in top:
            la, lb = _label(a, package, top), _label(b, package, top)
            problems.append(f"{where(a, line)}: {a} imports {b}: {la} -> {lb} points up a layer")
    for cycle in _cycles(edges):
        chain = " -> ".join(f"{a} ({where(a, line)})" for a, _, line in cycle)
        problems.append(f"import cycle: {chain} -> {cycle[0][0]}")
    return problems


# --------------------------------------------------------------------------- zmpjax itself
def test_every_module_is_parsed_and_has_a_layer():
    known = package_modules(SRC, "zmpjax")
    assert {"zmpjax", "zmpjax.sweep.engine", "zmpjax.cli", "zmpjax.layers"} <= set(known)
    missing = []
    for m in known:
        try:
            layer_of(m)
        except KeyError as err:
            missing.append(err.args[0])
    assert not missing, "\n".join(missing)


def test_no_import_cycle_in_zmpjax():
    cycles = [p for p in check(SRC) if p.startswith("import cycle")]
    assert not cycles, "\n".join(cycles)


def test_no_import_points_up_a_layer_in_zmpjax():
    up = [p for p in check(SRC) if "points up a layer" in p]
    assert not up, "\n".join(up)


# --------------------------------------------------------------------------- the checker
SYN_LAYERS = (("low",), ("mid",), ("high",), ("cli",))
SYN_TOP = ("pkg",)
CLEAN = {
    "pkg/__init__.py": "from pkg import high, low\nfrom pkg.mid import a\n",
    "pkg/low.py": "X = 1\n",
    "pkg/mid/__init__.py": "",
    "pkg/mid/a.py": "from pkg.low import X\n",
    "pkg/mid/b.py": "from . import a\nfrom ..low import X\n",
    "pkg/mid/commands.py": "from pkg.high import Y  # a CLI verb may wire any floor\n",
    "pkg/high.py": "import importlib\nfrom pkg.mid import a, b\nY = 2\n",
    "pkg/cli.py": "import importlib\n\nimportlib.import_module('pkg.mid.commands')\n",
}


def _package(tmp_path: Path, extra: dict[str, str]) -> Path:
    for name, text in {**CLEAN, **extra}.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(CLEAN.get(name, "") + text if name in CLEAN else text)
    return tmp_path


def _check(tmp_path: Path, extra: dict[str, str]) -> list[str]:
    return check(_package(tmp_path, extra), "pkg", SYN_LAYERS, SYN_TOP)


def test_checker_passes_the_clean_package(tmp_path):
    assert _check(tmp_path, {}) == []


@pytest.mark.parametrize(
    "extra, expected",
    [
        (  # absolute, at module level
            {"pkg/mid/a.py": "from pkg.high import Y\n"},
            "pkg/mid/a.py:2: pkg.mid.a imports pkg.high: mid -> high points up a layer",
        ),
        (  # relative, two levels up
            {"pkg/mid/b.py": "from .. import high\n"},
            "pkg/mid/b.py:3: pkg.mid.b imports pkg.high: mid -> high points up a layer",
        ),
        (  # inside a function
            {"pkg/low.py": "\n\ndef f():\n    import pkg.mid.a\n"},
            "pkg/low.py:5: pkg.low imports pkg.mid.a: low -> mid points up a layer",
        ),
        (  # under TYPE_CHECKING
            {
                "pkg/low.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.mid import b\n"
            },
            "pkg/low.py:4: pkg.low imports pkg.mid.b: low -> mid points up a layer",
        ),
        (  # importlib with a literal name
            {"pkg/mid/a.py": "import importlib\nimportlib.import_module('pkg.high')\n"},
            "pkg/mid/a.py:3: pkg.mid.a imports pkg.high: mid -> high points up a layer",
        ),
        (  # the package root is above every layer
            {"pkg/low.py": "import pkg\n"},
            "pkg/low.py:2: pkg.low imports pkg: low -> top points up a layer",
        ),
        (  # two modules of one layer importing each other
            {"pkg/mid/a.py": "from pkg.mid import b\n"},
            "import cycle: pkg.mid.a (pkg/mid/a.py:2) -> pkg.mid.b (pkg/mid/b.py:1) -> pkg.mid.a",
        ),
        (  # a longer cycle, one import inside a function
            {
                "pkg/mid/c.py": "from pkg.mid import d\n",
                "pkg/mid/d.py": "def f():\n    from . import e\n",
                "pkg/mid/e.py": "from pkg.mid.c import Z\n",
            },
            "import cycle: pkg.mid.c (pkg/mid/c.py:1) -> pkg.mid.d (pkg/mid/d.py:2) -> "
            "pkg.mid.e (pkg/mid/e.py:1) -> pkg.mid.c",
        ),
        (  # a module no layer names
            {"pkg/extra.py": "X = 3\n"},
            "pkg/extra.py: pkg.extra: in no layer of pkg.layers.LAYERS; add its name there",
        ),
    ],
    ids=[
        "absolute",
        "relative",
        "in-function",
        "type-checking",
        "importlib",
        "root",
        "mutual",
        "3-cycle",
        "no-layer",
    ],
)
def test_checker_finds_a_planted_bad_import(tmp_path, extra, expected):
    assert expected in _check(tmp_path, extra)
