"""A job's own log: the records of the ``dicpp`` loggers while it runs, for its MCAP file.

The library never prints: every module logs on its own logger (``dicpp.<module>``),
and whoever runs a job configures what reaches a console or a file (``run.py``:
Hydra's job logging). A job also keeps its records for the ``/log`` channel of
its ``log.mcap`` (`dicpp.io.mcap_log`), whatever the configuration shows:
`recording` collects every INFO-or-higher record of a ``dicpp`` logger of this
process while its block runs (a job runs alone in its process: ``run.py``'s
sweeps use worker processes). When the configuration shows less than INFO, the
``dicpp`` logger is lowered to INFO inside the block to keep the records, and every
handler of the configuration, on ``dicpp``, on a child of it or above it, is given a
filter (`AsConfigured`) so that it still receives only what the configuration would
have shown: collecting for ``log.mcap`` never changes what a console or file shows.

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

__all__ = ["AsConfigured", "JobRecords", "foxglove_level", "recording", "silenced"]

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
    """

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.lines: list[tuple[str, str]] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append((foxglove_level(record.levelno), record.getMessage()))


class AsConfigured(logging.Filter):
    """Passes a record only if the logging configuration before `recording` made it.

    `recording` lowers ``top`` from ``shown`` (its effective level before) to INFO. A
    record of ``top`` or of a child without a level of its own then exists only
    because of that, unless it is at ``shown`` or above; a child with a level of its
    own decides as before. Records of other loggers pass.
    """

    def __init__(self, top: logging.Logger, shown: int) -> None:
        super().__init__()
        self.top, self.shown = top, shown

    def filter(self, record: logging.LogRecord) -> bool:
        if record.levelno >= self.shown or not _under(record.name, self.top.name):
            return True
        logger = logging.getLogger(record.name)
        while logger is not self.top:
            if logger.level != logging.NOTSET:
                return True  # its own level let the record through, as without recording
            logger = logger.parent
        return False


def _under(name: str, top: str) -> bool:
    return name == top or name.startswith(top + ".")


def _handlers_reached(top: logging.Logger) -> set[logging.Handler]:
    """The handlers a record of ``top`` or of one of its children can reach."""
    loggers = [top, *(lg for name, lg in logging.Logger.manager.loggerDict.items()
                      if isinstance(lg, logging.Logger) and _under(name, top.name))]
    parent = top.parent
    while parent is not None:
        loggers.append(parent)
        parent = parent.parent
    return {h for lg in loggers for h in lg.handlers}


@contextmanager
def recording() -> Iterator[JobRecords]:
    """The records of every ``dicpp`` logger of this process while the block runs.

    When the configuration shows less than INFO, the ``dicpp`` logger is lowered to
    INFO inside the block, and every handler configured when the block starts (on
    ``dicpp``, its children or above it) gets an `AsConfigured` filter: it receives
    exactly the records it would have received without the block.
    """
    top = logging.getLogger(TOP)
    handler = JobRecords()
    level, shown = top.level, top.getEffectiveLevel()
    guard = AsConfigured(top, shown)
    guarded = _handlers_reached(top) if shown > logging.INFO else set()
    for h in guarded:
        h.addFilter(guard)
    if shown > logging.INFO:
        top.setLevel(logging.INFO)
    top.addHandler(handler)
    try:
        yield handler
    finally:
        top.removeHandler(handler)
        top.setLevel(level)
        for h in guarded:
            h.removeFilter(guard)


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
