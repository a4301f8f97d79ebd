"""zmpjax: JAX-accelerated robustness sweeps of ZMP preview-control walking.

Importing zmpjax enables float64 in JAX (``jax_enable_x64``): the preview
gains and reference results need it (SPEC §1); the float32 throughput mode
casts explicitly.
"""

import jax

jax.config.update("jax_enable_x64", True)

__version__ = "0.1.0"
