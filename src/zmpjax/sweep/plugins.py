"""Plug-ins: pattern generators and controllers registered from outside the package.

A plug-in is a Python module that, when imported, registers its specs with
:func:`zmpjax.control.registry.register_generator`,
:func:`~zmpjax.control.registry.register_controller` or
:func:`~zmpjax.control.registry.register_stabiliser`. A sweep file names its
plug-ins under ``plugins:``, each an importable module name (``my_lab.zmp``) or a
``.py`` file (a relative path is resolved against the sweep file's folder); an
installed package declares its modules in the entry-point group ``zmpjax.plugins``
(loaded by every sweep). A plug-in's parameters become sweep columns of the scenarios
that take its generator or controller, validated like every other parameter
(:meth:`zmpjax.scenarios.base.Scenario.extended`).

Each loaded plug-in is a :class:`Plugin` carrying its source text and its SHA-256,
which is part of the sweep's dataset identity (:attr:`zmpjax.sweep.schema.Sweep.identity`):
a changed plug-in does not resume into the parts of the old one. A file plug-in runs
from that text (as module ``zmpjax_plugin_<stem>_<sha12>``), so a Dask worker runs the
client's file without having it (the text travels with the pickled sweep,
:func:`install`); a module plug-in is imported on the worker, and a worker that cannot
import it, or holds another version of it, fails with one line.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import inspect
import os
import sys
import types
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from zmpjax.config import ConfigError
from zmpjax.control import registry

ENTRY_POINTS = "zmpjax.plugins"


@dataclass(frozen=True)
class Plugin:
    """A loaded plug-in: ``ref`` as the sweep file (or entry point) names it, ``kind``
    ``"file"`` or ``"module"``, ``module`` the module name it runs as, ``source`` its text
    (a module plug-in's: its file's) and ``sha256`` that text's hash."""

    ref: str
    kind: str
    module: str
    source: str
    sha256: str


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


_REGISTERED: dict[str, list] = {}  # module -> [(registry, spec)] it registered


def _exec_file(module: str, path: str, source: str, sha: str) -> None:
    """Run ``source`` as module ``module`` (once per process: its name holds its hash;
    loaded again, its specs are registered again, over those of another version)."""
    registries = (registry.GENERATORS, registry.CONTROLLERS, registry.STABILISERS)
    if module in sys.modules:
        for reg, spec in _REGISTERED.get(module, ()):
            if spec.name not in reg or reg[spec.name] is not spec:
                reg.register(spec)
        return
    before = [dict(zip(reg, reg.specs(), strict=True)) for reg in registries]
    mod = types.ModuleType(module)
    mod.__file__ = path
    mod.__zmpjax_sha256__ = sha
    sys.modules[module] = mod  # before running it: its dataclasses look their module up
    try:
        exec(compile(source, path, "exec"), mod.__dict__)
    except BaseException:
        del sys.modules[module]
        raise
    _REGISTERED[module] = [
        (reg, spec)
        for reg, old in zip(registries, before, strict=True)
        for spec in reg.specs()
        if old.get(spec.name) is not spec
    ]


def _module_source(mod: types.ModuleType) -> str:
    try:
        return inspect.getsource(mod)
    except (OSError, TypeError):
        return ""


def load(ref: str, base_dir: Path | None = None, where: str = "plugins") -> Plugin:
    """Load plug-in ``ref`` (a module name or a ``.py`` file, relative to ``base_dir``);
    ConfigError (one line, at ``where``) when it cannot be found or fails to load."""
    if ref.endswith(".py") or os.sep in ref or "/" in ref:
        path = Path(ref).expanduser()
        path = path if path.is_absolute() else (base_dir or Path(".")) / path
        if not path.is_file():
            raise ConfigError(f"{where}: plug-in file not found: {path}")
        source = path.read_text()
        sha = _sha(source)
        stem = "".join(ch if ch.isalnum() else "_" for ch in path.stem)
        module = f"zmpjax_plugin_{stem}_{sha[:12]}"
        try:
            _exec_file(module, str(path.resolve()), source, sha)
        except Exception as err:
            raise ConfigError(f"{where}: {path}: {type(err).__name__}: {err}") from None
        return Plugin(ref, "file", module, source, sha)
    try:
        mod = importlib.import_module(ref)
    except Exception as err:
        raise ConfigError(
            f"{where}: cannot import plug-in module {ref!r}: {type(err).__name__}: {err}"
        ) from None
    source = _module_source(mod)
    sha = _sha(source)
    mod.__zmpjax_sha256__ = sha
    return Plugin(ref, "module", ref, source, sha)


def _builtins() -> None:
    """Register the built-in generators, controllers and stabilisers (their modules)."""
    for module in ("zmpjax.control.generators", "zmpjax.sim.four_link", "zmpjax.sim.cart"):
        importlib.import_module(module)


def load_all(refs: Iterable[str], base_dir: Path | None, path: str) -> tuple[Plugin, ...]:
    """The entry-point plug-ins (:func:`entry_point_plugins`) and those of a sweep file
    ``path`` (``refs``, its ``plugins:`` list, relative to ``base_dir``), in that order;
    the built-in generators and controllers are registered first (a plug-in cannot take
    their names)."""
    _builtins()
    own = tuple(load(r, base_dir, f"{path}: plugins[{i}]") for i, r in enumerate(refs))
    return (*entry_point_plugins(), *own)


@functools.cache
def entry_point_plugins() -> tuple[Plugin, ...]:
    """The modules installed packages declare in the entry-point group ``zmpjax.plugins``
    (each imported once per process)."""
    from importlib.metadata import entry_points

    out = []
    for ep in entry_points(group=ENTRY_POINTS):
        try:
            mod = ep.load()
        except Exception as err:
            raise ConfigError(
                f"entry point {ENTRY_POINTS}:{ep.name} ({ep.value}): {type(err).__name__}: {err}"
            ) from None
        if isinstance(mod, types.ModuleType):
            name = mod.__name__
        else:
            name = ep.value.split(":")[0]
            mod = importlib.import_module(name)
        source = _module_source(mod)
        sha = _sha(source)
        mod.__zmpjax_sha256__ = sha
        out.append(Plugin(f"entry point {ep.name}", "module", name, source, sha))
    return tuple(out)


def install(plugins: Iterable[Plugin]) -> None:
    """Make ``plugins`` (a pickled sweep's, on a Dask worker) registered in this process:
    a file plug-in runs from its shipped text; a module plug-in is imported and must be
    the client's version. RuntimeError (one line) naming the worker otherwise."""
    host = f"{os.uname().nodename}:{os.getpid()}"
    plugins = tuple(plugins)
    if plugins:
        _builtins()
    for p in plugins:
        if p.kind == "file":
            _exec_file(p.module, p.ref, p.source, p.sha256)
            continue
        try:
            mod = importlib.import_module(p.module)
        except Exception as err:
            raise RuntimeError(
                f"plug-in {p.ref!r}: module {p.module!r} is not importable on worker {host} "
                f"({type(err).__name__}: {err}); install it there or name it as a .py file"
            ) from None
        sha = _sha(_module_source(mod))
        if sha != p.sha256:
            raise RuntimeError(
                f"plug-in {p.ref!r}: worker {host} holds another version of module "
                f"{p.module!r} (sha256 {sha[:12]}, the client's {p.sha256[:12]})"
            )
        mod.__zmpjax_sha256__ = sha


def worker_problem(plugins: Iterable[Plugin]) -> str:
    """On a Dask worker (``client.run``): "" when :func:`install` succeeds, else its
    one-line message (checked before the sweep is sent, so that a worker without a
    plug-in fails in one line instead of deep inside Dask's deserialisation)."""
    try:
        install(plugins)
    except Exception as err:  # reported to the client as one line
        return str(err).splitlines()[0] if str(err) else type(err).__name__
    return ""
