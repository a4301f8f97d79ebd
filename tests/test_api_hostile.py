"""The public functions of ``zmpjax`` under hostile arguments (issue 31; the table of every
public name: ``tests/test_api_validation_all.py``): one argument at a time replaced by a
value it may not take (not a number, NaN/±inf, zero or negative where it must be
positive, another shape, an integer argument as a float, a value out of its declared
range, a params object with a field out of range or a static size that does not fit).
Each call raises ValueError/TypeError in one line naming the function and the argument.
The valid values: ``tests/test_api_validation_all.py`` and, for the functions of item 7,
``tests/test_api_validation.py``.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import zmpjax as zj
from zmpjax.gait.timing import GaitTiming, SagittalGait
from zmpjax.models.cart_table import CartModel, Foot

fl = zj.four_link
P = fl.DEFAULT
SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


def raises_naming(call, *names):
    """The call raises ValueError/TypeError with a one-line message naming all of names."""
    with pytest.raises((ValueError, TypeError)) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg and len(msg) < 400, msg
    assert all(n in msg for n in names), (names, msg)
    return msg


# ----------------------------------------------------------------------------- zmpjax.*
NOT_NUMBERS = [None, "0.8", b"1", {"a": 1}, True, 1 + 2j, [0.5, 0.6], object()]
NON_FINITE = [math.nan, math.inf, -math.inf]
A3 = np.array([[1.0, 0.1, 0.0], [0.0, 1.0, 0.1], [0.0, 0.0, 1.0]])
B3 = np.array([[0.0], [0.0], [0.1]])
TIMING = GaitTiming()
GAIT = dict(
    step_time=TIMING.step_time,
    double_support=TIMING.double_support,
    n_steps=TIMING.n_steps,
    accel_step_time=TIMING.accel_step_time,
    accel_double_support=TIMING.accel_double_support,
    stop_step_time=TIMING.stop_step_time,
    stop_double_support=TIMING.stop_double_support,
    settle_time=TIMING.settle_time,
    region=TIMING.zmp_limit_region,
    step_size=SagittalGait().step_size,
    rot_half_width=Foot().rot_half_width(CartModel().safety_margin),
)
KP, KD, M, G = 1000.0, 419.6, 88.02, 9.81
FINITE, POSITIVE, NONNEG = "finite", "positive", "nonneg"
NUMBER_BAD = {
    FINITE: NOT_NUMBERS + NON_FINITE,
    POSITIVE: [*NOT_NUMBERS, *NON_FINITE, 0.0, -0.0, -1.0, -1e-300],
    NONNEG: [*NOT_NUMBERS, *NON_FINITE, -1.0, -1e-300],
}
COUNT_BAD = [0, -1, 2.5, True, None, "8", np.float64(8.0)]


@functools.cache
def _single_support_params():
    from zmpjax.scenarios import cart_single_support as css

    cols = css.SCENARIO.columns(dict(sim_time=0.5, sim_dt=0.005, x0=0.02), n=1)
    return dataclasses.replace(
        css.SCENARIO.make_params({k: v[0] for k, v in cols.items()}), n_kicks=9
    )


@functools.cache
def _bad_single_support():
    p = _single_support_params()
    m = p.model
    return [
        None,
        {},
        "cart",
        dataclasses.replace(p, x0=np.float64(0.5)),  # outside the RoT
        dataclasses.replace(p, sim_dt=np.float64(math.nan)),
        dataclasses.replace(p, n_samples=10),
        dataclasses.replace(p, rounds=0),
        dataclasses.replace(p, n_kicks=1),
        dataclasses.replace(p, model=dataclasses.replace(m, com_height=np.float64(-1.0))),
        dataclasses.replace(p, model=dataclasses.replace(m, mass=np.zeros(2))),
    ]


# function -> (valid keyword arguments, {argument: its hostile values (none of them allowed)})
HOSTILE = {
    "dare": (
        dict(A=A3, B=B3, Q=np.eye(3), R=1.0),
        dict(
            A=[None, "A", A3.tolist(), A3[:2], np.full((3, 3), math.nan), A3.astype(complex)],
            B=[None, B3[:2], np.full((3, 1), math.inf), B3.astype(bool)],
            Q=[None, -np.eye(3), np.triu(np.ones((3, 3))), np.eye(2), np.full((3, 3), math.nan)],
            R=NUMBER_BAD[POSITIVE] + [np.eye(2), -np.eye(1)],
            n_doublings=COUNT_BAD,
            tol=[0.0, -1.0, math.nan, "1e-9"],
            solve=[None, 1.0],
        ),
    ),
    "walking_pattern": (
        dict(dt=0.01, n_samples=600, max_steps=4, **GAIT),
        dict(
            dt=NUMBER_BAD[POSITIVE],
            n_samples=[c for c in COUNT_BAD if c is not None],  # None: the whole pattern
            max_steps=[-1, 2.5, True, 1],  # 1 < n_steps = 4
            step_time=[*NUMBER_BAD[FINITE], 0.0, 20.0],
            double_support=[*NUMBER_BAD[FINITE], 0.0, 1.0],
            n_steps=[*NUMBER_BAD[FINITE], 2.5, -1, 51],
            accel_step_time=[*NUMBER_BAD[FINITE], -1.0, 21.0],
            accel_double_support=[*NUMBER_BAD[FINITE], 0.0, 1.5],
            stop_step_time=[*NUMBER_BAD[FINITE], -0.5],
            stop_double_support=[*NUMBER_BAD[FINITE], -0.1],
            settle_time=[*NUMBER_BAD[FINITE], -1.0, 31.0],
            step_size=[*NUMBER_BAD[FINITE], 1.5, -2.0],
            rot_half_width=NUMBER_BAD[POSITIVE],
            region=["x", "Support", 3, -1, 1.5, None, True],
        ),
    ),
    "in_lqr_basin_explicit": (
        dict(e=0.01, e_dot=0.0, com_height=0.8, xi_lim=0.105, mass=M, gravity=G, Kp=KP, Kd=KD),
        dict(
            e=NUMBER_BAD[FINITE],
            e_dot=NUMBER_BAD[FINITE],
            com_height=NUMBER_BAD[POSITIVE],
            xi_lim=NUMBER_BAD[NONNEG],
            mass=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
            Kp=NUMBER_BAD[POSITIVE],
            Kd=[*NUMBER_BAD[POSITIVE], 5000.0],  # over-damped: the construction fails
        ),
    ),
    "cart_single_support": (None, dict(params=None)),  # its params: _bad_single_support
    "load": (dict(path="."), dict(path=[None, 5, 1.5, b"/tmp", ["/tmp"], ""])),
    "get_scenario": (
        dict(name="cart_walking"),
        dict(name=[None, 5, b"cart_walking", ["cart_walking"], 1.5]),
    ),
    "preview_gains": (
        dict(com_height=0.8, T=0.005, Qe=1.0, Qx=0.0, R=1e-6, n_preview=8, gravity=G),
        dict(
            com_height=NUMBER_BAD[POSITIVE],
            T=NUMBER_BAD[POSITIVE],
            Qe=NUMBER_BAD[POSITIVE],
            Qx=NUMBER_BAD[NONNEG],
            R=NUMBER_BAD[POSITIVE],
            n_preview=COUNT_BAD,
            gravity=NUMBER_BAD[POSITIVE],
        ),
    ),
    "preview_reference": (
        None,  # needs gains: _preview_reference_kwargs
        dict(
            gains=[None, (1.0, 2.0), {}],
            p_ref=[None, [0.0] * 5, np.zeros((3, 3)), np.zeros(0), np.array([0.0, math.nan])],
            com_height=NUMBER_BAD[POSITIVE],
            T=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
        ),
    ),
    "lqr_gains": (
        dict(mass=M, Q=(1.0, 1e-5), R=1e-6),
        dict(
            mass=NUMBER_BAD[POSITIVE],
            Q=[None, 1.0, (1.0,), (1.0, 2.0, 3.0), "Q"],
            R=NUMBER_BAD[POSITIVE],
        ),
    ),
    "lqr_zmp_peak": (
        dict(e=0.02, e_dot=-0.1, com_height=0.8, mass=M, Kp=KP, Kd=KD, gravity=G),
        dict(
            e=NUMBER_BAD[FINITE],
            e_dot=NUMBER_BAD[FINITE],
            com_height=NUMBER_BAD[POSITIVE],
            mass=NUMBER_BAD[POSITIVE],
            Kp=NUMBER_BAD[POSITIVE],
            Kd=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
        ),
    ),
    "in_lqr_basin": (
        dict(e=0.02, e_dot=-0.1, com_height=0.8, xi_lim=0.105, mass=M, Kp=KP, Kd=KD, gravity=G),
        dict(xi_lim=NUMBER_BAD[NONNEG], e=NUMBER_BAD[FINITE], Kd=NUMBER_BAD[POSITIVE]),
    ),
    "capture_point": (
        dict(x=0.01, x_dot=0.1, com_height=0.8, gravity=G),
        dict(
            x=NUMBER_BAD[FINITE],
            x_dot=NUMBER_BAD[FINITE],
            com_height=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
        ),
    ),
    "in_zmp_limit_basin": (
        dict(x=0.01, x_dot=0.1, com_height=0.8, xi_neg=-0.105, xi_pos=0.105, gravity=G),
        dict(
            x=NUMBER_BAD[FINITE],
            xi_neg=NUMBER_BAD[FINITE],
            xi_pos=NUMBER_BAD[FINITE],
            com_height=NUMBER_BAD[POSITIVE],
        ),
    ),
    "max_single_support_impulse": (
        dict(com_height=0.8, xi_neg=-0.105, xi_pos=0.105, mass=M, gravity=G, x0=0.0),
        dict(
            com_height=NUMBER_BAD[POSITIVE],
            mass=NUMBER_BAD[POSITIVE],
            gravity=NUMBER_BAD[POSITIVE],
            xi_neg=NUMBER_BAD[FINITE],
            x0=[*NUMBER_BAD[FINITE], 0.5],  # outside the RoT
        ),
    ),
    "cart_walking_params": (
        dict(),
        dict(
            com_height=[*NUMBER_BAD[FINITE], 0.1, 3.0],
            n_steps=[*NUMBER_BAD[FINITE], 2.5, -1],
            impulse_scale=NUMBER_BAD[FINITE],
        ),
    ),
    "cart_walking": (None, dict(params=[None, {}, {"foot": 1}, 0.8, "cart"])),
    "four_link.reference_pose": (
        dict(com_height=0.7, params=P),
        dict(com_height=[*NUMBER_BAD[POSITIVE], 2.0], params=[None, {}], com_x=NUMBER_BAD[FINITE]),
    ),
}


def _function(name):
    return getattr(fl, name.split(".")[1]) if name.startswith("four_link.") else getattr(zj, name)


@functools.cache
def _gains():
    return zj.preview_gains(0.8, 0.005, 1.0, 0.0, 1e-6, 8, G)


@settings(max_examples=250, **SETTINGS)
@given(data=st.data(), name=st.sampled_from(sorted(HOSTILE)))
def test_hostile_everywhere(data, name):
    """One argument replaced by a value it may not take: one line naming the function and
    the argument (dare's solve failures and the RoT's order name what failed)."""
    valid, bad = HOSTILE[name]
    arg = data.draw(st.sampled_from(sorted(bad)))
    if name == "cart_single_support":
        value = data.draw(st.sampled_from(range(len(_bad_single_support()))))
        value = _bad_single_support()[value]
        valid = {}
    else:
        value = data.draw(st.sampled_from(bad[arg]))
    if name == "preview_reference":
        valid = dict(
            gains=_gains(),
            p_ref=np.zeros(50),
            com_height=0.8,
            T=0.005,
            gravity=G,
        )
    elif name == "cart_walking":
        valid = {}
    call = lambda: _function(name)(**{**valid, arg: value})  # noqa: E731
    # cart_walking_params's messages name the scenario's column (cart_walking.com_height)
    where = {"cart_walking_params": "cart_walking"}.get(name, name.split(".")[-1])
    names = {"Q": "Q", "xi_neg": "xi_", "xi_pos": "xi_", "x0": "x0"}.get(arg, arg)
    with pytest.raises((ValueError, TypeError)) as info:
        call()
    msg = str(info.value)
    assert "\n" not in msg and len(msg) < 400, msg
    assert where in msg, msg
    if name == "cart_single_support":
        return  # the field it names: test_cart_single_support_checks_its_fields
    assert names in msg or (name == "dare" and "no stabilising solution" in msg), msg


def test_cart_single_support_checks_its_fields():
    names = [
        None,
        None,
        None,
        "x0",
        "sim_dt",
        "n_samples",
        "rounds",
        "n_kicks",
        "com_height",
        "mass",
    ]
    for bad, field in zip(_bad_single_support(), names, strict=True):
        msg = raises_naming(lambda b=bad: zj.cart_single_support(b), "cart_single_support")
        assert field is None or field in msg, msg
