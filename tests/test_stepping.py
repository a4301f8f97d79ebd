"""The step-adjusting stabiliser (issue 32) against N-step capturability.

Expected values are the closed form d_N of Koolen et al. 2012, written out here in
NumPy (the module zmpjax.control.capturability is checked against SymPy and a
brute-force strategy search in tests/test_capturability.py); limits and
trajectories are checked from the recorded runs, not from the stepper's summary.
"""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.control.stepping import Stepping
from zmpjax.control.zmp_limit import omega
from zmpjax.scenarios.cart_robustness import robustness_params
from zmpjax.sim.cart import Pushes
from zmpjax.sim.planes import frontal_plane, sagittal_plane
from zmpjax.sim.push_test import push_plan
from zmpjax.sim.stepping import step_timeline, stepping_failed, stepping_rollout

pytestmark = pytest.mark.slow  # the fast tier leaves this file out (issue 26)

G, R = 9.81, 0.105
STAND = dict(n_steps=0, accel_step_time=0.0, stop_step_time=0.0, settle_time=3.0)
# standing on one foot with the other lifted at t = 0, both at 0: an in-place step
# (single support 0-0.5 s, transfer 0.5-1.0 s, then standing): at rest throughout
MID = dict(
    n_steps=0, accel_step_time=1.0, accel_double_support=0.5, stop_step_time=0.0,
    settle_time=3.0, step_size=0.0,
)  # fmt: skip
T_SS = 0.5  # its single support [s]
CONFIGS = [(0.8, 0.4, 0.3), (0.5, 0.25, 0.5), (0.9, 0.6, 0.2)]  # z_c [m], l_max [m], dt_s [s]


def d_n(n, r, ell, dt, w, t_first=None):
    """Koolen's recursion with a first step after t_first (default dt)."""
    t_first = dt if t_first is None else t_first
    if n == 0:
        return r
    d = r
    for _ in range(n - 1):
        d = (d - r + ell) * np.exp(-w * dt) + r
    return (d - r + ell) * np.exp(-w * t_first) + r


def _runs(p, steps, a, at, record=False, plane=sagittal_plane):
    """The plane's runs pushed by a (n,) x P at sample ``at`` (n,)."""
    pattern_on, r, final_rot = plane(p)
    plan = push_plan(p, pattern_on, r)
    w = omega(p.model.com_height, p.model.gravity)
    timeline = step_timeline(plan.sim_pattern, jnp.exp(-w * plan.h))
    pushes = Pushes(a * plan.ss_impulse / p.model.mass, at, plan.end_index)
    x0 = (plan.ref[0, 0], plan.ref[0, 1])
    out = stepping_rollout(
        plan.law, steps, p.model, plan.h, x0, plan.reference, timeline, r, pushes, record
    )
    return stepping_failed(out, steps, final_rot, 1 / w), out


def _stack(trees):
    return jax.tree.map(lambda *x: jnp.stack([jnp.asarray(v) for v in x]), *trees)


def _batch(base, n, extra=()):
    ps, ss = [], []
    for z, ell, dt in CONFIGS:
        ps.append(robustness_params(com_height=z, **base))
        ss.append(Stepping(n, jnp.asarray(ell), jnp.asarray(dt)))
    return _stack(ps), _stack(ss)


def _with_max_steps(p, n):
    """``p`` (scenario params or :class:`Stepping`) with max_steps ``n``: a static field, so
    the same arrays run another rollout. Several n in one jitted function share the
    compile and the computation of what does not depend on n (the plans and gains)."""
    if isinstance(p, Stepping):
        return dataclasses.replace(p, max_steps=n)
    return dataclasses.replace(p, stepping=dataclasses.replace(p.stepping, max_steps=n))


def _same_params(p, q):
    """``p`` and ``q`` are the same input: tree (static fields included) and arrays."""
    assert jax.tree.structure(p) == jax.tree.structure(q)
    for x, y in zip(jax.tree.leaves(p), jax.tree.leaves(q)):
        np.testing.assert_array_equal(x, y)


def _runs_for_each_n(base, a, at):
    """{n: (failed, outcome)} of the runs of ``_batch(base, n)`` pushed by ``a[n]``
    ((configs, runs)) at samples ``at`` (runs,), every n in one program."""
    p, steps = _batch(base, 0)

    def run(p, steps, a):
        one = jax.vmap(lambda p, s, a: _runs(p, s, a, at))
        return {n: one(p, _with_max_steps(steps, n), a[n]) for n in a}

    for n in a:
        _same_params((p, _with_max_steps(steps, n)), _batch(base, n))
    out = jax.jit(run)(p, steps, {n: jnp.asarray(v) for n, v in a.items()})
    return {n: (np.asarray(failed), o) for n, (failed, o) in out.items()}


def _first_failure(a, failed):
    """The least failing size and whether every larger size fails too."""
    assert failed.any() and not failed[0]
    i = int(np.argmax(failed))
    return a[i], bool(failed[i:].all())


STAND_N = (0, 1, 2)
STAND_REL = np.linspace(0.9, 2.0, 221)  # x the bound, 0.5 % apart


def _standing_bounds(n):
    return np.array([d_n(n, R, ell, dt, np.sqrt(G / z)) / R for z, ell, dt in CONFIGS])


@pytest.fixture(scope="module")
def standing_runs():
    """The runs of test_standing_robot_reaches_the_n_step_bound_... for each of its n."""
    a = {}
    for n in STAND_N:
        b = _standing_bounds(n)[:, None]
        a[n] = np.concatenate([b * STAND_REL, -b * STAND_REL], axis=1)
    return _runs_for_each_n(STAND, a, jnp.zeros(2 * STAND_REL.size, jnp.int32))


@pytest.mark.parametrize("n", STAND_N)
def test_standing_robot_reaches_the_n_step_bound_and_no_larger_push_survives(n, standing_runs):
    """Forward and backward pushes at t = 0 of the standing robot: the first failure lies
    within 1 % of d_N / r (above it by at most the sampled ZMP's leniency, 1 ms), every
    larger push up to twice the bound fails, and both directions agree (mirror)."""
    rel, bounds = STAND_REL, _standing_bounds(n)
    failed, out = standing_runs[n]
    for c in range(len(bounds)):
        for sign in (0, 1):
            half = slice(sign * rel.size, (sign + 1) * rel.size)
            first, beyond = _first_failure(rel, failed[c, half])
            assert 1.0 <= first <= 1.01, (CONFIGS[c], n, sign, first)
            assert beyond  # no larger push survives
        np.testing.assert_array_equal(failed[c, : rel.size], failed[c, rel.size :])
        taken = np.asarray(out.steps.taken)[c]
        survived = ~failed[c]
        assert (taken[survived] <= n).all() and (n == 0 or taken[survived].max() == n)


MID_N = (1, 2)
MID_TIMES = np.array([0.1, 0.25, 0.4])
MID_REL = np.linspace(0.95, 1.5, 111)


@pytest.fixture(scope="module")
def mid_runs():
    """The runs of test_mid_single_support_robot_reaches_the_n_step_bound for each n."""
    times, rel = MID_TIMES, MID_REL
    a = {}
    for n in MID_N:
        bounds = np.array(
            [
                [d_n(n, R, ell, dt, np.sqrt(G / z), max(min(dt, T_SS) - e, 0.0)) / R for e in times]
                for z, ell, dt in CONFIGS
            ]
        )  # (configs, times)
        a[n] = (bounds[:, :, None] * rel).reshape(len(CONFIGS), -1)
    at = jnp.asarray(np.repeat(np.round(times / 0.001).astype(np.int32), rel.size))
    return _runs_for_each_n(MID, a, at)


@pytest.mark.parametrize("n", MID_N)
def test_mid_single_support_robot_reaches_the_n_step_bound(n, mid_runs):
    """Pushed e s into a single support whose swing foot lifted at 0: the first step can
    land at max(min(dt_s, T_ss) - e, 0), the rest dt_s apart; first failure within 1 %
    of d_N(t_first) / r, no larger push up to 1.5x survives."""
    times, rel = MID_TIMES, MID_REL
    failed = mid_runs[n][0].reshape(len(CONFIGS), times.size, rel.size)
    for c in range(len(CONFIGS)):
        for i, e in enumerate(times):
            first, beyond = _first_failure(rel, failed[c, i])
            assert 1.0 <= first <= 1.01, (CONFIGS[c], n, e, first)
            assert beyond


# ------------------------------------------------------------ the robustness scenarios


def _scenario_batch(name, rows, **fixed):
    """Batched params of the scenario ``name``: one row per dict of ``rows``."""
    from zmpjax.scenarios.cart_robustness import SCENARIOS, robustness_static_sizes

    sc = SCENARIOS[name]
    keys = rows[0].keys()
    cols = sc.columns({**fixed, **{k: np.array([r[k] for r in rows]) for k in keys}}, n=len(rows))
    return sc, sc.make_params(cols, robustness_static_sizes(cols))


def _scenario_for_each_max_steps(name, rows, ns, **fixed):
    """{n: vmapped ``run`` of the scenario ``name`` over ``rows`` at max_steps n}, every n
    of ``ns`` in one program (its inputs checked equal to the n's own batch)."""
    sc, p = _scenario_batch(name, rows, max_steps=ns[0], **fixed)
    for n in ns:
        _same_params(_with_max_steps(p, n), _scenario_batch(name, rows, max_steps=n, **fixed)[1])
    return jax.jit(lambda p: {n: jax.vmap(sc.run)(_with_max_steps(p, n)) for n in ns})(p)


COLUMN_N = (1, 2)
FRONTAL_FOOT = dict(step_width=0.2, foot_width=0.14, safety_margin=0.02)


@pytest.fixture(scope="module")
def robustness_columns():
    """test_robustness_column_of_the_standing_robot_is_d_n_over_r's runs: per plane, its
    three configurations at each n, one program."""
    rows = [dict(com_height=z, max_step_length=ell, min_step_time=dt) for z, ell, dt in CONFIGS]
    kw = dict(robustness_tol=1e-4, **STAND)
    return {
        "sagittal": _scenario_for_each_max_steps("cart_walking_robustness", rows, COLUMN_N, **kw),
        "frontal": _scenario_for_each_max_steps(
            "cart_frontal_robustness", rows, COLUMN_N, **FRONTAL_FOOT, **kw
        ),
    }


@pytest.mark.parametrize("n", COLUMN_N)
def test_robustness_column_of_the_standing_robot_is_d_n_over_r(n, robustness_columns):
    """The scenario's own search (robustness_tol 1e-4): sagittal d_N / r, frontal (standing
    on both feet, support edge w/2 + r_y, then one foot of edge r_y) d_N(r_0 = w/2 + r_y)
    / r_y, each within 1 % (the sampled ZMP at 1 ms lies a little above), one compile
    per plane for three configurations and both n."""
    out = robustness_columns["sagittal"][n]
    want = np.array([d_n(n, R, ell, dt, np.sqrt(G / z)) / R for z, ell, dt in CONFIGS])
    got = np.asarray(out["robustness"])
    assert (got >= want * (1 - 1e-4)).all() and (got <= want * 1.01).all(), (got, want)
    assert not np.asarray(out["robustness_capped"]).any()

    w_step, r_y = FRONTAL_FOOT["step_width"], 0.05  # the frontal foot of tests/test_robustness.py
    R0 = w_step / 2 + r_y
    out = robustness_columns["frontal"][n]

    def d_frontal(z, ell, dt):
        w = np.sqrt(G / z)
        d = r_y  # the n - 1 later steps from one foot of edge r_y, then the first from R0
        for _ in range(n - 1):
            d = (d - r_y + ell) * np.exp(-w * dt) + r_y
        return (d - R0 + ell) * np.exp(-w * dt) + R0

    want = np.array([d_frontal(*c) / r_y for c in CONFIGS])
    got = np.asarray(out["robustness"])
    assert (got >= want * (1 - 1e-4)).all() and (got <= want * 1.01).all(), (got, want)


def test_stepping_never_costs_robustness_on_a_walk():
    """Below the fixed footholds' capture interval the stepper leaves a run alone, so on
    a walk every push the fixed walk survives is survived with stepping too: the
    robustness with max_steps 1 is at least the fixed walk's (5 ms, short walks)."""
    rows = [
        dict(com_height=z, step_size=d, double_support=f)
        for z, d, f in [(0.5, 0.45, 0.2), (0.9, 0.2, 0.5), (0.7, 0.3, 0.3)]
    ]
    kw = dict(n_steps=1, settle_time=1.5, impulse_every=0.1, accel_step_time=1.0, sim_substeps=1)
    kw.update(robustness_tol=0.01, robustness_rel_tol=0.01, robustness_scan_step=0.25)
    got = _scenario_for_each_max_steps("cart_walking_robustness", rows, (0, 1), **kw)
    fixed, stepped = np.asarray(got[0]["robustness"]), np.asarray(got[1]["robustness"])
    res = 0.01 * fixed + 0.01  # the search's resolution
    assert (stepped >= fixed - res).all(), (fixed, stepped)
    assert (stepped > 1.2 * fixed).any()  # and it buys something
    np.testing.assert_array_equal(got[0]["worst_zmp_margin"], got[1]["worst_zmp_margin"])


def _timeline(t, accel, T_s, f, n_steps, stop=2.5, f_stop=0.7, f_acc=0.5):
    """NumPy: for times t, (single support, lift, planned touchdown, stance foothold index;
    in a transfer the index of its rear foothold) of the sagittal pattern (SPEC §2.2)."""
    durs = [accel] + [T_s] * n_steps + [stop]
    fracs = [f_acc] + [f] * n_steps + [f_stop]
    start = np.concatenate([[0.0], np.cumsum(durs)])
    single = np.ones(t.shape, bool)
    lift, td, foot = np.zeros(t.shape), np.full(t.shape, np.inf), np.zeros(t.shape, int)
    for j, (d, fr) in enumerate(zip(durs, fracs)):
        ss_end = start[j] + (1 - fr) * d
        in_ss = (t >= start[j] - 1e-9) & (t < ss_end - 1e-9)
        in_ds = (t >= ss_end - 1e-9) & (t < start[j + 1] - 1e-9)
        single[in_ds] = False
        lift[in_ss], td[in_ss], foot[in_ss | in_ds] = start[j], ss_end, j
    after = t >= start[-1] - 1e-9
    lift[after], foot[after] = start[-1], len(durs)
    return single, lift, td, foot


def test_footholds_and_step_times_keep_their_limits_over_a_seeded_sample():
    """Random gaits, limits and pushes (seeded): from the recorded runs, every capture
    starts on a planned foothold (the stance foot, or in a transfer one of its two), each
    step moves the foot
    by at most max_step_length, lands no sooner than min_step_time after lift-off (or
    the planned touchdown) and after the previous one, and the ZMP stays inside each
    run's own support (1e-6 m). Step-time adaptation (rule 2): the first step lands at
    the first sample from its earliest time min(lift + min_step_time, planned touchdown)
    on at which the recorded capture point ξ = x + ẋ/ω lies outside the support, so
    in single support never after the planned touchdown where ξ is out by then, and in
    the sample often before it (the step taken early)."""
    rng = np.random.default_rng(32)
    k = 4
    rows = [
        dict(
            com_height=rng.uniform(0.5, 0.9),
            step_size=rng.uniform(0.2, 0.45),
            double_support=rng.uniform(0.2, 0.6),
            max_step_length=rng.uniform(0.15, 0.6),
            min_step_time=rng.choice([0.2, 0.3, 0.45]),
        )
        for _ in range(k)
    ]
    kw = dict(n_steps=2, step_time=0.8, accel_step_time=1.0, settle_time=2.0, sim_substeps=1)
    _, p = _scenario_batch("cart_walking_robustness", rows, max_steps=3, **kw)
    h = 0.005
    n_runs = 24
    at = rng.integers(0, int(4.1 / h), size=(k, n_runs)).astype(np.int32)
    a = rng.uniform(0.5, 5.0, size=(k, n_runs)) * rng.choice([-1.0, 1.0], size=(k, n_runs))

    def run(p, a, at):
        return _runs(p, p.stepping, a, at, record=True)

    failed, out = jax.jit(jax.vmap(run))(p, jnp.asarray(a), jnp.asarray(at))
    tr = jax.tree.map(np.asarray, out.trajectory)
    t = np.arange(tr["x"].shape[1]) * h
    n_steps_taken = n_transfer = n_early = 0
    for c, row in enumerate(rows):
        single, lift, td, foot_idx = _timeline(t, 1.0, 0.8, row["double_support"], 2)
        ell, dts, d_s = row["max_step_length"], row["min_step_time"], row["step_size"]
        w = np.sqrt(G / row["com_height"])
        for j in range(n_runs):
            cap = tr["capturing"][c, :, j]
            if not cap.any():
                continue
            k0 = int(np.argmax(cap))
            lands = np.flatnonzero(tr["landed"][c, :, j])
            if single[k0]:  # on its stance foot; its swing foot lifted at the support's start
                prev_foot = foot_idx[k0] * d_s
                prev_t = min(lift[k0] + dts, td[k0])
            else:  # in a transfer: on one of its two feet, the other lifts now
                two = foot_idx[k0] * d_s + np.array([0.0, d_s])
                prev_foot = two[np.argmin(np.abs(two - tr["foot"][c, k0, j]))]
                prev_t = t[k0] + dts
                n_transfer += 1
            if lands.size:  # rule 2: the first sample from the earliest time that needs a step
                xi = tr["x"][c, k0:, j] + tr["x_dot"][c, k0:, j] / w
                due = (t[k0:] >= prev_t - 1e-9) & (np.abs(xi - prev_foot) > R)
                assert due.any() and k0 + int(np.argmax(due)) == lands[0], (c, j)
                if single[k0] and t[lands[0]] < td[k0] - 1e-9:
                    n_early += 1
            if not tr["landed"][c, k0, j]:  # else it stepped at once, from that foothold
                assert tr["foot"][c, k0, j] == pytest.approx(prev_foot, abs=1e-9)
            feet = tr["foot"][c, k0:, j]
            edges = tr["edge"][c, k0:, j]
            zmp = tr["zmp"][c, k0:, j]
            assert (np.abs(zmp - feet) <= edges + 1e-6).all()
            for s in lands:
                assert t[s] >= prev_t - 1e-9 and t[s] >= t[k0] - 1e-12
                assert abs(tr["foot"][c, s, j] - prev_foot) <= ell * (1 + 1e-12)
                assert tr["edge"][c, s, j] == pytest.approx(R, rel=1e-12)
                prev_t, prev_foot = t[s] + dts, tr["foot"][c, s, j]
                n_steps_taken += 1
            assert len(lands) <= 3
    assert n_steps_taken >= 20 and n_transfer >= 3  # the sample exercises the stepper
    assert n_early >= 3  # and the step-time adaptation
    assert np.asarray(failed).any() and not np.asarray(failed).all()


def test_mirror_symmetry_of_the_frontal_walk_with_stepping():
    """Starting on the other foot mirrors the lateral walk: with step adjustment, a +y
    push on one is a −y push on the other, run for run (verdicts, steps taken, and the
    footholds mirrored), at every 0.1 s slot and three sizes up to 12 P."""
    rows = [dict(first_support=side) for side in ("left", "right")]
    kw = dict(n_steps=2, settle_time=1.5, step_width=0.24, sim_substeps=1, impulse_every=0.1)
    _, p = _scenario_batch("cart_frontal_robustness", rows, max_steps=2, **kw)
    h = 0.005
    slots = np.arange(0, int(2.5 + 2 * 1.0 + 2.5) * 10 + 1) * 0.1
    sizes = np.array([2.0, 6.0, 12.0])
    a = np.concatenate([np.repeat(sizes, slots.size), -np.repeat(sizes, slots.size)])
    at = np.tile(np.round(slots / h).astype(np.int32), 2 * sizes.size)
    a2 = np.stack([a, -a])  # the right-footed walk gets the mirrored pushes

    def run(p, a):
        return _runs(p, p.stepping, a, jnp.asarray(at), record=True, plane=frontal_plane)

    failed, out = jax.jit(jax.vmap(run))(p, jnp.asarray(a2))
    failed, taken = np.asarray(failed), np.asarray(out.steps.taken)
    np.testing.assert_array_equal(failed[0], failed[1])
    np.testing.assert_array_equal(taken[0], taken[1])
    foot = np.asarray(out.trajectory["foot"])
    np.testing.assert_allclose(foot[0], -foot[1], rtol=0, atol=1e-9, equal_nan=True)
    assert taken.max() >= 1 and failed.any() and not failed.all()
    # the lateral footholds keep their limits too (the defaults: 0.4 m, 0.3 s), run for run
    landed, cap = np.asarray(out.trajectory["landed"]), np.asarray(out.trajectory["capturing"])
    checked = 0
    for c in range(2):
        for j in range(a.size):
            lands = np.flatnonzero(landed[c, :, j])
            if not lands.size:
                continue
            k0 = int(np.argmax(cap[c, :, j]))
            lengths = np.abs(np.diff(foot[c, lands, j]))
            if lands[0] > k0:  # the foot it captured on, before the first step
                lengths = np.append(lengths, abs(foot[c, lands[0], j] - foot[c, k0, j]))
            assert (lengths <= 0.4 * (1 + 1e-12)).all() and (np.diff(lands) * h >= 0.3 - 1e-9).all()
            checked += lengths.size
    assert checked >= 20


@pytest.mark.parametrize("plane", ["sagittal", "frontal"])
def test_walking_robot_in_mid_single_support_reaches_the_n_step_bound(plane):
    """A walk pushed in the middle of its first regular step's single support (0.45 s
    after lift-off, min_step_time 0.6 s: the first step lands 0.15 s later): from the
    unpushed walk's capture point there, ξ₀ − F off its stance foot F, Koolen's bound is
    ω (d_N(t_1) − s (ξ₀ − F)) for a push of sign s (sagittal: both signs; frontal: away
    from the swing foot, the direction the planned steps do not help). The first
    failure lies within 1 % of it for 1 and 2 steps, and no larger push up to 1.5x
    survives."""
    ell, dts, z = 0.4, 0.6, 0.8
    w = np.sqrt(G / z)
    kw = dict(n_steps=2, step_time=1.2, double_support=0.25, accel_step_time=1.0,
              settle_time=2.0, com_height=z, max_step_length=ell, min_step_time=dts)  # fmt: skip
    name, fn, r = "cart_walking_robustness", sagittal_plane, R
    if plane == "frontal":
        name, fn, r = "cart_frontal_robustness", frontal_plane, 0.05
        kw.update(step_width=0.2, foot_width=0.14, safety_margin=0.02)
    t_push, t1 = 1.45, 0.15
    k = round(t_push / 0.001)
    rel = np.linspace(0.97, 1.5, 107)
    lanes = (2 if plane == "sagittal" else 1) * rel.size  # the pushed runs: signs x sizes
    ns = (1, 2)
    ps = {}
    for n in ns:
        ps[n] = jax.tree.map(lambda x: x[0], _scenario_batch(name, [dict(max_steps=n)], **kw)[1])
        _same_params(_with_max_steps(ps[1], n), ps[n])

    # one program for every n, the unpushed walks and the pushed runs: the unpushed walk
    # is its lanes with no push (index -1), recorded
    def one(p, a, at):
        return _runs(p, p.stepping, a, at, True, fn)

    @jax.jit
    def runs(p, a, at):
        return {n: one(_with_max_steps(p, n), a[n], at[n]) for n in ns}

    def each(x):
        return {n: x for n in ns}

    nominal = runs(ps[1], each(jnp.zeros(lanes)), each(jnp.full(lanes, -1, jnp.int32)))
    pushes, checked = {}, {}
    for n in ns:
        p = ps[n]
        tr = nominal[n][1].trajectory
        xi0 = float(tr["x"][k, 0] + tr["x_dot"][k, 0] / w)
        pattern_on, _, _ = fn(p)
        foot = float(pattern_on(0.001, k + 1).zmp[k])  # the stance foot: the desired ZMP there
        signs = [1.0, -1.0] if plane == "sagittal" else [float(np.sign(foot))]
        bounds = [(d_n(n, r, ell, dts, w, t1) - s * (xi0 - foot)) / r for s in signs]
        pushes[n] = jnp.asarray(np.concatenate([s * b * rel for s, b in zip(signs, bounds)]))
        assert pushes[n].size == lanes
        checked[n] = signs, bounds
    del nominal, tr  # (the recorded trajectories)
    out = runs(ps[1], pushes, each(jnp.full(lanes, k, jnp.int32)))
    for n in ns:
        signs, bounds = checked[n]
        failed = np.asarray(out[n][0]).reshape(len(signs), rel.size)
        for i, s in enumerate(signs):
            first, beyond = _first_failure(rel, failed[i])
            assert 1.0 <= first <= 1.01, (plane, n, s, first, bounds[i])
            assert beyond


@pytest.mark.slow
def test_two_phase_stepping_search_equals_the_stepping_search_from_0():
    """The stepping search's cheap first phase (fixed footholds, watching the step law's
    trigger; :func:`zmpjax.sim.robustness_search.search`) changes nothing: against one scan
    from 0 of the stepping runs alone (:func:`first_failure` of the same ``fails``), the
    scalar search (the sweep metric) and the per-lane one (the record mode) give the same
    bracket, weakest lanes and pocket evidence, exactly, and the scalar one the same
    evaluation count, in both planes (5 ms, short walks)."""
    from zmpjax.sim.robustness import _prepare
    from zmpjax.sim.robustness_search import first_failure, search

    rows = [
        dict(com_height=z, step_time=t, double_support=f)
        for z, t, f in [(0.5, 0.6, 0.2), (0.9, 1.0, 0.5), (0.7, 0.8, 0.3)]
    ]
    kw = dict(n_steps=1, settle_time=0.8, impulse_every=0.15, sim_substeps=1, max_steps=2)
    kw.update(robustness_tol=0.01, robustness_rel_tol=0.01)

    def both(plane):
        def one(p):
            _, _, fails, top, _ = _prepare(p, plane(p))
            r, scale = p.robust, p.push.impulse_scale
            out = {}
            for per_lane in (False, True):
                args = (scale, top, r.scan_step, r.rel_tol, r.tol, per_lane)
                out[per_lane] = (first_failure(fails, *args), search(p, fails, top, per_lane, True))
            return out

        return jax.vmap(one)

    sag = _scenario_batch("cart_walking_robustness", rows, step_size=0.3, **kw)[1]
    fro = _scenario_batch("cart_frontal_robustness", rows, **FRONTAL_FOOT, **kw)[1]
    got = jax.jit(lambda a, b: (both(sagittal_plane)(a), both(frontal_plane)(b)))(sag, fro)
    for plane in got:
        for per_lane, (pure, two) in plane.items():
            # per lane, ``evaluations`` counts loop rounds (the record mode reports none)
            for field in [f for f in pure._fields if not (per_lane and f == "evaluations")]:
                np.testing.assert_array_equal(
                    getattr(two, field), getattr(pure, field), err_msg=f"{field} {per_lane}"
                )
    # stepping bought something (the second phase's runs were needed) on every gait
    for plane in got:
        assert (np.asarray(plane[False][0].lo) > 1.2).all(), plane[False][0].lo
