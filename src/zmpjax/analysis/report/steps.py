"""Progress of ``zmpjax reproduce``: each long step names itself and says how long it took.

Lines go to stderr and are flushed at once, on a terminal or not (a log file
or CI shows them as they happen); nested steps are indented. The steps are
the report's parts (from :mod:`.reproduce`), each sweep a part runs
(:func:`.sweeps.run_dataset`) and the rendering. :data:`STEPS` is off unless
:func:`.reproduce.reproduce` turns it on (``--quiet`` leaves it off).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path


class Steps:
    """A step logger writing ``[reproduce] <name> ...`` and ``[reproduce] <name>: <s> s``."""

    def __init__(self) -> None:
        self.enabled = False
        self.depth = 0

    def _say(self, text: str) -> None:
        if self.enabled:
            print(f"[reproduce] {'  ' * self.depth}{text}", file=sys.stderr, flush=True)

    @contextlib.contextmanager
    def step(self, name: str) -> Iterator[None]:
        """Announce ``name``, run the body, then report its wall time (or that it failed).

        A step's start is a checkpoint of :data:`TURNS`: a part in a worker process waits
        there while another part times something (:meth:`Turns.quiet`)."""
        TURNS.checkpoint()
        self._say(f"{name} ...")
        t0 = time.perf_counter()
        self.depth += 1
        ok = False
        try:
            yield
            ok = True
        finally:
            self.depth -= 1
            self._say(f"{name}: {'done' if ok else 'FAILED'} in {time.perf_counter() - t0:.1f} s")


class Turns:
    """Report parts running in several processes make room for a timing (Table 3.2).

    Each worker's part computes holding a shared ``flock`` on ``OUT/.turns.lock``
    (:meth:`attach`, :meth:`detach`); :meth:`quiet` announces itself by holding
    ``OUT/.quiet.lock`` exclusively, then takes ``.turns.lock`` exclusively, which it
    gets once every other part has reached a checkpoint (the start of a step: a sweep,
    a part) and is waiting on ``.quiet.lock``. So the block inside runs with no other part
    computing, its wall time measures the machine as a lone run would. The kernel drops a
    process's locks when it exits, so a crashed part blocks no one. Outside a worker (one
    part at a time in one process) everything here is a no-op.
    """

    def __init__(self) -> None:
        self.turns: int | None = None
        self.quiet_fd: int | None = None

    def attach(self, folder: Path) -> None:
        """Start computing under ``folder``'s shared lock (a worker, at a part's start)."""
        folder.mkdir(parents=True, exist_ok=True)
        self.turns = os.open(folder / ".turns.lock", os.O_RDWR | os.O_CREAT, 0o644)
        self.quiet_fd = os.open(folder / ".quiet.lock", os.O_RDWR | os.O_CREAT, 0o644)
        fcntl.flock(self.turns, fcntl.LOCK_SH)

    def detach(self) -> None:
        """Stop (a part's end): release and close both locks."""
        for fd in (self.turns, self.quiet_fd):
            if fd is not None:
                os.close(fd)
        self.turns = self.quiet_fd = None

    def checkpoint(self) -> None:
        """Wait here while another part's :meth:`quiet` block runs."""
        if self.turns is None:
            return
        try:
            fcntl.flock(self.quiet_fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:  # someone asks for quiet: step aside until it is done
            fcntl.flock(self.turns, fcntl.LOCK_UN)
            fcntl.flock(self.quiet_fd, fcntl.LOCK_SH)
            fcntl.flock(self.quiet_fd, fcntl.LOCK_UN)
            fcntl.flock(self.turns, fcntl.LOCK_SH)
        else:
            fcntl.flock(self.quiet_fd, fcntl.LOCK_UN)

    @contextlib.contextmanager
    def quiet(self) -> Iterator[None]:
        """Run the block while no other part computes (module and class docstrings)."""
        if self.turns is None:
            yield
            return
        fcntl.flock(self.quiet_fd, fcntl.LOCK_EX)
        fcntl.flock(self.turns, fcntl.LOCK_UN)
        fcntl.flock(self.turns, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(self.turns, fcntl.LOCK_UN)
            fcntl.flock(self.quiet_fd, fcntl.LOCK_UN)
            fcntl.flock(self.turns, fcntl.LOCK_SH)


STEPS = Steps()
step = STEPS.step
TURNS = Turns()
quiet = TURNS.quiet
