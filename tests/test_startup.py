"""Fast start (issue 26): ``import zmpjax`` and the command line's parser import no heavy
dependency, float64 still holds whenever zmpjax code runs JAX, and the lazy scenario
registry (``zmpjax.scenarios.MODULES``) names exactly what the scenario files register.

Each check runs in a fresh interpreter, since this test process has imported JAX long
before. Import budgets are asserted as the modules present in ``sys.modules`` (robust on
a loaded machine), never as wall times.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("jax", "pandas", "pyarrow", "dask", "distributed", "qpax", "matplotlib", "scipy")


def run_python(code: str) -> str:
    """stdout of ``python -c code`` in a fresh interpreter; fails the test on an error."""
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def heavy_after(statements: str) -> list[str]:
    """The :data:`HEAVY` top-level packages in ``sys.modules`` after ``statements``."""
    out = run_python(
        f"import json, sys\n{statements}\n"
        f"print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))))"
    )
    return json.loads(out.splitlines()[-1])


@pytest.mark.parametrize(
    "statements",
    [
        "import zmpjax",
        "import zmpjax.cli",
        "import zmpjax.cli\nzmpjax.cli.build_parser()",
        "import zmpjax\ndir(zmpjax)\nzmpjax.__version__",
    ],
)
def test_no_heavy_import(statements):
    assert heavy_after(statements) == []


@pytest.mark.parametrize("argv", [["--help"], ["sweep", "--help"], ["bogusverb"], ["sweep"]])
def test_cli_parser_answers_without_jax(argv):
    """``--help`` exits 0, a parse error exits 2, neither having imported a heavy module."""
    code = (
        "import json, sys\nfrom zmpjax import cli\n"
        f"try:\n    cli.main({argv!r})\nexcept SystemExit as e:\n    code = e.code\n"
        f"print(json.dumps([code, sorted({{m.split('.')[0] for m in sys.modules}}"
        f" & set({HEAVY!r}))]))"
    )
    code_, heavy = json.loads(run_python(code).splitlines()[-1])
    assert (code_, heavy) == (0 if "--help" in argv else 2, [])


def test_module_help_exits_zero():
    proc = subprocess.run(
        [sys.executable, "-m", "zmpjax.cli", "--help"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "sweep" in proc.stdout


@pytest.mark.parametrize(
    "statements",
    [
        "import zmpjax\nimport jax.numpy as jnp",
        "import jax\nimport zmpjax\nimport jax.numpy as jnp",
        "import zmpjax.sweep.engine\nimport jax.numpy as jnp",
        "from zmpjax.control.dare import dare\nimport jax.numpy as jnp",
        "import os\nos.environ['JAX_ENABLE_X64'] = '0'\nimport zmpjax\nimport jax.numpy as jnp",
    ],
)
def test_float64_holds(statements):
    """x64 whichever of JAX and zmpjax comes first, and through any submodule."""
    out = run_python(f"{statements}\nprint(jnp.zeros(1).dtype, jnp.asarray(1.0).dtype)")
    assert out.split() == ["float64", "float64"]


def test_public_names_resolve_lazily():
    out = run_python(
        "import zmpjax as zj\n"
        "missing = [n for n in zj.__all__ if not hasattr(zj, n)]\n"
        "from zmpjax import cart_walking, four_link, load\n"
        "assert set(zj.__all__) <= set(dir(zj)), 'dir'\n"
        "assert callable(four_link.mass_matrix) and callable(cart_walking) and callable(load)\n"
        "try:\n    zj.no_such_name\nexcept AttributeError:\n    pass\n"
        "else:\n    raise AssertionError('no AttributeError')\n"
        "print(missing)"
    )
    assert out.split() == ["[]"]


def test_scenario_table_equals_what_the_scenario_files_register():
    """Every scenario module, imported, registers exactly the names MODULES gives it; a new
    scenario file without its line in the table fails here."""
    code = """
import importlib, json, pkgutil, sys
import zmpjax.scenarios as pkg
from zmpjax.scenarios import base

before = list(pkg.scenario_names())
assert not set(base._REGISTRY), sorted(base._REGISTRY)
found = {}
real = base.register

def recording(scenario):
    found[scenario.name] = sys._getframe(1).f_globals["__name__"].rpartition(".")[2]
    return real(scenario)

base.register = recording  # the scenario files bind register at their import
for m in sorted(m.name for m in pkgutil.iter_modules(pkg.__path__)):
    if m != "base":
        importlib.import_module(f"zmpjax.scenarios.{m}")
print(json.dumps([found, pkg.MODULES, before, pkg.scenario_names()]))
"""
    found, table, before, after = json.loads(run_python(code).splitlines()[-1])
    assert found == table
    assert before == after == sorted(table)


def test_get_scenario_imports_only_its_module_and_suggests_close_names():
    code = """
import json, sys
from zmpjax.scenarios import get_scenario
sc = get_scenario("cart_walking")
loaded = sorted(m for m in sys.modules if m.startswith("zmpjax.scenarios."))
try:
    get_scenario("cart_walkin")
except KeyError as err:
    message = err.args[0]
print(json.dumps([sc.name, loaded, message]))
"""
    name, loaded, message = json.loads(run_python(code).splitlines()[-1])
    assert name == "cart_walking"
    assert loaded == ["zmpjax.scenarios.base", "zmpjax.scenarios.cart_walking"]
    assert "unknown scenario 'cart_walkin' (did you mean 'cart_walking'?)" in message
    assert "four_link_tracking" in message  # known names listed without importing them


def test_get_scenario_in_process_errors():
    from zmpjax.scenarios import get_scenario, scenario_names

    with pytest.raises(KeyError, match=r"did you mean 'four_link_basin'\?"):
        get_scenario("four_link_basn")
    with pytest.raises(KeyError, match="known: cart_frontal, "):
        get_scenario("zzz")
    assert get_scenario("cart_walking_3d_robustness").name == "cart_walking_3d_robustness"
    assert {"cart_walking", "cart_frontal_robustness"} <= set(scenario_names())


def test_a_folder_named_zmpjax_in_the_working_folder_does_not_shadow_the_package(tmp_path):
    """Issue 31 item 11: a script run beside a clone named ``zmpjax/`` (a folder without
    ``__init__.py``) imported that folder as a namespace package, and the README's snippet
    failed with "module 'zmpjax' has no attribute 'preview_gains'". The src layout makes
    the editable install a plain path entry, so the regular package wins over a namespace
    portion wherever it is on ``sys.path``; a wheel installs a regular package too."""
    clone = tmp_path / "zmpjax"
    (clone / "docs").mkdir(parents=True)
    (clone / "README.md").write_text("a clone of the repository\n")
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            "import zmpjax; print(zmpjax.__file__); print(callable(zmpjax.preview_gains))",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    file, ok = proc.stdout.split()
    assert file.endswith("__init__.py") and not file.startswith(str(clone)) and ok == "True"
