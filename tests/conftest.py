"""Shared test setup: float64 JAX (imported through zmpjax), headless matplotlib."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import zmpjax  # noqa: F401  (enables jax_enable_x64)
