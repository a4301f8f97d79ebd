"""Ctrl-C and SIGTERM end the ``zmpjax`` program at once, in one line (issue 31, item 4).

Python runs a signal handler only when its main thread is back in the interpreter, so a
Ctrl-C during an XLA compile took effect when the compile ended (9.6 s later for a
robustness sweep), and the interpreter's shutdown with XLA's threads still running then
segfaulted (exit 139); a Ctrl-C during ``import`` printed a ``KeyboardInterrupt``
traceback. Here the signals' C-level handler writes the signal's number to a pipe
(:func:`signal.set_wakeup_fd`), which a daemon thread reads at once: it stops the
process's ``multiprocessing`` children (a local Dask cluster's workers, ``reproduce``'s
parts), prints ``zmpjax VERB: interrupted; re-run the same command to resume`` (or
``terminated (SIGTERM)``) and leaves with :func:`os._exit` (130 or 143), skipping the
interpreter's shutdown. That is safe for the data exactly as a SIGKILL is: every file is
written under a temporary name and renamed (tests/test_sweep_kill.py); the next run
resumes.

Only the program installs it (the console script ``zmpjax`` and ``python -m zmpjax.cli``,
from :mod:`zmpjax`'s first lines, before anything heavy is imported, and again from
:func:`zmpjax.cli.main` when it parses ``sys.argv``); the library used from Python keeps
Python's own ``KeyboardInterrupt``. Standard library only.
"""

from __future__ import annotations

import os
import signal
import sys
import threading

CODES = {signal.SIGINT: 130, signal.SIGTERM: 143}
WHAT = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated (SIGTERM)"}
_installed: list[bool] = []


def is_program() -> bool:
    """Whether this process is the ``zmpjax`` program (its console script, or ``python -m
    zmpjax.cli`` while runpy imports the package)."""
    orig = getattr(sys, "orig_argv", [])
    return os.path.basename(sys.argv[0] if sys.argv else "") == "zmpjax" or (
        len(orig) >= 3 and orig[1] == "-m" and orig[2] in ("zmpjax", "zmpjax.cli")
    )


def exit_on_signals() -> None:
    """Install the exits (idempotent; only from the main thread)."""
    if _installed or threading.current_thread() is not threading.main_thread():
        return
    read, write = os.pipe()
    os.set_blocking(write, False)
    for sig in CODES:
        signal.signal(sig, _nothing)  # the C handler still runs, and writes the wakeup fd
    signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    threading.Thread(target=_watch, args=(read,), daemon=True, name="zmpjax-signals").start()
    _installed.append(True)


def _nothing(signum, frame) -> None:
    """The Python-level handler: nothing (the watcher thread acts)."""


def _watch(read: int) -> None:
    while True:
        try:
            data = os.read(read, 64)
        except OSError:
            return
        if not data:
            return
        for sig in data:
            if sig in CODES:
                _leave(signal.Signals(sig))


def _leave(sig: signal.Signals) -> None:
    verb = next((a for a in sys.argv[1:] if not a.startswith("-")), "")
    name = f"zmpjax {verb}".strip()
    try:
        try:  # (during the interpreter's shutdown these may be gone already)
            mp = sys.modules.get("multiprocessing")
            for child in mp.active_children() if mp else ():
                child.terminate()
        except Exception:
            pass
        try:
            start = "\n" if sys.stderr is not None and sys.stderr.isatty() else ""
        except (ValueError, OSError):  # stderr closed
            start = ""
        line = f"{start}{name}: {WHAT[sig]}; re-run the same command to resume\n"
        os.write(2, line.encode())
    finally:
        os._exit(CODES[sig])
