"""zmpjax.control.qp.linalg: values against NumPy, and every LAPACK call small enough for
jaxlib to run inline (batch × flop estimate < 2·10⁵), whatever the vmap nesting."""

import re

import jax
import numpy as np
import pytest
import scipy.linalg

from zmpjax.control.qp import linalg as la

# jaxlib 0.10.2 lapack_kernels.cc cost_per_matrix of each routine, from the operand shapes
COST = {
    "potrf": lambda s: s[0][-1] ** 3 // 3,
    "getrf": lambda s: s[0][-1] ** 3,
    "trsm": lambda s: s[1][-2] * s[1][-1] * s[1][-2],  # y_rows · y_cols · y_rows (left side)
}


def lapack_calls(f, *args):
    """(routine, batch, cost per matrix) of every LAPACK custom call in f's lowering."""
    calls = []
    for line in jax.jit(f).lower(*args).as_text().splitlines():
        m = re.search(r"lapack_d(\w+?)_ffi.*?: \((.*?)\) ->", line)
        if not m:
            continue
        shapes = [
            [int(d) for d in t.split("x")[:-1]]
            for t in re.findall(r"tensor<([0-9x]+f64)>", m.group(2))
        ]
        name = m.group(1)
        calls.append((name, int(np.prod(shapes[0][:-2])), COST[name](shapes)))
    return calls


def spd(rng, *shape):
    n = shape[-1]
    A = rng.standard_normal(shape)
    return A @ np.swapaxes(A, -1, -2) + n * np.eye(n)


@pytest.mark.slow
@pytest.mark.parametrize("lanes", [(1,), (40,), (2, 3, 7)])
@pytest.mark.parametrize("n", [8, 30, 60])
def test_values_and_inline_batches(lanes, n):
    rng = np.random.default_rng(n)
    A = spd(rng, *lanes, n, n)
    B = rng.standard_normal((*lanes, n, 3))
    b = rng.standard_normal((*lanes, n))
    G = rng.standard_normal((*lanes, n, n)) + n * np.eye(n)

    def nest(f):
        for _ in lanes:
            f = jax.vmap(f)
        return f

    L, min_pivot = nest(la.cholesky)(A)
    np.testing.assert_allclose(L, np.linalg.cholesky(A), atol=1e-12 * n)
    np.testing.assert_allclose(
        min_pivot, np.min(np.diagonal(L, axis1=-2, axis2=-1) ** 2, -1), rtol=1e-12
    )
    np.testing.assert_allclose(nest(la.cho_solve)(L, B), np.linalg.solve(A, B), atol=1e-12)
    np.testing.assert_allclose(
        nest(la.solve_lower)(L, b), np.linalg.solve(L, b[..., None])[..., 0], atol=1e-12
    )
    Lt = np.swapaxes(L, -1, -2)
    np.testing.assert_allclose(nest(la.solve_upper_t)(L, B), np.linalg.solve(Lt, B), atol=1e-12)
    np.testing.assert_allclose(nest(la.solve)(G, B), np.linalg.solve(G, B), atol=1e-11)
    np.testing.assert_allclose(nest(la.gauss_solve)(G, B), np.linalg.solve(G, B), atol=1e-11)
    if n <= 10:  # small_solve: LAPACK on one problem, gauss_solve (no LAPACK) under vmap
        np.testing.assert_allclose(nest(la.small_solve)(G, B), np.linalg.solve(G, B), atol=1e-11)
        assert not lapack_calls(nest(la.small_solve), G, B)
        single = (G.reshape(-1, n, n)[0], B.reshape(-1, n, 3)[0])
        assert [c[0] for c in lapack_calls(la.small_solve, *single)] == ["getrf", "trsm", "trsm"]
    for f, args in [
        (la.cholesky, (A,)),
        (la.cho_solve, (L, B)),
        (la.solve_lower, (L, b)),
        (la.solve, (G, B)),
    ]:
        calls = lapack_calls(nest(f), *args)
        assert calls, f
        for name, batch, cost in calls:
            assert batch == 1 or batch * cost < 200_000, (f.__name__, name, batch, cost)


def test_not_positive_definite_is_flagged():
    A = np.diag([1.0, -1.0, 2.0])
    L, min_pivot = la.cholesky(A)
    assert not np.all(np.isfinite(L)) and min_pivot == -np.inf
    _, mps = jax.vmap(la.cholesky)(np.stack([A, np.eye(3)]))
    assert mps[0] == -np.inf and mps[1] == 1.0


_expm_batch = jax.jit(jax.vmap(la.expm))  # one program for every scale (same shapes)


@pytest.mark.parametrize("scale", [1e-3, 0.3, 1.0, 4.0, 40.0, 400.0])
def test_expm_is_scipys(scale):
    """Paterson–Stockmeyer Taylor with scaling and squaring vs SciPy's Padé expm, random
    13 × 13 matrices (the MPC's augmented ZOH size) over the norms its linearisations
    reach (‖A T_s‖₁ ~ 1.5 standing, up to ~10³ in falling states)."""
    rng = np.random.default_rng(int(scale * 1000))
    A = rng.standard_normal((20, 13, 13)) * scale / np.sqrt(13)
    E = np.asarray(_expm_batch(A))
    for Ei, Ai in zip(E, A):
        ref = scipy.linalg.expm(Ai)
        assert np.max(np.abs(Ei - ref)) / np.max(np.abs(ref)) < 1e-12 * max(1.0, scale)
