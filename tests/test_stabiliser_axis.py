"""The stabiliser as a sweep axis of the walking push test (issue 28 point 4).

One tiny robustness sweep (one short walk, 5 ms step, 1 % resolution) with the axis
``controller: [combined, lqr]``, and the same walk without the axis; a dataset written
before the column existed resumes into the same rows, and is refused with another
stabiliser.

The LQR bound (thesis §2.2.1, eq. 2.5, 2.8): under LQR tracking alone a velocity kick
Δv at a sample moves that sample's ZMP x − z_c F/(m g) by z_c K_d Δv / (m g) at once
(F jumps by −K_d Δv; the kick comes before the controller acts,
:func:`zmpjax.sim.cart.rollout`). In single support the two signs' room, upper − p and
p − lower, add up to the RoT width 2r, so one of them is ≤ r: a slot there survives
both signs only if Δv ≤ r m g / (z_c K_d). In units of the worst single-support push
P = m ω r (eq. 2.25; Δv = a ω r) that is a ≤ m ω / K_d (0.735 for Table 2.1's gains,
K_d of eq. 2.9 in closed form), whatever the walk, so LQR's robustness cannot exceed
it; the combined controller's ZMP-limit force (eq. 2.18) is not bound by it.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest

from zmpjax.config import DEFAULT_CART_CONFIG, ConfigError, load_config
from zmpjax.sweep import storage
from zmpjax.sweep.engine import run_sweep
from zmpjax.sweep.schema import load_sweep

FIXED = dict(
    n_steps=1, accel_step_time=1.5, stop_step_time=1.5, settle_time=1.5, impulse_every=0.1,
    preview_T=0.05, sim_substeps=10, robustness_tol=0.01, robustness_rel_tol=0.01,
    com_height=0.8, step_size=0.3, step_time=1.0, generator="preview",  # columns (bounds, report)
)  # fmt: skip


def _sweep(folder, name, grid, fixed=FIXED):
    path = folder / f"{name}.yaml"
    lines = [
        f"name: {name}",
        "scenario: cart_walking_robustness",
        f"config: {DEFAULT_CART_CONFIG}",
        "fixed: " + json.dumps(fixed),
        "grid: " + json.dumps(grid),
        "chunk: 1",
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def _lqr_bound() -> float:
    """m ω / K_d (module docstring), K_d of eq. 2.9 in closed form from the config."""
    c = load_config(DEFAULT_CART_CONFIG)
    m, g, z = c["mass"], c["gravity"], c["com_height"]
    q_x, q_v, r = c["lqr_Q_pos"], c["lqr_Q_vel"], c["lqr_R"]
    k_d = math.sqrt((q_v + 2 * m * math.sqrt(q_x * r)) / r)
    return m * math.sqrt(g / z) / k_d


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    root = tmp_path_factory.mktemp("stabiliser_axis")
    axis = _sweep(
        root,
        "axis",
        {"controller": {"values": ["combined", "lqr"]}},
        {**FIXED, "double_support": 0.5},
    )
    plain = _sweep(root, "plain", {"double_support": {"values": [0.5, 0.6]}})
    return root, run_sweep(axis, root / "axis_ds"), run_sweep(plain, root / "plain_ds"), plain


@pytest.mark.slow
def test_each_stabiliser_is_a_row_and_lqr_stays_below_its_bound(datasets):
    _, axis, plain, _ = datasets
    df = storage.load(axis)
    assert list(df.controller.astype(str)) == ["combined", "lqr"]
    rob = dict(zip(df.controller.astype(str), df.robustness.astype(float)))
    bound = _lqr_bound()
    assert bound == pytest.approx(0.7346, abs=2e-4)  # Table 2.1: m 88.02 kg, K_d 419.6 N s/m
    assert 0 < rob["lqr"] <= bound + 0.01  # + the search's resolution (1 %)
    # the gait is inside Table 2.2's box (thesis §2.5: it takes 0.99 P under the combined
    # controller at 5 ms; this short walk at 1 % resolution measured 0.984)
    assert rob["combined"] >= 0.9 > bound + 0.01 >= rob["lqr"]
    # the default's row is the walk's without the axis, bit for bit (f_DS 0.5 is the config's)
    base = storage.load(plain)
    assert "controller" not in base.columns  # not swept, not fixed: a constant, no column
    same = base[base.double_support == 0.5].drop(columns=["config_id"])
    mine = df[df.controller.astype(str) == "combined"].drop(columns=["config_id", "controller"])
    assert sorted(same.columns) == sorted(mine.columns)
    pd.testing.assert_frame_equal(
        same.reset_index(drop=True),
        mine[same.columns].reset_index(drop=True),
        check_exact=True,
        check_dtype=False,  # double_support: swept there (float), fixed here
        check_categorical=False,
    )
    # the report part's table per generator × stabiliser, against the rows
    from zmpjax.analysis.report.generator_comparison import stabiliser_table, thesis_rows

    t = stabiliser_table(df, 0.9)
    assert list(t.index) == [("preview", "combined"), ("preview", "lqr")]
    for c in ("combined", "lqr"):
        assert t.loc[("preview", c), "least robustness"] == round(rob[c], 4)
        assert t.loc[("preview", c), "gaits ≥ 0.9"] == int(rob[c] >= 0.9)
    assert t.loc[("preview", "combined"), "gaits inside"] == 1  # the one gait is the box
    assert t.loc[("preview", "lqr"), "box at 0.9: z_c [m]"] == "none"
    assert list(thesis_rows(df).controller.astype(str)) == ["combined"]


@pytest.mark.slow
def test_bounds_where_controller(datasets, capsys):
    from zmpjax.cli import main

    _, axis, _, _ = datasets
    # the lqr row (config_id 1) alone: inside at level 0.1, no box at 0.8 (> its bound)
    assert main(["bounds", str(axis), "--level", "0.1", "--where", "controller=lqr"]) == 0
    out = capsys.readouterr().out
    assert "1 of 1 configurations" in out and "config_id 1 " in out, out
    assert main(["bounds", str(axis), "--level", "0.8", "--where", "controller=lqr"]) == 0
    assert "No all-stable box" in capsys.readouterr().out
    assert main(["bounds", str(axis), "--level", "0.8", "--where", "controller=combined"]) == 0
    out = capsys.readouterr().out
    assert "1 of 1 configurations" in out and "config_id 0 " in out, out


def _as_written_before(folder, sweep) -> None:
    """The dataset as a zmpjax without the ``controller`` parameter wrote it: its
    constants lack it and its identity is the hash of those (the same
    :attr:`~zmpjax.sweep.schema.Sweep.identity`), in the manifest and every part."""
    constants = {k: v for k, v in sweep.constants.items() if k != "controller"}
    old = dataclasses.replace(sweep, constants=constants).identity
    assert old != sweep.identity
    manifest = json.loads((folder / storage.MANIFEST).read_text())
    manifest.update(identity=old, constants=constants)
    shas = {}
    for i in sorted(storage.done_chunks(folder)):
        path = folder / storage.part_name(i)
        table = storage._read_part(str(path))
        meta = json.loads(table.schema.metadata[storage.META_KEY])
        meta.update(identity=old, constants=constants)
        columns = {n: table.column(n).combine_chunks() for n in table.column_names}
        shas[i] = storage.write_part(folder, i, columns, meta)
    for c in manifest["chunks"]:
        c["sha256"] = shas.get(c["index"], c.get("sha256"))
    (folder / storage.MANIFEST).write_text(json.dumps(manifest))
    lines = [json.loads(x) for x in (folder / storage.COMMITS).read_text().splitlines()]
    text = "".join(json.dumps({**r, "sha256": shas[r["index"]]}) + "\n" for r in lines)
    (folder / storage.COMMITS).write_text(text)


@pytest.mark.slow
def test_a_dataset_from_before_the_column_resumes_or_is_refused(datasets, tmp_path):
    import shutil

    _, _, plain, path = datasets
    folder = tmp_path / "old"
    shutil.copytree(plain, folder)
    sweep = load_sweep(path)
    _as_written_before(folder, sweep)
    full = storage.load(folder)
    # an interrupted run: the last chunk missing
    (folder / storage.part_name(1)).unlink()
    lines = (folder / storage.COMMITS).read_text().splitlines()
    (folder / storage.COMMITS).write_text("".join(x + "\n" for x in lines if '"index": 1' not in x))
    manifest = json.loads((folder / storage.MANIFEST).read_text())
    for c in manifest["chunks"]:
        if c["index"] == 1:
            c["status"] = "pending"
            c.pop("sha256", None)
    (folder / storage.MANIFEST).write_text(json.dumps(manifest))
    # the missing column is its default (combined): the resume completes the same rows
    run_sweep(path, folder)
    again = storage.load(folder)
    assert len(again) == 2 and again.attrs["identity"] != sweep.identity  # the old one kept
    pd.testing.assert_frame_equal(full, again, check_exact=True)
    # another stabiliser is another sweep: refused in one line, nothing mixed
    with pytest.raises(ConfigError) as err:
        run_sweep(path, folder, overrides={"controller": "lqr"})
    assert "refusing to mix" in str(err.value) and "\n" not in str(err.value)
    assert np.array_equal(storage.load(folder).robustness, again.robustness)


def test_a_plugin_stabiliser_is_a_choice_of_the_push_test(tmp_path):
    """A plug-in stabiliser (test_cart_stabiliser_registry's cart PD, its own gains as
    columns) is a ``controller`` value of every push-test scenario, and its gains reach
    the push test's law (traced only, nothing compiled)."""
    import jax
    from test_cart_stabiliser_registry import PLUGIN

    from zmpjax.control.registry import STABILISERS
    from zmpjax.scenarios import get_scenario
    from zmpjax.sim.planes import sagittal_plane
    from zmpjax.sim.push_test import push_plan, push_static_sizes
    from zmpjax.sweep import plugins

    (tmp_path / "cart_pd.py").write_text(PLUGIN)
    try:
        plugins.load("cart_pd.py", tmp_path)
        for name in ("cart_walking", "cart_frontal", "cart_walking_3d", "cart_walking_robustness"):
            sc = get_scenario(name)
            assert sc.param("controller").choices[-1] == "cart_pd", name
            assert sc.param("cpd_kp").acts_with == (("controller", "cart_pd"),), name
        sc = get_scenario("cart_walking")
        cols = sc.columns({"controller": "cart_pd", "cpd_kp": 321.0, "n_steps": 1}, n=1)
        p = sc.make_params({k: v[0] for k, v in cols.items()}, push_static_sizes(cols))
        assert p.stabiliser.controller == "cart_pd"
        law = jax.eval_shape(lambda q: push_plan(q, *sagittal_plane(q)[:2]).law, p)
        own, model = law  # the plug-in's make: (its gains, the model)
        assert type(own).__name__ == "CartPDGains" and type(model).__name__ == "CartModel"
        assert float(p.stabiliser.plugins["cart_pd"].kp) == 321.0
    finally:
        if "cart_pd" in STABILISERS:
            STABILISERS.unregister("cart_pd")
