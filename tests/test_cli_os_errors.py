"""Operating-system errors end as one line naming the path, exit 2 (issue 13)."""

import errno

import pytest

from zmpjax import cli


def test_output_under_a_file_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    rc = cli.main(["sweep", "sweeps/engine_check.yaml", "--out", str(blocker / "sub")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 1 and str(blocker / "sub") in err[0] and "Not a directory" in err[0]


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS, errno.EACCES])
def test_any_oserror_of_a_verb_is_one_line(monkeypatch, capsys, code):
    def full_disk(args):
        raise OSError(code, "simulated", "/data/out/part-000001.parquet")

    parser = cli.build_parser()
    args = parser.parse_args(["show", "whatever"])
    monkeypatch.setattr(cli, "build_parser", lambda: _Fixed(parser, args, full_disk))
    rc = cli.main(["show", "whatever"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert err[0] == "zmpjax show: error: /data/out/part-000001.parquet: simulated"


class _Fixed:
    """A parser whose parse_args returns args with ``func`` replaced."""

    def __init__(self, parser, args, func):
        self.parser, self.args = parser, args
        self.args.func = func

    def parse_args(self, argv):
        return self.args
