"""Largest admissible impulse in single support (thesis §2.3.1, Fig. 2.2–2.5).

The cart stands at x₀ on one foot (RoT [−r, r], r = support_polygon/2 −
safety_margin) under the stabiliser ``controller`` (default the combined LQR /
ZMP-limit controller, thesis §2.2; any of :data:`zmpjax.control.registry.STABILISERS`,
plug-ins included). The closed form (eq. 2.25) admits impulses with the capture point
inside the RoT:

    p_max,+ = m ω (r − x₀),   p_max,− = m ω (r + x₀),   ω = √(g/z_c).

The scenario confirms it by simulation: a vectorised bisection over the kick
(``rounds`` rounds of ``n_kicks`` simultaneous runs spanning the bracket
[0, 2 p_max]) with the run verdict of the walking test (ZMP inside the RoT to
1e-6 m, CoM back inside the RoT after ``sim_time``); the closed form is the combined
controller's, so ``sim_rel_error`` measures another stabiliser against it.

Record mode (figures, thesis Fig. 2.2–2.4): the response of ``controller``
(combined, LQR or ZMP-limit force alone, or a plug-in's) from the initial state
(x₀ + e_init, v_init), and with ``basin_grid`` > 0 the stable set over a
``basin_grid`` × ``basin_grid`` grid of initial states spanning
[x₀ − basin_x, x₀ + basin_x] × [−basin_v, basin_v].
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.control.combined import LQRTuning
from zmpjax.control.registry import STABILISERS
from zmpjax.control.zmp_limit import omega
from zmpjax.models.cart_table import CartModel, Foot
from zmpjax.params import check_count, columns_of, group, param, static_field, traced
from zmpjax.scenarios.base import Scenario, register
from zmpjax.sim.cart import (
    DEFAULT_STABILISER,
    Pushes,
    StabiliserChoice,
    controller_reference,
    rollout,
    stabiliser,
)
from zmpjax.sim.push_test import ZMP_TOLERANCE

_GRID = dict(acts_with={"basin_grid": 4})  # the record's grid ranges act with a grid


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class SingleSupportParams:
    """One single-support configuration (traced scalars, SI units) and its static sizes."""

    model: CartModel = group(CartModel)
    foot: Foot = group(Foot)
    lqr: LQRTuning = group(LQRTuning, prefix="lqr_")
    x0: Array = param(0.0, "m", "CoM position about the foot centre", low=-0.5, high=0.5)
    sim_dt: Array = param(0.001, "s", "simulation step", low=1e-5, high=0.02)
    sim_time: Array = param(4.0, "s", "simulated time after the push", low=0.5, high=30.0)
    stabiliser: StabiliserChoice = group(StabiliserChoice)  # column ``controller``
    e_init: Array = param(0.0, "m", "record: initial CoM offset from x0", low=-1.0, high=1.0)
    v_init: Array = param(0.0, "m/s", "record: initial CoM velocity", low=-5.0, high=5.0)
    basin_x: Array = param(0.3, "m", "record: half-range of the grid's position", low=0.0, **_GRID)
    basin_v: Array = param(
        1.2, "m/s", "record: half-range of the grid's velocity", low=0.0, **_GRID
    )
    basin_grid: int = param(
        0, "", "record: stable-set grid points per axis (0: none)", low=0, high=400, static=True
    )
    n_samples: int = static_field(4001)  # sim_time / sim_dt + 1 (static_sizes)
    n_kicks: int = static_field(33)
    rounds: int = static_field(3)


def check(c: Mapping[str, np.ndarray]) -> None:
    """Physical consistency beyond per-parameter ranges (raises ValueError)."""
    r = np.asarray(c["support_polygon"]) / 2 - np.asarray(c["safety_margin"])
    if np.any(r <= 0):
        raise ValueError(
            "safety_margin must be smaller than support_polygon/2 (the RoT would be empty)"
        )
    if np.any(np.abs(np.asarray(c["x0"])) >= r):
        raise ValueError(
            "x0 must lie strictly inside the RoT (|x0| < support_polygon/2 - safety_margin)"
        )
    for name in np.unique(np.asarray(c.get("controller", DEFAULT_STABILISER))):
        own = STABILISERS[str(name)].check  # it judges the rows of its own stabiliser
        if own is not None:
            own(c, r)


def static_sizes(c: Mapping[str, np.ndarray]) -> dict:
    """n_samples = sim_time / sim_dt + 1 (the longest), the stabiliser and the record's grid."""
    n = np.asarray(c["sim_time"]) / np.asarray(c["sim_dt"])
    kinds = np.unique(np.asarray(c.get("controller", DEFAULT_STABILISER)))
    if kinds.size != 1:
        raise ValueError("controller is static: one value per sweep group")
    return dict(
        n_samples=math.ceil(float(np.max(n)) - 1e-9) + 1,
        controller=str(kinds[0]),
        basin_grid=int(np.max(c.get("basin_grid", 0))),
    )


def _standing(p: SingleSupportParams, r: Array):
    """Stabiliser, its parameters and reference of the cart standing at x0 on the foot."""
    n = p.n_samples
    states = jnp.zeros((n, 3)).at[:, 0].set(p.x0)
    controller, ctrl = stabiliser(p.stabiliser, p.model, p.lqr, r)
    kind = p.stabiliser.controller
    reference = controller_reference(kind, ctrl, states, jnp.full(n, -r), jnp.full(n, r))
    return controller, ctrl, reference


def _end(p: SingleSupportParams) -> Array:
    """The last sample of this configuration's run: sim_time / sim_dt (n_samples fits the
    longest of a batch; a shorter run ends at its own time, not the batch's)."""
    return jnp.ceil(p.sim_time / p.sim_dt - 1e-9).astype(jnp.int32)


def _bisect(p: SingleSupportParams, r: Array, direction: float, p_guess: Array) -> Array:
    """Largest impulse [kg m/s] in ``direction`` (±1) the simulation survives."""
    controller, ctrl, reference = _standing(p, r)
    kick_at = jnp.zeros(p.n_kicks, jnp.int32)
    end_index = _end(p)

    def round_(_, bracket):
        lo, hi = bracket
        impulses = jnp.linspace(lo, hi, p.n_kicks)
        pushes = Pushes(direction * impulses / p.model.mass, kick_at, end_index)
        out = rollout(controller, ctrl, p.model, p.sim_dt, (p.x0, 0.0), reference, pushes)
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


def check_params(params: SingleSupportParams, where: str = "cart_single_support") -> None:
    """A concrete :class:`SingleSupportParams` as a sweep would build it: one configuration,
    every field in its declared range, :func:`check` satisfied, the static sizes covering
    it (``n_samples`` >= sim_time / sim_dt + 1: a shorter grid ends the run early and the
    bisection finds no bound, silently), ``n_kicks`` >= 2 and ``rounds`` >= 1 (else the
    "simulated" bound is the closed form's guess). Traced params are not checked."""
    if traced(params):
        return
    if not isinstance(params, SingleSupportParams):
        raise TypeError(
            f"{where}: params must be a SingleSupportParams (SCENARIO.make_params(...)), "
            f"got {type(params).__name__}"
        )
    cols = {k: np.atleast_1d(v) for k, v in columns_of(params).items()}
    big = next((k for k, v in cols.items() if v.size != 1), None)
    if big is not None:
        raise ValueError(
            f"{where}: params.{big} holds {cols[big].size} values; one configuration "
            "(vmap it for a batch)"
        )
    for spec in SCENARIO.params:
        spec.check_values(cols[spec.name], f"{where}: params.{spec.name}")
    try:
        check(cols)
    except ValueError as err:
        raise ValueError(f"{where}: params: {err}") from None
    need = static_sizes(cols)
    if not isinstance(params.n_samples, int) or params.n_samples < need["n_samples"]:
        raise ValueError(
            f"{where}: params.n_samples = {params.n_samples!r} does not fit sim_time / sim_dt "
            f"(needs an integer >= {need['n_samples']}); build the params with "
            "SCENARIO.make_params(columns)"
        )
    check_count(where, "params.n_kicks", params.n_kicks, low=2)
    check_count(where, "params.rounds", params.rounds, low=1)


def cart_single_support(params: SingleSupportParams) -> dict[str, Array]:
    """Closed-form and simulated largest admissible impulses [kg m/s] of one configuration.

    Concrete params are checked first (:func:`check_params`): a TypeError for anything
    but a :class:`SingleSupportParams`, a ValueError naming the field out of range or the
    static size that does not fit."""
    check_params(params)
    p = params
    r = p.foot.rot_half_width(p.model.safety_margin)
    w = omega(p.model.com_height, p.model.gravity)
    p_pos = p.model.mass * w * (r - p.x0)
    p_neg = p.model.mass * w * (r + p.x0)
    sim_pos = _bisect(p, r, 1.0, p_pos)
    sim_neg = _bisect(p, r, -1.0, p_neg)
    return dict(
        max_impulse=jnp.minimum(p_pos, p_neg),
        max_impulse_pos=p_pos,
        max_impulse_neg=p_neg,
        sim_max_impulse_pos=sim_pos,
        sim_max_impulse_neg=sim_neg,
        sim_rel_error=jnp.maximum(jnp.abs(sim_pos / p_pos - 1), jnp.abs(sim_neg / p_neg - 1)),
    )


def record(params: SingleSupportParams) -> dict[str, Array]:
    """The response and the stable set of one configuration (module docstring).

    Returns t (n,) [s]; x, x_dot, zmp (n,) [m, m/s, m]; limit (n,) bool (ZMP-limit
    mode) of the run from (x0 + e_init, v_init); with basin_grid G > 0 also
    grid_x (G,) [m], grid_v (G,) [m/s] and stable (G, G) (position-major): ZMP
    inside the RoT (to 1e-6 m) throughout and the CoM inside it at the end.
    """
    p = params
    r = p.foot.rot_half_width(p.model.safety_margin)
    controller, ctrl, reference = _standing(p, r)
    end = _end(p)
    none = Pushes(jnp.zeros(1), jnp.full(1, -1, jnp.int32), end)
    start = (p.x0 + p.e_init, p.v_init)
    out = rollout(controller, ctrl, p.model, p.sim_dt, start, reference, none, record=True)
    trace = {k: v[:, 0] for k, v in out.trajectory.items()}
    result = dict(t=jnp.arange(p.n_samples) * p.sim_dt, **trace)
    if p.basin_grid > 0:
        gx = p.x0 + jnp.linspace(-p.basin_x, p.basin_x, p.basin_grid)
        gv = jnp.linspace(-p.basin_v, p.basin_v, p.basin_grid)
        X, V = (a.ravel() for a in jnp.meshgrid(gx, gv, indexing="ij"))
        n_runs = X.shape[0]
        grid = Pushes(jnp.zeros(n_runs), jnp.full(n_runs, -1, jnp.int32), end)
        runs = rollout(controller, ctrl, p.model, p.sim_dt, (X, V), reference, grid)
        ok = (runs.min_margin >= -ZMP_TOLERANCE) & (jnp.abs(runs.x_end - p.x0) <= r)
        result.update(grid_x=gx, grid_v=gv, stable=ok.reshape(p.basin_grid, p.basin_grid))
    return result


SCENARIO = register(
    Scenario.from_params(
        SingleSupportParams,
        static_sizes,
        name="cart_single_support",
        doc=__doc__.splitlines()[0],
        metrics={
            "max_impulse": "float",
            "max_impulse_pos": "float",
            "max_impulse_neg": "float",
            "sim_max_impulse_pos": "float",
            "sim_max_impulse_neg": "float",
            "sim_rel_error": "float",
        },
        run=cart_single_support,
        record=record,
        check=check,
    )
)
PARAMS = SCENARIO.params
make_params = SCENARIO.make_params
