"""``zmpjax design`` for several pattern generators from one sweep file (issue 28 point 4).

from_sweep is checked against the sweep file's own YAML (read here with PyYAML); the
design of two generators against its evaluated gaits by brute force (the fastest gait
at or above the level, per generator) and against each other (the generator reaches
the evaluation: their robustness differs on the same gaits)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from zmpjax.cli import main
from zmpjax.config import SWEEPS
from zmpjax.optimize.design import from_sweep

ROOT = Path(__file__).parents[1]
SWEEP = dict(
    name="design_generators",
    scenario="cart_walking_robustness",
    config=str(ROOT / "configs" / "atlas_cart.yaml"),
    fixed=dict(
        preview_T=0.05, sim_substeps=10, predictive_horizon=1.6, zmp_bound_margin=0.02,
        com_height=0.8, step_time=1.0, n_steps=1, accel_step_time=1.5, stop_step_time=1.5,
        settle_time=1.5, impulse_every=0.1, robustness_tol=0.01, robustness_rel_tol=0.01,
    ),
    grid=dict(
        generator={"values": ["preview", "dcm", "linear_mpc"]},
        step_size={"values": [0.2, 0.4]},
        double_support={"values": [0.3, 0.6]},
    ),
    chunk=4,
)  # fmt: skip


def test_from_sweep_reads_the_packaged_comparison_file():
    path = SWEEPS / "quick" / "generator_comparison.yaml"
    spec = yaml.safe_load(path.read_text())
    robot = yaml.safe_load((path.parent / spec["config"]).read_text())
    config, generators, box = from_sweep(path)
    assert generators == spec["grid"]["generator"]["values"]
    for axis in ("step_size", "double_support"):
        values = spec["grid"][axis]["values"]
        assert box[axis] == (min(values), max(values))
    for axis in ("com_height", "step_time"):
        assert box[axis] == (spec["fixed"][axis],) * 2
    assert config["preview_T"] == spec["fixed"]["preview_T"]
    assert config["mass"] == robot["model"]["mass"] and "generator" not in config


def test_unknown_generator_is_one_line(tmp_path, capsys):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(yaml.safe_dump(SWEEP))
    argv = ["design", str(sweep), "--level", "0.5", "--generator", "nope", "--out", str(tmp_path)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "nope" in err and "preview" in err and "\n" not in err


@pytest.mark.slow
def test_design_per_generator_from_a_sweep_file(tmp_path, capsys):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(yaml.safe_dump(SWEEP))
    out = tmp_path / "out"
    argv = ["design", str(sweep), "--level", "0.5", "--rounds", "0", "--out", str(out)]
    assert main([*argv, "--generator", "preview", "--generator", "linear_mpc"]) == 0
    text = capsys.readouterr().out
    g = pd.read_parquet(out / "gaits.parquet")
    assert sorted(set(g.generator)) == ["linear_mpc", "preview"]  # the option wins over the file
    for name in ("preview", "linear_mpc"):
        mine = g[g.generator == name]
        # the coarse grid of the file's box: 4 step sizes x 3 double supports, z_c and T_S fixed
        assert len(mine) == 12 and set(mine.com_height) == {0.8} and set(mine.step_time) == {1.0}
        assert np.isclose(sorted(set(mine.step_size))[::3], [0.2, 0.4]).all()
        ok = mine[mine.robustness >= 0.5]
        assert f"Generator {name}: " in text and (out / f"pareto_{name}.png").is_file()
        if len(ok):
            fastest = 3.6 * ok.step_size / ok.step_time
            line = text.split(f"Generator {name}: ")[1].splitlines()[4]  # the first row
            assert float(line.split("|")[1]) == pytest.approx(fastest.max(), abs=5e-3)
            assert line.rstrip().endswith("True |")  # verified by the binary push test
    both = g.pivot_table(index=["step_size", "double_support"], columns="generator",
                         values="robustness")  # fmt: skip
    assert (both.preview - both.linear_mpc).abs().max() > 0.05  # the generator acts


def test_the_comparison_files_stabilisers_are_read():
    """The full comparison sweeps the stabiliser too (issue 28): the design reads its
    controller axis (one design per generator and stabiliser); the quick one has none."""
    from zmpjax.optimize.design import controllers_from_sweep

    full = SWEEPS / "generator_comparison.yaml"
    assert (
        controllers_from_sweep(full)
        == yaml.safe_load(full.read_text())["grid"]["controller"]["values"]
    )
    assert controllers_from_sweep(SWEEPS / "quick" / "generator_comparison.yaml") == []


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (["--controller", "nope"], "nope"),
        (["--controller", "lqr,combined", "--max-step-length", "0.2"], "combined stabiliser only"),
    ],
)
def test_bad_controller_is_one_line(extra, fragment, tmp_path, capsys):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(yaml.safe_dump(SWEEP))
    argv = [
        "design",
        str(sweep),
        "--level",
        "0.5",
        "--generator",
        "preview",
        "--out",
        str(tmp_path),
    ]
    assert main([*argv, *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err, err
    assert not (tmp_path / "gaits.parquet").exists()


@pytest.mark.slow
def test_design_per_stabiliser(tmp_path, capsys):
    """One design per stabiliser: the LQR alone holds less than the combined controller
    (thesis §2.2: no ZMP-limit force once the push leaves the LQR basin; its single-support
    bound m ω / K_d, tests/test_stabiliser_axis.py), so on the same gaits its robustness is
    never above the combined one's, and its rows say which stabiliser they are."""
    sweep = tmp_path / "s.yaml"
    sweep.write_text(yaml.safe_dump(SWEEP))
    out = tmp_path / "out"
    argv = ["design", str(sweep), "--level", "0.5", "--rounds", "0", "--generator", "preview"]
    assert main([*argv, "--controller", "combined,lqr", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    g = pd.read_parquet(out / "gaits.parquet")
    assert sorted(set(g.controller)) == ["combined", "lqr"] and set(g.generator) == {"preview"}
    both = g.pivot_table(index=["step_size", "double_support"], columns="controller",
                         values="robustness")  # fmt: skip
    assert len(both) == 12 and (both.lqr <= both.combined + 0.01).all(), both
    assert (both.lqr < both.combined - 0.05).any(), both  # the LQR alone is weaker somewhere
    for c in ("combined", "lqr"):
        assert f"stabiliser {c}" in text and (out / f"pareto_preview_{c}.png").is_file()
