"""The cart rollout: one controller of the protocol on the cart-on-table plant.

Many runs of one configuration advance together (vectorised over runs, one
loop over time that ends at the last checked sample ``end_index``: in a sweep's
batch, the batch's latest, :func:`zmpjax.batching.batch_max`), each with one
impulse ``kick`` [m/s] applied at its own sample ``kick_index``. At every sample
the controller (:mod:`zmpjax.sim.protocol`: ``step(ctrl, cstate, x, ref) ->
(force, cstate, info)``; :mod:`zmpjax.control.combined`,
:mod:`~zmpjax.control.lqr`, :mod:`~zmpjax.control.zmp_limit`) computes the
force, held over the step by the plant's exact zero-order hold
(:func:`zmpjax.models.cart_table.step`). The ZMP is evaluated at the samples,
where the force changes (the discrete-time ZMP of Kajita's generator,
p_k = C x_k); in ZMP-limit mode it is the bound itself. Only per-run summaries are carried, so memory does not grow with the
time horizon (``record=True`` also keeps the trajectories, for figures).

Cart controllers report ``info = {"zmp": ZMP [m], "limit": ZMP-limit mode}``.
They are the stabilisers of :data:`zmpjax.control.registry.STABILISERS`, each a
:class:`~zmpjax.control.registry.StabiliserSpec` (the built-in ones registered here,
in this order: combined, LQR, ZMP limit; a plug-in's by
:func:`~zmpjax.control.registry.register_stabiliser`); :class:`StabiliserChoice` is the
group of the scenarios' ``controller`` column, whose choices come from the registry.
This loop is the project's throughput benchmark (benchmarks/RESULTS.md): the
combined controller's constants are folded once per configuration
(:func:`zmpjax.control.combined.combined_law`) and its allowed ZMP-error band is
part of the reference, computed ahead of the loop.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import Array

from zmpjax.batching import batch_max
from zmpjax.control import combined, lqr, zmp_limit
from zmpjax.control.registry import STABILISERS as REGISTRY
from zmpjax.control.registry import StabiliserInput, register_stabiliser
from zmpjax.models import cart_table
from zmpjax.params import param
from zmpjax.sim.protocol import Controller

for _spec in (combined.SPEC, lqr.SPEC, zmp_limit.SPEC):
    register_stabiliser(_spec, builtin=True)
DEFAULT_STABILISER = "combined"  # the thesis's (§2.2), the cart scenarios' default


class _Stabilisers(Mapping):
    """:data:`CONTROLLERS`: the registry's ``init``/``step`` pairs by name (read only)."""

    def __getitem__(self, name: str) -> Controller:
        if name not in REGISTRY:
            raise KeyError(name)
        spec = REGISTRY[name]
        return Controller(spec.init, spec.step)

    def __iter__(self) -> Iterator[str]:
        return iter(REGISTRY)

    def __len__(self) -> int:
        return len(REGISTRY)


CONTROLLERS: Mapping[str, Controller] = _Stabilisers()
"""The cart stabilisers' ``init``/``step`` pairs by name, a view of
:data:`zmpjax.control.registry.STABILISERS` (plug-ins included)."""


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class StabiliserChoice:
    """The cart stabiliser of a configuration (group without prefix: column
    ``controller``, static, one compiled code path each); ``plugins`` the plug-in
    stabilisers' own groups by name (filled by
    :meth:`zmpjax.scenarios.base.Scenario.extended`)."""

    controller: str = param(
        DEFAULT_STABILISER,
        "",
        "cart stabiliser",
        choices=REGISTRY.builtin_names(),
        static=True,
    )
    plugins: Mapping[str, Any] = field(default_factory=dict)
    REGISTRY: ClassVar = REGISTRY  # the stabilisers the ``controller`` column chooses from


class CartReference(NamedTuple):
    """What a cart controller tracks, per sample (leading axis n in a rollout).

    states: (n, 3) reference CoM [x, ẋ, ẍ] [m, m/s, m/s²]; lower, upper: (n,)
    RoT bounds [m]; band: what the stabiliser's spec computes ahead of the loop
    (its ``band``; the combined controller's (low, high) (n,) bounds on the ZMP error,
    :func:`zmpjax.control.combined.allowed_band`), None without one.
    """

    states: Array
    lower: Array
    upper: Array
    band: Any = None


class Pushes(NamedTuple):
    """kick: (n_runs,) velocity jumps [m/s] at samples index (n_runs,) int (−1: none);
    end_index: () the last sample checked (the end of the settle phase)."""

    kick: Array
    index: Array
    end_index: Array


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
    recovered: Array | None = None  # with ``settled``: (n_runs,) its verdict "recovered" held
    watched: Array | None = None  # with a ``settled`` of three flags: (n_runs,) the third held


def rollout(
    controller: Controller,
    ctrl,
    model: cart_table.CartModel,
    dt: Array,
    x0: tuple[Array, Array],
    reference: CartReference,
    pushes: Pushes,
    record: bool = False,
    settled=None,
) -> PushOutcome:
    """Simulate n_runs pushed runs of one controller tracking one reference.

    Args:
      controller: an ``init``/``step`` pair (:data:`CONTROLLERS`, :func:`cart_controller`);
        ctrl its parameters.
      model: the plant (mass [kg]).  dt: simulation step [s].
      x0: () initial CoM (x [m], ẋ [m/s]), the same for every run.
      reference: :class:`CartReference` on the n samples of the run.
      pushes: :class:`Pushes` (n_runs of them).
      record: static; also return the (n, n_runs) trajectories (for plots).
      settled: optional ``(k, x, ẋ, margin, kicked) -> (recovered, decided)``, (n_runs,)
        bools at each sample k (the state after the kick, the margin so far, whether the
        run's kick has come): ``recovered`` a proof that the rest of the run survives
        (:mod:`zmpjax.sim.recovery`), ``decided`` that its outcome is fixed (recovered,
        failed, or past its end); both are held once true, and the loop ends when every
        run of every configuration of the batch is decided (``recovered`` is returned;
        the end state of a run recovered early is not set). A third flag, if returned, is
        held likewise and comes back as ``watched`` (the stepping search's trigger watch,
        :func:`zmpjax.sim.robustness.lane_failures`). Not with ``record``.
    """
    n_runs = pushes.kick.shape[0]
    x0 = (jnp.full(n_runs, x0[0]), jnp.full(n_runs, x0[1]))
    end_index = pushes.end_index

    def step(carry, inputs):
        x, v, cstate, margin, limit_steps, x_end, v_end = carry
        k, ref = inputs
        v = v + jnp.where(pushes.index == k, pushes.kick, 0.0)
        force, cstate, info = controller.step(ctrl, cstate, (x, v), ref)
        zmp, mode = info["zmp"], info["limit"]
        lo, hi = ref.lower, ref.upper
        valid = k <= end_index
        margin = jnp.where(valid, jnp.minimum(margin, jnp.minimum(zmp - lo, hi - zmp)), margin)
        limit_steps = limit_steps + (valid & mode)
        at_end = k == end_index
        x_end = jnp.where(at_end, x, x_end)
        v_end = jnp.where(at_end, v, v_end)
        trace = (
            dict(x=x, x_dot=v, zmp=zmp, limit=mode | jnp.zeros_like(x, bool)) if record else None
        )
        x, v = cart_table.step(model, (x, v), force, dt)
        return (x, v, cstate, margin, limit_steps, x_end, v_end), trace

    n = reference.states.shape[0]
    cstate = controller.init(ctrl, x0)
    init = (*x0, cstate, jnp.full(n_runs, jnp.inf), jnp.zeros(n_runs, jnp.int32), *x0)
    if record:
        (_, _, _, margin, limit_steps, x_end, v_end), trace = jax.lax.scan(
            step, init, (jnp.arange(n), reference)
        )
    else:
        judge = None
        if settled is not None:  # judged on the state after the kick, before the step

            def judge(k, c):
                v = c[1] + jnp.where(pushes.index == k, pushes.kick, 0.0)
                return settled(k, c[0], v, c[3], pushes.index <= k)

        (_, _, _, margin, limit_steps, x_end, v_end), flags = until_decided(
            step,
            init,
            lambda k: (k, jax.tree_util.tree_map(lambda a: a[k], reference)),
            batch_max(jnp.minimum(end_index, n - 1)),
            n_runs,
            judge,
        )
        trace = None
    held = None if settled is None or record else flags
    return PushOutcome(
        min_margin=margin,
        limit_time=limit_steps * dt,
        x_end=x_end,
        x_dot_end=v_end,
        trajectory=trace,
        recovered=None if held is None else held[0],
        watched=None if held is None or held.shape[0] < 3 else held[2],
    )


JUDGE_EVERY = 4  # samples between two judgements of until_decided's ``settled``


def until_decided(step, init, inputs_at, last, n_runs: int, settled=None):
    """``carry = step(carry, inputs_at(k))[0]`` for k = 0 … ``last`` (a rollout's samples
    after its end change nothing that is returned: ``last`` is the batch's latest end, an
    unbatched trip count, :func:`zmpjax.batching.batch_max`; the engine orders a grid by
    the parameters that set a walk's length, so a batch's walks end close together,
    :mod:`zmpjax.sweep.grid`), as one ``while_loop``; the final carry and, with
    ``settled``, the (m, n_runs) held flags (row 0 ``recovered``), else None.

    ``settled(k, carry) -> (recovered, decided, *more)``, m (n_runs,) bools judged before
    step k, each held once true (:func:`rollout`'s ``settled``); the loop then also ends
    once every run of every configuration of the batch is decided. The flags are carried
    only with ``settled``: an unused carry of the loop cost the binary sweep 8 %
    (benchmarks/RESULTS.md row 34)."""
    flags = None
    if settled is not None:
        m = len(jax.eval_shape(settled, jnp.zeros((), int), init))
        flags = jnp.zeros((m, n_runs), bool)

    def body(c):
        k, carry, flags = c
        inputs = inputs_at(k)
        if settled is not None:
            flags = jax.lax.cond(
                k % JUDGE_EVERY == 0,
                lambda: flags | jnp.stack(settled(k, carry)),
                lambda: flags,
            )
        return k + 1, step(carry, inputs)[0], flags

    def more(c):
        if settled is None:
            return c[0] <= last
        return (c[0] <= last) & (batch_max(jnp.any(~c[2][1]).astype(jnp.int32)) > 0)

    _, carry, flags = jax.lax.while_loop(more, body, (jnp.zeros((), int), init, flags))
    return carry, flags


def cart_controller(
    kind: str, model: cart_table.CartModel, tuning: combined.LQRTuning, r: Array, own: Any = None
) -> tuple[Controller, object]:
    """The stabiliser ``kind`` (static, a name of :data:`CONTROLLERS`) and its parameters.

    model: the cart (mass [kg], com_height [m], gravity); tuning: the LQR tuning
    (weights, margin, basin); r: the foot's RoT half-width [m]; own: a plug-in's own
    group. The combined controller's parameters are its folded law
    (:func:`combined.combined_law`). ValueError naming the registered ones otherwise.
    """
    spec = REGISTRY[kind]
    return Controller(spec.init, spec.step), spec.make(StabiliserInput(model, tuning, r, own))


def stabiliser(
    choice: StabiliserChoice, model: cart_table.CartModel, tuning: combined.LQRTuning, r: Array
) -> tuple[Controller, object]:
    """:func:`cart_controller` of a configuration's :class:`StabiliserChoice`."""
    return cart_controller(
        choice.controller, model, tuning, r, choice.plugins.get(choice.controller)
    )


def controller_reference(
    kind: str, ctrl, states: Array, lower: Array, upper: Array
) -> CartReference:
    """The :class:`CartReference` the stabiliser ``kind`` tracks: ``states`` (n, 3), RoT
    (n,) and, where its spec has a ``band``, that (the combined one's allowed band)."""
    band = REGISTRY[kind].band
    if band is None:
        return CartReference(states, lower, upper)
    return CartReference(states, lower, upper, band(ctrl, states[:, 0], states[:, 2], lower, upper))


def stabiliser_static(c: Mapping[str, np.ndarray]) -> dict:
    """The static ``controller`` of a block of columns (default :data:`DEFAULT_STABILISER`);
    ValueError when the block holds several (the engine groups a grid by it)."""
    kinds = np.unique(np.asarray(c.get("controller", DEFAULT_STABILISER)))
    if kinds.size != 1:
        raise ValueError("controller is static: one value per sweep group")
    return dict(controller=str(kinds[0]))


def check_stabiliser(c: Mapping[str, np.ndarray], rot_half_width: np.ndarray) -> None:
    """Each stabiliser of the columns judges the rows of its own (its spec's ``check``);
    step adjustment (``max_steps`` > 0, :mod:`zmpjax.sim.stepping`) runs the combined law
    only, so another stabiliser with it is a one-line ValueError."""
    kinds = np.asarray(c.get("controller", DEFAULT_STABILISER))
    for name in np.unique(kinds):
        own = REGISTRY[str(name)].check
        if own is not None:
            own(c, rot_half_width)
    if "max_steps" in c:
        stepping = np.broadcast_to(np.asarray(c["max_steps"]) > 0, np.shape(kinds))
        other = np.broadcast_to(kinds, stepping.shape) != DEFAULT_STABILISER
        if np.any(stepping & other):
            name = np.broadcast_to(kinds, stepping.shape)[np.argmax(stepping & other)]
            raise ValueError(
                f"max_steps > 0 (step adjustment) runs the {DEFAULT_STABILISER!r} stabiliser "
                f"only; got controller {str(name)!r} (set max_steps 0 or controller "
                f"{DEFAULT_STABILISER})"
            )
