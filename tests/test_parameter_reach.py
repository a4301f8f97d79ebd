"""Every declared parameter reaches its kernels (issue 29): for every registered scenario,
a change of one parameter, the others at a tiny base configuration, changes the
scenario's metrics or its recorded trace, unless the parameter's declaration says
where it acts (``Param.acts_with``: the check then runs in that setting) or that it
changes nothing (``Param.inert``, with its reason).

Cost (the compiles are nearly all of it): each configuration runs alone (unbatched, so
that batch layout cannot fake a change), and every configuration with the same static
sizes runs one compiled program: a setting's traced changes run with the sizes that fit
them all (as one sweep batch of them would; a change that keeps the base's sizes is
preferred, so that the base's program serves them, a static check's base and, often,
another setting's base); a static change compiles its own. The MPC's static tuning is
checked on the traced program (:data:`PROGRAM_ONLY`). A record program compiles only
for a setting where some change leaves the metrics alike, so :data:`PERTURB` prefers
changes the metrics see. ~20 programs of the four-link scenarios, ~40 of the cart ones.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from zmpjax.params import Param, param
from zmpjax.scenarios import MODULES, Scenario, get_scenario
from zmpjax.sweep.plan import freeze

pytestmark = pytest.mark.slow


@pytest.fixture(autouse=True)
def _unoptimised_programs():
    """XLA's optimisations off while this module compiles (its own programs, kept apart
    from the engine's cache): the check compares runs of programs compiled alike, its
    runs take ~1 % of its time and its compiles the rest, ~27 % shorter unoptimised
    (4.1 -> 2.9 CPU-s a robustness program, 10.2 -> 7.7 an MPC one)."""
    before = jax.config.read("jax_disable_most_optimizations")
    jax.config.update("jax_disable_most_optimizations", True)
    yield
    jax.config.update("jax_disable_most_optimizations", before)


_WALK = dict(
    n_steps=1,
    step_time=0.6,
    accel_step_time=0.8,
    stop_step_time=0.8,
    settle_time=0.6,
    impulse_every=0.3,
)
_ROBUST = dict(_WALK, sim_substeps=1, impulse_every=0.8)
# tiny base configurations: short walks and runs, every parameter still in play
BASE: dict[str, dict[str, Any]] = {
    "cart_walking": _WALK,
    "cart_frontal": _WALK,
    "cart_walking_3d": _WALK,
    "cart_walking_robustness": _ROBUST,
    "cart_frontal_robustness": _ROBUST,
    "cart_walking_3d_robustness": _ROBUST,
    # off the foot centre (where the region and symmetric LQR basins differ), the record's
    # run started off the reference, near the LQR basin's edge
    "cart_single_support": dict(sim_time=0.5, x0=0.02, e_init=0.03, v_init=0.1),
    # a push the MFC holds (so that the verdict's joint tolerance can flip it), 0.3 s
    "four_link_impulse": dict(sim_time=0.3, impulse=5.0),
    # a fine bisection (16 rounds), so that any change moving the boundary is seen; a tight
    # joint tolerance at y_c 0.85 m: the largest push ATR holds then depends on its PD gains
    # and their saturation (with 0.5 rad it is set by the ZMP-limit phase alone)
    "four_link_max_impulse": dict(
        sim_time=0.3, impulse_max=64.0, resolution=0.001, com_height=0.85, joint_tolerance=0.05
    ),
    # started off the reference pose, moving: still away from it at the end
    "four_link_basin": dict(sim_time=0.3, x0=0.1, v0=0.2),
    "four_link_tracking": dict(sim_time=1.0, step_at=0.5),
}
# what a setting of Param.acts_with needs besides, to be a valid configuration or one where
# the parameters of that setting act: (setting item) -> overrides, in every scenario, or
# (scenario, setting item) -> overrides in that one
NEEDS: dict[Any, dict[str, Any]] = {
    # one QP per generator sample: a coarse generator grid (as sweeps/quick/predictive_*)
    ("generator", "predictive_constrained"): dict(preview_T=0.05, sim_substeps=10),
    ("generator", "linear_mpc"): dict(preview_T=0.05, sim_substeps=10),
    # ATR acts once MFC's ankle torque would put the ZMP outside the RoT; the MPC's ZMP
    # margin once its ZMP bound is active: pushes beyond what MFC holds
    # (at y_c 0.85 m and 20 kg m/s its PD and the PD's saturation act within 0.3 s)
    ("four_link_impulse", ("controller", "atr")): dict(impulse=20.0, com_height=0.85),
    ("four_link_impulse", ("controller", "mpc")): dict(impulse=30.0),
    # the QP's unconstrained-first shortcut acts where no bound is active: a small push
    ("four_link_impulse", ("mpc_qp_backend", "qpax")): dict(impulse=5.0),
}
# static parameters whose change is checked on the traced program (it must differ) rather
# than on the outputs: the MPC's static tuning (horizon N, T_s, the held linearisation, the
# QP backend and its shortcut), read by the one MPC kernel that every four-link scenario
# builds (sim.four_link.make_controller); that the kernel acts on each is tested there:
# tests/test_mpc.py (the QP's sizes follow N and T_s, relinearise_every holds the
# linearisation), tests/test_qp.py (the backends), the shortcut below. Their output checks
# cost five MPC compiles (~8 CPU-s each) per scenario, 160 CPU-s of the ~200 the test has
MPC_STATIC = {"mpc_horizon", "mpc_ts", "mpc_relinearise_every", "mpc_qp_backend", "mpc_qp_shortcut"}
PROGRAM_ONLY = {name: MPC_STATIC for name in MODULES if name.startswith("four_link")}
# the cart push tests' stabiliser (static ``controller``): one more program per scenario;
# that the stabiliser changes the outputs is tested in tests/test_stabiliser_axis.py (LQR's
# robustness below its closed-form bound, the combined controller's above it)
PROGRAM_ONLY.update(
    {
        name: {"controller"}
        for name in MODULES
        if name.startswith("cart_") and name != "cart_single_support"
    }
)
# a parameter checked from another base than its setting's: (scenario, name) -> overrides
BASE_FOR: dict[tuple[str, str], dict[str, Any]] = {
    # ATR holds the ZMP inside the RoT by construction: the tolerance acts on MFC's exits
    ("four_link_max_impulse", "zmp_tolerance"): dict(controller="mfc"),
    # the verdict's threshold acts on a stable run: a small ZMP step (at the base's 6 cm the
    # planned ZMP, with the step 0.5 s ahead from t = 0, leaves the RoT)
    ("four_link_tracking", "joint_tolerance"): dict(zmp_end=0.05),
}
# changes (the first valid one is used) that the metrics can see where the generic ones
# (below) land on a flat spot
PERTURB: dict[str, list[Any]] = {
    "joint_tolerance": [1e-4],  # a verdict threshold: tight enough to flip the verdict
    "mpc_qp_backend": ["qpax"],  # 'native' builds a C library
    # bounds tight enough for the QP to meet them (RoT ±0.105 m sagittal, ±0.05 frontal)
    "zmp_bound_margin": [0.09, 0.049],
    # the robustness search's stopping tolerances: finer than the base's, so that the search
    # goes on (its resolution is the finer of rel_tol x the value and tol: a coarser rel_tol
    # changes nothing where the value exceeds tol / rel_tol, 0.4 at the defaults)
    "robustness_tol": [0.05],
    "robustness_rel_tol": [0.0005],
    # the four-link controllers: MPC differs from MFC at any push (ATR from MFC only at one
    # MFC cannot hold)
    "controller": ["mpc"],
    # the bisection's rounds (its resolution acts through them): 16 -> 14
    ("four_link_max_impulse", "resolution"): [0.004],
    ("four_link_max_impulse", "sim_dt"): [0.002],
    # the simulation step: the robustness found at 1/2 the step equals the base's (the search's
    # resolution), at 1/3 it does not (saves two record-mode compiles)
    **{(n, "sim_substeps"): [3] for n in ("cart_walking_robustness", "cart_frontal_robustness")},
    # MFC tracks its moving reference to ~1e-6 rad: a tolerance below that flips the verdict
    ("four_link_tracking", "joint_tolerance"): [1e-8],
    # changes the frontal robustness sees (x1.5 of lqr_Q_vel and preview_Qe, x0.6 of
    # settle_time and min_step_time do not: only the record did), so that these scenarios
    # compile no record program (5-8 CPU-s each, a third of a robustness test's compiles)
    **{
        (n, k): v
        for n in ("cart_frontal_robustness", "cart_walking_3d_robustness")
        for k, v in (("lqr_Q_vel", [0.1]), ("settle_time", [0.2]), ("preview_Qe", [1000.0]))
    },
    ("cart_frontal_robustness", "min_step_time"): [0.2],
}


def _candidates(scenario: Scenario, p: Param, v: Any) -> list[Any]:
    """Values to try for a one-parameter change from v (the first valid one is used)."""
    first = PERTURB.get((scenario.name, p.name), PERTURB.get(p.name, []))
    first = [c for c in first if c != v]
    if p.kind == "bool":
        return [*first, not bool(v)]
    if p.kind == "category":
        choices = list(p.choices or ())
        i = choices.index(v)
        return first + choices[i + 1 :] + choices[:i]
    if p.kind == "int":
        return [*first, v + 1, v - 1, -v]
    if v == 0:
        return [*first, 0.01, -0.01]
    return [*first, v * 1.5, v * 0.6, v * 2.0, v * 0.5, v * 1.1, v * 0.9]


def _valid(scenario: Scenario, cols: dict[str, Any]) -> bool:
    try:
        full = scenario.columns(cols, n=1)
        scenario.static_sizes(full)
    except ValueError:
        return False
    return True


def _setting(p: Param) -> tuple[tuple[str, Any], ...]:
    return tuple(sorted(p.acts_with))


def _group(scenario: Scenario, p: Param) -> tuple:
    """(setting, the base's overrides for p, :data:`BASE_FOR`): parameters checked together."""
    return _setting(p), tuple(sorted(BASE_FOR.get((scenario.name, p.name), {}).items()))


def _offered(scenario: Scenario, setting: tuple[tuple[str, Any], ...]) -> bool:
    """Whether the scenario allows every value of ``setting`` (the four-link basin and
    tracking offer no ATR, whose gains come with the controller group)."""
    for name, value in setting:
        p = scenario.param(name)
        if p.kind == "category" and value not in (p.choices or ()):
            return False
    return True


def _differs(a: Any, b: Any) -> bool:
    """Whether two outputs differ: in structure, shape or any value (NaN equal to NaN)."""
    if jax.tree.structure(a) != jax.tree.structure(b):
        return True
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b)):
        x, y = np.asarray(x), np.asarray(y)
        if x.shape != y.shape or not np.array_equal(x, y, equal_nan=x.dtype.kind in "fc"):
            return True
    return False


def _static(scenario: Scenario, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The static sizes fitting every row (as a sweep batch of these rows would have)."""
    stacked = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    return scenario.static_sizes(scenario.columns(stacked, n=len(rows)))


# the check's own compiled programs (one configuration, unbatched): apart from the engine's
# cache, keyed by the static sizes, so that every configuration with the same sizes (the
# rows of a setting, a static check's base, another setting's base) runs one compile
_PROGRAMS: dict[Any, Any] = {}


@pytest.fixture(autouse=True, scope="module")
def _release_programs():
    """The compiled programs above let go when the module ends: a Compiled object keeps
    its executable (and its memory maps) alive past ``jax.clear_caches()``, so the worker
    kept ~37,000 maps after this file and conftest's guard (60 % of vm.max_map_count)
    failed every later file of that worker in the .ci/run of 2026-12-25."""
    yield
    _PROGRAMS.clear()


def _outputs(
    scenario: Scenario, row: dict[str, Any], static: dict[str, Any], record: bool
) -> dict[str, Any]:
    """The metrics (or with ``record`` the recorded arrays) of one configuration ``row`` run
    with the static sizes ``static``."""
    cols = scenario.columns(row, n=1)
    params = scenario.make_params({k: v[0] for k, v in cols.items()}, static)
    key = (scenario.name, record, freeze(static))
    if key not in _PROGRAMS:
        fn = scenario.record if record else scenario.run
        _PROGRAMS[key] = jax.jit(fn).lower(params).compile()
    return jax.tree.map(np.asarray, _PROGRAMS[key](params))


def _same(scenario: Scenario, a: tuple, b: tuple) -> bool:
    """Whether configurations a and b, each (row, static sizes), give the same metrics and
    (with a record mode) the same recorded arrays."""
    if _differs(*(_outputs(scenario, *x, False) for x in (a, b))):
        return False
    if scenario.record is None:
        return True
    return not _differs(*(_outputs(scenario, *x, True) for x in (a, b)))


def _change(scenario: Scenario, p: Param, start: dict[str, Any], static: dict) -> Any:
    """The first valid change of p from ``start`` (None if none), preferring one that keeps
    the static sizes ``static`` (it then runs in the base's compiled program)."""
    first = None
    for c in _candidates(scenario, p, start[p.name]):
        if not _valid(scenario, {**start, p.name: c}):
            continue
        if p.static or _static(scenario, [start, {**start, p.name: c}]) == static:
            return c
        first = c if first is None else first
    return first


_TRACES: dict[Any, str] = {}


def _program(scenario: Scenario, row: dict[str, Any], static: dict[str, Any]) -> str:
    """The traced program (jaxpr) of one configuration's metrics, as text (a setting's base
    traced once)."""
    key = (scenario.name, freeze(static), tuple(sorted((k, str(v)) for k, v in row.items())))
    if key not in _TRACES:
        cols = scenario.columns(row, n=1)
        params = scenario.make_params({k: v[0] for k, v in cols.items()}, static)
        _TRACES[key] = str(jax.make_jaxpr(scenario.run)(params))
    return _TRACES[key]


def unreached(scenario: Scenario, base: dict[str, Any]) -> dict[str, str]:
    """The parameters of ``scenario`` whose change leaves every metric and (with a record
    mode) every recorded array unchanged: name -> what was tried. ``base``: overrides
    of the defaults for the base configuration.

    Per setting (the ``acts_with`` of a group of parameters): every traced change runs
    with the static sizes that fit the base and all changes together (as one sweep batch
    of them would: a parameter that only sizes the batch, such as a run length the
    loop ignores, is found); a static change runs with the sizes of the base with that
    value, against the base at its own sizes. Each configuration runs alone (unbatched,
    so batch layout cannot fake a change), one compile per distinct static sizes."""
    out: dict[str, str] = {}
    params = [p for p in scenario.params if not p.inert]
    for setting, extra in sorted({_group(scenario, p) for p in params}):
        if not _offered(scenario, setting):
            continue  # the declaration says where it acts, and this scenario offers no such run
        needs = {}
        for item in setting:
            needs.update(NEEDS.get(item, {}), **NEEDS.get((scenario.name, item), {}))
        start = {**scenario.defaults(), **base, **needs, **dict(setting), **dict(extra)}
        static0 = _static(scenario, [start])
        changes = []
        for p in (p for p in params if _group(scenario, p) == (setting, extra)):
            value = _change(scenario, p, start, static0)
            if value is None:
                out[p.name] = f"no valid change from {start[p.name]!r}"
            else:
                changes.append((p, value))
        traced = [(p, {**start, p.name: v}) for p, v in changes if not p.static]
        fit = _static(scenario, [start] + [row for _, row in traced])
        for p, row in traced:
            if _same(scenario, (start, fit), (row, fit)):
                out[p.name] = f"{start[p.name]!r} -> {row[p.name]!r} in setting {dict(setting)}"
        for p, v in ((p, v) for p, v in changes if p.static):
            row = {**start, p.name: v}
            a, b = (start, static0), (row, _static(scenario, [row]))
            if p.name in PROGRAM_ONLY.get(scenario.name, ()):
                if _program(scenario, *a) == _program(scenario, *b):
                    out[p.name] = f"{start[p.name]!r} -> {v!r} (static) leaves the program"
            elif _same(scenario, a, b):
                out[p.name] = f"{start[p.name]!r} -> {v!r} (static) in setting {dict(setting)}"
    return out


@pytest.mark.parametrize("name", sorted(MODULES))
def test_every_parameter_reaches_the_scenario(name):
    scenario = get_scenario(name)
    assert set(BASE) == set(MODULES), "a registered scenario without a tiny base here"
    missing = unreached(scenario, BASE[name])
    assert not missing, f"{name}: parameters that change nothing: {missing}"


def test_the_reach_check_reports_a_planted_unused_parameter(monkeypatch):
    """A throwaway scenario with parameters its kernel never reads: the check names them
    (and only them), a traced one on its outputs, a static one on its outputs and on its
    program (:data:`PROGRAM_ONLY`); declared inert, a parameter is not checked."""

    @jax.tree_util.register_dataclass
    @dataclasses.dataclass(frozen=True)
    class Planted:
        gain: Any = param(2.0, "", "used", low=0.0)
        unused: Any = param(1.0, "", "declared, never read", low=0.0)
        quiet: Any = param(1.0, "", "declared inert", low=0.0, inert="test: by declaration")
        steps: int = param(3, "", "static, used", low=1, high=10, static=True)
        spare: int = param(3, "", "static, never read", low=1, high=10, static=True)
        size: int = param(
            3, "", "static, used, checked on the program", low=1, high=10, static=True
        )
        slack: int = param(3, "", "static, never read, on the program", low=1, high=10, static=True)

    def run(p):
        return {"y": p.gain * p.steps + jnp.sum(jnp.ones(p.size))}

    def static(cols):
        return {k: int(np.max(cols[k])) for k in ("steps", "spare", "size", "slack")}

    planted = Scenario.from_params(
        Planted,
        static,
        name="planted_unused",
        doc="reach-check test",
        metrics={"y": "float"},
        run=run,
    )
    monkeypatch.setitem(PROGRAM_ONLY, "planted_unused", {"size", "slack"})
    assert set(unreached(planted, {})) == {"unused", "spare", "slack"}


def test_the_qp_shortcut_changes_the_solution():
    """The MPC's qp_shortcut, checked on the program in the scenarios (PROGRAM_ONLY), changes
    the QP's output (the other static MPC fields' effects: tests/test_mpc.py, test_qp.py):
    with no bound active the shortcut returns the unconstrained minimiser -P^-1 q
    directly, no interior-point iterations, the qpax solver a point near it."""
    from zmpjax.control import qp

    P = jnp.array([[4.0, 1.0], [1.0, 3.0]])
    q = jnp.array([1.0, -2.0])
    G, h = jnp.eye(2), jnp.array([10.0, 10.0])  # far from the minimiser: inactive
    # jitted: run eagerly, the solver's ops compiled one by one (80 compiles, ~14 CPU-s)
    solve = jax.jit(qp.solve, static_argnames=("backend", "unconstrained_first"))
    short = solve(P, q, G, h, backend="qpax", unconstrained_first=True)
    full = solve(P, q, G, h, backend="qpax")
    x_u = np.linalg.solve(np.asarray(P), -np.asarray(q))
    np.testing.assert_allclose(short.x, x_u, rtol=1e-14)
    assert int(short.iterations) == 0 and int(full.iterations) > 0
    np.testing.assert_allclose(full.x, x_u, atol=1e-5)
    assert not np.array_equal(np.asarray(short.x), np.asarray(full.x))
