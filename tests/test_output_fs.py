"""Output on a real full or read-only file system (issue 13).

A small tmpfs is mounted where the test process may (root, as in CI); where it
may not, the same assertions run against a simulated ``OSError`` from the part
writer. Every verb that writes must end with one line naming the path and exit
2; a full disk leaves the finished parts loadable and no temporary behind, and
the re-run after space is freed resumes to exactly the uninterrupted dataset.
"""

from __future__ import annotations

import errno
import subprocess

import pandas as pd
import pytest

from zmpjax import cli
from zmpjax.sweep import engine, storage
from zmpjax.sweep.storage import load
from zmpjax.testing import toy_scenario  # noqa: F401  (registers toy_oscillator)
from zmpjax.testing.toy_scenario import TOY_SWEEP, write_sweep

# four cart_walking gaits: enough for a step map
TINY_WALK = """\
name: tiny_walk
scenario: cart_walking
fixed: {n_steps: 1, accel_step_time: 0.0, stop_step_time: 0.0, settle_time: 0.5,
        impulse_every: 0.25}
grid:
  step_size: {values: [0.1, 0.2]}
  step_time: {values: [0.6, 0.8]}
"""


def _mount(path, *options: str) -> bool:
    """Mount (or remount) a tmpfs at ``path``; False where this process may not."""
    path.mkdir(exist_ok=True)
    cmd = ["mount", "-t", "tmpfs", "-o", ",".join(options), "tmpfs", str(path)]
    try:
        return subprocess.run(cmd, capture_output=True, timeout=30).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


@pytest.fixture
def small_fs(tmp_path, monkeypatch):
    """(folder, real): a 40 KiB tmpfs, or a folder whose part writer fails with ENOSPC
    after two parts (real False), plus a function that frees the space."""
    mnt = tmp_path / "mnt"
    real = _mount(mnt, "size=40k")
    if not real:
        original, calls = storage.write_part, []

        def failing(folder, index, columns, metadata):
            if mnt in folder.parents:
                calls.append(index)
            if mnt in folder.parents and len(calls) > 2 and not getattr(failing, "freed", False):
                raise OSError(errno.ENOSPC, "No space left on device", str(folder / "part"))
            return original(folder, index, columns, metadata)

        monkeypatch.setattr(storage, "write_part", failing)

    def free() -> None:
        if real:
            assert _mount(mnt, "remount", "size=4m")
        else:
            failing.freed = True

    yield mnt, real, free
    if real:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def _one_line(capsys, verb: str, path) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"zmpjax {verb}: error: ") and str(path) in err[0], err
    return err[0]


def test_full_disk_is_one_line_and_resumes_exactly(tmp_path, small_fs, capsys, monkeypatch):
    mnt, real, free = small_fs
    monkeypatch.setattr(cli, "VERBS", (cli.sweep, cli.show))
    path = write_sweep(tmp_path, TOY_SWEEP)
    reference = load(engine.run_sweep(path, tmp_path / "reference", quiet=True))
    out = mnt / "ds"
    capsys.readouterr()
    rc = cli.main(["sweep", str(path), "--out", str(out), "--quiet"])
    line = _one_line(capsys, "sweep", out)
    assert rc == 2 and "No space left on device" in line
    assert not list(out.glob(".*"))  # no temporary, no lock left behind
    partial = load(out)  # what finished is loadable
    assert 0 < len(partial) < len(reference), (real, len(partial))
    pd.testing.assert_frame_equal(
        partial, reference[reference.config_id.isin(partial.config_id)].reset_index(drop=True)
    )
    free()
    assert cli.main(["sweep", str(path), "--out", str(out), "--quiet"]) == 0
    pd.testing.assert_frame_equal(load(out), reference)


@pytest.mark.slow
def test_read_only_output_is_one_line_for_every_writing_verb(tmp_path, capsys):
    ro = tmp_path / "ro"
    if _mount(ro, "size=1m") and _mount(ro, "remount", "ro"):
        target = ro / "out"
    else:  # no mount allowed: a path under a regular file fails the same way (ENOTDIR)
        (tmp_path / "file").write_text("x")
        target = tmp_path / "file" / "out"
    dataset = engine.run_sweep(write_sweep(tmp_path, TINY_WALK), tmp_path / "ds", quiet=True)
    try:
        for verb, argv in [
            ("sweep", ["sweep", "sweeps/engine_check.yaml", "--out", str(target), "--quiet"]),
            ("simulate", ["simulate", "configs/atlas_cart.yaml", "--out", str(target)]),
            ("figures", ["figures", "--chapter", "2", "--out", str(target)]),
            (
                "plot",
                [
                    "plot",
                    str(dataset),
                    "--kind",
                    "step_map",
                    "--panel",
                    "none",
                    "--out",
                    str(target),
                ],
            ),
        ]:
            capsys.readouterr()
            rc = cli.main(argv)
            line = _one_line(capsys, verb, target)
            assert rc == 2, (verb, line)
            assert not target.exists()
    finally:
        subprocess.run(["umount", "-l", str(ro)], capture_output=True)


def test_existing_file_as_out_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    for verb in ("simulate", "sweep"):
        argv = [
            verb,
            "configs/atlas_cart.yaml" if verb == "simulate" else "sweeps/engine_check.yaml",
        ]
        rc = cli.main([*argv, "--out", str(blocker)])
        line = _one_line(capsys, verb, blocker)
        assert rc == 2 and "not a folder" in line
    assert blocker.read_text() == "x"
