"""Progress of ``zmpjax reproduce``: each long step names itself and says how long it took.

Lines go to stderr and are flushed at once, on a terminal or not (a log file
or CI shows them as they happen); nested steps are indented. The steps are
the report's parts (from :mod:`.reproduce`), each sweep a part runs
(:func:`.sweeps.run_dataset`) and the rendering. :data:`STEPS` is off unless
:func:`.reproduce.reproduce` turns it on (``--quiet`` leaves it off).
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Iterator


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
        """Announce ``name``, run the body, then report its wall time (or that it failed)."""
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


STEPS = Steps()
step = STEPS.step
