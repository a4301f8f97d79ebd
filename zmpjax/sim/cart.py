"""Closed-loop push simulation of the cart, shared by the cart scenarios.

Many runs of one configuration advance together (vectorised over runs, one
``lax.scan`` over time), each with one impulse ``kick`` [m/s] applied at its
own sample ``kick_index``. The control force is recomputed at every sample and
held over the step (exact ZOH, :mod:`zmpjax.models.cart_table`); the ZMP is
evaluated at the samples, where the force changes (the discrete-time ZMP of
Kajita's generator, p_k = C x_k); in ZMP-limit mode it is the bound itself. Only per-run summaries are carried, so
memory does not grow with the time horizon.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.config import cart_defaults
from zmpjax.control.combined import (
    LQR_BASINS,
    CombinedController,
    allowed_band,
    apply_law,
    combined_law,
    limit_mode,
)
from zmpjax.control.lqr import lqr_gains
from zmpjax.params import Param


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PushOutcome:
    """Per-run summary (all (n_runs,) arrays).

    min_margin: least distance [m] of the ZMP inside [lower, upper] over the
      run's valid samples (negative: the ZMP left the RoT).
    limit_time: time [s] spent in ZMP-limit mode.
    x_end, x_dot_end: CoM state at the end sample.
    """

    min_margin: Array
    limit_time: Array
    x_end: Array
    x_dot_end: Array
    trajectory: dict | None = None  # with record=True: (n, n_runs) "x", "x_dot", "zmp", "limit"


def _materialise(mode: Array) -> Array:
    """``mode`` unchanged, computed once per sample.

    XLA:CPU copies a cheap producer into each of its consumers' loops; the
    ZMP-limit mode has four (position, velocity, margin, limit time), so its
    ~100-op computation ran four times per sample. A square root (exact on
    0/1) counts as expensive, which XLA does not duplicate: the mode is then
    stored once (cart_walking: 913 → 622 HLO ops per lane and sample, measured).
    """
    return jnp.sqrt(mode.astype(jnp.float64)) > 0.5


def simulate_pushes(
    ctrl: CombinedController,
    h: Array,
    ref: Array,
    lower: Array,
    upper: Array,
    kick: Array,
    kick_index: Array,
    end_index: Array,
    record: bool = False,
) -> PushOutcome:
    """Simulate n_runs pushed runs tracking one reference.

    Args:
      ctrl: combined controller parameters.  h: time step [s].
      ref: (n, 3) reference CoM [x, ẋ, ẍ] at the samples.
      lower, upper: (n,) RoT bounds [m] at the samples.
      kick: (n_runs,) velocity jumps [m/s].  kick_index: (n_runs,) their samples.
      end_index: () last sample checked (the end of the settle phase).
      record: static; also return the (n, n_runs) trajectories (for plots).
    """
    n_runs = kick.shape[0]
    x0 = jnp.full(n_runs, ref[0, 0])
    v0 = jnp.full(n_runs, ref[0, 1])
    law = combined_law(ctrl)
    band_lo, band_hi = allowed_band(law, ref[:, 0], ref[:, 2], lower, upper)
    gain_x, gain_v = 0.5 * h * h / ctrl.mass, h / ctrl.mass  # exact ZOH (cart_table.zoh_step)

    def step(carry, inputs):
        x, v, margin, limit_steps, x_end, v_end = carry
        k, r, lo, hi, b_lo, b_hi = inputs
        v = v + jnp.where(kick_index == k, kick, 0.0)
        e, e_dot = x - r[0], v - r[1]
        mode = _materialise(limit_mode(law, e, e_dot, (b_lo, b_hi)))
        force, zmp = apply_law(law, mode, x, e, e_dot, r[2], lo, hi)
        valid = k <= end_index
        margin = jnp.where(valid, jnp.minimum(margin, jnp.minimum(zmp - lo, hi - zmp)), margin)
        limit_steps = limit_steps + (valid & mode)
        at_end = k == end_index
        x_end = jnp.where(at_end, x, x_end)
        v_end = jnp.where(at_end, v, v_end)
        trace = dict(x=x, x_dot=v, zmp=zmp, limit=mode) if record else None
        x, v = x + v * h + gain_x * force, v + gain_v * force
        return (x, v, margin, limit_steps, x_end, v_end), trace

    n = ref.shape[0]
    init = (x0, v0, jnp.full(n_runs, jnp.inf), jnp.zeros(n_runs, jnp.int32), x0, v0)
    (_, _, margin, limit_steps, x_end, v_end), trace = jax.lax.scan(
        step, init, (jnp.arange(n), ref, lower, upper, band_lo, band_hi)
    )
    return PushOutcome(
        min_margin=margin,
        limit_time=limit_steps * h,
        x_end=x_end,
        x_dot_end=v_end,
        trajectory=trace,
    )


def cart_model_params() -> tuple[Param, ...]:
    """Parameters every cart scenario shares: model (Table 2.1) and combined controller."""
    d = cart_defaults()
    pos = dict(low=0.0, low_open=True)
    return (
        Param("com_height", "float", d["com_height"], "m", "CoM height z_c", low=0.3, high=1.5),
        Param("mass", "float", d["mass"], "kg", "robot mass", **pos),
        Param("gravity", "float", d["gravity"], "m/s^2", "gravity", **pos),
        Param("support_polygon", "float", d["support_polygon"], "m", "foot length", **pos),
        Param("safety_margin", "float", d["safety_margin"], "m", "RoT safety margin", low=0.0),
        Param(
            "lqr_margin",
            "float",
            d["lqr_margin"],
            "",
            "LQR RoT reduction",
            low=0.0,
            high=1.0,
            high_open=True,
        ),
        Param("lqr_Q_pos", "float", d["lqr_Q_pos"], "", "LQR position weight", **pos),
        Param("lqr_Q_vel", "float", d["lqr_Q_vel"], "", "LQR velocity weight", low=0.0),
        Param("lqr_R", "float", d["lqr_R"], "", "LQR force weight", **pos),
        Param(
            "lqr_basin", "category", d["lqr_basin"], "", "LQR basin definition", choices=LQR_BASINS
        ),
    )


def cart_controller(p, rot_half_width: Array) -> CombinedController:
    """Combined controller of a cart scenario's params (fields of :func:`cart_model_params`)."""
    Kp, Kd = lqr_gains(p.mass, (p.lqr_Q_pos, p.lqr_Q_vel), p.lqr_R)
    r = rot_half_width
    return CombinedController(
        p.mass,
        p.com_height,
        Kp,
        Kd,
        (1.0 - p.lqr_margin) * r,
        p.lqr_margin * r,
        p.lqr_basin == 0,
        p.gravity,
    )
