"""Progress of a long loop on a logger: the share done and an estimate of the time left.

A stage that runs for minutes (the Theta* table of a large map) must say how far it
is, on the console and in the job's ``run.log``, without printing (the library never
prints) and without flooding short runs: nothing is logged before ``every`` seconds
have passed, and then at most one line per ``every`` seconds. The clock decides only
what is logged, never what is computed.

Examples
--------
>>> import logging
>>> ticks = iter([0.0, 1.0, 6.0, 7.0, 13.0])
>>> p = Progress(logging.getLogger("demo"), "Theta* table", 400, unit="sources",
...              clock=lambda: next(ticks))
>>> [p.line(done) for done in (100, 200, 300, 400)]
[None, '200/400 sources (50 %), about 6 s left', None, '400/400 sources (100 %), 13 s']
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

__all__ = ["Progress"]


class Progress:
    """Reports ``done`` out of ``total`` units of a loop on ``logger`` at INFO.

    Parameters
    ----------
    logger : logging.Logger
    what : str
        What the loop computes, the start of every line.
    total : int
    unit : str
        The name of the units (``"sources"``).
    every : float
        Seconds before the first line and between two lines.
    clock : callable, optional
        Seconds since some epoch (default `time.perf_counter`); tests pass their own.
    """

    def __init__(
        self,
        logger: logging.Logger,
        what: str,
        total: int,
        *,
        unit: str = "items",
        every: float = 5.0,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.logger, self.what, self.total, self.unit = logger, what, int(total), unit
        self.every, self.clock = float(every), clock
        self.t0 = clock()
        self.last = self.t0
        self.reported = False

    def line(self, done: int) -> str | None:
        """The line for ``done`` units, or None when it is too early to say anything."""
        now = self.clock()
        finished = done >= self.total
        if finished and not self.reported:
            return None  # a short loop stays silent
        if not finished and now - self.last < self.every:
            return None
        self.last, self.reported = now, True
        elapsed = now - self.t0
        share = f"{done}/{self.total} {self.unit} ({100 * done / max(self.total, 1):.0f} %)"
        if finished:
            return f"{share}, {elapsed:.0f} s"
        left = elapsed * (self.total - done) / max(done, 1)
        return f"{share}, about {left:.0f} s left"

    def step(self, done: int) -> None:
        """Log the line for ``done`` units, if one is due."""
        text = self.line(done)
        if text is not None:
            self.logger.info("%s: %s", self.what, text)
