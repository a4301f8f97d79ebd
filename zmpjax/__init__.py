"""zmpjax: JAX-accelerated robustness sweeps of ZMP preview-control walking.

Importing zmpjax enables float64 in JAX (``jax_enable_x64``): the preview
gains and reference results need it (SPEC §1). It also sets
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
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before SciPy's OpenBLAS loads (docstring)

import jax

jax.config.update("jax_enable_x64", True)

from zmpjax import four_link  # noqa: E402
from zmpjax._version import __version__  # noqa: E402
from zmpjax.control.basins import in_lqr_basin_explicit  # noqa: E402
from zmpjax.control.dare import dare  # noqa: E402
from zmpjax.control.lqr import in_lqr_basin, lqr_gains, lqr_zmp_peak  # noqa: E402
from zmpjax.control.preview import PreviewGains, preview_gains, preview_reference  # noqa: E402
from zmpjax.control.zmp_limit import (  # noqa: E402
    capture_point,
    in_zmp_limit_basin,
    max_single_support_impulse,
)
from zmpjax.gait import walking_pattern  # noqa: E402
from zmpjax.scenarios import get_scenario, scenario_names  # noqa: E402
from zmpjax.scenarios.cart_single_support import cart_single_support  # noqa: E402
from zmpjax.scenarios.cart_walking import (  # noqa: E402
    CartWalkingParams,
    cart_walking,
    cart_walking_params,
)
from zmpjax.sweep.storage import load  # noqa: E402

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
