"""When a pushed run has provably recovered: the robustness search's early end (issue 30).

A pushed run of the combined controller (thesis §2.2; :mod:`zmpjax.control.combined`)
equals the unpushed (nominal) run plus a deviation δ = (x − x_n, ẋ − ẋ_n). While both
are in LQR mode, their forces differ by −K_p δ_x − K_d δ_ẋ, so δ evolves by the linear
closed loop sampled with the plant's zero-order hold, δ_{k+1} = A_d δ_k; everything
the push test judges is linear in δ:

* the ZMP: p − p_n = a(δ) = (1 + c K_p/m) δ_x + (c K_d/m) δ_ẋ (c = z_c/g);
* the LQR basin test (``limit_mode``): the extremes over t ≥ 0 of the continuous
  ZMP-error trajectory ξ_e(t) (:func:`zmpjax.control.lqr.extremes_from`), linear in
  the error, so the run's extremes lie within ρ(δ) of the nominal's, where
  ξ_e(t; δ) = ρ e^{−σt} cos(ω_d t − φ) and ρ(δ) = ‖T δ‖ = √(a² + b²);
* the end state: |δ_x| ≤ κ_x ρ(δ), κ_x the norm of the first row of T⁻¹.

If ‖T A_d T⁻¹‖₂ ≤ 1 (checked per configuration; 0.988–0.999 at the defaults for
steps of 0.3–5 ms), ρ never grows while both runs stay in LQR mode. So at a sample k
after the push, if ρ(δ_k) is below the nominal's least slack over the samples
k … end (its distance from leaving the basin band and its ZMP margin inside the
RoT, :class:`Recovery`) and κ_x ρ(δ_k) below its end state's distance from the
final RoT's bounds, both by EPS, then by induction the run stays in LQR mode,
keeps its ZMP inside the RoT and ends inside the final RoT: it survives, whatever
the samples left. The search then needs no more samples of it, and the rollout ends
once every run of the batch is recovered or failed
(:func:`zmpjax.sim.cart.rollout`'s ``settled``). The verdicts are the full runs':
EPS (1e-9 m) is far above the runs' round-off (~1e-13 m) and far below the
survival rule's tolerance (ZMP_TOLERANCE, 1e-6 m).

Only the combined controller has this proof; any other stabiliser runs every sample.
With step adjustment (:mod:`zmpjax.sim.stepping`) a run that has not begun to capture
is proven as above, the slack also keeping its capture point inside the capture
interval that would trigger a step (:func:`recovery`'s ``timeline``): it then walks the
fixed footholds' walk to the end. A run that captures stands on its foothold F
(edge distance r_F): its reference is the rest state (F, 0), an equilibrium of the
LQR loop, so the same argument holds with δ = (x − F, ẋ) and the equilibrium's slack,
min(r_F, its band's distance from 0) (the ZMP at F, the error at 0): if ρ(δ) is below
that, and κ_x ρ and κ_ξ ρ below r_F (|ξ − F| ≤ κ_ξ ρ), all by EPS, it stays in LQR
mode with its ZMP inside the support, needs no further step (its capture point stays
inside the support) and ends inside it at rest: it survives (:func:`settled`'s
``standing``).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control import combined
from zmpjax.control.lqr import extremes_from

EPS = 1e-9  # [m] the proof's margin: >> the runs' round-off, << ZMP_TOLERANCE


class Recovery(NamedTuple):
    """The nominal run's slack, per sample of the simulation grid (all (n,) but the
    scalars): what a pushed run's deviation must stay below (module docstring)."""

    x: Array  # nominal CoM [m] at each sample, before the controller acts
    v: Array  # nominal CoM velocity [m/s]
    slack: Array  # least of band slack and ZMP margin over k … end [m]; −inf: no proof
    final: Array  # () the nominal end state's distance inside the final RoT [m]
    t: tuple[Array, Array, Array, Array]  # T's rows (a_e, a_ed, b_e, b_ed): ρ = ‖T δ‖
    kappa_x: Array  # () |δ_x| ≤ kappa_x ρ
    kappa_xi: Array  # () |δ_x + δ_ẋ/ω| ≤ kappa_xi ρ
    contracts: Array  # () ‖T A_d T⁻¹‖₂ ≤ 1: ρ never grows in LQR mode (else no proof)


def _contraction(law: combined.CombinedLaw, h: Array) -> Array:
    """‖T A_d T⁻¹‖₂ of the LQR deviation's zero-order-hold step (module docstring)."""
    co = law.extremes
    kp, kd = law.Kp / law.mass, law.Kd / law.mass
    a = jnp.array([[1 - 0.5 * h * h * kp, h - 0.5 * h * h * kd], [-h * kp, 1 - h * kd]])
    t = jnp.array([[co.a_e, co.a_ed], [co.b_e, co.b_ed]])
    (p, q), (r, s) = t @ a @ jnp.linalg.inv(t)
    # the larger singular value of [[p, q], [r, s]], free of cancellation near identity
    return 0.5 * (jnp.hypot(p + s, r - q) + jnp.hypot(p - s, q + r))


def recovery(
    plan, x: Array, v: Array, margin_at: Array, x_end: Array, final_rot, timeline=None
) -> Recovery | None:
    """The :class:`Recovery` of a push plan's nominal run (x, v, its ZMP margin per
    sample ``margin_at`` (+inf past the end), its end CoM ``x_end``), or None where the
    plan's stabiliser is not the combined controller. With step adjustment, the step
    ``timeline`` (:func:`zmpjax.sim.stepping.step_timeline`): a run that has not begun to
    capture never will if its capture point ξ = x + ẋ/ω stays inside the timeline's
    capture interval, and |ξ − ξ_n| ≤ κ_ξ ρ, so the slack also holds the nominal's
    distance from that interval's bounds over κ_ξ (the run then walks the fixed
    footholds' walk, judged by their rule)."""
    if plan.controller is None or plan.controller.step is not combined.step:
        return None
    law, ref = plan.law, plan.reference
    lo, hi = extremes_from(law.extremes, x - ref.states[:, 0], v - ref.states[:, 1])
    s = jnp.minimum(jnp.minimum(ref.band[1] - hi, lo - ref.band[0]), margin_at)
    co = law.extremes
    det = co.a_e * co.b_ed - co.a_ed * co.b_e
    w = law.inv_omega
    kappa_xi = jnp.hypot(co.b_ed - w * co.b_e, w * co.a_e - co.a_ed) / jnp.abs(det)
    if timeline is not None:
        xi = x + w * v
        s = jnp.minimum(s, jnp.minimum(timeline.xi_max - xi, xi - timeline.xi_min) / kappa_xi)
    s = jnp.where(jnp.arange(x.shape[0]) > plan.end_index, jnp.inf, s)
    slack = jax.lax.cummin(s, reverse=True)
    contracts = _contraction(law, plan.h) <= 1.0
    slack = jnp.where(contracts, slack, -jnp.inf)
    kappa_x = jnp.hypot(co.b_ed, co.a_ed) / jnp.abs(det)
    final = jnp.minimum(x_end - final_rot[0], final_rot[1] - x_end)
    t = (co.a_e, co.a_ed, co.b_e, co.b_ed)
    return Recovery(x, v, slack, final, t, kappa_x, kappa_xi, contracts)


def settled(rec: Recovery, w0: Array, end: Array, fail_below: Array):
    """``rollout``'s ``settled`` for runs over the window from sample ``w0`` (window
    sample k is sample w0 + k; ``end`` the window's last checked sample): recovered
    after its kick by the proof of the module docstring; decided if recovered, failed
    (its ZMP margin so far below ``fail_below``) or past ``end`` (nothing after it is
    judged). ``free``: the run may be proven (with step adjustment: it has not begun
    to capture). ``standing``: with step adjustment, (foot, edge, band, capturing) of
    each run: a run capturing on its foothold (centre ``foot``, edge distance ``edge``
    [m], the LQR band of its rest reference ``band`` = (low, high), the combined
    controller's :func:`~zmpjax.control.combined.allowed_band`) is proven by the module
    docstring's standing argument."""
    n = rec.x.shape[0]
    a_e, a_ed, b_e, b_ed = rec.t

    def norm(dx, dv):  # ρ = ‖T δ‖
        return jnp.sqrt((a_e * dx + a_ed * dv) ** 2 + (b_e * dx + b_ed * dv) ** 2)

    def check(k, x, v, margin, kicked, free=True, standing=None):
        j = jnp.minimum(w0 + k, n - 1)
        rho = norm(x - rec.x[j], v - rec.v[j])
        ok = (rho < rec.slack[j] - EPS) & (rec.kappa_x * rho < rec.final - EPS) & free
        if standing is not None:
            foot, edge, (band_lo, band_hi), capturing = standing
            rho = norm(x - foot, v)
            slack = jnp.minimum(jnp.minimum(band_hi, -band_lo), edge)
            rest = (rho < slack - EPS) & (jnp.maximum(rec.kappa_x, rec.kappa_xi) * rho < edge - EPS)
            ok = ok | (capturing & rest & rec.contracts)
        ok = ok & kicked & (k <= end)
        return ok, ok | (kicked & (margin < fail_below)) | (k > end)

    return check
