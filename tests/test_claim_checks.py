"""No claim of the report agrees by construction: a planted wrong fact flips every check.

Every :class:`ClaimSpec` of the report's modules is found by walking
``zmpjax.analysis.report`` (module attributes, and the tuples and dicts of specs
they hold), so a new claim is covered as soon as it exists: it needs agreeing facts
in :data:`AGREEING` (the test fails otherwise). For each spec, the facts its check
reads are recorded while it judges the agreeing facts; each of them is then planted
wrong (a boolean flipped; a number moved by ±1, ×2, ÷2, to 0, negated or by ±0.1 %;
inside lists, tuples and dicts one element at a time) and the verdict must change
for at least one planted value of every fact read. A differing verdict must give
its reason.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Iterator, Mapping

import pytest

import zmpjax.analysis.report as report
from zmpjax.analysis.report import table_2_2 as t22
from zmpjax.analysis.report.claims import ClaimSpec


def _specs() -> dict[str, ClaimSpec]:
    """Every ClaimSpec defined or held by a module of the report package, by heading."""
    found: dict[int, ClaimSpec] = {}
    for info in pkgutil.iter_modules(report.__path__):
        module = importlib.import_module(f"{report.__name__}.{info.name}")
        for value in vars(module).values():
            if isinstance(value, dict):
                value = tuple(value.values())
            for spec in value if isinstance(value, tuple | list) else (value,):
                if isinstance(spec, ClaimSpec):
                    found[id(spec)] = spec
    by_figure = {s.figure: s for s in found.values()}
    assert len(by_figure) == len(found), "two claim specs share a heading"
    return by_figure


SPECS = _specs()

# the other facts of some claims (their texts only)
TRACKING = dict(all_stable=True, rms_ratio_mapped=46.0, rms_mapped_mfc=3e-6, mapping_rms=3e-4)
BASIN = dict(jaccard_inside_heel=[0.92, 0.99], lost_inside=[("mfc", 2, 2, 2.8), ("mpc", 0, 0, 0)])
PUSH_BOUND = dict(box=dict(t22.THESIS_TABLE), shown="", at_edge=False, limit=3)

# heading -> facts under which the claim agrees (values as a report measures them)
AGREEING = {
    "Fig. 2.2–2.4": dict(
        lqr_v0=0.2,
        lqr_zmp_peak=0.0779,
        lqr_x_peak=0.027,
        lqr_x_end=5e-5,
        limit_v0=0.33,
        limit_zmp_peak=0.105,
        limit_x_peak=0.0586,
        limit_x_end=-6470.7,
        combined_v0=0.33,
        combined_zmp_peak=0.105,
        combined_x_peak=0.0586,
        combined_x_end=1.1e-4,
        jaccard_lqr=0.996,
        jaccard_combined=0.997,
        grid=121,
    ),
    "Fig. 2.5a": dict(decreasing=True, sim_rel_error=0.001),
    "Fig. 2.5b": dict(increasing=True),
    "Fig. 2.6b": dict(threshold_ok=True, margin_needed=True, stable_ds=[0.3, 0.4]),
    "Fig. 2.7": dict(inside_ok=True, high_ok=True, outside_unstable=5),
    "Fig. 2.8 (z_c 0.5 m)": dict(critical_unstable=2),
    "Fig. 2.8 (z_c 0.9 m)": dict(critical_unstable=2),
    "Fig. 2.8 (40–80 %)": dict(band_unstable=0),
    "Fig. 2.9": dict(with_ok=True, without_all_unstable=True),
    "Table 2.2, the bounds the thesis set": dict(inside=40, failing_inside=0),
    "Table 2.2, d_S ≤ 0.45 m (from the push test)": PUSH_BOUND,
    "Table 2.2, f_DS ≥ 40 % (from the push test)": PUSH_BOUND,
    "Fig. 3.5b": dict(TRACKING, rms_ratio=3.0),
    "Fig. 3.7a": dict(
        x0=0.0,
        v0=0.65,
        stable=dict(mfc=True, mpc=True),
        zmp_excess=dict(mfc=0.0, mpc=0.0),
        excess_time=dict(mfc=0.0, mpc=0.02),
        com_end=dict(mfc=0.0677, mpc=0.0675),
        cart_end=0.0676,
    ),
    "Fig. 3.7b": dict(BASIN, jaccard_inside=[0.95, 0.99], outside_counts=[(3, 4), (2, 4)]),
    "Fig. 3.8a ranking": dict(ranking=True, saturated=False),
    "Fig. 3.8a ratios": dict(max_ratio=dict(mpc_mfc=4.9, mpc_atr=1.2, atr_mfc=4.5)),
    "Fig. 3.8a vs the cart line": dict(mpc_over_cart=[1.1, 1.2]),
    "Fig. 3.8b": dict(max_impulse_fwd=[(20.0, 40.0, 45.0)]),
    "Table 3.2": dict(speedup=200.0),
    "§2 intro, §4.2: the frontal plane": dict(frontal_only_failures=0),
    "Eq. 2.25 laterally: capture-point basin": dict(agreement=[(16, 16), (18, 18)]),
    "Frontal plane, mid-walk push": dict(mid_first_fail=1.0, mid_monotone=True),
    "Frontal plane, mirror symmetry": dict(mirror=True),
    "cart_walking_3d": dict(conjunction=True),
    "Outlook §4.2 (MFC, y_c 0.7 m)": dict(improvement=0.2),
    "Constraints": dict(poses=[(5e-4, True), (2e-4, True)]),
    "Surrogate": dict(configured_rho=[0.95], best={}),
    "Seed 2, Fig. 2–3": dict(zmp_error=1e-3, com_end=1e-4),
    "Seed 2, Fig. 4": dict(lim_excess=0.0, converged=True, free_excess=0.01),
    "Seed 2, eq. 12 over the sweep": dict(least_margin=0.02, bound_margin=0.02, qp_failures=0),
    "Seed 2, robustness": dict(stable=dict(predictive_constrained=0.9, preview=0.8)),
    "Seed 2, eq. 10 receding horizon": dict(max_radius=0.95),
    "§2.3.2 (Table 2.2): higher disturbances": dict(n_above=3),
    "§2.3.2: the suggested gait": dict(suggested_min=1.0),
    # the stepping part (issue 32): the quick report's standing robot within +0.12-0.15 %
    # of d_N / r; a gait losing 0.012 x m w r (inside the 1 % resolution); 2.9x the run time
    "Koolen et al. 2012: N-step capturability (standing robot)": dict(
        rel_min=0.0012, rel_max=0.0015, capped=False
    ),
    "Issue 32: stepping never costs robustness": dict(worst_loss=0.012, fixed_at_worst=0.5),
    "Issue 32: the cost of stepping": dict(cost_ratio=2.9),
}


class Recording(Mapping):
    """Facts that remember which of them were read."""

    def __init__(self, facts: Mapping) -> None:
        self.facts, self.read = dict(facts), set()

    def __getitem__(self, key):
        self.read.add(key)
        return self.facts[key]

    def __iter__(self):
        return iter(self.facts)

    def __len__(self) -> int:
        return len(self.facts)


def wrong(value) -> Iterator:
    """Planted wrong values of one measured fact (each differs from it)."""
    if isinstance(value, bool):
        yield not value
    elif isinstance(value, int | float):
        for v in (
            value + 1,
            value - 1,
            2 * value,
            value / 2,
            -value,
            0,
            value * 1.001,
            value / 1.001,
        ):
            if v != value:
                yield type(value)(v) if isinstance(value, int) and float(v).is_integer() else v
    elif isinstance(value, tuple | list):
        for i, item in enumerate(value):
            for v in wrong(item):
                yield type(value)([*value[:i], v, *value[i + 1 :]])
    elif isinstance(value, dict):
        for key, item in value.items():
            for v in wrong(item):
                yield {**value, key: v}


def test_every_claim_spec_has_agreeing_facts():
    assert len(SPECS) >= 35
    assert set(SPECS) == set(AGREEING), "claims without agreeing facts here, or stale entries"


@pytest.mark.parametrize("figure", sorted(SPECS))
def test_a_planted_wrong_fact_flips_the_verdict(figure):
    spec, facts = SPECS[figure], AGREEING[figure]
    recorded = Recording(facts)
    assert spec.agrees(recorded), "the agreeing facts do not agree"
    assert recorded.read, "the check reads no fact: it is constant"
    for key in sorted(recorded.read):
        flips = [v for v in wrong(facts[key]) if not spec.agrees({**facts, key: v})]
        assert flips, f"no wrong value of {key!r} changes the verdict"
        claim = spec.judge({**facts, key: flips[0]}, "planted")
        assert not claim.agrees and claim.why, f"a planted {key!r} gives no reason"
