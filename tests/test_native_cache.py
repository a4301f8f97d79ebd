"""The native kernels' cache is private and checked (issue 31, items 1 and 2).

Every load runs in a fresh process, as a sweep with ``mpc_qp_backend: native`` would, with
``ZMPJAX_CACHE`` pointing at a temporary folder. The compiler is a stand-in (``CXX``: a
script that copies a library the real compiler built once for this module), so a rebuild
costs nothing and the library's name is the same in every process. Cases:

- a library truncated in the cache (``truncate -s 100000``: SIGBUS when mapped) is rebuilt
  with one notice, never mapped;
- a planted library with a valid-looking SHA-256 record, in a cache folder writable by
  other users: the folder is not used (one notice), the planted constructor never runs;
- a planted library owned by another uid in the user's own folder (where the test may
  ``chown``, i.e. as root), and one that is a symbolic link: rebuilt, never loaded.
"""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from zmpjax.control.qp import native

pytestmark = pytest.mark.spawns  # builds the native library in child processes

LOAD = (
    "from zmpjax.control.qp import native; native.load(); "
    "print(native._library_path(native._compiler()))"
)
PLANTED_C = textwrap.dedent(
    """
    #include <stdio.h>
    #include <stdlib.h>
    __attribute__((constructor)) static void planted(void) {
        FILE *f = fopen(getenv("PLANTED_MARKER"), "w");
        if (f) { fputs("planted constructor ran", f); fclose(f); }
    }
    """
)


def _load(cache: Path, cxx: Path, marker: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "ZMPJAX_CACHE": str(cache), "CXX": str(cxx)}
    env["PLANTED_MARKER"] = str(marker)
    return subprocess.run(
        [sys.executable, "-c", LOAD], env=env, capture_output=True, text=True, timeout=300
    )


@pytest.fixture(scope="module")
def toolchain(tmp_path_factory):
    """(stand-in compiler, a planted shared object): the real compiler builds the kernels
    once (a fresh process, its own cache), the stand-in copies that library to ``-o``."""
    real = native._compiler()
    assert real, "these tests need the C++ compiler the native backend builds with (g++)"
    base = tmp_path_factory.mktemp("native_toolchain")
    proc = subprocess.run(
        [sys.executable, "-c", LOAD],
        env={**os.environ, "ZMPJAX_CACHE": str(base / "real")},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    pristine = base / "pristine.so"
    shutil.copy(proc.stdout.strip().splitlines()[-1], pristine)
    cxx = base / "fake-cxx"
    cxx.write_text(
        "#!/bin/sh\n"
        'while [ "$#" -gt 0 ]; do [ "$1" = -o ] && out="$2"; shift; done\n'
        f'cp "{pristine}" "$out"\n'
    )
    cxx.chmod(0o755)
    src = base / "planted.c"
    src.write_text(PLANTED_C)
    planted = base / "planted.so"
    subprocess.run([real, "-shared", "-fPIC", "-o", str(planted), str(src)], check=True)
    return cxx, planted, pristine


def _plant(folder: Path, name: str, planted: Path) -> Path:
    """The planted library under the kernel's name, with a SHA-256 record that matches it."""
    lib = folder / name
    shutil.copy(planted, lib)
    lib.with_suffix(".sha256").write_text(native._digest(lib) + "\n")
    return lib


def test_a_truncated_library_is_rebuilt_never_mapped(toolchain, tmp_path):
    cxx, _, pristine = toolchain
    first = _load(tmp_path / "cache", cxx, tmp_path / "marker")
    assert first.returncode == 0 and first.stderr == "", first.stderr
    lib = Path(first.stdout.strip().splitlines()[-1])
    assert stat.S_IMODE(os.stat(lib.parent).st_mode) == 0o700
    assert native._digest(lib) == native._digest(pristine)
    os.truncate(lib, 100_000)  # the case: SIGBUS (exit 135) when loaded
    again = _load(tmp_path / "cache", cxx, tmp_path / "marker")
    assert again.returncode == 0, (again.returncode, again.stderr)
    notice = again.stderr.strip().splitlines()
    assert len(notice) == 1 and "SHA-256 differs" in notice[0] and "rebuilding" in notice[0]
    assert native._digest(lib) == native._digest(pristine)
    # a library whose record is missing (built by something else) is rebuilt too
    lib.with_suffix(".sha256").unlink()
    third = _load(tmp_path / "cache", cxx, tmp_path / "marker")
    assert third.returncode == 0 and "no recorded SHA-256" in third.stderr, third.stderr


def test_a_folder_others_can_write_is_not_used(toolchain, tmp_path):
    cxx, planted, _ = toolchain
    folder = tmp_path / "cache" / "native"
    folder.mkdir(parents=True)
    folder.chmod(0o777)
    _plant(folder, native._library_name(str(cxx)), planted)
    marker = tmp_path / "marker"
    proc = _load(tmp_path / "cache", cxx, marker)
    assert proc.returncode == 0, proc.stderr
    notice = proc.stderr.strip().splitlines()
    assert len(notice) == 1 and "writable by other users" in notice[0], notice
    assert not marker.exists(), "the planted library's constructor ran"
    used = Path(proc.stdout.strip().splitlines()[-1])
    assert used.parent != folder and stat.S_IMODE(os.stat(used.parent).st_mode) == 0o700
    shutil.rmtree(used.parent)


@pytest.mark.parametrize("how", ["other_uid", "symlink"])
def test_a_planted_library_in_the_users_folder_is_rebuilt(toolchain, tmp_path, how):
    cxx, planted, pristine = toolchain
    folder = tmp_path / "cache" / "native"
    folder.mkdir(parents=True, mode=0o700)
    name = native._library_name(str(cxx))
    if how == "other_uid":
        lib = _plant(folder, name, planted)
        if os.geteuid() == 0:
            os.chown(lib, 65534, 65534)  # nobody
            expected = "owned by uid 65534"
        else:  # no chown without root: a library others may rewrite is refused as well
            lib.chmod(0o666)
            expected = "writable by other users"
    else:
        elsewhere = _plant(tmp_path, "elsewhere.so", planted)
        (folder / name).symlink_to(elsewhere)
        (folder / name).with_suffix(".sha256").write_text(native._digest(elsewhere) + "\n")
        expected = "not a regular file"
    marker = tmp_path / "marker"
    proc = _load(tmp_path / "cache", cxx, marker)
    assert proc.returncode == 0, proc.stderr
    notice = proc.stderr.strip().splitlines()
    assert len(notice) == 1 and expected in notice[0] and "rebuilding" in notice[0], notice
    assert not marker.exists(), "the planted library's constructor ran"
    rebuilt = folder / name
    assert not rebuilt.is_symlink() and native._digest(rebuilt) == native._digest(pristine)
    assert os.stat(rebuilt).st_uid == os.getuid()
