"""How a synthesis run is stopped by signals: SIGINT (Ctrl-C) and SIGTERM.

* The first SIGINT stops the search; the best program so far is then evaluated
  and written.  A SIGINT during the evaluation (a second Ctrl-C, or the first
  when the search had already ended) skips the evaluation; the program is still
  written, its record says it was not evaluated.
* SIGTERM (``timeout``, systemd, a scheduler, ``kill``) stops the search and
  skips the evaluation, so the run writes its result and ends at once.

Workers pass the signals they get on to the main process
(:func:`pbrlang.parallel._worker_signals`), so a signal to the whole process
group arrives here several times within milliseconds: a repeat within
:data:`REPEAT_S` of the first counts once.  The exit status is 128 + the signal
(130 for SIGINT, 143 for SIGTERM).
"""

from __future__ import annotations

import signal
import time

REPEAT_S = 0.5
"""A second SIGINT sooner than this after the first is the same Ctrl-C (seen by a worker too)."""


class Stops:
    """Installs the SIGINT and SIGTERM handlers for the length of a ``with`` block."""

    def __init__(self):
        self.signal: int | None = None
        """The signal that stopped the run (SIGTERM once one came), or None."""
        self.skip_evaluation = False
        self.evaluating = False
        """Set by the caller while the best program is being evaluated."""
        self._first = 0.0
        self._old: dict = {}

    def __enter__(self) -> "Stops":
        self._old = {sig: signal.signal(sig, self._handle) for sig in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._old.items():
            signal.signal(sig, handler)

    def requested(self) -> bool:
        """Whether the search should stop (``should_stop`` for the driver)."""
        return self.signal is not None

    def _handle(self, signum: int, frame) -> None:
        now = time.monotonic()
        if signum == signal.SIGTERM:
            self.signal, self.skip_evaluation = signum, True
        elif self.signal is None:
            self.signal, self._first = signum, now
            self.skip_evaluation = self.evaluating
        elif now - self._first >= REPEAT_S:
            self.skip_evaluation = True
