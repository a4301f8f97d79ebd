"""Frontal plane (issue 8 item 3): lateral pattern, cart_frontal, cart_walking_3d.

Reference values are independent of the code under test: the pattern's
timeline is computed by hand from the step durations; the push verdicts are
compared with the capture-point basin of thesis eq. 2.25
(:func:`zmpjax.in_zmp_limit_basin`), with its exact zero-order-hold
counterpart derived below, and with the capture-point bound of a
time-varying support (closed form over the hand-computed support timeline).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import zmpjax as zj
from zmpjax.gait import walking_pattern
from zmpjax.gait.frontal import frontal_pattern
from zmpjax.gait.timing import GaitTiming
from zmpjax.models.cart_table import CartModel, Foot
from zmpjax.scenarios import cart_frontal as cf
from zmpjax.scenarios import cart_walking as cw
from zmpjax.scenarios import cart_walking_3d as c3
from zmpjax.sim.push_test import run_failures

G = 9.81
H = 0.005  # simulation step = preview_T
BASE = dict(n_steps=2, settle_time=2.0, impulse_every=0.1)


# --- the lateral pattern -------------------------------------------------------------------


def test_pattern_alternates_between_the_feet_and_starts_and_stops_in_the_middle():
    w, r, T, f = 0.24, 0.05, 1.0, 0.4
    # the declared acceleration / stopping steps and settle phase (GaitTiming): 2.5 s at
    # f 0.5, 2.5 s at f 0.7, 3 s (the hand timeline below)
    timing = dict(
        GaitTiming().pattern_kwargs(max_steps=2), step_time=T, double_support=f, n_steps=2
    )
    kw = dict(timing, step_width=w, rot_half_width=r)
    n = round((2.5 + 2 * T + 2.5 + 3.0) / 0.005) + 1
    pattern = jax.jit(lambda side: frontal_pattern(0.005, n, first_support=side, **kw))
    left, right = pattern(0), pattern(1)
    t = np.asarray(left.t)
    # hand timeline: stand 0-1.25, shift 1.25-2.5 (accel 2.5 s, f 0.5); steps of 1 s
    # (SS 0.6 s, DS 0.4 s) on the left then the right foot; stop step on the left foot
    # (SS 0.75 s, DS 1.75 s) back to the middle at 7.0 s; settle 3 s
    hull = (-w / 2 - r, w / 2 + r)
    cases = [  # time, desired ZMP, support RoT
        (0.5, 0.0, hull),
        (1.875, w / 4, hull),  # halfway through the weight shift (half cosine: half way)
        (2.8, w / 2, (w / 2 - r, w / 2 + r)),
        (3.3, 0.0, hull),  # halfway through the first transfer
        (3.8, -w / 2, (-w / 2 - r, -w / 2 + r)),
        (4.8, w / 2, (w / 2 - r, w / 2 + r)),  # stopping step's single support
        (5.25 + 1.75 / 2, w / 4, hull),
        (8.0, 0.0, hull),
    ]
    for time, zmp, (lo, hi) in cases:
        k = int(np.argmin(np.abs(t - time)))
        assert abs(t[k] - time) < 1e-9
        assert float(left.zmp[k]) == pytest.approx(zmp, abs=1e-12), time
        assert (float(left.lower[k]), float(left.upper[k])) == pytest.approx((lo, hi), abs=1e-12)
        # the right foot first mirrors everything
        assert float(right.zmp[k]) == pytest.approx(-zmp, abs=1e-12)
        assert (float(right.lower[k]), float(right.upper[k])) == pytest.approx(
            (-hi, -lo), abs=1e-12
        )
    assert float(left.walk_end) == pytest.approx(7.0) and float(left.final_foothold) == 0.0
    # the sagittal pattern with the same timing switches feet at the same samples
    sag = jax.jit(
        lambda: walking_pattern(
            0.005,
            n,
            step_size=0.3,
            rot_half_width=Foot().rot_half_width(CartModel().safety_margin),
            **timing,
        )
    )()
    np.testing.assert_array_equal(np.asarray(sag.double_support), np.asarray(left.double_support))


# --- frontal push tests: one batch, one compilation ---------------------------------------


def _evaluate(p):
    s = cf.frontal_setup(p)
    zmp_exit, not_recovered = run_failures(s)
    k = jnp.clip(jnp.round(s.t_kick / H).astype(jnp.int32), 0, s.reference.shape[0] - 1)
    return dict(
        cf.cart_frontal(p),
        failed=zmp_exit | not_recovered,
        min_margin=s.outcome.min_margin,
        limit_time=s.outcome.limit_time,
        x_end=s.outcome.x_end,
        ref_at_kick=s.reference[k],
        t_kick=s.t_kick,
    )


EVALUATE = jax.jit(jax.vmap(_evaluate))

# mirrored pairs with failures: the thesis-matching tuning at a short step time, and
# the default tuning under 1.25 x the lateral single-support push
MIRROR = [
    dict(BASE, preview_R=3e-3, step_time=0.4, step_width=0.14),
    dict(BASE, impulse_scale=1.25, step_time=0.8, step_width=0.26, double_support=0.3),
]
STAND = dict(n_steps=0, accel_step_time=0.0, stop_step_time=0.0, settle_time=4.0)
# pushes in the stopping step's single support (the last stance foot, the left one):
# (com_height, step_width, foot_width, push time)
LAST_STANCE = [(0.8, 0.2, 0.14, 2.75), (0.5, 0.3, 0.14, 2.6), (0.9, 0.16, 0.16, 3.0)]
LAST_FACTORS = (0.9, 0.97, 0.99, 1.01, 1.03, 1.1)  # x the continuous capture-point bound
MID_WALK = dict(com_height=0.8, step_width=0.2, step_time=1.0, double_support=0.2, n_steps=1)


def _columns(configs):
    keys = sorted({k for c in configs for k in c})
    defaults = cf.SCENARIO.defaults()
    return cf.SCENARIO.columns(
        {k: np.array([c.get(k, defaults[k]) for c in configs]) for k in keys}, n=len(configs)
    )


def _configs(last_scales, mid_scales):
    configs = []
    for c in MIRROR:
        configs += [dict(c, first_support="left"), dict(c, first_support="right")]
    for w in (0.14, 0.3):
        for z in (0.5, 0.9):
            r = 0.05
            bound = (w / 2 + r) / r  # standing on both feet: hull half-width / r
            for factor in (0.95, 0.99, 1.01, 1.05):
                configs.append(
                    dict(STAND, step_width=w, com_height=z, impulse_scale=factor * bound)
                )
    for (z, w, fw, tp), scales in zip(LAST_STANCE, last_scales):
        for s in scales:
            configs.append(
                dict(
                    com_height=z,
                    step_width=w,
                    foot_width=fw,
                    n_steps=0,
                    impulse_every=tp,
                    impulse_scale=s,
                )
            )
    for s in mid_scales:
        configs.append(dict(MID_WALK, impulse_every=3.0, impulse_scale=s))
    return configs


def _zoh_capture_gain(z):
    """c of the discrete divergent component e + c·v of the ZMP-limit law under ZOH at step H.

    With the ZMP held on the limit ξ by F = m g (x − ξ)/z_c at the samples, e = x − ξ
    obeys e' = (1 + ω²h²/2) e + h v, v' = ω²h e + v. Its left eigenvector (1, c) of the
    unstable eigenvalue 1 + d gives c = h/d, d = ω²h²/4 + √(ω⁴h⁴/16 + ω²h²): the
    discrete basin is e + c v < 0 (c → 1/ω as h → 0, the capture point).
    """
    w2 = G / z
    d = w2 * H**2 / 4 + np.sqrt(w2**2 * H**4 / 16 + w2 * H**2)
    return H / d


@pytest.fixture(scope="module")
def frontal():
    """All frontal cases in one vmapped batch; a first pass gives the reference states."""
    n_last, n_mid = len(LAST_FACTORS) + 2, 6
    probe = _columns(_configs([[1.0] * n_last] * len(LAST_STANCE), [1.0] * n_mid))
    static = cf.static_sizes(probe)
    first = jax.device_get(EVALUATE(cf.make_params(probe, static)))
    start = 4 + 16
    last_scales, last_info = [], []
    for i, (z, w, fw, _) in enumerate(LAST_STANCE):
        y, v, _ = first["ref_at_kick"][start + i * n_last, 1]
        r, om = fw / 2 - 0.02, np.sqrt(G / z)
        edge = w / 2 + r  # the left foot's outer edge = the hull's: constant to the end
        s_cont = (edge - y - v / om) / r  # scale of m ω r putting the capture point on the edge
        s_zoh = ((edge - y) / _zoh_capture_gain(z) - v) / (om * r)
        last_scales.append([f * s_cont for f in LAST_FACTORS] + [0.999 * s_zoh, 1.001 * s_zoh])
        last_info.append((y, v, r, edge, s_cont, s_zoh))
    mid_first = start + len(LAST_STANCE) * n_last
    y, v, _ = first["ref_at_kick"][mid_first, 1]
    s_bound = _mid_walk_bound(y, v)
    mid_scales = [f * s_bound for f in (0.8, 0.9, 1.0, 1.02, 1.05, 1.2)]
    cols = _columns(_configs(last_scales, mid_scales))
    assert cf.static_sizes(cols) == static
    out = jax.device_get(EVALUATE(cf.make_params(cols, static)))
    return dict(out=out, cols=cols, last=(start, n_last, last_info), mid=(mid_first, s_bound))


def _mid_walk_bound(y, v):
    """Largest outward impulse scale with the capture point viable on the support timeline.

    For ẏ = ω(ξ_cp − p) with the ZMP p(t) ≤ upper(t), the capture point ξ_cp stays
    bounded iff ξ_cp(t0) ≤ ω ∫_{t0}^∞ e^{−ω(s−t0)} upper(s) ds (the capture-point basin
    of eq. 2.25 with a time-varying limit). Hand timeline of MID_WALK (left foot first,
    r 0.05): left foot SS to 2.5 + 0.8 s, transfer to 3.5 s, right foot SS to 4.25 s
    (upper −w/2 + r), then both feet (upper w/2 + r).
    """
    z, w, r, t0 = MID_WALK["com_height"], MID_WALK["step_width"], 0.05, 3.0
    om = np.sqrt(G / z)
    a, b = 3.5 - t0, 4.25 - t0
    bound = (w / 2 + r) - w * (np.exp(-om * a) - np.exp(-om * b))
    return (bound - y - v / om) / r


@pytest.mark.slow
def test_mirror_symmetry(frontal):
    """First step to the left vs to the right: identical verdicts, mirrored signs and runs."""
    out = frontal["out"]
    n = out["t_kick"].shape[1]
    for pair in range(len(MIRROR)):
        a, b = 2 * pair, 2 * pair + 1
        assert out["n_failed"][a] > 0  # failures exist, so the mirror means something
        for key in ("stable", "n_failed", "n_impulses", "failure_mode", "first_failure_time"):
            np.testing.assert_array_equal(out[key][a], out[key][b], err_msg=key)
        for key in (
            "worst_zmp_margin",
            "zmp_limit_time",
            "planned_zmp_error",
            "planned_zmp_margin",
            "sway",
        ):
            np.testing.assert_allclose(out[key][a], out[key][b], atol=1e-12, err_msg=key)
        np.testing.assert_allclose(
            out["final_capture_point"][a], -out["final_capture_point"][b], atol=1e-12
        )
        # run by run: a +push with the left foot first is a −push with the right foot first
        swap = np.concatenate([np.arange(n, 2 * n), np.arange(n), [2 * n]])
        np.testing.assert_array_equal(out["failed"][a], out["failed"][b][swap])
        np.testing.assert_allclose(out["min_margin"][a], out["min_margin"][b][swap], atol=1e-12)
        np.testing.assert_allclose(out["x_end"][a], -out["x_end"][b][swap], rtol=1e-9, atol=1e-12)
        # the reported first failure is the earliest failing push (from the runs themselves);
        # it has one sign here, so the two reported signs are opposite
        t_runs = np.concatenate([out["t_kick"][a]] * 2)
        t_first = out["first_failure_time"][a]
        assert t_first == t_runs[out["failed"][a][:-1]].min()
        at_first = np.isclose(t_runs, t_first) & out["failed"][a][:-1]
        assert at_first.sum() == 1
        assert out["first_failure_sign"][a] == -out["first_failure_sign"][b] != 0


def test_standing_push_matches_the_capture_point_basin(frontal):
    """Standing on both feet: stable iff the pushed state is in the ZMP-limit basin of the hull."""
    out, cols = frontal["out"], frontal["cols"]
    rows = slice(4, 20)
    w, z = cols["step_width"][rows], cols["com_height"][rows]
    r = cols["foot_width"][rows] / 2 - cols["safety_margin"][rows]
    dv = out["impulse"][rows] / cols["mass"][rows]
    assert np.all(out["n_impulses"][rows] == 2)  # one push time (t = 0), both signs
    g = cols["gravity"][rows]
    expected = np.asarray(zj.in_zmp_limit_basin(0.0, dv, z, -(w / 2 + r), w / 2 + r, g))
    np.testing.assert_array_equal(out["stable"][rows], expected)
    assert 0 < expected.sum() < expected.size


def test_single_support_push_matches_the_capture_point_basin(frontal):
    """Outward push on the last stance foot: the basin of eq. 2.25 at the foot's outer edge.

    Away from the boundary (±1 % and more) the verdict is the continuous capture-point
    test; at ±0.1 % of the exact ZOH boundary (``_zoh_capture_gain``) it flips as predicted.
    """
    out, cols = frontal["out"], frontal["cols"]
    start, n_last, info = frontal["last"]
    for i, (y, v, _, edge, s_cont, s_zoh) in enumerate(info):
        rows = np.arange(start + i * n_last, start + (i + 1) * n_last)
        assert np.all(out["t_kick"][rows, 1] == cols["impulse_every"][rows])
        pushed = out["failed"][rows, 1]  # the outward (+) push in single support on the left foot
        z = cols["com_height"][rows[0]]
        dv = out["impulse"][rows] / cols["mass"][rows]
        inside = np.asarray(
            zj.in_zmp_limit_basin(y, v + dv, z, -edge, edge, cols["gravity"][rows[0]])
        )
        n_c = len(LAST_FACTORS)
        np.testing.assert_array_equal(~pushed[:n_c], inside[:n_c], err_msg=f"case {i}")
        assert 0 < inside[:n_c].sum() < n_c  # the grid straddles the boundary
        assert list(pushed[n_c:]) == [False, True], f"case {i}: ZOH boundary"
        assert 1.0 < s_zoh / s_cont < 1.01  # the ZOH basin is larger by ~ωh/4


def test_mid_walk_push_is_bounded_by_the_time_varying_capture_point(frontal):
    """Mid-walk the support narrows to the other foot: the viable capture point bounds every
    survivor exactly; the combined controller reaches 90 % of that bound (it is not the
    optimal ZMP policy: its ZMP-limit side follows the error, not the viability)."""
    out = frontal["out"]
    first, _ = frontal["mid"]
    rows = np.arange(first, first + 6)
    pushed = out["failed"][rows, 1]
    factors = np.array([0.8, 0.9, 1.0, 1.02, 1.05, 1.2])
    assert not pushed[:2].any()  # 0.8 and 0.9 x the bound survive
    assert np.all(pushed[factors >= 1.02])  # nothing survives beyond it (ZOH gain < 1 %)
    assert np.all(np.diff(pushed.astype(int)) >= 0)  # one threshold, in (0.9, 1.02) x the bound


# --- cart_walking_3d ------------------------------------------------------------------------

CASES_3D = [  # both stable, sagittal fails, frontal fails, both fail
    dict(com_height=0.8, step_size=0.2, step_time=1.0, double_support=0.5, step_width=0.2),
    # thesis Fig. 2.9b: without the acceleration and stopping steps the sagittal plane fails
    dict(
        com_height=0.5,
        step_size=0.3,
        step_time=1.0,
        double_support=0.5,
        step_width=0.2,
        accel_step_time=0.0,
        stop_step_time=0.0,
    ),
    dict(
        com_height=0.8,
        step_size=0.1,
        step_time=0.4,
        double_support=0.5,
        step_width=0.14,
        preview_R=3e-3,
    ),
    dict(
        com_height=0.5,
        step_size=0.45,
        step_time=0.6,
        double_support=0.2,
        step_width=0.3,
        impulse_scale=1.1,
    ),
]


def _columns_3d(cases):
    defaults = c3.SCENARIO.defaults()
    keys = sorted({k for c in cases for k in c} | set(BASE))
    values = {k: np.array([{**BASE, **c}.get(k, defaults[k]) for c in cases]) for k in keys}
    return c3.SCENARIO.columns(values, n=len(cases))


@pytest.fixture(scope="module")
def batch_3d():
    cols = _columns_3d(CASES_3D)
    static = c3.static_sizes(cols)
    traces = []

    def counted(p):
        traces.append(1)
        return c3.cart_walking_3d(p)

    f = jax.jit(jax.vmap(counted))
    params = c3.make_params(cols, static)
    out = jax.device_get(f(params))
    return cols, static, params, f, traces, out


@pytest.mark.slow
def test_3d_is_stable_iff_both_planes_are(batch_3d):
    _, _, params, _, _, out = batch_3d
    sag = jax.device_get(jax.jit(jax.vmap(cw.cart_walking))(params))  # both planes read it
    fro = jax.device_get(jax.jit(jax.vmap(cf.cart_frontal))(params))
    for key in cw.METRICS:
        np.testing.assert_array_equal(out[f"sagittal_{key}"], sag[key], err_msg=key)
    for key in cf.FRONTAL_METRICS:
        np.testing.assert_array_equal(out[f"frontal_{key}"], fro[key], err_msg=key)
    np.testing.assert_array_equal(out["stable"], sag["stable"] & fro["stable"])
    # the four cases: none, sagittal, frontal, both failing
    assert [c3.PLANES[k] for k in out["failing_plane"]] == ["none", "sagittal", "frontal", "both"]


@pytest.mark.slow
def test_vmap_equals_per_configuration(batch_3d):
    cols, static, _, _, _, out = batch_3d
    single = jax.jit(c3.cart_walking_3d)
    for i in range(len(CASES_3D)):
        one = jax.device_get(single(c3.make_params({k: v[i] for k, v in cols.items()}, static)))
        for key, value in one.items():
            if np.issubdtype(np.asarray(value).dtype, np.floating):
                # batched FFT/fusion reorders float64 sums (as in test_cart_walking)
                np.testing.assert_allclose(out[key][i], value, rtol=1e-9, atol=1e-8, err_msg=key)
            else:
                assert out[key][i] == value, key


def test_second_call_does_not_recompile(batch_3d):
    cols, static, _, f, traces, _ = batch_3d
    cols2 = dict(cols, step_width=cols["step_width"] + 0.02, com_height=cols["com_height"] + 0.01)
    jax.block_until_ready(f(c3.make_params(cols2, static)))
    assert len(traces) == 1


@pytest.mark.parametrize(
    "scenario, override, fragment",
    [
        ("cart_frontal", {"step_width": 0.1}, "step_width"),
        ("cart_frontal", {"foot_width": 0.04}, "safety_margin"),
        ("cart_frontal", {"foot_width": 0.0}, "foot_width"),
        ("cart_frontal", {"step_width": 1.5}, "step_width"),
        ("cart_frontal", {"first_support": "middle"}, "first_support"),
        ("cart_frontal", {"step_time": 0.1, "double_support": 0.05}, "too short"),
        ("cart_walking_3d", {"step_width": 0.1}, "step_width"),
        ("cart_walking_3d", {"support_polygon": 0.03}, "safety_margin"),
    ],
)
def test_bad_parameters_raise_before_tracing(scenario, override, fragment):
    with pytest.raises(ValueError) as info:
        zj.get_scenario(scenario).columns(override)
    message = str(info.value)
    assert fragment in message and "\n" not in message
    if "too short" not in fragment:
        assert "allowed" in message or "must be" in message
