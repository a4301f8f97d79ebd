"""cart_walking (SPEC §2.4): vmap consistency, no recompiles, symmetry, physics, validation."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import zmpjax as zj
from zmpjax.scenarios.cart_walking import SCENARIO, make_params, static_sizes

FAST = dict(n_steps=2, settle_time=2.0, accel_step_time=1.5, stop_step_time=1.5, impulse_every=0.1)


def batch_columns():
    cols = dict(
        com_height=np.array([0.5, 0.8, 0.9, 0.6]),
        step_time=np.array([0.6, 1.0, 0.8, 1.2]),
        step_size=np.array([0.45, 0.3, 0.4, -0.2]),
        double_support=np.array([0.2, 0.5, 0.8, 0.3]),
        impulse_scale=np.array([1.1, 1.0, 1.25, 0.9]),
        zmp_limit_region=np.array(["support", "desired", "stance", "support"]),
    )
    return SCENARIO.columns({**FAST, **cols}, n=4)


@pytest.fixture(scope="module")
def batched():
    cols = batch_columns()
    static = static_sizes(cols)
    traces = []

    def counted(p):
        traces.append(1)
        return zj.cart_walking(p)

    f = jax.jit(jax.vmap(counted))
    out = jax.device_get(f(make_params(cols, static)))
    return cols, static, f, traces, out


@pytest.mark.slow
def test_vmap_equals_per_configuration(batched):
    cols, static, _, _, out = batched
    single = jax.jit(zj.cart_walking)
    for i in range(4):
        one = jax.device_get(single(make_params({k: v[i] for k, v in cols.items()}, static)))
        for key, value in one.items():
            if np.issubdtype(np.asarray(value).dtype, np.floating):
                # batched FFT/fusion reorders float64 sums: ~1e-9 m differences
                np.testing.assert_allclose(out[key][i], value, rtol=1e-9, atol=1e-8, err_msg=key)
            else:  # verdicts, counts and modes must be identical
                assert out[key][i] == value, key
    # the batch is not trivial: some configurations fail, some do not
    assert 0 < int(np.sum(out["stable"])) < 4


def test_second_call_does_not_recompile(batched):
    cols, static, f, traces, _ = batched
    n_before = len(traces)
    cols2 = dict(cols)
    cols2["com_height"] = cols["com_height"] + 0.01
    cols2["double_support"] = cols["double_support"] * 0.9
    jax.block_until_ready(f(make_params(cols2, static)))
    assert len(traces) == n_before == 1


def test_metrics_are_finite_and_consistent(batched):
    _, _, _, _, out = batched
    assert np.all(np.isfinite(out["worst_zmp_margin"]))
    assert np.all(out["n_failed"] <= out["n_impulses"])
    failed = ~out["stable"]
    assert np.all(np.isnan(out["first_failure_time"]) == ~failed)
    assert np.all((out["failure_mode"] > 0) == failed)
    assert np.all(np.abs(out["first_failure_sign"][failed]) == 1)


@pytest.mark.slow
def test_mirror_symmetry():
    """Walking backwards mirrors walking forwards: same verdicts, mirrored signs."""
    f = jax.jit(jax.vmap(zj.cart_walking))
    base = {**FAST, "impulse_scale": 1.15, "com_height": 0.6, "double_support": 0.3}
    cols = SCENARIO.columns({**base, "step_size": np.array([0.35, -0.35])}, n=2)
    out = jax.device_get(f(make_params(cols, static_sizes(cols))))
    assert out["n_failed"][0] > 0  # failures exist, so the sign check means something
    for key in ("stable", "n_failed", "n_impulses", "failure_mode", "first_failure_time"):
        np.testing.assert_array_equal(out[key][0], out[key][1], err_msg=key)
    for key in ("worst_zmp_margin", "zmp_limit_time", "planned_zmp_error"):
        np.testing.assert_allclose(out[key][0], out[key][1], atol=1e-9, err_msg=key)
    assert out["first_failure_sign"][0] == -out["first_failure_sign"][1]
    np.testing.assert_allclose(
        out["final_capture_point"][0], -out["final_capture_point"][1], atol=1e-9
    )


def test_standing_push_limit_matches_capture_point_bound():
    """Standing still (no steps), the push test passes just below the closed-form impulse and fails above."""
    f = jax.jit(jax.vmap(zj.cart_walking))
    standing = dict(
        n_steps=0, step_size=0.0, accel_step_time=0.0, stop_step_time=0.0, settle_time=4.0
    )
    cols = SCENARIO.columns({**standing, "impulse_scale": np.array([0.97, 1.05])}, n=2)
    # the "walk" has zero length: exactly one impulse time (t = 0), both signs
    out = jax.device_get(f(make_params(cols, static_sizes(cols))))
    assert list(out["stable"]) == [True, False]
    assert list(out["n_impulses"]) == [2, 2]
    np.testing.assert_allclose(
        out["impulse"], np.array([0.97, 1.05]) * 88.02 * np.sqrt(9.81 / 0.8) * 0.105
    )


def test_no_push_is_always_stable_and_larger_pushes_fail_more():
    f = jax.jit(jax.vmap(zj.cart_walking))
    cols = SCENARIO.columns(
        {
            **FAST,
            "com_height": 0.5,
            "double_support": 0.2,
            "impulse_scale": np.array([0.0, 1.1, 1.4]),
        },
        n=3,
    )
    out = jax.device_get(f(make_params(cols, static_sizes(cols))))
    assert out["stable"][0] and out["n_failed"][0] == 0
    assert out["n_failed"][0] <= out["n_failed"][1] < out["n_failed"][2]


@pytest.mark.parametrize(
    "override, fragment",
    [
        ({"com_height": -0.1}, "com_height"),
        ({"double_support": 1.0}, "double_support"),
        ({"double_support": 0.0}, "double_support"),
        ({"preview_T": 0.0}, "preview_T"),
        ({"step_time": 0.1, "double_support": 0.05}, "too short"),
        ({"zmp_limit_region": "hull"}, "zmp_limit_region"),
        ({"typo_param": 1.0}, "typo_param"),
    ],
)
def test_bad_parameters_raise_before_tracing(override, fragment):
    with pytest.raises((ValueError, KeyError)) as info:
        zj.cart_walking_params(**override)
    message = str(info.value)
    assert fragment in message
    if "too short" not in fragment and fragment != "typo_param":
        assert "allowed" in message or "must be" in message


def test_pattern_and_reference_shapes_are_static():
    p = zj.cart_walking_params(step_time=0.7)
    assert p.n_samples == int(np.ceil((2.5 + 4 * 0.7 + 2.5 + 3.0) / 0.005 - 1e-9)) + 1
    assert p.n_preview == 320 and p.n_impulses == int((2.5 + 2.8 + 2.5) / 0.05 + 1e-9) + 1
    assert isinstance(p.model.com_height, jnp.ndarray)


@pytest.mark.slow
def test_first_failure_is_the_earliest_failing_push(batched):
    """first_failure_time/sign against the runs themselves: the earliest failing impulse
    time, the positive push first at equal times (regression: a + push up to 0.5 s later
    used to be reported before an earlier − push)."""
    from zmpjax.scenarios.cart_walking import walking_setup

    cols, static, _, _, out = batched
    setups = jax.device_get(jax.jit(jax.vmap(walking_setup))(make_params(cols, static)))
    o = setups.outcome
    zmp_exit = np.asarray(o.min_margin) < -1e-6
    x_end = np.asarray(o.x_end)
    not_recovered = (x_end < np.asarray(setups.final_lower)[:, None]) | (
        x_end > np.asarray(setups.final_upper)[:, None]
    )
    n = static["n_impulses"]
    checked = 0
    for i in range(len(cols["com_height"])):
        failed = (zmp_exit[i] | not_recovered[i])[:-1] & np.tile(
            np.asarray(setups.kick_valid[i]), 2
        )
        t = np.tile(np.asarray(setups.t_kick[i]), 2)
        if not failed.any():
            assert np.isnan(out["first_failure_time"][i]) and out["first_failure_sign"][i] == 0
            continue
        t_first = t[failed].min()
        plus_fails = failed[:n][np.isclose(t[:n], t_first)].any()
        assert out["first_failure_time"][i] == pytest.approx(t_first, abs=1e-12)
        assert out["first_failure_sign"][i] == (1 if plus_fails else -1)
        checked += 1
    assert checked >= 2


@pytest.mark.slow
def test_first_failure_orders_by_impulse_time_not_by_sign():
    """Synthetic outcome: the − push fails at slot 21, the + push only at slot 25 (0.4 s later)."""
    import dataclasses

    from zmpjax.scenarios.cart_walking import cart_walking_params, walking_setup
    from zmpjax.sim.push_test import push_metrics

    p = cart_walking_params(**FAST)
    s = jax.device_get(jax.jit(walking_setup)(p))
    n = p.n_impulses
    margin = np.full(2 * n + 1, 0.01)
    margin[n + 21] = margin[25] = -0.01  # − at t 2.1 s, + at t 2.5 s
    foothold = 0.5 * (float(s.final_lower) + float(s.final_upper))
    outcome = dataclasses.replace(
        s.outcome, min_margin=jnp.asarray(margin), x_end=jnp.full(2 * n + 1, foothold)
    )
    m = push_metrics(dataclasses.replace(s, outcome=outcome), n, p.model)
    assert float(m["first_failure_time"]) == pytest.approx(21 * float(p.push.impulse_every))
    assert int(m["first_failure_sign"]) == -1 and int(m["n_failed"]) == 2
