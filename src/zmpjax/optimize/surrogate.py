"""Smooth surrogates of a standing pose's push robustness (thesis §3.3.2 and outlook §4.2; SPEC §4).

Each surrogate maps a pose q* (4,) to a *predicted largest admissible impulse*
[kg m/s] on the centre of body (torso CoM), smooth in q*; the optimiser
maximises its logarithm. The exact value is the bisection of
:mod:`zmpjax.scenarios.four_link_max_impulse`; :mod:`zmpjax.optimize.study`
measures how well each surrogate ranks random poses against it.

Impulse map (appendix C, eq. C.12–C.13): q̇(0⁺) = p v, v = M⁻¹ J_c3ᵀ [1, 0].
Because the ankle is pinned and the joint reactions are internal, the
ankle angular momentum right after the push is the push's moment about the
ankle, L(0⁺) = (M v)_1 p = −y_c3 p: only the torso CoM height y_c3 enters,
not the velocity distribution (the thesis's outlook conjectures the latter).

``linear`` — MFC, linearised response. Under MFC (eq. 3.7–3.8) with exact
computed torque the joint errors obey ë = −K_p e − K_d ė on every joint, so
after the push q(t) = q* + p s(t) v with s the PD response from
(s, ṡ)(0) = (0, 1) (closed form, :func:`zmpjax.control.atr.pd_error_response`),
and τ = M(q) p s̈ v + H(q, p ṡ v). The ZMP ξ = τ1/(m_tot (g + ÿ_CoM))
(eq. 3.2–3.3) is then a closed-form function of (q*, p, t); its derivative
g(t) = ∂ξ/∂p at p = 0 (``jax.jvp``) is the linearised response. With the CoM
at the RoT centre (distance d = 0.11 m to either edge),

    p_lin = d / max_t |g(t)|,

the max taken smoothly as a 64-norm over t ∈ [0, 0.6] s (2 ms grid). At t = 0⁺,
g = (K_d y_c3 − x_c m ẏ_v s̈(0)/…)/(m g) is dominated by K_d y_c3 / (m_tot g):
MFC kills the push's momentum within ~0.1 s, which takes an ankle torque
K_d L, so p_lin ≈ m_tot g d / (K_d y_c3) (6.45 vs the exact 6.43/6.46 kg m/s at
y_c 0.7 m). It ignores the 1 ms zero-order hold of the simulation and the
quadratic terms (centrifugal, F_GRF change), which make the exact value
direction dependent.

``rollout`` — MFC or any controller of the max-impulse scenario, through the
RK4 rollout: the smooth maximum (64-norm over the fine steps and both push
directions) of the ZMP's normalised excursion toward the RoT edge,
ε = max((ξ − x_c)/d_hi, (x_c − ξ)/d_lo), after a reference impulse ±p_ref held
for ``horizon`` s; prediction p_ref / ε (linear extrapolation). Meaningful for
MFC only: ATR and MPC keep the ZMP inside the RoT by construction.

``capture`` — ATR, lumped-pendulum capture bound. ATR (eq. 3.10–3.11) ends in
the lumped one-link pendulum (inertia I = M₁₁ about the ankle, CoM distance
lc, ω² = m g lc / I) with the ankle torque bounded by the ZMP limits, i.e.
|τ1 − τ_static| ≤ m g d. Linearised, its divergent component ζ = e + ė/ω obeys
ζ̇ = ω ζ + Δτ/(I ω) and is capturable iff |ζ| ≤ d / lc; the push starts it at
ζ = |L(0⁺)|/(I ω) (e = 0), so

    p_cap = d I ω / (lc |L_v|) = d √(m g lc I) / (lc |L_v|),   L_v = (M v)_1.

It ignores ATR's 30 ms zero-torque phase and the joints' transient (the
exact ATR value is 8–16 % below p_cap at the reference poses).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control import atr
from zmpjax.control.mfc import MFCGains, mfc_torque
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT, ROT_CENTRE, FourLinkParams
from zmpjax.sim.four_link import CONTROLLERS, make_controller, rollout, standing

SURROGATES = ("linear", "rollout", "capture")
NORM = 64.0  # smooth maximum: the NORM-norm (over ≤ a few thousand samples: ≤ ~10 % above the max)
LINEAR_TIMES = jnp.linspace(0.0, 0.6, 301)  # s
DISTANCE = min(ROT[1] - ROT_CENTRE, ROT_CENTRE - ROT[0])  # m, CoM at the RoT centre


def smooth_max(a: Array) -> Array:
    """Smooth maximum () of non-negative a (any shape): (Σ a^NORM)^(1/NORM), ≥ max a."""
    a = jnp.ravel(a)
    return jnp.exp(jax.nn.logsumexp(NORM * jnp.log(a + 1e-300)) / NORM)


def _smooth_abs(x: Array) -> Array:
    return jnp.sqrt(x**2 + 1e-18)


def unit_impulse_velocity(q: Array, params: FourLinkParams) -> Array:
    """v (4,) [rad/s per kg m/s]: joint velocities after a unit forward impulse on the torso CoM."""
    return fl.impulse_velocity(q, jnp.asarray(1.0), params)


def mfc_response(
    q: Array,
    p: Array,
    ts: Array,
    kp: Array,
    kd: Array,
    params: FourLinkParams,
) -> Array:
    """ZMP ξ(t) (n,) [m] after an impulse p [kg m/s] on pose q (4,) under continuous MFC.

    Exact computed torque: q(t) = q + p s(t) v (module docstring); ts: (n,) [s].
    """
    v = unit_impulse_velocity(q, params)
    s, sd = atr.pd_error_response(kp, kd, jnp.zeros_like(ts), jnp.ones_like(ts), ts)
    sdd = -kp * s - kd * sd
    zero = jnp.zeros(4)

    def at(si, sdi, sddi):
        qt, qdt, qddt = q + p * si * v, p * sdi * v, p * sddi * v
        tau = mfc_torque(qt, qdt, q, zero, zero, kp, kd, params)
        ydd = fl.com_acceleration(qt, qdt, qddt, params)[1]
        return tau[0] / (fl.total_mass(params) * (params.gravity + ydd))

    return jax.vmap(at)(s, sd, sdd)


def linear_response(q: Array, ts: Array, kp: Array, kd: Array, params: FourLinkParams) -> Array:
    """g(t) = ∂ξ/∂p (n,) [m per kg m/s] at p = 0 (linearised MFC response)."""
    return jax.jvp(lambda p: mfc_response(q, p, ts, kp, kd, params), (0.0,), (1.0,))[1]


def linear_capacity(q: Array, kp: Array, kd: Array, params: FourLinkParams) -> Array:
    """p_lin () [kg m/s]: MFC's predicted largest admissible impulse, d / smooth-max |g(t)|."""
    g = linear_response(q, LINEAR_TIMES, kp, kd, params)
    return DISTANCE / smooth_max(_smooth_abs(g))


def capture_capacity(q: Array, params: FourLinkParams) -> Array:
    """p_cap () [kg m/s]: ATR's lumped-pendulum capture bound d √(m g lc I) / (lc |L_v|)."""
    v = unit_impulse_velocity(q, params)
    L_v = fl.ankle_angular_momentum(q, v, params)
    pend = atr.lumped_pendulum(q, jnp.zeros(4), params)
    m, g = fl.total_mass(params), params.gravity
    return DISTANCE * jnp.sqrt(m * g * pend.lc * pend.inertia) / (pend.lc * _smooth_abs(L_v))


def rollout_capacity(
    q: Array,
    p_ref: Array,
    controller_params,
    params: FourLinkParams,
    n_steps: int = 400,
) -> Array:
    """p_ref / ε () [kg m/s]: ε the smooth-max normalised ZMP excursion over an RK4 rollout.

    controller_params: one configuration of
    :class:`zmpjax.scenarios.four_link_max_impulse.MaxImpulseParams` (controller,
    gains ``control``, sim_dt, mpc_substeps); n_steps fine steps of sim_dt after
    impulses ±p_ref on pose q, held by the controller (:func:`zmpjax.sim.four_link.rollout`).
    """
    cp = controller_params
    d_hi, d_lo = ROT[1] - ROT_CENTRE, ROT_CENTRE - ROT[0]
    ctrl, n_hold = make_controller(cp.controller, cp.control, cp.sim_dt, cp.mpc_substeps, params)
    reference = standing(cp.controller, ctrl, q)

    def excursion(impulse):
        v0 = fl.impulse_velocity(q, impulse, params)
        x0 = (q, v0)
        run = rollout(
            CONTROLLERS[cp.controller],
            ctrl,
            x0,
            reference,
            n_steps // n_hold,
            n_hold,
            cp.sim_dt,
            params,
        )
        xi = run.zmp
        return jnp.maximum((xi - ROT_CENTRE) / d_hi, (ROT_CENTRE - xi) / d_lo)

    eps = jnp.stack([excursion(p_ref), excursion(-p_ref)])
    return p_ref / smooth_max(jnp.maximum(eps, 0.0))


def capacity(
    name: str, q: Array, controller_params, params: FourLinkParams, p_ref: float = 5.0
) -> Array:
    """Predicted largest admissible impulse () [kg m/s] of pose q of robot ``params`` by
    surrogate ``name``. controller_params: one configuration of
    :class:`zmpjax.scenarios.four_link_max_impulse.MaxImpulseParams` (``linear``: its MFC
    gains, the declared ones where None; ``rollout``: the controller holding the pose)."""
    if name == "linear":
        gains = MFCGains() if controller_params is None else controller_params.control.mfc
        return linear_capacity(q, gains.kp, gains.kd, params)
    if name == "capture":
        return capture_capacity(q, params)
    if name == "rollout":
        if controller_params is None:
            raise ValueError("surrogate 'rollout' needs controller_params")
        return rollout_capacity(q, jnp.asarray(p_ref), controller_params, params)
    raise ValueError(f"surrogate must be one of {SURROGATES}, got {name!r}")
