"""Phase boundaries by integer sample indices (issue 27, point 4).

Every boundary of the gaits below (support switches, transfer midpoints, step
ends) falls exactly on a sample of the 5 ms and 1 ms grids in exact decimal
arithmetic. The expected phase of each sample comes from Python's exact
rationals (:class:`fractions.Fraction`), independent of the pattern code; a
sample on a boundary belongs to the phase that starts there. With float times
(3.13 − 2.5 = 0.6299999… < 0.63) the old code put 7 samples of the first gait in
the wrong phase.
"""

import functools
from fractions import Fraction as F

import jax
import numpy as np
import pytest

from zmpjax.gait import walking_pattern
from zmpjax.gait.frontal import frontal_pattern
from zmpjax.gait.timing import GaitTiming, LateralGait

# (step_time, double_support) of the regular steps; accel 2.5 s / 0.5, stop 2.5 s / 0.7
GAITS = [("0.9", "0.3"), ("0.75", "0.2"), ("1.0", "0.5"), ("0.6", "0.35"), ("0.45", "0.4")]
STEPS = 4
# the declared acceleration / stopping steps and settle phase (GaitTiming; _expected's table)
_PHASES = ("accel_step_time", "accel_double_support", "stop_step_time", "stop_double_support")
TIMING = {k: getattr(GaitTiming(), k) for k in (*_PHASES, "settle_time")}
FIRST = LateralGait().first_support  # the declared first support foot


def _expected(step_time, ds, dt, n):
    """(double_support, stance slot) per sample k from exact rationals, and whether every
    boundary is a sample: a boundary b lies on sample b/dt, an integer in exact arithmetic."""
    table = [(F("2.5"), F("0.5"))] + [(F(step_time), F(ds))] * STEPS + [(F("2.5"), F("0.7"))]
    k = np.arange(n)
    in_ds = np.zeros(n, bool)
    stance = np.full(n, len(table))  # after the walk: the last foothold
    start, on_grid = F(0), True
    for j, (T, f) in enumerate(table):
        b = [start, start + (1 - f) * T, start + (1 - f / 2) * T, start + T]
        on_grid &= all((x / dt).denominator == 1 for x in b)
        k0, k_ds, k_mid, k1 = (int(x / dt) for x in b)
        step = (k >= k0) & (k < k1)
        in_ds[step] = k[step] >= k_ds
        stance[step] = np.where(k[step] >= k_mid, j + 1, j)
        start += T
    return in_ds, stance, on_grid


@pytest.mark.parametrize("dt", ["0.005", "0.001"])
@pytest.mark.parametrize("gait", GAITS)
def test_samples_on_every_boundary_fall_in_the_phase_that_starts_there(gait, dt):
    step_time, ds = gait
    d_S, r = 0.3, 0.105
    n = int(12 / F(dt)) + 1  # past every gait's end (one compile per grid)
    kw = dict(step_time=float(step_time), double_support=float(ds), n_steps=STEPS, **TIMING)
    static = dict(n_samples=n, max_steps=STEPS, region="stance")
    sag = jax.jit(functools.partial(walking_pattern, **static))(
        dt=float(dt), step_size=d_S, rot_half_width=r, **kw
    )
    in_ds, stance, on_grid = _expected(step_time, ds, F(dt), n)
    assert on_grid  # every boundary of the gait is a sample
    assert np.array_equal(np.asarray(sag.double_support), in_ds)
    # the stance region is [F - r, F + r] about the stance foothold F_j = j d_S
    np.testing.assert_allclose(np.asarray(sag.lower) + r, d_S * stance, atol=1e-12)
    fro = jax.jit(functools.partial(frontal_pattern, first_support=FIRST, **static))(
        dt=float(dt), step_width=0.2, rot_half_width=0.05, **kw
    )
    assert np.array_equal(np.asarray(fro.double_support), in_ds)
    # frontal stance switches at the same samples as the sagittal one
    lat = np.asarray(fro.lower)
    assert np.array_equal(np.diff(lat) != 0, np.diff(stance) != 0)
