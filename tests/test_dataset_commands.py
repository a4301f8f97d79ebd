"""``zmpjax bounds`` and ``zmpjax plot`` on a synthetic dataset folder written with pyarrow."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from zmpjax.cli import main


@pytest.fixture
def dataset(tmp_path):
    # z in {.5,.7,.9}, s in {.2,.3,.4}, t in {.5,1}, f in {.3,.5}; two impulse scales.
    # Unstable: every row with speed s/t > 0.6 m/s (s .4 at t .5) and, at scale 1.0,
    # z .9 with f .3. Five (s, t) pairs have v <= .6. Largest all-stable box, by hand:
    # z .5-.7, v <= .6, f .3-.5 (2 z * 5 pairs * 2 f * 2 scales = 40 rows) beats
    # z .5-.9 with f .5 only (3 * 5 * 1 * 2 = 30).
    rows = list(
        itertools.product([0.5, 0.7, 0.9], [0.2, 0.3, 0.4], [0.5, 1.0], [0.3, 0.5], [0.5, 1.0])
    )
    df = pd.DataFrame(
        rows, columns=["com_height", "step_size", "step_time", "double_support", "impulse_scale"]
    )
    df["stable"] = ~(
        (df.step_size / df.step_time > 0.6 + 1e-9)
        | ((df.impulse_scale == 1.0) & (df.com_height == 0.9) & (df.double_support == 0.3))
    )
    df["worst_zmp_margin"] = 0.05 - 0.01 * df.com_height
    df.insert(0, "config_id", np.arange(len(df), dtype=np.int64))
    folder = tmp_path / "ds"
    folder.mkdir()
    # a part as zmpjax writes it: its sweep metadata (identity, chunk) in the schema; the
    # readers leave out parquet files without it (issue 31)
    table = pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(
        {b"zmpjax": json.dumps({"identity": "synthetic", "chunk_index": 0}).encode()}
    )
    pq.write_table(table, folder / "part-000000.parquet")
    return folder


def test_bounds_verb_prints_table_and_writes_csv(dataset, tmp_path, capsys):
    assert main(["bounds", str(dataset), "--csv", str(tmp_path / "b.csv")]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].startswith("| Parameter | Lower Bound | Upper Bound | Unit |")
    assert "| 0.5 (grid edge) | 0.7 (+0.2) | m |" in lines[2]
    # v_max = .3/.5 = .6 m/s = 2.16 km/h; next reachable .8 m/s (+.72 km/h)
    assert "| - | 2.16 (+0.72) | km/h |" in lines[3]
    assert "| 30 (grid edge) | 50 (grid edge) | % |" in lines[6]
    assert "Inside the box: 40 of 72 configurations" in out
    csv = pd.read_csv(tmp_path / "b.csv").set_index("key")
    assert csv.loc["com_height", "upper"] == pytest.approx(0.7)
    assert csv.loc["com_height", "upper_unstable_beyond"] == 5  # z .9, f .3, scale 1: the 5 pairs
    assert main(["bounds", str(dataset), "--where", "impulse_scale=0.5"]) == 0
    assert "| 0.5 (grid edge) | 0.9 (grid edge) | m |" in capsys.readouterr().out


@pytest.mark.slow
def test_plot_verb_writes_every_kind(dataset, tmp_path, capsys):
    assert (
        main(
            [
                "plot",
                str(dataset),
                "--kind",
                "all",
                "--out",
                str(tmp_path / "maps"),
                "--where",
                "impulse_scale=1",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out.split()
    for kind in ("step_map", "ds_map", "ds_speed_map", "margin_map"):
        for ext in ("png", "pdf"):
            assert str(tmp_path / "maps" / f"{kind}.{ext}") in printed
            assert (tmp_path / "maps" / f"{kind}.{ext}").stat().st_size > 1000


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["bounds", "{ds}", "--where", "nope=1"], "no column 'nope'"),
        (["bounds", "{ds}", "--where", "impulse_scale=0.7"], "no row has impulse_scale = 0.7"),
        (["plot", "{ds}", "--where", "impulse_scale"], "expected KEY=VALUE"),
        (["plot", "{missing}"], "no such dataset folder"),
    ],
)
def test_user_errors_are_one_line(dataset, tmp_path, capsys, argv, message):
    argv = [a.format(ds=dataset, missing=tmp_path / "missing") for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
