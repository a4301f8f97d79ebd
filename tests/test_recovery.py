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
from zmpjax.sim.stepping import step_timeline, stepping_rollout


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


@pytest.mark.parametrize("scenario, overrides", CASES)
@pytest.mark.slow
def test_early_end_gives_the_full_runs_verdicts(scenario, overrides):
    """Every slot and sign at every size: the runs ended early by the proof fail exactly
    where the full runs fail; and the proof fires: runs pushed by 0.5 P from t = 0 are
    recovered, and every recovered run survives its full run."""
    p = robustness_params(scenario, **SHORT, **overrides)
    plane_of = frontal_plane if scenario.startswith("cart_frontal") else sagittal_plane

    def verdicts(p):
        _, r, final_rot = plane = plane_of(p)
        plan, nom, _, _, _ = R._prepare(p, plane)
        wins = R.windows(p, plan, nom)
        timeline = None
        if R.stepping_of(p) is not None:
            decay = jnp.exp(-plan.h / plan.law.inv_omega)
            timeline = step_timeline(plan.sim_pattern, decay)
        rec = rec_mod.recovery(plan, nom.x, nom.v, nom.margin_at, nom.x_end, final_rot, timeline)
        unit = plan.ss_impulse / p.model.mass
        signs = jnp.array([[1.0], [-1.0]])
        n_imp = plan.t_kick.shape[0]

        def at(a, proof):
            dv = jnp.broadcast_to(signs * a * unit, (2, n_imp))
            return R.lane_failures(p, plan, wins, final_rot, dv, r, timeline, proof)

        early = jax.vmap(lambda a: at(a, rec))(jnp.asarray(SIZES))
        full = jax.vmap(lambda a: at(a, None))(jnp.asarray(SIZES))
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
            recovered = out.trajectory
        whole = plan.run(p.model, kicks)
        return early, full, plan.kick_valid, recovered, whole.min_margin

    early, full, valid, recovered, margin = jax.device_get(jax.jit(verdicts)(p))
    np.testing.assert_array_equal(early, full)
    lanes = full[:, :, valid]
    assert lanes.any() and not lanes.all()  # both verdicts occur among the sizes
    assert recovered[valid].mean() > 0.5, recovered[valid].mean()
    assert np.all(margin[recovered] >= 0.0)  # a recovered run's ZMP never leaves the RoT
