"""The robustness search's early end of provably recovered runs (zmpjax.sim.recovery).

References independent of the code under test: SciPy's zero-order-hold discretisation
and SVD for the contraction of the LQR deviation; the full runs (every sample, no
early end) for the verdicts, on seeded gaits, both LQR basins, both planes and pushes
from 0.2 to 1.6 x the single-support push (survivors and failures alike).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.signal import cont2discrete

from zmpjax.control.combined import LQRTuning, combined_controller, combined_law
from zmpjax.models.cart_table import CartModel
from zmpjax.scenarios.cart_robustness import robustness_params
from zmpjax.sim import recovery as rec_mod
from zmpjax.sim import robustness as R
from zmpjax.sim.cart import Pushes
from zmpjax.sim.planes import frontal_plane, sagittal_plane
from zmpjax.sim.push_test import ZMP_TOLERANCE
from zmpjax.sim.stepping import step_timeline, stepping_failed, stepping_rollout


@pytest.mark.parametrize("com_height", [0.5, 0.8, 1.2])
@pytest.mark.parametrize("q_vel", [1e-5, 0.05])
@pytest.mark.parametrize("h", [3e-4, 1e-3, 5e-3])
def test_contraction_is_the_zoh_closed_loops_norm(com_height, q_vel, h):
    law = combined_law(
        combined_controller(
            CartModel(com_height=com_height, mass=88.02, gravity=9.81, safety_margin=0.02),
            LQRTuning(margin=0.2, Q_pos=1.0, Q_vel=q_vel, R=1e-6, basin=0),
            0.105,
        )
    )
    m, kp, kd = 88.02, float(law.Kp), float(law.Kd)
    phi, gam, *_ = cont2discrete(
        (np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1 / m]]), np.eye(2), 0), h
    )
    a_d = phi - gam @ np.array([[kp, kd]])
    co = law.extremes
    t = np.array([[co.a_e, co.a_ed], [co.b_e, co.b_ed]], float)
    want = np.linalg.svd(t @ a_d @ np.linalg.inv(t), compute_uv=False)[0]
    got = float(rec_mod._contraction(law, jnp.asarray(h)))
    assert abs(got - want) < 1e-12
    assert got < 1.0  # the proof holds at these settings (module docstring: 0.988-0.999)


CASES = [  # (scenario, overrides): seeded-looking gaits, both basins, both planes
    ("cart_walking_robustness", dict(step_size=0.3, step_time=0.6, double_support=0.2)),
    ("cart_walking_robustness", dict(step_size=0.45, step_time=1.0, double_support=0.5,
                                     com_height=0.6, lqr_basin="symmetric")),
    ("cart_walking_robustness", dict(step_size=0.2, step_time=0.5, double_support=0.8,
                                     com_height=0.9, preview_R=0.003)),
    ("cart_frontal_robustness", dict(step_time=0.6, double_support=0.3)),
    # step adjustment: a run is proven only before it begins to capture
    ("cart_walking_robustness", dict(step_size=0.3, step_time=0.6, double_support=0.2,
                                     max_steps=1, max_step_length=0.3)),
]  # fmt: skip
SIZES = np.array([0.2, 0.5, 0.8, 0.95, 1.05, 1.2, 1.6])  # x the single-support push
SHORT = dict(n_steps=2, impulse_every=0.1)


def _early_and_full(p, plane_of, sizes):
    """(plan, r, final RoT, step timeline or None, the nominal's Recovery, and the
    (sizes, 2, n_impulses) verdicts of every slot and sign at each size with the early
    end and without it (the full runs))."""
    _, r, final_rot = plane = plane_of(p)
    plan, nom, _, _, _ = R._prepare(p, plane)
    wins = R.windows(p, plan, nom)
    timeline = None
    if R.stepping_of(p) is not None:
        timeline = step_timeline(plan.sim_pattern, jnp.exp(-plan.h / plan.law.inv_omega))
    rec = rec_mod.recovery(plan, nom.x, nom.v, nom.margin_at, nom.x_end, final_rot, timeline)
    unit = plan.ss_impulse / p.model.mass
    signs = jnp.array([[1.0], [-1.0]])

    def at(a, proof):
        dv = jnp.broadcast_to(signs * a * unit, (2, plan.t_kick.shape[0]))
        return R.lane_failures(p, plan, wins, final_rot, dv, r, timeline, proof)

    early = jax.vmap(lambda a: at(a, rec))(jnp.asarray(sizes))
    full = jax.vmap(lambda a: at(a, None))(jnp.asarray(sizes))
    return plan, r, final_rot, timeline, rec, early, full


@pytest.mark.parametrize("scenario, overrides", CASES)
@pytest.mark.slow
def test_early_end_gives_the_full_runs_verdicts(scenario, overrides):
    """Every slot and sign at every size: the runs ended early by the proof fail exactly
    where the full runs fail; and the proof fires: runs pushed by 0.5 P from t = 0 are
    recovered, and every recovered run survives its full run."""
    p = robustness_params(scenario, **SHORT, **overrides)
    plane_of = frontal_plane if scenario.startswith("cart_frontal") else sagittal_plane

    def verdicts(p):
        plan, r, _, timeline, rec, early, full = _early_and_full(p, plane_of, SIZES)
        unit, n_imp = plan.ss_impulse / p.model.mass, plan.t_kick.shape[0]
        # all slots from t = 0, pushed forward by 0.5 P: which runs the proof ends early
        kicks = Pushes(jnp.full(n_imp, 0.5 * unit), plan.kick_index, plan.end_index)
        fb = -ZMP_TOLERANCE
        if timeline is None:
            out = plan.run(p.model, kicks, settled=rec_mod.settled(rec, 0, plan.end_index, fb))
            recovered = out.recovered
        else:
            args = (plan.law, R.stepping_of(p), p.model, plan.h, (plan.ref[0, 0], plan.ref[0, 1]),
                    plan.reference, timeline, r, kicks)  # fmt: skip
            out = stepping_rollout(*args, settled=rec_mod.settled(rec, 0, plan.end_index, fb))
            recovered = out.recovered
        whole = plan.run(p.model, kicks)
        return early, full, plan.kick_valid, recovered, whole.min_margin

    early, full, valid, recovered, margin = jax.device_get(jax.jit(verdicts)(p))
    np.testing.assert_array_equal(early, full)
    lanes = full[:, :, valid]
    assert lanes.any() and not lanes.all()  # both verdicts occur among the sizes
    assert recovered[valid].mean() > 0.5, recovered[valid].mean()
    assert np.all(margin[recovered] >= 0.0)  # a recovered run's ZMP never leaves the RoT


STEP_CASES = [  # (plane, overrides): step adjustment, both basins, one and two steps
    ("sagittal", dict(step_size=0.3, step_time=0.6, double_support=0.2, max_steps=2)),
    ("sagittal", dict(step_size=0.45, step_time=1.0, double_support=0.5, com_height=0.6,
                      lqr_basin="symmetric", preview_R=0.003, max_steps=1)),
    ("frontal", dict(step_time=0.8, double_support=0.3, max_steps=2, max_step_length=0.3)),
]  # fmt: skip
STEP_SIZES = np.array([0.5, 1.0, 1.3, 1.7, 2.2, 2.8, 3.5])  # x P, to beyond what 2 steps buy
DIRECT_SIZES = np.array([1.7, 4.0])  # x P: some runs captured and standing, some lost


@pytest.mark.parametrize("plane, overrides", STEP_CASES)
@pytest.mark.slow
def test_stepping_early_end_gives_the_full_runs_verdicts(plane, overrides):
    """With step adjustment, runs end early by three proofs (zmpjax.sim.recovery,
    zmpjax.sim.stepping.lost): walking the planned walk, standing at rest on the adjusted
    foothold, and lost after the last step. At every slot, sign and size from 0.5 to 3.5 P
    the verdicts equal the full runs' (every sample), and each proof fires: pushed by
    1.7 and 4 P from t = 0, some runs are proven standing (they survive their full runs)
    and some lost (they fail theirs)."""
    name = f"cart_{'walking' if plane == 'sagittal' else 'frontal'}_robustness"
    p = robustness_params(name, **SHORT, **overrides)
    plane_of = sagittal_plane if plane == "sagittal" else frontal_plane

    def verdicts(p):
        plan, r, final_rot, timeline, rec, early, full = _early_and_full(p, plane_of, STEP_SIZES)
        unit, n_imp, steps = plan.ss_impulse / p.model.mass, plan.t_kick.shape[0], R.stepping_of(p)

        def direct(a):  # every slot from t = 0, pushed forward by a P
            kicks = Pushes(jnp.full(n_imp, a * unit), plan.kick_index, plan.end_index)
            args = (plan.law, steps, p.model, plan.h, (plan.ref[0, 0], plan.ref[0, 1]),
                    plan.reference, timeline, r, kicks)  # fmt: skip
            fb = -ZMP_TOLERANCE
            out = stepping_rollout(*args, settled=rec_mod.settled(rec, 0, plan.end_index, fb))
            whole = stepping_rollout(*args)
            failed = stepping_failed(whole, steps, final_rot, plan.law.inv_omega)
            # a run proven standing: recovered once it captured (its state at the early end)
            return out.recovered & out.steps.capturing, out.lost, failed

        standing, lost, failed = jax.vmap(direct)(jnp.asarray(DIRECT_SIZES))
        return early, full, plan.kick_valid, standing, lost, failed

    early, full, valid, standing, lost, failed = jax.device_get(jax.jit(verdicts)(p))
    np.testing.assert_array_equal(early, full)
    lanes = full[:, :, valid]
    assert lanes.any() and not lanes.all()
    standing, lost, failed = standing[:, valid], lost[:, valid], failed[:, valid]
    assert standing.any() and lost.any(), (standing.sum(), lost.sum())
    assert not failed[standing].any() and failed[lost].all()


@pytest.mark.parametrize("com_height", [0.5, 0.8, 1.2])
@pytest.mark.parametrize("h", [2.5e-4, 1e-3, 5e-3])
def test_discrete_capture_gain_is_the_sampled_carts_unstable_left_eigenvector(com_height, h):
    """ζ = x + γ ẋ of zmpjax.sim.stepping.lost: NumPy's eigen-decomposition of the cart's
    step under a ZMP held over h (ẍ = ω²(x − p)), and SciPy's zero-order hold of it."""
    from zmpjax.sim.stepping import discrete_capture_gain

    w2 = 9.81 / com_height
    a_c = np.array([[0.0, 1.0], [0.0, 0.0]])
    phi, gam, *_ = cont2discrete((a_c, np.array([[0.0], [1.0]]), np.eye(2), 0), h)
    a = phi + gam @ np.array([[w2, 0.0]])  # the held acceleration ω²(x_k − p_k)
    vals, left = np.linalg.eig(a.T)
    i = int(np.argmax(vals.real))
    lam, vec = vals[i].real, left[:, i].real
    gamma = float(discrete_capture_gain(jnp.asarray(np.sqrt(w2)), jnp.asarray(h)))
    assert abs(gamma - vec[1] / vec[0]) < 1e-12 * max(1.0, gamma)
    assert lam > 1.0 and gamma < 1 / np.sqrt(w2)
    # one step maps ζ − p to λ (ζ − p): b = (a − I)(x, ẋ) for p held; check on a state
    b = -gam @ np.array([[w2]])  # the ZMP's input column
    s0, p0 = np.array([0.03, 0.2]), 0.01
    s1 = a @ s0 + (b * p0).ravel()
    zeta = lambda s: s[0] + gamma * s[1]  # noqa: E731
    assert abs((zeta(s1) - p0) - lam * (zeta(s0) - p0)) < 1e-12
