"""Gait design (issue 15): Pareto front, the design search, bad input.

The Pareto front is checked against a brute-force dominance test; the design's
gaits against the binary push test (``cart_walking`` at the required level)."""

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
