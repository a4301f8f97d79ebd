"""The cart stabilisers on the registry (issue 28, point 1).

LQR (thesis eq. 2.5), the ZMP-limit force (eq. 2.18) and the combined controller
(§2.2, Fig. 2.4) are :class:`~zmpjax.control.registry.StabiliserSpec` entries of
:data:`~zmpjax.control.registry.STABILISERS`; the cart scenarios' ``controller`` column
takes its choices from there, and a plug-in stabiliser written outside the package
(a cart PD, one file calling ``register_stabiliser``) sweeps in process with its gains
as columns acting on its rows only.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.control import combined, lqr, zmp_limit
from zmpjax.control.registry import STABILISERS, StabiliserSpec, register_stabiliser
from zmpjax.models.cart_table import CartModel
from zmpjax.scenarios import get_scenario
from zmpjax.sim import cart
from zmpjax.sweep import engine, plugins
from zmpjax.sweep.storage import load

PLUGIN = '''"""A cart PD stabiliser: F = -kp e - kd de + m a_ref (no ZMP limit)."""
from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.control.registry import StabiliserSpec, register_stabiliser
from zmpjax.params import param


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class CartPDGains:
    kp: Array = param(1000.0, "N/m", "cart PD stiffness", low=0.0, high=1e5)
    kd: Array = param(420.0, "N s/m", "cart PD damping", low=0.0, high=1e4)


def step(ctrl, cstate, x, ref):
    g, m = ctrl
    (pos, vel), r = x, ref.states
    force = -g.kp * (pos - r[0]) - g.kd * (vel - r[1]) + m.mass * r[2]
    zmp = pos - m.com_height * force / (m.mass * m.gravity)
    return force, cstate, dict(zmp=zmp, limit=jnp.zeros_like(pos, bool))


register_stabiliser(
    StabiliserSpec(
        "cart_pd", lambda c, x0: (), step, lambda i: (i.own, i.model),
        tuning=CartPDGains, prefix="cpd_",
    )
)
'''

SWEEP = """name: cart_pd_single_support
scenario: cart_single_support
plugins: [cart_pd.py]
fixed: {sim_time: 0.5}
grid:
  controller: {values: [cart_pd]}
  cpd_kp: {values: [300.0, 1000.0]}
chunk: 2
"""


@pytest.fixture
def folder(tmp_path):
    """The plug-in and its sweep file in a folder outside the repository."""
    dst = tmp_path / "elsewhere"
    dst.mkdir()
    (dst / "cart_pd.py").write_text(PLUGIN)
    (dst / "sweep.yaml").write_text(SWEEP)
    yield dst
    if "cart_pd" in STABILISERS:
        STABILISERS.unregister("cart_pd")


def test_the_builtin_stabilisers_are_specs_and_the_scenario_choices_come_from_them():
    assert STABILISERS.builtin_names() == ("combined", "lqr", "zmp_limit")
    specs = [STABILISERS[n] for n in STABILISERS]
    assert [s.make for s in specs] == [combined.make, lqr.make, zmp_limit.make]
    assert [s.source for s in specs] == [m.__name__ for m in (combined, lqr, zmp_limit)]
    assert tuple(cart.CONTROLLERS) == STABILISERS.names()
    assert cart.CONTROLLERS["lqr"].step is lqr.step
    param = get_scenario("cart_single_support").param("controller")
    assert (param.default, param.choices) == ("combined", STABILISERS.builtin_names())
    with pytest.raises(ValueError, match=r"unknown stabiliser 'lqrr' \(did you mean 'lqr'\?\)"):
        cart.cart_controller("lqrr", CartModel(), combined.LQRTuning(), jnp.asarray(0.1))
    with pytest.raises(ValueError, match="stabiliser 'combined' is built in"):
        register_stabiliser(StabiliserSpec("combined", lqr.init, lqr.step, lqr.make))
    # only the combined controller's reference carries a band (its allowed ZMP error)
    states, lo, hi = jnp.zeros((4, 3)), jnp.full(4, -0.1), jnp.full(4, 0.1)
    for kind in STABILISERS:
        _, ctrl = cart.cart_controller(kind, CartModel(), combined.LQRTuning(), 0.1)
        ref = cart.controller_reference(kind, ctrl, states, lo, hi)
        assert (ref.band is not None) == (kind == "combined")


def test_a_plugin_stabiliser_sweeps_in_process(folder, tmp_path):
    plugins.load("cart_pd.py", folder)
    sc = get_scenario("cart_single_support")
    assert sc.param("controller").choices == ("combined", "lqr", "zmp_limit", "cart_pd")
    assert sc.param("cpd_kd").acts_with == (("controller", "cart_pd"),)

    rows = load(engine.run_sweep(folder / "sweep.yaml", tmp_path / "out"))
    rows = rows.sort_values("config_id")
    assert list(rows.controller) == ["cart_pd", "cart_pd"]
    assert list(rows.cpd_kp) == [300.0, 1000.0]
    sim = rows.sim_max_impulse_pos.to_numpy()
    assert np.all(np.isfinite(sim)) and np.all(sim > 0)
    assert sim[0] != sim[1]  # its stiffness acts
    # a PD without the ZMP-limit force takes less than the capture-point bound (eq. 2.25)
    assert np.all(sim < rows.max_impulse_pos.to_numpy())
