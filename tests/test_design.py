"""Gait design (issue 15): Pareto front, the design search, bad input; with stepping
(issue 32 point 4).

The Pareto front is checked against a brute-force dominance test; the design's
gaits against the binary push test (``cart_walking`` at the required level). With
one capture step of ℓ_max 0.4 m on the same 16 coarse gaits: against the capture-point
bound m ω r (eq. 2.25, the fixed walk's cap), the fixed design's robustness per gait
(stepping ≥ fixed is measured, not a theorem) and the binary test with stepping."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from zmpjax.cli import main
from zmpjax.optimize.design import design, pareto_front

ROOT = Path(__file__).parents[1]
# short walks at the binary test's 5 ms step, for time (the design's logic is checked,
# not the robustness scenarios' converged 1 ms step)
SHORT = dict(
    n_steps=1, accel_step_time=0.0, stop_step_time=0.0, settle_time=1.0, impulse_every=0.1,
    sim_substeps=1,
)  # fmt: skip
BOX = dict(
    com_height=(0.6, 0.9), step_size=(0.2, 0.4), step_time=(0.6, 1.0), double_support=(0.3, 0.7)
)


def test_pareto_front_is_the_non_dominated_set():
    rng = np.random.default_rng(3)
    df = pd.DataFrame({"speed": rng.uniform(0, 4, 300), "robustness": rng.uniform(0, 1.2, 300)})
    df.loc[len(df)] = df.iloc[5]  # a duplicate
    front = pareto_front(df)
    s, r = df.speed.to_numpy(), df.robustness.to_numpy()
    dominated = [
        bool(((s >= s[i]) & (r >= r[i]) & ((s > s[i]) | (r > r[i]))).any()) for i in range(len(df))
    ]
    want = {(s[i], r[i]) for i in range(len(df)) if not dominated[i]}
    assert set(zip(front.speed, front.robustness)) == want
    assert front.speed.is_monotonic_increasing and front.robustness.is_monotonic_decreasing


def _config():
    from zmpjax.config import load_config

    return {**load_config(ROOT / "configs" / "atlas_cart.yaml"), **SHORT}


LOG: list[str] = []  # the design's progress lines (the module fixture's run)


@pytest.fixture(scope="module")
def result():
    coarse = dict.fromkeys(BOX, 2)
    return design(_config(), level=0.5, box=BOX, rounds=1, coarse=coarse, log=LOG.append)


@pytest.fixture(scope="module")
def stepped():
    """The fixture's request with one capture step of ℓ_max 0.4 m, its coarse grid only."""
    from zmpjax.optimize.design_stepping import design_stepping

    coarse = dict.fromkeys(BOX, 2)
    (d,) = design_stepping(_config(), [0.4], level=0.5, box=BOX, rounds=0, coarse=coarse).values()
    return d


@pytest.mark.slow
def test_the_round_log_says_what_the_rounds_did(result):
    """Issue 31 item 9: the log read 'round 1: 30 gaits, 172 feasible so far' (30 new of 202
    evaluated). Each round's line counts its new gaits, all evaluated so far and the feasible
    among those, as the returned table has them."""
    import re

    g, rounds = result.gaits, [s for s in LOG if s.startswith("round ")]
    assert rounds, LOG
    for line in rounds:
        k, new, seen, ok = map(
            int,
            re.fullmatch(
                r"round (\d+): (\d+) new gaits \((\d+) evaluated\), (\d+) feasible so far", line
            ).groups(),
        )
        upto = g[g["round"] <= k]
        assert (new, seen, ok) == ((g["round"] == k).sum(), len(upto), upto.feasible.sum()), line


@pytest.mark.slow
def test_design_returns_verified_fastest_gaits_and_the_front(result):
    g = result.gaits
    assert result.message is None and len(result.best) > 0
    assert result.best.verified.all()  # the binary push test at 0.5 survives
    assert (result.best.robustness >= 0.5).all()
    # the fastest evaluated feasible gait leads the table; the front is non-dominated
    assert result.best.speed.iloc[0] == g[g.robustness >= 0.5].speed.max()
    assert set(result.pareto.index) <= set(g.index)
    assert g["round"].max() == 1 and (g["round"] == 1).sum() > 0  # refined beyond the grid
    for a, (lo, hi) in BOX.items():
        assert g[a].between(lo - 1e-12, hi + 1e-12).all()


@pytest.mark.parametrize("ask", ["push", "speed"])
@pytest.mark.slow
def test_no_gait_survives_a_push_beyond_every_gait_or_an_empty_speed_range(
    result, tmp_path, capsys, ask
):
    cfg = tmp_path / "robot.yaml"
    cfg.write_text("robot:\n" + "".join(f"  {k}: {v}\n" for k, v in _config().items()))
    too_much = float(result.gaits.robustness_push.max()) * 5
    want = ["--push", str(too_much)] if ask == "push" else ["--level", "0.5", "--speed", "50,60"]
    argv = ["design", str(cfg), *want, "--rounds", "0", "--out", str(tmp_path)]
    argv += [f"--{k.replace('_', '-')}={lo},{hi}" for k, (lo, hi) in BOX.items()]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "no gait survives" in out and "Traceback" not in out
    assert (tmp_path / "gaits.parquet").exists() and (tmp_path / "pareto.png").exists()


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (["--level", "0"], "--level 0: must be a number > 0"),
        (["--level", "-1"], "must be a number > 0"),
        (["--push", "0"], "--push 0: must be a number > 0"),
        ([], "exactly one of --level"),
        (["--level", "0.9", "--push", "30"], "exactly one of --level"),
        (["--level", "0.9", "--speed", "3,1"], "need 0 <= min < max"),
        (["--level", "0.9", "--speed", "fast"], "expected MIN,MAX"),
        (["--level", "0.9", "--step-time", "1.0,0.5"], "need min <= max"),
    ],
)
def test_bad_input_is_one_line(extra, fragment, capsys, tmp_path):
    argv = ["design", str(ROOT / "configs" / "atlas_cart.yaml"), "--out", str(tmp_path), *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err


@pytest.mark.slow
def test_stepping_design_against_the_fixed_one(result, stepped):
    keys = ["com_height", "step_size", "step_time", "double_support"]
    fixed = result.gaits[result.gaits["round"] == 0].set_index(keys).sort_index()
    step = stepped.gaits.set_index(keys).sort_index()
    assert stepped.info["max_steps"] == 1 and stepped.info["max_step_length"] == 0.4
    assert len(step) == 16 and fixed.index.equals(step.index)  # the same coarse grid
    # fixed footholds are capped by the capture-point bound m ω r (eq. 2.25; + the
    # sampled ZMP's 1 %), stepping is not
    assert fixed.robustness.max() <= 1.01 and step.robustness.max() > 1.5
    # measured, not a theorem (a capture step could fail a push the planned walk
    # survives): on these 16 gaits each takes at least its fixed push, to the search's
    # resolution (0.5 % or 0.002 P)
    tol = np.maximum(0.005 * fixed.robustness, 0.002)
    assert (step.robustness >= fixed.robustness - tol).all()
    # the fastest gaits and the front's feasible ones re-tested, each with its setting
    for d in (result, stepped):
        assert d.message is None and d.best.verified.all()
        ok = d.pareto.robustness >= 0.5
        assert d.pareto[ok].verified.notna().all() and d.pareto[ok].verified.all()
        assert d.pareto[~ok].verified.isna().all()
    # gaits below the level with fixed footholds are feasible and verified with stepping:
    # the verification took its capture steps (with fixed footholds a push below 0.5
    # already fails them)
    best = stepped.best.set_index(keys)
    lifted = best.index.difference(fixed.index[fixed.robustness >= 0.5])
    assert len(lifted) > 0 and best.loc[lifted].verified.all()
    assert (fixed.loc[lifted].robustness < 0.5).all()


@pytest.mark.slow
def test_fronts_with_and_without_stepping_in_one_figure(result, stepped, tmp_path):
    from zmpjax.cli.design import _plot_fronts

    results = {"fixed footholds": result, "stepping: ℓ_max 0.4 m, N ≤ 1": stepped}
    tags = {k: dict(generator="preview") for k in results}
    (png,) = _plot_fronts(results, tags, tmp_path)
    assert Path(png).name == "pareto_stepping.png" and Path(png).stat().st_size > 20_000
