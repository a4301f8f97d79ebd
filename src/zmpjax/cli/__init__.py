"""``zmpjax`` command line: a thin shell over typed functions.

One module of this package per verb (``zmpjax/cli/sweep.py`` is ``zmpjax sweep``),
each with ``register(subparsers)`` and its handler; this module only assembles
them (:data:`VERBS`, in the order ``--help`` lists them) and runs one. Every user
error (bad YAML, unknown key, value out of range, missing file) ends as one line on
stderr and exit status 2.

Building the parser imports no JAX, NumPy or pandas (each verb module imports
what its handler needs inside it), so ``--help`` and a mistyped command answer at
once; JAX is configured (:func:`use_all_cpu_cores`) only once a verb that runs it
has been parsed.
"""

from __future__ import annotations

import argparse
import errno
import os
import sys

from zmpjax.cli import (
    bounds,
    design,
    figures,
    init,
    optimize_pose,
    plot,
    reproduce,
    show,
    simulate,
    sweep,
)

VERBS = (sweep, show, simulate, figures, reproduce, design, plot, bounds, optimize_pose, init)
"""The verb modules, in the order ``zmpjax --help`` lists them."""

HOST_VERBS = frozenset({"show", "init"})
"""Verbs that run no JAX: :func:`main` does not import it for them."""


def build_parser() -> argparse.ArgumentParser:
    """The ``zmpjax`` parser with every verb of :data:`VERBS` registered."""
    parser = argparse.ArgumentParser(
        prog="zmpjax",
        description="JAX-accelerated robustness sweeps of ZMP preview-control walking.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for verb in VERBS:
        verb.register(sub)
    return parser


def use_all_cpu_cores() -> None:
    """Expose every CPU core as a JAX CPU device, so the engine shards chunks across them.

    XLA runs one computation's elementwise loops on one core; the engine
    splits each chunk over the local devices (cart_walking: ~2x on 2 cores).
    Skipped if the user chose a count (``JAX_NUM_CPU_DEVICES`` or XLA_FLAGS)
    or JAX's backend has already started; accelerators are unaffected. It imports JAX
    (~2.4 s CPU), so :func:`main` calls it only for a parsed verb that runs JAX, before the
    verb starts JAX's backend.
    """
    import jax

    if os.environ.get("JAX_NUM_CPU_DEVICES") or "host_platform_device_count" in os.environ.get(
        "XLA_FLAGS", ""
    ):
        return
    cores = (
        len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    )
    if cores > 1:
        try:
            jax.config.update("jax_num_cpu_devices", cores)
        except RuntimeError:  # backend already initialised (e.g. main() called in a test process)
            return


MAX_MESSAGE = 400
"""The longest error line the CLI prints (characters): a value echoed from the input (a
huge list, a long string) is cut in the middle."""


def _short(message: str) -> str:
    """``message`` on one line, at most :data:`MAX_MESSAGE` characters."""
    line = " ".join(message.split())
    if len(line) <= MAX_MESSAGE:
        return line
    half = MAX_MESSAGE // 2 - 10
    return f"{line[:half]} … ({len(line) - 2 * half} characters) … {line[-half:]}"


def main(argv: list[str] | None = None) -> int:
    """Run one verb (``argv`` default: ``sys.argv[1:]``); user errors end as one line, exit 2."""
    if argv is None:  # the program (not a library call): signals end it at once, one line
        from zmpjax._signals import exit_on_signals

        exit_on_signals()
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command not in HOST_VERBS:
        use_all_cpu_cores()
    try:
        return int(args.func(args) or 0)
    except (ValueError, KeyError, FileNotFoundError) as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else str(err)
        print(f"zmpjax {args.command}: error: {_short(str(message))}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into head & co.: not an error
        sys.stderr.close()
        return 0
    except OSError as err:  # output under a file, a read-only folder, a full disk
        where = err.filename if err.filename is not None else "output"
        reason = err.strerror or type(err).__name__
        if err.errno == errno.EEXIST:
            reason = "exists and is not a folder; choose another --out"
        print(f"zmpjax {args.command}: error: {where}: {reason}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            f"zmpjax {args.command}: interrupted; re-run the same command to resume",
            file=sys.stderr,
        )
        return 130
