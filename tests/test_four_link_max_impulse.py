"""four_link_max_impulse: bisection vs a dense scan, vmap vs per-config, the thesis ranking."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT
from zmpjax.models.poses import reference_pose
from zmpjax.scenarios import four_link_impulse as imp
from zmpjax.scenarios import four_link_max_impulse as mi
from zmpjax.sweep.execute import run_one


def _params(overrides, n):
    cols = mi.SCENARIO.columns(overrides, n=n)
    return mi.make_params(cols, mi.static_sizes(cols))


# one jitted function for every test: batches of the same static sizes and shapes (the
# impulse point is traced) reuse its compiled program instead of compiling it again
_max_impulse_batch = jax.jit(jax.vmap(mi.four_link_max_impulse))


def _one(batch, i):
    return jax.tree_util.tree_map(lambda a: a[i], batch)


SCAN = {
    "mfc": np.arange(0.5, 12.01, 0.5),
    "atr": np.arange(0.5, 40.01, 0.5),
    "mpc": np.arange(24.0, 36.01, 1.0),  # around the boundary only (MPC runs are costly)
}  # kg m/s


@pytest.mark.slow
@pytest.mark.parametrize(
    ("controller", "heights", "directions"),
    [("mfc", [0.7, 0.55], [1, -1]), ("atr", [0.7, 0.85], [-1, 1]), ("mpc", [0.85], [1])],
)
def test_bisection_agrees_with_dense_scan(controller, heights, directions):
    n = len(heights)
    batch = _params(
        {
            "controller": controller,
            "com_height": np.array(heights),
            "direction": np.array(directions),
        },
        n,
    )
    out = _max_impulse_batch(batch)
    # the cart-on-table line: m_tot sqrt(g / y_c) * 0.11 m (pose CoM at the RoT centre)
    np.testing.assert_allclose(
        out["cart_max_impulse"], 88.01 * np.sqrt(9.81 / np.array(heights)) * 0.11, rtol=1e-9
    )

    grid = SCAN[controller]

    def scan(p):
        return jax.vmap(lambda s: mi.survives(p, p.direction * s))(jnp.asarray(grid))

    dense = np.asarray(jax.jit(jax.vmap(scan))(batch))  # (n, len(grid))
    for i in range(n):
        best = float(out["max_impulse"][i])
        first_fail = grid[np.argmin(dense[i])]
        assert not dense[i].all(), "the scan must reach a failure"
        print(
            controller,
            heights[i],
            directions[i],
            "bisection",
            best,
            "first scan failure",
            first_fail,
        )
        assert float(out["bracket_width"][i]) <= 0.1
        # all scanned impulses below the boundary survive, all above fail (monotone here)
        np.testing.assert_array_equal(dense[i], grid <= best, err_msg=f"{controller} case {i}")
        step = grid[1] - grid[0]
        assert first_fail - step <= best < first_fail

    best = np.asarray(out["max_impulse"])
    if controller == "mfc":  # thesis Fig. 3.8b: 35 kg m/s is far beyond MFC
        assert np.all(best < 10.0)
    elif controller == "mpc":  # above ATR (26.1 at 0.85 m); 10.8 with the unstable Q_N = Q
        assert np.all(best > 27.0)
    else:  # ATR several times above MFC (thesis: up to ~4.5x)
        assert np.all(best > 20.0)


@pytest.mark.slow
def test_vmap_equals_per_config():
    overrides = {
        "com_height": np.array([0.55, 0.7, 0.85]),
        "direction": np.array([1, -1, 1]),
        "sim_time": 1.0,
        "impulse_max": 64.0,
        "resolution": 1.0,
    }
    batch = _params({**overrides, "controller": "atr"}, 3)
    out = _max_impulse_batch(batch)
    run = jax.jit(mi.four_link_max_impulse)
    for i in range(3):
        one = run(_one(batch, i))
        for k in one:
            np.testing.assert_allclose(out[k][i], one[k], rtol=1e-12, err_msg=k)
    assert batch.n_bisect == 6 and not np.any(out["saturated"])
    assert len(set(np.asarray(out["max_impulse"]).tolist())) >= 2  # the configs differ


def test_static_sizes_and_check():
    cols = mi.SCENARIO.columns({"controller": "atr", "impulse_max": 150.0, "resolution": 0.1}, n=2)
    assert mi.static_sizes(cols) == dict(
        controller="atr",
        n_steps=2000,
        n_bisect=11,
        mpc_substeps=1,  # the MPC's T_s / sim_dt: fixed for the other controllers (unused)
        mpc_qp_shortcut=False,
        mpc_horizon=15,
        mpc_ts=0.02,
        mpc_relinearise_every=1,
        mpc_qp_backend="dual",
    )
    with pytest.raises(ValueError, match="direction"):
        mi.SCENARIO.columns({"direction": 0})
    mixed = dict(cols, controller=np.array(["atr", "mfc"]))
    with pytest.raises(ValueError, match="static"):
        mi.static_sizes(mixed)
    # the impulse point is a traced category: both points share one compiled sweep group
    both = dict(cols, impulse_point=np.array(["torso", "com"]))
    assert mi.static_sizes(both) == mi.static_sizes(cols)
    p = mi.make_params(cols)
    assert dataclasses.replace(p, controller="mfc").controller == "mfc"


def test_traced_impulse_point_is_the_named_one():
    """The sweep's category code (traced) selects the Jacobian the name selects: equal to
    rounding (XLA fuses the program with both Jacobians differently, ~1e-16 rad/s), and
    the two points differ by far more."""
    # jitted: run eagerly, the pose solve and the Jacobians compile op by op (94 compiles)
    q = jax.jit(reference_pose)(0.7, fl.DEFAULT)
    by_code = jax.jit(lambda p, c: fl.impulse_velocity(q, p, fl.DEFAULT, c))  # one compile
    named = {}
    for code, name in enumerate(fl.IMPULSE_POINTS):
        named[name] = jax.jit(lambda p, n=name: fl.impulse_velocity(q, p, fl.DEFAULT, n))(12.5)
        traced = by_code(12.5, code)
        np.testing.assert_allclose(
            np.asarray(traced), np.asarray(named[name]), rtol=1e-14, atol=1e-15
        )
    assert not np.allclose(named["torso"], named["com"])


@pytest.mark.slow
@pytest.mark.parametrize("point", ["torso", "com"])
def test_mfc_limit_is_the_first_step_zmp(point):
    """MFC fails at the first control step: its largest admissible impulse is where the
    first step's ZMP (affine in p, from time-domain records) reaches the RoT edge plus
    the ZMP-test tolerance (the study's mechanism for the MPC/MFC ratio)."""
    base = {"controller": "mfc", "com_height": 0.7, "impulse_point": point, "sim_time": 0.2}
    ps = np.array([2.0, 4.0, 6.0])
    z0 = np.array([run_one(imp.SCENARIO, {**base, "impulse": p})["zmp"][0] for p in ps])
    slope, icpt = np.polyfit(ps, z0, 1)
    assert np.max(np.abs(np.polyval([slope, icpt], ps) - z0)) < 1e-4  # affine to 0.1 mm
    tols = np.array([0.0, 0.01])
    predicted = (ROT[1] + tols - icpt) / slope
    batch = _params(
        {
            "controller": "mfc",
            "com_height": 0.7,
            "impulse_point": point,
            "zmp_tolerance": tols,
            "resolution": 0.02,
            "impulse_max": 20.0,
        },
        2,
    )
    found = np.asarray(_max_impulse_batch(batch)["max_impulse"])
    print(point, "first-step prediction", predicted, "bisection", found)
    np.testing.assert_allclose(found, predicted, atol=0.05)
    assert found[1] > found[0] * 1.05  # the tolerance helps MFC
