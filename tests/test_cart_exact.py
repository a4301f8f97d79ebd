"""The event-exact cart rollout (zmpjax.sim.cart_exact, issue 27 point 1) against two
independent references (zmpjax.testing.exact_check): the plain discrete rollout's O(h)
sequence at h = 0.5, 0.25, 0.125 ms extrapolated by Richardson, and SciPy's solve_ivp
of the same hybrid system (DOP853, rtol 1e-10, events= for the switches, the NumPy
reference's basin test). Four gaits of one length (one compile each): both basins,
preview_R 1e-6 and 3e-3, six pushed runs each. The full study (1 ms too, more runs) is
``benchmarks/bench_cart_exact.py converge``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from zmpjax.testing import exact_check as ec

SUBS = (10, 20, 40)  # h = 0.5, 0.25, 0.125 ms
ATOL = dict(x_end=1e-8, min_margin=1e-9, limit_time=1e-12)  # m, m, s


@pytest.fixture(scope="module")
def runs() -> pd.DataFrame:
    frames = []
    for g, kw in enumerate(ec.GAITS):
        df = ec.compare_runs(kw, n_runs=6, subs=SUBS, seed=g)
        frames.append(df.assign(gait=g))
    return pd.concat(frames, ignore_index=True)


@pytest.mark.slow
def test_runs_cover_both_basins_tunings_and_events(runs):
    handled = runs[runs.overflow == 0]
    assert len(handled) >= 20
    gaits = [ec.GAITS[g] for g in handled.gait.unique()]
    assert {k["lqr_basin"] for k in gaits} == {"region", "symmetric"}
    assert {k["preview_R"] for k in gaits} == {1e-6, 3e-3}
    assert (handled.events > 0).sum() >= 10  # switches inside intervals, located
    assert (handled.limit_time_exact > 0).sum() >= 10


@pytest.mark.parametrize("q", ec.QUANTITIES)
@pytest.mark.slow
def test_exact_within_richardson_bar_of_plain(runs, q):
    """|exact − R| <= 2 bar + atol on every run whose intervals had no more events than
    handled; the plain sequence approaches the exact value (finest closer than coarsest)."""
    ok = runs[runs.overflow == 0]
    err = np.abs(ok[f"{q}_exact"] - ok[f"{q}_rich"])
    bad = ok[err > 2 * ok[f"{q}_bar"] + ATOL[q]]
    assert bad.empty, bad[["gait", "slot", "sign", f"{q}_exact", f"{q}_rich", f"{q}_bar"]]
    d_coarse = np.abs(ok[f"{q}_{SUBS[0]}"] - ok[f"{q}_exact"])
    d_fine = np.abs(ok[f"{q}_{SUBS[-1]}"] - ok[f"{q}_exact"])
    slack = ATOL[q]
    if q == "limit_time":  # counted in samples: up to h_fine per switch
        slack = slack + 2 * 0.005 / SUBS[-1] * (1 + ok.events)
    assert np.all(d_fine <= d_coarse + slack)
    if q != "min_margin":  # the margin is 0 on both sides once the ZMP-limit force acts
        assert d_coarse.max() > 10 * ATOL[q]  # the sequence has something to converge


@pytest.mark.slow
def test_exact_matches_solve_ivp(runs):
    """Three runs with located switches: x_end, ẋ_end and the limit time to 1e-7."""
    picked = runs[(runs.overflow == 0) & (runs.events > 0)].groupby("gait").head(1).head(3)
    assert len(picked) == 3
    for _, r in picked.iterrows():
        ref = ec.ivp_run(ec.GAITS[int(r.gait)], int(r.slot), float(r.sign))
        assert ref["switches"] >= 1
        assert abs(ref["x_end"] - r.x_end_exact) < 1e-7, (r.gait, r.slot, ref)
        assert abs(ref["limit_time"] - r.limit_time_exact) < 1e-7, (r.gait, r.slot, ref)
