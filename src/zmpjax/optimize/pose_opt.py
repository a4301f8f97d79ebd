"""Gradient-based optimisation of the standing reference pose for push robustness (SPEC §4).

Decision variable: the upper-body angles u = (φ3, φ4) (2,) [rad]; the pose is
q(u) = :func:`zmpjax.optimize.constraints.pose` (CoM at the RoT centre and the
chosen height by construction). Objective, minimised with optax Adam (cosine-decayed step) in a
``lax.scan`` of fixed length, vmapped over (starting pose, CoM height):

    J(u) = −log p̂(q(u)) + w · penalty(q(u)),

p̂ the surrogate's predicted largest admissible impulse
(:mod:`zmpjax.optimize.surrogate`), penalty the squared-hinge joint-limit
and knee-reach penalty. The result is verified with the exact largest
admissible impulse, bisection over full closed-loop rollouts in both push
directions (:func:`exact_max_impulse`, thesis §3.3.2 / Fig. 3.8a setting).
"""

from __future__ import annotations

from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax
from jax import Array

from zmpjax.models import four_link as fl
from zmpjax.optimize import constraints as cons
from zmpjax.optimize import surrogate as sur
from zmpjax.scenarios import four_link_max_impulse as mi


def controller_params(controller: str, n: int = 1, **overrides) -> mi.MaxImpulseParams:
    """Batched (n,) max-impulse scenario parameters for controller (scenario defaults + overrides)."""
    cols = mi.SCENARIO.columns({"controller": controller, **overrides}, n=n)
    return mi.make_params(cols, mi.static_sizes(cols))


def single(params: mi.MaxImpulseParams, i: int = 0) -> mi.MaxImpulseParams:
    """Configuration i of a batched parameter pytree."""
    return jax.tree_util.tree_map(lambda a: a[i], params)


def exact_max_impulse(
    qs: np.ndarray,
    heights: np.ndarray,
    controller: str,
    impulse_max: float = 100.0,
    resolution: float = 0.02,
    sim_time: float = 2.0,
) -> dict[str, np.ndarray]:
    """Exact largest admissible impulse [kg m/s] of poses qs (n, 4) standing at heights (n,) [m].

    Bisection of :func:`zmpjax.scenarios.four_link_max_impulse.four_link_max_impulse`
    with the pose held by ``controller``, both directions in one vmapped call.
    Returns ``forward``, ``backward`` and ``min`` (n,) arrays and ``saturated`` (n,) bool.
    """
    qs, heights = np.asarray(qs, float), np.asarray(heights, float)
    n = len(qs)
    p = controller_params(
        controller,
        2 * n,
        com_height=np.tile(heights, 2),
        direction=np.repeat([1, -1], n),
        impulse_max=impulse_max,
        resolution=resolution,
        sim_time=sim_time,
    )
    run = jax.jit(jax.vmap(mi.four_link_max_impulse))
    out = run(p, jnp.asarray(np.tile(qs, (2, 1))))
    best = np.asarray(out["max_impulse"])
    sat = np.asarray(out["saturated"])
    return dict(
        forward=best[:n],
        backward=best[n:],
        min=np.minimum(best[:n], best[n:]),
        saturated=sat[:n] | sat[n:],
    )


class Result(NamedTuple):
    """Optimisation output, batch axis B first: u (B, 2), q (B, 4), loss/capacity (n_iter+1, B)."""

    u: Array
    q: Array
    loss: Array
    capacity: Array
    penalty: Array


def objective(u: Array, com_height: Array, surrogate: str, weight, limits, cparams, p_ref):
    """(J (), (capacity (), penalty ())) of upper-body angles u (2,) at com_height [m]."""
    q = cons.pose(u, com_height, params=fl.DEFAULT)
    cap = sur.capacity(surrogate, q, cparams, fl.DEFAULT, p_ref)
    pen = cons.limit_penalty(q, u, com_height, fl.DEFAULT, limits)
    return -jnp.log(cap) + weight * pen, (cap, pen)


def optimise(
    u0: Array,
    heights: Array,
    surrogate: str = "linear",
    n_iter: int = 200,
    learning_rate: float = 0.02,
    weight: float = 1e3,
    limits=cons.JOINT_LIMITS,
    cparams=None,
    p_ref: float = 5.0,
    fd_step: float | None = None,
) -> Result:
    """Adam on J(u) from u0 (B, 2) [rad] at heights (B,) [m]; one jitted, vmapped scan.

    cparams: one configuration of the max-impulse parameters (needed by ``rollout``).
    fd_step: if given, central finite differences of that step [rad] replace
    the forward-mode gradient (the benchmark's baseline). Compiled once per static setting and shape.
    """
    if surrogate not in sur.SURROGATES:
        raise ValueError(f"surrogate must be one of {sur.SURROGATES}, got {surrogate!r}")
    limits = tuple(jnp.asarray(x, float) for x in limits)
    u, q, js, caps, pens = _optimise(
        jnp.asarray(u0, float),
        jnp.asarray(heights, float),
        limits,
        cparams,
        jnp.asarray(p_ref, float),
        jnp.asarray(learning_rate, float),
        jnp.asarray(weight, float),
        surrogate=surrogate,
        n_iter=n_iter,
        fd_step=fd_step,
    )
    return Result(u=u, q=q, loss=js.T, capacity=caps.T, penalty=pens.T)


@partial(jax.jit, static_argnames=("surrogate", "n_iter", "fd_step"))
def _optimise(
    u0, heights, limits, cparams, p_ref, learning_rate, weight, *, surrogate, n_iter, fd_step
):
    # cosine-decayed step (to 5 %): Adam settles instead of bouncing off the limit penalty
    opt = optax.adam(optax.cosine_decay_schedule(learning_rate, n_iter, alpha=0.05))

    def value_grad(u, h):
        f = partial(
            objective,
            com_height=h,
            surrogate=surrogate,
            weight=weight,
            limits=limits,
            cparams=cparams,
            p_ref=p_ref,
        )
        if fd_step is None:  # forward mode: two tangents for the two parameters (cheaper
            # than reverse mode through the vmapped-over-time linear response, measured)
            tangents = jax.vmap(lambda e: jax.jvp(lambda x: f(x)[0], (u,), (e,))[1])(jnp.eye(2))
            return f(u), tangents
        steps = fd_step * jnp.concatenate([jnp.eye(2), -jnp.eye(2)])
        vals = jax.vmap(lambda d: f(u + d)[0])(steps)
        return f(u), (vals[:2] - vals[2:]) / (2 * fd_step)

    def one(u, h):
        def step(carry, _):
            u, state = carry
            (j, (cap, pen)), grad = value_grad(u, h)
            upd, state = opt.update(grad, state, u)
            return (optax.apply_updates(u, upd), state), (j, cap, pen)

        (u_end, _), (js, caps, pens) = jax.lax.scan(step, (u, opt.init(u)), None, n_iter)
        (j, (cap, pen)), _ = value_grad(u_end, h)
        trace = [jnp.append(x, y) for x, y in ((js, j), (caps, cap), (pens, pen))]
        return u_end, cons.pose(u_end, h, params=fl.DEFAULT), *trace

    return jax.vmap(one)(u0, heights)
