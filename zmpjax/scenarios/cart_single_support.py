"""Largest admissible impulse in single support (thesis §2.3.1, Fig. 2.5).

The cart stands at x₀ on one foot (RoT [−r, r], r = support_polygon/2 −
safety_margin) under the combined LQR / ZMP-limit controller. The closed form
(eq. 2.25) admits impulses with the capture point inside the RoT:

    p_max,+ = m ω (r − x₀),   p_max,− = m ω (r + x₀),   ω = √(g/z_c).

The scenario confirms it by simulation: a vectorised bisection over the kick
(``rounds`` rounds of ``n_kicks`` simultaneous runs spanning the bracket
[0, 2 p_max]) with the run verdict of the walking test (ZMP inside the RoT to
1e-6 m, CoM back inside the RoT after ``sim_time``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.zmp_limit import omega
from zmpjax.scenarios.base import Param, Scenario, register
from zmpjax.sim.cart import cart_controller, cart_model_params, simulate_pushes

ZMP_TOLERANCE = 1e-6


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class SingleSupportParams:
    com_height: Array
    support_polygon: Array
    safety_margin: Array
    mass: Array
    gravity: Array
    x0: Array
    lqr_margin: Array
    lqr_Q_pos: Array
    lqr_Q_vel: Array
    lqr_R: Array
    lqr_basin: Array  # code into combined.LQR_BASINS
    sim_dt: Array
    n_samples: int = field(default=4000, metadata={"static": True})
    n_kicks: int = field(default=33, metadata={"static": True})
    rounds: int = field(default=3, metadata={"static": True})


TRACED = tuple(f.name for f in fields(SingleSupportParams) if not f.metadata.get("static"))


def _params() -> tuple[Param, ...]:
    return (
        *cart_model_params(),
        Param("x0", "float", 0.0, "m", "CoM position about the foot centre", low=-0.5, high=0.5),
        Param("sim_dt", "float", 0.001, "s", "simulation step", low=1e-5, high=0.02),
        Param("sim_time", "float", 4.0, "s", "simulated time after the push", low=0.5, high=30.0),
    )


PARAMS = _params()
_BY_NAME = {p.name: p for p in PARAMS}


def check(c: Mapping[str, np.ndarray]) -> None:
    r = np.asarray(c["support_polygon"]) / 2 - np.asarray(c["safety_margin"])
    if np.any(r <= 0):
        raise ValueError(
            "safety_margin must be smaller than support_polygon/2 (the RoT would be empty)"
        )
    if np.any(np.abs(np.asarray(c["x0"])) >= r):
        raise ValueError(
            "x0 must lie strictly inside the RoT (|x0| < support_polygon/2 - safety_margin)"
        )


def static_sizes(c: Mapping[str, np.ndarray]) -> dict[str, int]:
    n = np.asarray(c["sim_time"]) / np.asarray(c["sim_dt"])
    return dict(n_samples=math.ceil(float(np.max(n)) - 1e-9) + 1)


def make_params(
    c: Mapping[str, np.ndarray], static: Mapping[str, int] | None = None
) -> SingleSupportParams:
    full = {p.name: np.asarray(c.get(p.name, p.default)) for p in PARAMS}
    static = dict(static or static_sizes(full))
    traced = {
        k: jnp.asarray(_BY_NAME[k].to_array(np.atleast_1d(full[k])).reshape(np.shape(full[k])))
        for k in TRACED
    }
    return SingleSupportParams(**traced, **static)


def _bisect(p: SingleSupportParams, ctrl, r, direction: float, p_guess: Array) -> Array:
    """Largest impulse [kg m/s] in ``direction`` (±1) the simulation survives."""
    n = p.n_samples
    ref = jnp.zeros((n, 3)).at[:, 0].set(p.x0)
    lower, upper = jnp.full(n, -r), jnp.full(n, r)
    kick_at = jnp.zeros(p.n_kicks, jnp.int32)
    end_index = jnp.asarray(n - 1)

    def round_(_, bracket):
        lo, hi = bracket
        impulses = jnp.linspace(lo, hi, p.n_kicks)
        out = simulate_pushes(
            ctrl, p.sim_dt, ref, lower, upper, direction * impulses / p.mass, kick_at, end_index
        )
        ok = (out.min_margin >= -ZMP_TOLERANCE) & (jnp.abs(out.x_end) <= r)
        # the stable set is an interval [0, p*]: the first failing candidate bounds it
        first_bad = jnp.argmin(jnp.concatenate([ok, jnp.zeros(1, bool)]))
        new_hi = jnp.where(
            first_bad < p.n_kicks, impulses[jnp.minimum(first_bad, p.n_kicks - 1)], hi
        )
        new_lo = jnp.where(first_bad > 0, impulses[jnp.maximum(first_bad - 1, 0)], lo)
        return new_lo, new_hi

    lo, hi = jax.lax.fori_loop(0, p.rounds, round_, (jnp.zeros(()), 2.0 * p_guess))
    return 0.5 * (lo + hi)


def cart_single_support(params: SingleSupportParams) -> dict[str, Array]:
    """Closed-form and simulated largest admissible impulses [kg m/s] of one configuration."""
    p = params
    r = p.support_polygon / 2 - p.safety_margin
    w = omega(p.com_height, p.gravity)
    p_pos = p.mass * w * (r - p.x0)
    p_neg = p.mass * w * (r + p.x0)
    ctrl = cart_controller(p, r)
    sim_pos = _bisect(p, ctrl, r, 1.0, p_pos)
    sim_neg = _bisect(p, ctrl, r, -1.0, p_neg)
    return dict(
        max_impulse=jnp.minimum(p_pos, p_neg),
        max_impulse_pos=p_pos,
        max_impulse_neg=p_neg,
        sim_max_impulse_pos=sim_pos,
        sim_max_impulse_neg=sim_neg,
        sim_rel_error=jnp.maximum(jnp.abs(sim_pos / p_pos - 1), jnp.abs(sim_neg / p_neg - 1)),
    )


SCENARIO = register(
    Scenario(
        name="cart_single_support",
        doc=__doc__.splitlines()[0],
        params=PARAMS,
        metrics={
            "max_impulse": "float",
            "max_impulse_pos": "float",
            "max_impulse_neg": "float",
            "sim_max_impulse_pos": "float",
            "sim_max_impulse_neg": "float",
            "sim_rel_error": "float",
        },
        run=cart_single_support,
        make_params=make_params,
        static_sizes=static_sizes,
        check=check,
    )
)
