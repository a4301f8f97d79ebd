"""Robustness scenarios (issue 15): the binary verdict follows from them, the standing
robot's largest push is the closed-form capture-point bound (thesis eq. 2.25, and
its exact zero-order-hold counterpart), mirror symmetry.

Expected values are independent of the code under test: the binary sweep of
``sweeps/engine_check.yaml`` (``cart_walking``), and closed forms.
"""

import dataclasses
from pathlib import Path

import jax
import numpy as np
import pytest

from zmpjax.scenarios.cart_robustness import (
    ROBUSTNESS_SUBSTEPS,
    SCENARIOS,
    robustness_params,
    robustness_static_sizes,
)
from zmpjax.sim.robustness_search import resolution
from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.storage import load

ROOT = Path(__file__).parents[1]
G = 9.81
STAND = dict(n_steps=0, accel_step_time=0.0, stop_step_time=0.0, settle_time=3.0)


@pytest.fixture(scope="module")
def engine_check(engine_check_cli, tmp_path_factory):
    """sweeps/engine_check.yaml binary (cart_walking; the session's CLI run, conftest.py)
    and as robustness (in process), row-aligned."""
    tmp = tmp_path_factory.mktemp("engine_check_robustness")
    paths = (
        engine_check_cli[0],
        run_sweep(ROOT / "sweeps" / "engine_check_robustness.yaml", tmp / "rob"),
    )
    b, r = (load(p).sort_values("config_id").reset_index(drop=True) for p in paths)
    return b, r, paths


@pytest.mark.spawns
@pytest.mark.slow
def test_binary_verdict_follows_from_robustness_on_the_engine_check_grid(engine_check):
    """At the same simulation step (the sweep file sets the binary test's 5 ms)."""
    b, r, _ = engine_check
    assert len(b) == len(r) == 2160
    for axis in ("com_height", "step_size", "double_support", "impulse_scale"):
        assert np.array_equal(b[axis], r[axis])
    assert 0.2 < b.stable.mean() < 0.8  # both verdicts occur
    assert np.array_equal((r.robustness >= r.impulse_scale).to_numpy(), r.stable.to_numpy())
    # every push up to impulse_scale surviving (impulse_scale is a point of the scan)
    # implies the binary test's survival at impulse_scale
    assert not (r.stable & ~b.stable).any()
    # the converse fails only where a smaller push fails and the binary one survives
    # (non-monotone survival): rare, printed
    pocket = b.stable & ~r.stable
    print(f"\nbinary-stable rows with a smaller failing push: {int(pocket.sum())} of {len(b)}")
    assert pocket.mean() < 0.01
    assert not r.robustness_capped.any()
    # the unpushed walk is the same run in both: its margin is the binary test's
    np.testing.assert_allclose(r.worst_zmp_margin, b.worst_zmp_margin, rtol=0, atol=1e-12)


@pytest.mark.spawns
@pytest.mark.slow
def test_bounds_at_the_sweeps_level_equal_the_binary_table(engine_check):
    """``zmpjax bounds --level ρ`` on the robustness dataset = ``zmpjax bounds`` on the
    binary one at impulse_scale ρ (engine_check: its rows of ρ = 0.5; at 0.99 every
    row of its short walks fails, the table is empty; ρ = 0.99 on the Table 2.2 grid:
    benchmarks/bench_robustness.py)."""
    from zmpjax.analysis.bounds import derive_bounds
    from zmpjax.analysis.bounds_table import at_level, format_table, level_frame

    b, r, _ = engine_check
    pick = np.isclose(b.impulse_scale, 0.5)
    cols = [c for c in b.columns if c in r.columns and c not in ("stable",)]
    binary = b[pick]
    robust = at_level(r[pick], 0.5)
    want, got = derive_bounds(binary[[*cols, "stable"]]), derive_bounds(robust[[*cols, "stable"]])
    assert not want.empty and want.n_inside < len(binary)  # a real box, limited by failures
    assert format_table(got) == format_table(want)
    assert got.box == want.box and got.least_margin == want.least_margin
    # the level table: higher levels admit fewer rows; 0.5 is the table above
    f = level_frame(r[pick], (0.3, 0.4, 0.5, 0.7, 0.9))
    assert list(f.n_stable) == [int((r[pick].robustness >= lv).sum()) for lv in f.level]
    assert (np.diff(f.n_stable) <= 0).all() and f.n_stable.iloc[0] > f.n_stable.iloc[-1]
    assert f.n_inside.iloc[2] == want.n_inside


@pytest.mark.spawns
@pytest.mark.slow
def test_bounds_level_bad_input_is_one_line(engine_check, capsys):
    from zmpjax.cli import main

    ds, rob = engine_check[2]
    for argv, fragment in [
        (["bounds", str(ds), "--level", "0.99"], "needs a robustness dataset"),
        (["bounds", str(ds), "--level", "0"], "a level must be a number > 0"),
        (["bounds", str(ds), "--level", "abc"], "expected numbers > 0"),
    ]:
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert fragment in err and "\n" not in err and "Traceback" not in err
    # a level no gait reaches: a clear answer, no traceback; several levels: the level table
    assert main(["bounds", str(rob), "--level", "50"]) == 0
    assert "No all-stable box" in capsys.readouterr().out
    assert main(["bounds", str(rob), "--level", "0.5,0.99"]) == 0
    assert "| 0.99 |" in capsys.readouterr().out


@pytest.mark.spawns
@pytest.mark.slow
def test_plot_all_on_a_robustness_dataset_adds_the_robustness_maps(engine_check, tmp_path):
    from zmpjax.cli import main

    assert main(["plot", str(engine_check[2][1]), "--kind", "all", "--out", str(tmp_path)]) == 0
    for kind in ("step_map", "margin_map", "robustness_map", "robustness_ds_map"):
        assert (tmp_path / f"{kind}.png").stat().st_size > 10_000


def _zoh_factor(z, h):
    """Largest push from the foot centre under the sampled ZMP limit, / (m ω r).

    With the ZMP held on the limit r at the samples (F = m g (x − r)/z_c, zero-order
    hold over h) e = x − r obeys e' = (1 + ω²h²/2) e + h v, v' = ω²h e + v; the
    unstable mode's left eigenvector (1, c), c = h/d, d = ω²h²/4 + √(ω⁴h⁴/16 + ω²h²),
    bounds a recoverable push from e = −r by Δv < r/c, i.e. 1/(c ω) × m ω r
    (→ 1 as h → 0: eq. 2.25)."""
    w2 = G / z
    d = w2 * h**2 / 4 + np.sqrt(w2**2 * h**4 / 16 + w2 * h**2)
    return d / (h * np.sqrt(w2))


@pytest.mark.parametrize("z, sub", [(0.5, 1), (0.8, 1), (0.8, 4)])
@pytest.mark.slow
def test_standing_robot_takes_the_capture_point_bound(z, sub):
    tol = 1e-4
    p = robustness_params(com_height=z, sim_substeps=sub, robustness_tol=tol, **STAND)
    out = jax.jit(SCENARIOS["cart_walking_robustness"].run)(p)
    expected = _zoh_factor(z, 0.005 / sub)
    assert expected - tol - 1e-9 <= float(out["robustness"]) <= expected + 1e-9
    assert abs(float(out["robustness"]) - 1.0) < 0.02 / sub  # eq. 2.25 in the limit
    assert float(out["ss_impulse"]) == pytest.approx(88.02 * np.sqrt(G / z) * 0.105, rel=1e-12)
    assert bool(out["stable"])


@pytest.mark.slow
def test_standing_robot_is_symmetric_and_frontal_takes_the_hull():
    """Standing: the forward and backward pushes are equal; the frontal robot stands on
    both feet, so its bound is the hull half-width w/2 + r_y over r_y."""
    tol = 1e-4
    p = robustness_params(robustness_tol=tol, **STAND)
    prof = jax.jit(SCENARIOS["cart_walking_robustness"].record)(p)["sagittal"]
    rob = np.asarray(prof["robustness"])[:, np.asarray(prof["valid"])]
    assert abs(rob[0] - rob[1]).max() <= tol
    w, r, z = 0.2, 0.05, 0.8
    p = robustness_params(
        "cart_frontal_robustness", step_width=w, foot_width=0.14, com_height=z,
        safety_margin=0.02, robustness_tol=tol, **STAND,
    )  # fmt: skip
    out = jax.jit(SCENARIOS["cart_frontal_robustness"].run)(p)
    expected = (w / 2 + r) / r * _zoh_factor(z, 0.005 / ROBUSTNESS_SUBSTEPS)
    assert expected - tol - 1e-6 <= float(out["robustness"]) <= expected + 1e-6


@pytest.mark.slow
def test_frontal_mirror_symmetry():
    """Starting on the other foot mirrors the lateral pattern: the profile of forward
    (+y) pushes of one equals the backward pushes of the other."""
    kw = dict(n_steps=2, settle_time=1.5, impulse_every=0.1, step_width=0.24, robustness_tol=0.005)
    kw["sim_substeps"] = 1  # a property of the pattern, at any step: the 5 ms one, for time
    sc = SCENARIOS["cart_frontal_robustness"]
    rec = jax.jit(sc.record)
    left = rec(robustness_params(sc.name, first_support="left", **kw))["frontal"]
    right = rec(robustness_params(sc.name, first_support="right", **kw))["frontal"]
    valid = np.asarray(left["valid"])
    a, b = np.asarray(left["robustness"])[:, valid], np.asarray(right["robustness"])[:, valid]
    assert a.shape[1] > 50
    assert np.abs(a[0] - b[1]).max() <= 0.005 + 1e-9
    assert np.abs(a[1] - b[0]).max() <= 0.005 + 1e-9
    assert np.abs(a[0] - a[1]).max() > 0.05  # not trivially symmetric on one foot


@pytest.mark.slow
def test_3d_is_the_weaker_plane():
    """The 3-D scenario's sagittal metrics are the sagittal scenario's, its robustness and
    verdict the weaker plane's. Both scenarios in one program, the sagittal one on the
    3-D configuration's own arrays (checked equal to its own configuration), so that XLA
    compiles and runs the work they share once (36 -> 25 CPU-s, issue 26)."""
    kw = dict(n_steps=1, settle_time=1.5, impulse_every=0.1, accel_step_time=1.0)
    sc, sc_sag = SCENARIOS["cart_walking_3d_robustness"], SCENARIOS["cart_walking_robustness"]
    p = robustness_params(sc.name, **kw)
    want = robustness_params(sc_sag.name, **kw)

    def sagittal(p):  # the sagittal configuration: the 3-D one without its lateral gait
        return type(want)(**{f.name: getattr(p, f.name) for f in dataclasses.fields(want)})

    assert jax.tree.structure(sagittal(p)) == jax.tree.structure(want)
    for x, y in zip(jax.tree.leaves(sagittal(p)), jax.tree.leaves(want)):
        np.testing.assert_array_equal(x, y)
    out, sag = jax.jit(lambda p: (sc.run(p), sc_sag.run(sagittal(p))))(p)
    assert float(out["sagittal_robustness"]) == float(sag["robustness"])
    assert float(out["robustness"]) == min(
        float(out["sagittal_robustness"]), float(out["frontal_robustness"])
    )
    assert bool(out["stable"]) == (bool(out["sagittal_stable"]) and bool(out["frontal_stable"]))


@pytest.mark.parametrize("bad", [0.0, -0.1, 0.9])
def test_bad_resolution_is_one_line(bad):
    with pytest.raises(ValueError, match="robustness_tol") as e:
        robustness_params(robustness_tol=bad)
    assert "\n" not in str(e.value)


@pytest.mark.slow
def test_worst_zmp_margin_is_the_unpushed_walks_and_matches_numpy():
    """issue 13: worst_zmp_margin was 0 in every finite row (the ZMP-limit force holds the
    ZMP on the bound); it is now the unpushed walk's least margin, checked against the
    NumPy reference (src/zmpjax/testing/numpy_cart.py) on gaits where it varies."""
    from zmpjax.scenarios.cart_walking import SCENARIO, cart_walking, static_sizes
    from zmpjax.testing import numpy_cart as ref

    configs = [
        dict(double_support=0.5),
        dict(double_support=0.1, step_time=0.6, com_height=0.5),
        dict(preview_R=3e-3, double_support=0.2, com_height=0.5),
        dict(zmp_limit_region="stance", double_support=0.2),
        dict(lqr_basin="symmetric", accel_step_time=0.0, stop_step_time=0.0, step_size=0.35),
    ]
    base = dict(n_steps=1, impulse_every=0.1, settle_time=1.5)
    rows = [{**base, **c} for c in configs]
    keys = sorted({k for r in rows for k in r})
    d = SCENARIO.defaults()
    cols = SCENARIO.columns({k: np.array([r.get(k, d[k]) for r in rows]) for k in keys}, n=5)
    out = jax.jit(jax.vmap(cart_walking))(SCENARIO.make_params(cols, static_sizes(cols)))
    got = np.asarray(out["worst_zmp_margin"])
    want = np.array([r["worst_zmp_margin"] for r in ref.cart_walking_vectorised(cols)])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    assert np.ptp(got) > 0.05 and (got > 0.05).sum() >= 3  # informative, not 0 everywhere
    assert got[3] == 0.0  # stance region: even the unpushed walk sits on the bound
    assert got[4] < -0.1  # the thesis's symmetric basin: the unpushed walk leaves the RoT


@pytest.mark.slow
def test_robustness_does_not_depend_on_impulse_scale():
    """issue 27: the search starts from 0 whatever impulse_scale (the binary test's size,
    one point of the scan), so 50 seeded gaits of both tunings and basins give the same
    robustness at impulse_scale 0.5, 0.9 and 0.99, to the search's resolution. (Short
    walks at the 5 ms step, for time: the property is the search's, not the step's.)
    The search before issue 27 started its bisection at impulse_scale where that
    survived and gave 0.9998 / 0.6398 / 0.9976 on the issue's gait."""
    rng = np.random.default_rng(27)
    n = 50
    sc = SCENARIOS["cart_walking_robustness"]
    base = dict(
        n_steps=1, accel_step_time=0.0, stop_step_time=0.0, settle_time=1.5, sim_substeps=1,
        com_height=rng.uniform(0.5, 0.9, n), step_size=rng.uniform(0.1, 0.5, n),
        step_time=rng.choice([0.6, 0.8, 1.0], n), double_support=rng.uniform(0.2, 0.8, n),
        preview_R=rng.choice([1e-6, 3e-3], n), lqr_basin=rng.choice(["region", "symmetric"], n),
    )  # fmt: skip
    run = jax.jit(jax.vmap(sc.run))
    got = []
    for scale in (0.5, 0.9, 0.99):
        cols = sc.columns({**base, "impulse_scale": np.full(n, scale)}, n=n)
        sc.check(cols)
        out = jax.device_get(run(sc.make_params(cols, robustness_static_sizes(cols))))
        got.append(np.asarray(out["robustness"]))
        # the verdict is the robustness at that scale
        assert np.array_equal(np.asarray(out["stable"]), got[-1] >= scale)
    a = np.stack(got)
    res = np.asarray(resolution(a, 0.005, 0.002))
    spread = a.max(axis=0) - a.min(axis=0)
    assert (spread <= res.max(axis=0) + 1e-12).all(), spread
    walking = a[0] > 0  # (0: the unpushed walk fails, e.g. the symmetric basin)
    assert walking.sum() >= 25 and np.ptp(a[0][walking]) > 0.2  # gaits that differ
