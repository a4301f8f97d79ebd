"""Toy scenario for the sweep-engine tests: an unforced damped oscillator.

    x'' + 2 zeta omega x' + omega^2 x = 0,   x(0) = s x0,   x'(0) = 0,

integrated with ``n_steps`` classical RK4 steps up to ``t_end`` (``n_steps``
is static: it sets the scan length). ``s = +1`` for ``direction='forward'``,
``-1`` for ``'backward'``. For zeta < 1 the exact solution is

    x(t) = s x0 e^{-zeta omega t} (cos(wd t) + zeta omega / wd sin(wd t)),
    wd = omega sqrt(1 - zeta^2),

which the tests use as the independent reference (:func:`exact`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import jax
import jax.numpy as jnp
import numpy as np

from zmpjax.params import category_names
from zmpjax.scenarios.base import Param, Scenario, register

NAME = "toy_oscillator"


class Direction(IntEnum):
    """The ``direction`` codes: s = +1 forward, −1 backward."""

    FORWARD = 0
    BACKWARD = 1


DIRECTIONS = category_names(Direction)


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class ToyParams:
    """A damped oscillator: ω [rad/s], ζ, x0 [m], t_end [s], direction (code), absolute (bool)."""

    omega: jax.Array  # rad/s
    zeta: jax.Array
    x0: jax.Array  # m
    t_end: jax.Array  # s
    direction: jax.Array  # category code
    absolute: jax.Array  # bool
    n_steps: int = field(metadata={"static": True})


def run(p: ToyParams) -> dict[str, jax.Array]:
    """RK4 of ẍ = −2ζωẋ − ω²x over t_end in n_steps; scalar metrics of the end state."""
    dt = p.t_end / p.n_steps
    sign = jnp.where(p.direction == Direction.FORWARD, 1.0, -1.0)

    def f(y):
        return jnp.stack([y[1], -2 * p.zeta * p.omega * y[1] - p.omega**2 * y[0]])

    def step(y, _):
        k1 = f(y)
        k2 = f(y + dt / 2 * k1)
        k3 = f(y + dt / 2 * k2)
        k4 = f(y + dt * k3)
        return y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), None

    y, _ = jax.lax.scan(step, jnp.stack([sign * p.x0, 0.0]), None, length=p.n_steps)
    x = jnp.where(p.absolute, jnp.abs(y[0]), y[0])
    return {
        "x_end": x,
        "v_end": y[1],
        "settled": jnp.abs(y[0]) < 0.1 * jnp.abs(p.x0),
        "steps": jnp.asarray(p.n_steps, jnp.int32),
        "side": jnp.where(y[0] >= 0, 0, 1).astype(jnp.int32),
    }


def make_params(cols, static) -> ToyParams:
    """Columns (n,) -> ToyParams; ``static`` is the step count."""
    by = {p.name: p for p in PARAMS}
    arr = {k: by[k].to_array(cols[k]) for k in by if k != "n_steps"}
    return ToyParams(n_steps=static, **arr)


def static_sizes(cols) -> int:
    """The one n_steps of the columns (static: the engine groups the grid by it)."""
    steps = np.unique(cols["n_steps"])
    assert len(steps) == 1, "n_steps is static: the engine groups by it"
    return int(steps[0])


def check(cols) -> None:
    """ValueError where ω t_end > 400 (too many oscillations for n_steps)."""
    if np.any(np.asarray(cols["omega"]) * np.asarray(cols["t_end"]) > 400):
        raise ValueError("omega * t_end must be <= 400 (omega in rad/s, t_end in s)")


PARAMS = (
    Param("omega", "float", 2.0, "rad/s", low=0.0, high=50.0, low_open=True),
    Param("zeta", "float", 0.1, "", low=0.0, high=0.95),
    Param("x0", "float", 1.0, "m", low=-10.0, high=10.0),
    Param("t_end", "float", 1.0, "s", low=0.0, high=20.0, low_open=True),
    Param("direction", "category", "forward", choices=DIRECTIONS),
    Param("absolute", "bool", False),
    Param("n_steps", "int", 200, low=1, high=100_000, static=True),
)

SCENARIO = register(
    Scenario(
        name=NAME,
        doc="damped oscillator integrated with RK4 (engine tests)",
        params=PARAMS,
        metrics={
            "x_end": "float",
            "v_end": "float",
            "settled": "bool",
            "steps": "int",
            "side": "category",
        },
        metric_choices={"side": ("right", "left")},
        run=run,
        make_params=make_params,
        static_sizes=static_sizes,
        check=check,
    )
)


def exact(omega, zeta, x0, t, direction="forward", absolute=False):
    """Closed-form x(t), v(t) of the oscillator (zeta < 1), NumPy, independent of ``run``."""
    omega, zeta, x0, t = (np.asarray(a, dtype=float) for a in (omega, zeta, x0, t))
    s = np.where(np.asarray(direction) == "forward", 1.0, -1.0)
    wd = omega * np.sqrt(1 - zeta**2)
    e = np.exp(-zeta * omega * t)
    x = s * x0 * e * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))
    v = -s * x0 * e * omega**2 / wd * np.sin(wd * t)
    return np.where(absolute, np.abs(x), x), v


TOY_SWEEP = """\
name: toy
scenario: toy_oscillator
fixed: {x0: 0.5}
grid:
  omega: {linspace: [1.0, 5.0, 7]}
  zeta: {values: [0.0, 0.2, 0.5]}
  n_steps: {values: [100, 300]}
zip:
  - {direction: [forward, backward], absolute: [false, true]}
chunk: 10
"""


def write_sweep(folder, text: str = TOY_SWEEP, name: str = "toy.yaml"):
    """Write a sweep file into ``folder`` and return its path."""
    path = folder / name
    path.write_text(text)
    return path


SLOW_SWEEP = """\
name: slow
scenario: toy_oscillator
fixed: {n_steps: 100000, t_end: 2.0}
grid:
  omega: {linspace: [1.0, 5.0, 40]}
  zeta: {values: [0.1, 0.2]}
chunk: 4
"""
"""80 configurations in 20 chunks of ~40 ms each: a window of ~1 s to kill or lock in."""

TOY_CLI = (
    "import os, sys; from zmpjax import _signals; _signals.exit_on_signals();"
    "os.environ.get('ZMPJAX_TEST_READY') and open(os.environ['ZMPJAX_TEST_READY'], 'w').close();"
    "from zmpjax.testing import toy_scenario; from zmpjax import cli;"
    "cli.VERBS = (cli.sweep, cli.show);"
    "sys.exit(cli.main())"
)
"""``python -c TOY_CLI sweep ...``: the zmpjax CLI in a child process that knows the toy
(it installs the program's signal exits first, and then creates the file
``$ZMPJAX_TEST_READY`` names, if any: tests/test_signals.py times its signals from there)."""
