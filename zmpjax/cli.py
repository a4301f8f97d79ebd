"""``zmpjax`` command line: a thin shell over typed functions.

Each verb lives with the code it drives (``zmpjax/sweep/commands.py``,
``zmpjax/analysis/commands.py``); this module only assembles them. Every
user error (bad YAML, unknown key, value out of range, missing file) ends as
one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMAND_MODULES = (
    "zmpjax.sweep.commands",
    "zmpjax.analysis.commands",
    "zmpjax.analysis.dataset_commands",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="zmpjax",
        description="JAX-accelerated robustness sweeps of ZMP preview-control walking.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, KeyError, FileNotFoundError) as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else str(err)
        print(f"zmpjax {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"zmpjax {args.command}: interrupted; re-run the same command to resume", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
