"""A job's own log: the records of the ``dicpp`` loggers while it runs, for its MCAP file.

The library never prints: every module logs on its own logger (``dicpp.<module>``),
and whoever runs a job configures what reaches a console or a file (``run.py``:
Hydra's job logging). A job also keeps its records for the ``/log`` channel of
its ``log.mcap`` (`dicpp.io.mcap_log`), whatever the configuration shows:
`recording` collects every INFO-or-higher record of a ``dicpp`` logger of this
process while its block runs (a job runs alone in its process: ``run.py``'s
sweeps use worker processes). When the configuration shows less than INFO, the
``dicpp`` logger is lowered to INFO inside the block to keep the records, and only
what the configuration would have shown is handed on to the handlers above it.

Examples
--------
>>> import logging
>>> with recording() as rec:
...     logging.getLogger("dicpp.planning.zones").info("west (type 1): cost %.1f", 12.0)
...     logging.getLogger("elsewhere").info("not a dicpp record")
>>> rec.lines
[('INFO', 'west (type 1): cost 12.0')]
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["JobRecords", "foxglove_level", "recording", "silenced"]

#: The logger above every module of the library.
TOP = "dicpp"


def foxglove_level(levelno: int) -> str:
    """The ``foxglove.Log`` level name of a `logging` level number.

    >>> foxglove_level(logging.WARNING), foxglove_level(logging.CRITICAL), foxglove_level(5)
    ('WARNING', 'FATAL', 'DEBUG')
    """
    if levelno > logging.ERROR:
        return "FATAL"
    for name in ("ERROR", "WARNING", "INFO"):
        if levelno >= logging.getLevelNamesMapping()[name]:
            return name
    return "DEBUG"


class JobRecords(logging.Handler):
    """Keeps the INFO-or-higher records it handles as (foxglove level, message) lines.

    Attributes
    ----------
    lines : list of (str, str)
    shown : int or None
        When set, records at this level or above are also handed to the handlers of
        ``top``'s parents (what propagation would have shown; see `recording`).
    """

    def __init__(self, top: logging.Logger) -> None:
        super().__init__(logging.INFO)
        self.top = top
        self.lines: list[tuple[str, str]] = []
        self.shown: int | None = None

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append((foxglove_level(record.levelno), record.getMessage()))
        if self.shown is not None and record.levelno >= self.shown and self.top.parent:
            self.top.parent.callHandlers(record)


@contextmanager
def recording() -> Iterator[JobRecords]:
    """The records of every ``dicpp`` logger of this process while the block runs."""
    top = logging.getLogger(TOP)
    handler = JobRecords(top)
    level, propagate, shown = top.level, top.propagate, top.getEffectiveLevel()
    top.addHandler(handler)
    if shown > logging.INFO:
        handler.shown = shown if propagate else None
        top.setLevel(logging.INFO)
        top.propagate = False
    try:
        yield handler
    finally:
        top.removeHandler(handler)
        top.setLevel(level)
        top.propagate = propagate


@contextmanager
def silenced(name: str) -> Iterator[None]:
    """Drop the records logged on logger ``name`` itself (not its children) in the block.

    >>> with recording() as rec, silenced("dicpp.planning.zones"):
    ...     logging.getLogger("dicpp.planning.zones").info("a toy plan")
    >>> rec.lines
    []
    """
    target = logging.getLogger(name)

    def drop(_record: logging.LogRecord) -> bool:
        return False

    target.addFilter(drop)
    try:
        yield
    finally:
        target.removeFilter(drop)
