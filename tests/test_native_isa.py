"""The native kernels' build is chosen for the CPU and keyed by it (issue 30).

With AVX-512F the library is built with ``native.FLAGS`` (the 8-lane path, unchanged);
without it with ``native.NARROW_FLAGS`` (4 lanes, v8 as two AVX2 halves); the choice is
read here from /proc/cpuinfo, not from the code under test. ``ZMPJAX_NATIVE_ISA=avx2``
builds the narrow path on any CPU (``-mno-avx512f``), under another library name, so a
cache never hands one build for the other. No compiler runs here: the numerical checks of
each path against ``dual`` are tests/test_qp.py's (on the path of the CPU at hand) and
``benchmarks/bench_native_isa.py`` (both paths side by side on an AVX-512 CPU).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from zmpjax.control.qp import native


def _cpu_has_avx512f() -> bool:
    path = Path("/proc/cpuinfo")
    if not path.exists():
        return False
    for line in path.read_text().splitlines():
        if line.startswith("flags"):
            return "avx512f" in line.split(":", 1)[1].split()
    return False


def test_the_cpu_picks_the_flags(monkeypatch):
    monkeypatch.delenv(native.ISA_ENV, raising=False)
    expected = native.FLAGS if _cpu_has_avx512f() else native.NARROW_FLAGS
    assert native._flags() == expected
    assert "-march=native" in native.FLAGS and "-march=native" in native.NARROW_FLAGS
    assert "-mprefer-vector-width=512" in native.FLAGS
    assert not any("512" in f for f in native.NARROW_FLAGS)


def test_the_narrow_build_is_forced_and_named_apart(monkeypatch):
    monkeypatch.delenv(native.ISA_ENV, raising=False)
    default = native._library_name("g++")
    monkeypatch.setenv(native.ISA_ENV, "avx2")
    assert native._flags() == (*native.NARROW_FLAGS, "-mno-avx512f")
    forced = native._library_name("g++")
    assert forced != default
    monkeypatch.setenv(native.ISA_ENV, "native")
    assert native._library_name("g++") == default


def test_an_unknown_isa_is_a_clear_error(monkeypatch):
    monkeypatch.setenv(native.ISA_ENV, "sse9")
    with pytest.raises(native.NativeUnavailable, match=r"ZMPJAX_NATIVE_ISA='sse9'"):
        native._flags()
