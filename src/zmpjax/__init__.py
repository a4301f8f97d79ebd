"""zmpjax: JAX-accelerated robustness sweeps of ZMP preview-control walking.

Importing zmpjax enables float64 in JAX (``jax_enable_x64``): the preview
gains and reference results need it (SPEC §1). It does so without importing JAX
(~2.4 s CPU, issue 26): where JAX is already imported it updates JAX's config, else it
sets ``JAX_ENABLE_X64=1``, which JAX reads when it is first imported. Every submodule
(``import zmpjax.sweep.engine``) runs this file first, so JAX comes later. It also sets
``OPENBLAS_NUM_THREADS=1`` unless the environment names a count: jaxlib's CPU LAPACK
calls go to SciPy's OpenBLAS, which (loaded lazily, on the first LAPACK call) would
otherwise start its own thread pool; with one JAX device per core (the CLI) its threads
contended with the devices' and made the four-link MPC on 2 devices as slow as on one
(26 vs 12 ms per run at batch 256, benchmarks/RESULTS.md issue 14). The matrices here are
small (n ≤ ~100), where OpenBLAS gains nothing from threads.

Public names (SPEC §6, issue 2): :func:`dare`, :func:`preview_gains`,
:func:`lqr_gains`, :func:`in_lqr_basin`, :func:`in_zmp_limit_basin`,
:func:`max_single_support_impulse`, :func:`walking_pattern`,
:func:`cart_walking` (with :func:`cart_walking_params`),
:func:`cart_single_support`, :func:`load`, and the four-link model
:mod:`zmpjax.four_link` (``mass_matrix``, ``bias``, ``com``, ``zmp``,
``impulse_velocity``, ``reference_pose``).

The public names are resolved on first use (PEP 562: :data:`_PUBLIC` says which module
holds each), so ``import zmpjax`` and the command line's parser import neither JAX nor
pandas: ``zmpjax --help`` answers in a fraction of a second.
"""

import importlib
import os
import sys

from zmpjax import _signals

if _signals.is_program():  # Ctrl-C / SIGTERM: one line and exit 130 / 143 at once, even now
    _signals.exit_on_signals()

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before SciPy's OpenBLAS loads (docstring)
os.environ["JAX_ENABLE_X64"] = "1"  # read by JAX when first imported (also by Dask workers)
if "jax" in sys.modules:
    sys.modules["jax"].config.update("jax_enable_x64", True)

from zmpjax._version import __version__

_PUBLIC: dict[str, str] = {
    "CartWalkingParams": "zmpjax.scenarios.cart_walking",
    "PreviewGains": "zmpjax.control.preview",
    "capture_point": "zmpjax.control.zmp_limit",
    "cart_single_support": "zmpjax.scenarios.cart_single_support",
    "cart_walking": "zmpjax.scenarios.cart_walking",
    "cart_walking_params": "zmpjax.scenarios.cart_walking",
    "dare": "zmpjax.control.dare",
    "get_scenario": "zmpjax.scenarios",
    "in_lqr_basin": "zmpjax.control.lqr",
    "in_lqr_basin_explicit": "zmpjax.control.basins",
    "in_zmp_limit_basin": "zmpjax.control.zmp_limit",
    "load": "zmpjax.sweep.storage",
    "lqr_gains": "zmpjax.control.lqr",
    "lqr_zmp_peak": "zmpjax.control.lqr",
    "max_single_support_impulse": "zmpjax.control.zmp_limit",
    "preview_gains": "zmpjax.control.preview",
    "preview_reference": "zmpjax.control.preview",
    "scenario_names": "zmpjax.scenarios",
    "walking_pattern": "zmpjax.gait",
}
"""Public name -> the module that defines it (``four_link`` is the submodule itself)."""

__all__ = [
    "CartWalkingParams",
    "PreviewGains",
    "__version__",
    "capture_point",
    "cart_single_support",
    "cart_walking",
    "cart_walking_params",
    "dare",
    "four_link",
    "get_scenario",
    "in_lqr_basin",
    "in_lqr_basin_explicit",
    "in_zmp_limit_basin",
    "load",
    "lqr_gains",
    "lqr_zmp_peak",
    "max_single_support_impulse",
    "preview_gains",
    "preview_reference",
    "scenario_names",
    "walking_pattern",
]


def __getattr__(name: str) -> object:
    """A public name of :data:`_PUBLIC` (or ``four_link``), imported on first use."""
    if name == "four_link":
        value = importlib.import_module("zmpjax.four_link")
    elif name in _PUBLIC:
        value = getattr(importlib.import_module(_PUBLIC[name]), name)
    else:
        raise AttributeError(f"module 'zmpjax' has no attribute {name!r}")
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
