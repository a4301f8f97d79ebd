"""The single-support figures are written as non-empty PNG and PDF files."""

from __future__ import annotations

import pytest

import zmpjax  # noqa: F401  (float64)
from zmpjax.analysis.cart_figures import single_support_figures


@pytest.mark.slow
def test_single_support_figures_written(tmp_path):
    paths = single_support_figures(tmp_path)
    names = sorted(p.name for p in paths)
    assert len(names) == 8
    assert {p.suffix for p in paths} == {".png", ".pdf"}
    for p in paths:
        assert p.parent == tmp_path
        assert p.stat().st_size > 5_000
    for p in paths:
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        else:
            assert p.read_bytes()[:5] == b"%PDF-"
