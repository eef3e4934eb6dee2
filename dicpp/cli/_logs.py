"""Where the command line's log lines go, and how loud they are: stderr, at ``-q``/``-v``.

Results (tables, the paths written) are printed on stdout; everything the library logs
through its loggers under ``dicpp`` (progress of the long stages, the kernels' compile)
goes to stderr, so that ``dicpp plan ... > result.txt`` keeps only the results. The
level of the ``dicpp`` logger is INFO unless ``-q`` (WARNING) or ``-v`` (DEBUG) says
otherwise (`level_of`).

Two ways to get there. The commands that run in this process (``show``, ``import``,
``report``, ``export``) get a stderr handler on the ``dicpp`` logger for the time of
the command (`console_logging`). The Hydra jobs (``plan``, ``campaign``, ``run.py``)
log through Hydra's job logging (conf/hydra/job_logging/dicpp.yaml: stderr and the
job's ``run.log``); the level reaches them, in the workers of a sweep too, as the
environment variable `LEVEL_VAR` (``hydra.job.env_set``, `hydra_overrides`), which
`apply_level` reads when the job starts (``DICPP_LOG_LEVEL=WARNING python run.py ...``
works the same).

Examples
--------
>>> level_of(quiet=True, verbose=False)
'WARNING'
>>> hydra_overrides("DEBUG")
['++hydra.job.env_set.DICPP_LOG_LEVEL=DEBUG']
>>> hydra_overrides(None)
[]
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager

from dicpp.errors import InputError

__all__ = ["LEVELS", "LEVEL_VAR", "apply_level", "console_logging", "hydra_overrides",
           "level_of"]

#: The environment variable that sets the ``dicpp`` logger's level of a Hydra job.
LEVEL_VAR = "DICPP_LOG_LEVEL"
#: The levels `LEVEL_VAR` accepts.
LEVELS = ("DEBUG", "INFO", "WARNING", "ERROR")
#: The library's root logger: every module logs below it.
LOGGER = "dicpp"


def level_of(quiet: bool, verbose: bool) -> str | None:
    """The level ``-q`` / ``-v`` ask for (WARNING / DEBUG), or None for the default (INFO)."""
    if quiet:
        return "WARNING"
    return "DEBUG" if verbose else None


def hydra_overrides(level: str | None) -> list[str]:
    """The Hydra overrides that give every job of a run the level ``level`` (none for None).

    ``-q`` quiets Hydra's own INFO lines too (a sweep's "Launching jobs"); ``++`` adds
    the key whatever ``hydra/hydra_logging`` the user chose (``none``'s root is null).

    Examples
    --------
    >>> hydra_overrides("WARNING")[1]
    '++hydra.hydra_logging.root.level=WARNING'
    """
    if level is None:
        return []
    quiet = ["++hydra.hydra_logging.root.level=WARNING"] if level == "WARNING" else []
    return [f"++hydra.job.env_set.{LEVEL_VAR}={level}", *quiet]


def apply_level() -> None:
    """Set the ``dicpp`` logger to the level `LEVEL_VAR` names, if it names one.

    Raises
    ------
    InputError
        `LEVEL_VAR` set to something that is not one of `LEVELS`.

    Examples
    --------
    >>> import os
    >>> os.environ[LEVEL_VAR] = "warning"
    >>> apply_level(); logging.getLogger("dicpp").level == logging.WARNING
    True
    >>> del os.environ[LEVEL_VAR]; logging.getLogger("dicpp").setLevel(logging.NOTSET)
    """
    value = os.environ.get(LEVEL_VAR, "").strip()
    if not value:
        return
    if value.upper() not in LEVELS:
        raise InputError(f"{LEVEL_VAR}={value}: not a log level; use one of {', '.join(LEVELS)}")
    logging.getLogger(LOGGER).setLevel(value.upper())


class _Stderr(logging.StreamHandler):
    """A stream handler writing to whatever ``sys.stderr`` is when a record comes.

    A plain ``StreamHandler(sys.stderr)`` keeps the stream it was given; a test (or any
    caller) that swaps ``sys.stderr`` would leave it writing into a closed one.
    """

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:
        pass  # always sys.stderr


@contextmanager
def console_logging(level: str | None) -> Iterator[None]:
    """For the block: the ``dicpp`` logger at ``level`` (default INFO), its lines on stderr.

    A handler is added only when no handler would see the records yet (the caller, or
    pytest, may have configured logging already); the logger's level, handlers and
    propagation are put back afterwards, so calling a command's ``main`` leaves the
    process's logging as it was.

    Examples
    --------
    >>> with console_logging("WARNING"):
    ...     logging.getLogger("dicpp").getEffectiveLevel() == logging.WARNING
    True
    """
    log = logging.getLogger(LOGGER)
    saved = (log.level, log.propagate)
    handler = None
    if not log.hasHandlers():
        handler = _Stderr()
        handler.setFormatter(logging.Formatter("%(message)s"))
        log.addHandler(handler)
        log.propagate = False  # a root handler added later (basicConfig) would repeat it
    log.setLevel(level or logging.INFO)
    try:
        yield
    finally:
        if handler is not None:
            log.removeHandler(handler)
        log.setLevel(saved[0])
        log.propagate = saved[1]
