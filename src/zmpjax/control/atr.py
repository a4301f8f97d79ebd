"""Ankle torque reduction (ATR) of the four-link robot (thesis §3.2.2, eq. 3.10–3.11; SPEC §3.4).

A hybrid controller with three modes, written as the controller protocol
(:mod:`zmpjax.sim.protocol`) ``init(ctrl, x0) -> state`` and
``step(ctrl, state, x, ref) -> (τ, state, info)``, the torque held for ``ctrl.dt``:

0. **MFC** (eq. 3.8) on all joints while MFC's own ZMP ξ_MFC = τ1/F_GRF stays in
   the RoT. The first step at which ξ_MFC would leave the RoT *triggers* ATR.
1. **Zero ankle torque**: τ1 = 0 for ``t_crit`` (0.03 s) after the trigger.
2. **Lumped one-link pendulum**: the body above the ankle is treated as locked
   (mass m_p = m_tot, CoM distance lc_p = |r_CoM|, inertia about the ankle
   J_p + m_p lc_p² = M₁₁(q)) with angle θ_p = atan2(−x_CoM, y_CoM) from the
   vertical (θ1 plus a constant offset when joints 2–4 are locked). Inside the
   PD basin: PD with gravity compensation (eq. 3.10, K_p,1 = 9, K_d,1 = 3.6)

       τ1 = (J_p + m_p lc_p²)(θ̈_p,ref + K_p,1 (θ_p,ref − θ_p) + K_d,1 (θ̇_p,ref − θ̇_p))
            − g m_p lc_p sin θ_p,

   outside it the ZMP-limit torque: the τ1 that puts ξ exactly on the RoT limit
   (eq. 3.11 for the one-link pendulum).

Interpretations (the thesis leaves them open; each is a choice made here):

* **Joints 2–4 "keep MFC"** in modes 1–2 in the collocated sense: their
  accelerations are MFC's desired ones q̈_d,2..4 exactly, given the ankle
  torque τ1 actually applied (row 1 of M q̈ + H = τ yields q̈1, rows 2–4 the
  torques). Overwriting τ1 in MFC's full torque vector instead would let the
  ankle-torque change leak into the other joints' error dynamics.
* **θ̇_p** is the total angular momentum about the ankle divided by the lumped
  inertia, θ̇_p = L / M₁₁, the coordinate of the thesis's basin ("total angular
  momentum θ̇_p (J_p + m_p lc_p²)"). Since L̇ = τ1 − m_tot g x_CoM exactly
  (and −g m_p lc_p sin θ_p = m_tot g x_CoM), the PD then gives the exact
  closed loop ë = −K_p,1 e − K_d,1 ė for the momentum of the four-link body.
* **ZMP-limit torque** uses the exact affine dependence of the four-link ZMP
  on τ1 under the collocated law: ÿ_CoM = a + b τ1, so
  ξ = τ1 / (m_tot (g + a + b τ1)) = ξ_lim gives
  τ1 = ξ_lim m_tot (g + a) / (1 − ξ_lim m_tot b). For a locked one-link body it
  reduces to eq. 3.11.
* **Side of the limit**: the one toward which the pendulum diverges, from the
  sign of e + θ̇_p/ω_p, ω_p = √(m_p g lc_p / M₁₁) (falling forward, θ_p
  decreasing → front limit), the analogue of the cart's divergent component
  (:mod:`zmpjax.control.combined`).
* **PD basin** BoA_PD: the state (θ_p, θ̇_p) is inside iff the PD-controlled
  one-link pendulum from it keeps its exact ZMP
  ξ = (I θ̈ − g m lc sin θ) / (m (g + ÿ)),  ÿ = −lc (sin θ θ̈ + cos θ θ̇²),
  inside the RoT (and F_GRF > 0) at ``n_basin`` sample times over
  ``basin_horizon`` — the closed loop is linear in e = θ − θ_ref, so its
  trajectory is the constant 2×2 transition matrix applied to (e, ė). This is
  the one-link counterpart of the cart's LQR basin (thesis Appendix A).
* **PD saturation** (``saturate_pd``, default on; a sweep column): the PD torque is clipped to
  [τ1(ξ_neg), τ1(ξ_pos)], the exact four-link ZMP-limit torques (ξ is
  increasing in τ1 while g + a > 0). The basin is computed for the *lumped*
  pendulum, but right after t_crit joints 2–4 still move, and PD torques
  the basin admits can put the real ZMP up to ~5 mm outside the RoT
  (measured at y_c = 0.85 m, 20 kg m/s); without the clip the largest
  admissible impulse is not monotone in the impulse. The thesis does not say
  how it handles this; the clip keeps its "ZMP-limit torque when PD would
  leave the RoT" intent on the real ZMP.
* **Absorbing**: after the trigger the controller never returns to MFC (the PD
  brings θ_p back to θ_p,ref with joints 2–4 on their references); the
  PD/ZMP-limit choice is made afresh at every step.
* The reference here is a standing pose (θ̇_p,ref = θ̈_p,ref = 0), θ_p,ref from
  the CoM of q_ref; the ZMP of each step uses the torque held over it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.mfc import MFCGains, mfc_torque
from zmpjax.models import four_link as fl
from zmpjax.models.four_link import ROT, FourLinkParams
from zmpjax.params import param

KP1 = 9.0  # 1/s², pendulum PD (eq. 3.10)
KD1 = 3.6  # 1/s
T_CRIT = 0.03  # s
LIMIT_INSET = 1e-9  # m

MFC, ZERO, PENDULUM = 0, 1, 2


_ATR = dict(acts_with={"controller": "atr"})  # ATR's own gains act in ATR runs only


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class ATRGains:
    """ATR's own sweepable group (no column prefix): pendulum PD (eq. 3.10), t_crit and
    saturate_pd (module docstring: PD saturation)."""

    kp1: Array = param(
        KP1, "1/s^2", "ATR pendulum PD position gain", low=0.0, low_open=True, **_ATR
    )
    kd1: Array = param(KD1, "1/s", "ATR pendulum PD velocity gain", low=0.0, **_ATR)
    t_crit: Array = param(T_CRIT, "s", "ATR zero-ankle-torque time", low=0.0, high=0.5, **_ATR)
    saturate_pd: Array = param(
        True, "", "clip ATR's PD ankle torque to the ZMP-limit torques", **_ATR
    )


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class ATRController:
    """ATR parameters (traced scalars unless marked static).

    mfc: MFC gains kp [1/s²], kd [1/s]; gains: pendulum PD kp1 [1/s²], kd1 [1/s]
    and t_crit [s]; dt [s]: control step (the torque is held over it); rot_lo,
    rot_hi [m]: RoT about the ankle; basin_horizon [s]: look-ahead of the
    PD-basin test (gains.saturate_pd: clip the PD torque to the ZMP-limit
    torques, module docstring); n_basin (static): its sample count.
    """

    mfc: MFCGains = field(default_factory=MFCGains)
    gains: ATRGains = field(default_factory=ATRGains)
    dt: Array = 1e-3
    rot_lo: Array = ROT[0]
    rot_hi: Array = ROT[1]
    basin_horizon: Array = 3.0
    params: FourLinkParams = field(kw_only=True)
    n_basin: int = field(default=151, metadata={"static": True})


class ATRState(NamedTuple):
    """mode (): MFC / ZERO / PENDULUM (int32); elapsed (): time since the trigger [s]."""

    mode: Array
    elapsed: Array


class ATRInfo(NamedTuple):
    """Per-step diagnostics: ZMP-limit torque used (bool), PD-basin flag (bool), θ_p [rad]."""

    zmp_limit: Array
    in_basin: Array
    theta_p: Array


def init(ctrl: ATRController, x0: tuple[Array, Array]) -> ATRState:
    """Initial state: MFC mode, no time elapsed (x0 = (q, q̇), each (4,), unused)."""
    return ATRState(mode=jnp.asarray(MFC, jnp.int32), elapsed=jnp.asarray(0.0))


class Pendulum(NamedTuple):
    """Lumped one-link pendulum of the current configuration (SI units)."""

    mass: Array
    lc: Array
    inertia: Array  # about the ankle, J_p + m_p lc_p² = M₁₁
    theta: Array
    theta_dot: Array


def lumped_pendulum(q: Array, q_dot: Array, params: FourLinkParams) -> Pendulum:
    """Lumped one-link pendulum (m_p, lc_p, J_p + m_p lc_p², θ_p, θ̇_p) of state (q, q̇) (4,)."""
    c = fl.com(q, params)
    inertia = fl.mass_matrix_times(q, jnp.array([1.0, 0.0, 0.0, 0.0]), params)[0]
    L = fl.ankle_angular_momentum(q, q_dot, params)
    return Pendulum(
        mass=fl.total_mass(params),
        lc=jnp.sqrt(c[0] ** 2 + c[1] ** 2),
        inertia=inertia,
        theta=jnp.arctan2(-c[0], c[1]),
        theta_dot=L / inertia,
    )


def pendulum_theta(q: Array, params: FourLinkParams) -> Array:
    """θ_p () [rad] of pose q: angle of the ankle→CoM line from the vertical, ccw > 0."""
    c = fl.com(q, params)
    return jnp.arctan2(-c[0], c[1])


def pendulum_zmp(p: Pendulum, theta: Array, theta_dot: Array, theta_ddot: Array, g: Array):
    """Exact ZMP [m] and ground force [N] of the one-link pendulum for (θ, θ̇, θ̈)."""
    tau = p.inertia * theta_ddot - g * p.mass * p.lc * jnp.sin(theta)
    ydd = -p.lc * (jnp.sin(theta) * theta_ddot + jnp.cos(theta) * theta_dot**2)
    force = p.mass * (g + ydd)
    return tau / force, force


def pd_error_response(kp: Array, kd: Array, e0: Array, ed0: Array, t: Array):
    """(e(t), ė(t)) of ë = −kp e − kd ė from (e0, ė0), closed form, t: (n,) [s].

    exp(A t) = e^{σt} (c(t) I + s(t) (A − σ I)), σ = −kd/2, w² = kp − kd²/4,
    c = cos wt, s = sin(wt)/w (cosh/sinh for w² < 0, the limit t at w = 0).
    """
    sigma = -0.5 * kd
    w2 = kp - 0.25 * kd**2
    w = jnp.sqrt(jnp.abs(w2))
    safe_w = jnp.where(w > 1e-9, w, 1.0)
    c = jnp.where(w2 >= 0, jnp.cos(w * t), jnp.cosh(w * t))
    s = jnp.where(w > 1e-9, jnp.where(w2 >= 0, jnp.sin(w * t), jnp.sinh(w * t)) / safe_w, t)
    # (A − σI) (e0, ė0) with A = [[0, 1], [−kp, −kd]]
    u0 = -sigma * e0 + ed0
    u1 = -kp * e0 + (-kd - sigma) * ed0
    decay = jnp.exp(sigma * t)
    return decay * (c * e0 + s * u0), decay * (c * ed0 + s * u1)


def pd_basin_contains(ctrl: ATRController, p: Pendulum, theta_ref: Array) -> Array:
    """True if the PD-controlled pendulum from (θ_p, θ̇_p) keeps its ZMP in the RoT."""
    e0, ed0 = p.theta - theta_ref, p.theta_dot
    ts = jnp.linspace(0.0, ctrl.basin_horizon, ctrl.n_basin)
    kp1, kd1 = ctrl.gains.kp1, ctrl.gains.kd1
    e, ed = pd_error_response(kp1, kd1, e0, ed0, ts)
    th, thd = theta_ref + e, ed
    thdd = -kp1 * e - kd1 * ed
    xi, force = pendulum_zmp(p, th, thd, thdd, ctrl.params.gravity)
    return jnp.all((xi >= ctrl.rot_lo) & (xi <= ctrl.rot_hi) & (force > 0))


def _collocated(q, q_dot, tau1, qdd_rest, params):
    """(τ (4,), q̈ (4,)) with τ1 given and q̈2..4 = qdd_rest (rows of M q̈ + H = τ)."""
    return _collocated_mh(fl.mass_matrix(q, params), fl.bias(q, q_dot, params), tau1, qdd_rest)


def _collocated_mh(M, H, tau1, qdd_rest):
    """:func:`_collocated` from M(q) (4, 4) and H(q, q̇) (4,): the calls of one :func:`step`
    share them, so that its traced program holds the mass matrix and the bias once instead
    of five times (4,671 -> 2,688 lines of StableHLO; the same values, to the bit)."""
    qdd1 = (tau1 - H[0] - M[0, 1:] @ qdd_rest) / M[0, 0]
    qdd = jnp.concatenate([qdd1[None], qdd_rest])
    tau = M @ qdd + H
    return tau.at[0].set(tau1), qdd


def _zmp_affine(q, q_dot, M, H, qdd_rest, params: FourLinkParams) -> tuple[Array, Array]:
    """(a, b) of ÿ_CoM = a + b τ1 under the collocated law (exact: ÿ is affine in τ1)."""

    def ydd(tau1):
        _, qdd = _collocated_mh(M, H, tau1, qdd_rest)
        return fl.com_acceleration(q, q_dot, qdd, params)[1]

    a = ydd(0.0)
    return a, ydd(1.0) - a


def _limit_torque(a, b, xi_lim, params: FourLinkParams) -> Array:
    """τ1 () [N m] with ξ = τ1 / (m_tot (g + a + b τ1)) = xi_lim [m] (eq. 3.11 for the
    four-link body, module docstring)."""
    m, g = fl.total_mass(params), params.gravity
    return xi_lim * m * (g + a) / (1.0 - xi_lim * m * b)


def zmp_limit_torque(q, q_dot, qdd_rest, xi_lim, params: FourLinkParams) -> Array:
    """τ1 () [N m] putting the four-link ZMP exactly on xi_lim [m] under the collocated law."""
    M, H = fl.mass_matrix(q, params), fl.bias(q, q_dot, params)
    return _limit_torque(*_zmp_affine(q, q_dot, M, H, qdd_rest, params), xi_lim, params)


def step(
    ctrl: ATRController,
    state: ATRState,
    x: tuple[Array, Array],
    ref: tuple[Array, Array, Array],
) -> tuple[Array, ATRState, ATRInfo]:
    """One ATR control step (the torque is held for ``ctrl.dt``).

    x = (q, q̇), each (4,) [rad, rad/s]; ref = (q_ref, q̇_ref, q̈_ref), each (4,).
    Returns the torque τ (4,) [N m], the next controller state and per-step
    diagnostics.
    """
    q, q_dot = x
    dt = ctrl.dt
    params = ctrl.params
    m, g = fl.total_mass(params), params.gravity
    q_ref, qd_ref, qdd_ref = ref
    kp, kd = ctrl.mfc.kp, ctrl.mfc.kd
    tau_mfc = mfc_torque(q, q_dot, q_ref, qd_ref, qdd_ref, kp, kd, params)
    qdd_mfc = fl.forward_dynamics(q, q_dot, tau_mfc, params)
    f_mfc = m * (g + fl.com_acceleration(q, q_dot, qdd_mfc, params)[1])
    xi_mfc = tau_mfc[0] / f_mfc
    outside = (xi_mfc < ctrl.rot_lo) | (xi_mfc > ctrl.rot_hi) | (f_mfc <= 0)

    mode = jnp.where((state.mode == MFC) & outside, ZERO, state.mode)
    elapsed = jnp.where(state.mode == MFC, 0.0, state.elapsed)
    mode = jnp.where((mode == ZERO) & (elapsed >= ctrl.gains.t_crit - 0.5 * dt), PENDULUM, mode)

    qdd_rest = (qdd_ref + kp * (q_ref - q) + kd * (qd_ref - q_dot))[1:]
    p = lumped_pendulum(q, q_dot, params)
    theta_ref = pendulum_theta(q_ref, params)
    e = p.theta - theta_ref
    in_basin = pd_basin_contains(ctrl, p, theta_ref)
    tau_pd = p.inertia * (ctrl.gains.kp1 * (-e) - ctrl.gains.kd1 * p.theta_dot) - (
        g * p.mass * p.lc * jnp.sin(p.theta)
    )
    omega_p = jnp.sqrt(p.mass * g * p.lc / p.inertia)
    forward = e + p.theta_dot / omega_p < 0  # θ_p decreasing → CoM moving forward (+x)
    # 1 nm inside the limits so that round-off never puts ξ outside the RoT in the verdict
    M, H = fl.mass_matrix(q, params), fl.bias(q, q_dot, params)
    a, b = _zmp_affine(q, q_dot, M, H, qdd_rest, params)
    tau_hi = _limit_torque(a, b, ctrl.rot_hi - LIMIT_INSET, params)
    tau_lo = _limit_torque(a, b, ctrl.rot_lo + LIMIT_INSET, params)
    tau_lim = jnp.where(forward, tau_hi, tau_lo)
    tau_pd = jnp.where(ctrl.gains.saturate_pd, jnp.clip(tau_pd, tau_lo, tau_hi), tau_pd)
    tau1 = jnp.where(mode == ZERO, 0.0, jnp.where(in_basin, tau_pd, tau_lim))
    tau_col, _ = _collocated_mh(M, H, tau1, qdd_rest)

    tau = jnp.where(mode == MFC, tau_mfc, tau_col)
    new = ATRState(mode=mode.astype(jnp.int32), elapsed=elapsed + dt)
    info = ATRInfo(zmp_limit=(mode == PENDULUM) & ~in_basin, in_basin=in_basin, theta_p=p.theta)
    return tau, new, info
