"""Parameter declarations (zmpjax.params): one dataclass field per parameter, groups flattened."""

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import zmpjax  # noqa: F401  (float64)
from zmpjax.params import build, declared, group, param, static_field, static_names


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class Tuning:
    margin: jax.Array = param(0.2, "", "reduction", low=0.0, high=1.0, high_open=True)
    basin: jax.Array = param("region", choices=("region", "symmetric"))


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class Outer:
    height: jax.Array = param(0.8, "m", "CoM height", low=0.3)
    steps: jax.Array = param(4, "", "steps", low=0, high=50)
    lqr: Tuning = group(Tuning, prefix="lqr_")
    mode: str = param("a", choices=("a", "b"), static=True)
    n: int = static_field(0)


def test_declared_flattens_groups_with_prefixes_and_kinds():
    ps = {p.name: p for p in declared(Outer)}
    assert list(ps) == ["height", "steps", "lqr_margin", "lqr_basin", "mode"]
    assert (ps["height"].kind, ps["height"].unit, ps["height"].low) == ("float", "m", 0.3)
    assert ps["steps"].kind == "int"
    assert ps["lqr_basin"].kind == "category" and ps["lqr_basin"].choices == ("region", "symmetric")
    assert ps["mode"].static and not ps["height"].static
    assert static_names(Outer) == ("mode", "n")
    with pytest.raises(ValueError, match="lqr_margin = 1 is out of range"):
        ps["lqr_margin"].check_values(np.array([0.1, 1.0]), "x")


def test_build_nested_batched_and_vmappable():
    cols = {"height": np.array([0.7, 0.9]), "lqr_basin": np.array(["symmetric", "region"])}
    p = build(Outer, cols, {"mode": "b", "n": 7})
    assert p.mode == "b" and p.n == 7
    np.testing.assert_array_equal(p.height, [0.7, 0.9])
    np.testing.assert_array_equal(p.lqr.basin, [1, 0])  # category codes
    assert p.lqr.margin.shape == () and float(p.lqr.margin) == 0.2  # default fills the rest
    assert p.steps.dtype == jnp.int32
    leaves = jax.tree_util.tree_leaves(p)
    assert len(leaves) == 4  # static fields are metadata, not leaves

    def f(q):
        return q.height * (1 + q.lqr.basin) + q.n

    per = jax.vmap(f, in_axes=(Outer(height=0, steps=None, lqr=Tuning(None, 0), mode="b", n=7),))
    np.testing.assert_allclose(per(p), [0.7 * 2 + 7, 0.9 + 7])
