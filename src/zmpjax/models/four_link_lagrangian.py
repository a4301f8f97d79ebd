"""An independent derivation of the four-link dynamics, for the tests (thesis eq. B.2–B.15).

The Lagrangian summed link by link from the CoM velocities and angular rates,
and (M, H) from it by automatic differentiation; :mod:`zmpjax.models.four_link`
writes the same dynamics in closed form, and the tests compare the two.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.models.four_link import FourLinkParams, link_coms


def lagrangian(q: Array, q_dot: Array, params: FourLinkParams) -> Array:
    """L = T − V [J] summed link by link from the CoM velocities (eq. B.2–B.14).

    Written directly from r_i and Ω_i (not from the closed form above), so that
    :func:`lagrangian_dynamics` is an independent autodiff derivation.
    """

    def kin(q, qd):
        r = link_coms(q, params)
        v = jax.jvp(lambda qq: link_coms(qq, params), (q,), (qd,))[1]
        omega = jnp.cumsum(qd)
        T = 0.5 * jnp.sum(params.mass * jnp.sum(v**2, -1)) + 0.5 * jnp.sum(
            params.inertia * omega**2
        )
        V = params.gravity * jnp.sum(params.mass * r[:, 1])
        return T - V

    return kin(q, q_dot)


def lagrangian_dynamics(q: Array, q_dot: Array, params: FourLinkParams) -> tuple[Array, Array]:
    """(M, H) by automatic differentiation of :func:`lagrangian` (eq. B.15).

    M = ∂²L/∂q̇², H = (∂²L/∂q̇∂q) q̇ − ∂L/∂q. Single configuration.
    """
    dL_dqd = jax.grad(lagrangian, argnums=1)
    M = jax.jacfwd(dL_dqd, argnums=1)(q, q_dot, params)
    mixed = jax.jacfwd(dL_dqd, argnums=0)(q, q_dot, params)
    H = mixed @ q_dot - jax.grad(lagrangian, argnums=0)(q, q_dot, params)
    return M, H
