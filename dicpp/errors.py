"""Every exception dicpp raises, in one tree.

Each message names the file or field at fault and what is wrong with it, so a
command-line front end can print ``str(error)`` as a single line and exit non-zero.
Catch `DicppError` for "anything dicpp refused"; the branches say why:

.. code-block:: text

    DicppError
    ├── InputError (also ValueError)   a value handed to dicpp is unusable
    │   ├── ConfigError                a job configuration that cannot be run
    │   ├── MapError                   a map whose content breaks the model's rules
    │   │   ├── LevelShapeError, HeightsError, DepotError
    │   │   ├── ZoneOverlapError, ZoneCoverageError, ZoneTypeError
    │   │   ├── UnreachableCellError, UncoverableCellError
    │   │   └── MapTooLargeError       its voxels would not fit in memory
    │   ├── PlanInputError             a planner argument (zone, level, seed, ...)
    │   │   └── NotDividedError
    │   ├── CoverInputError            a set-cover / Art Gallery argument
    │   ├── MergeInputError            tours that cannot be merged
    │   └── TspInputError              a malformed distance matrix
    ├── FileFormatError                a file that is missing, unreadable or malformed
    │   ├── MapFormatError, ResultsFileError, WaypointFileError
    │   └── McapLogError, ReportInputError
    ├── MissingDependencyError         an optional dependency a feature needs is missing
    └── PlanningError                  planning ran but its result breaks a rule
        └── TourValidationError

Examples
--------
>>> issubclass(HeightsError, ValueError), issubclass(MapFormatError, FileFormatError)
(True, True)

Every command (`dicpp.cli`, and ``python -m dicpp.campaign.export``) refuses bad input
the same way: its ``main`` is wrapped by `refusing`, or prints with `refuse`, so a
refusal is one ``error:`` line on stderr and exit status `EXIT_REFUSED`.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable


class DicppError(Exception):
    """Base class of every error dicpp raises."""


# --- input: a value handed to dicpp is unusable --------------------------------------


class InputError(DicppError, ValueError):
    """A value handed to dicpp (argument, field, map content) is unusable."""


class ConfigError(InputError):
    """A job configuration that is well typed but cannot be run (names the field)."""


class MapError(InputError):
    """A map whose content breaks the environment model's rules."""


class LevelShapeError(MapError):
    """The occupancy grids of the levels do not all have the same shape."""


class HeightsError(MapError):
    """``heights_m`` does not start at 0 or is not strictly increasing."""


class DepotError(MapError):
    """The depot is outside the map or on an obstacle."""


class ZoneOverlapError(MapError):
    """Two zones of a division share a cell."""


class ZoneCoverageError(MapError):
    """The zones of a division leave some cell of the map out."""


class ZoneTypeError(MapError):
    """A zone's declared type (1 or 2) is contradicted by the occupancy grid."""


class UnreachableCellError(MapError):
    """Free voxels the UAV cannot reach from the depot (a closed yard or room)."""


class UncoverableCellError(MapError):
    """A free ground cell that no viewpoint can see."""


class MapTooLargeError(MapError):
    """A map whose voxel grid would not fit in the memory available (names the option)."""


class PlanInputError(InputError):
    """A planner argument (zone, level, context, seed, points) is not usable."""


class NotDividedError(PlanInputError):
    """`plan_configuration` was given an environment without a division into zones."""


class CoverInputError(InputError):
    """A set-cover or Art Gallery argument has the wrong shape or type."""


class MergeInputError(InputError):
    """Tours that cannot be merged: missing from the table, sharing points, unlike P."""


class TspInputError(InputError):
    """The distance matrix given to `dicpp.tsp.solve_tsp` is malformed."""


# --- file formats: a file is missing, unreadable or malformed ------------------------


class FileFormatError(DicppError):
    """A file dicpp reads is missing, unreadable or not in the expected format."""


class MapFormatError(FileFormatError):
    """A map file or field is missing, unreadable or of the wrong form."""


class ResultsFileError(FileFormatError):
    """A result row or table that does not match its schema, or an unreadable results file."""


class WaypointFileError(FileFormatError):
    """A waypoint file that is not in the format `dicpp.io.waypoints` writes."""


class McapLogError(FileFormatError):
    """A bad call of `McapLog` or an MCAP file without what the reader expects."""


class ReportInputError(FileFormatError):
    """The result table given to the report lacks what the report needs."""


# --- planning: a computed result breaks a rule ---------------------------------------


class MissingDependencyError(DicppError):
    """An optional dependency a feature needs cannot be imported (names the extra to install)."""


class PlanningError(DicppError):
    """Planning ran, but what it produced breaks one of the model's rules."""


class TourValidationError(PlanningError):
    """A tour that fails one of the checks of `validate`; the message names it."""


#: What a command turns into one ``error:`` line and exit status 2 (`refusal_line`): dicpp's
#: refusals, and the operating system's (a folder that cannot be written, a missing file).
REFUSALS = (DicppError, OSError)


def refusal_line(e: BaseException) -> str:
    """The one line a command prints for a refusal of `REFUSALS`.

    An `OSError` names its file (when it has one) and the system's reason, not its
    errno tuple.

    Examples
    --------
    >>> refusal_line(ConfigError("fov.alpha_deg: must be in (0, 90), got 95"))
    'error: fov.alpha_deg: must be in (0, 90), got 95'
    >>> refusal_line(FileNotFoundError(2, "No such file or directory", "maps/x.yaml"))
    'error: maps/x.yaml: No such file or directory'
    >>> refusal_line(OSError(28, "No space left on device"))
    'error: No space left on device'
    """
    if isinstance(e, OSError) and not isinstance(e, DicppError):
        where = "".join(f"{f}: " for f in (e.filename, e.filename2) if f)
        return f"error: {where}{e.strerror or e}"
    return f"error: {e}"


#: Exit status of a command that refused its input (the one ``error:`` line was printed).
EXIT_REFUSED = 2


def refuse(refusal: BaseException | str, status: int = EXIT_REFUSED) -> int:
    """Print a refusal's one line on stderr and return the exit status (`EXIT_REFUSED`).

    ``refusal`` is an exception (its `refusal_line`) or a line already written.

    Examples
    --------
    >>> import contextlib, io
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err):
    ...     status = refuse(ConfigError("merge: unknown"))
    >>> status, err.getvalue().splitlines()
    (2, ['error: merge: unknown'])
    """
    line = refusal if isinstance(refusal, str) else refusal_line(refusal)
    print(line, file=sys.stderr, flush=True)
    return status


def refusing(main: Callable[..., int]) -> Callable[..., int]:
    """Wrap a command's ``main``: a refusal of `REFUSALS` becomes `refuse`'s line and status.

    Anything else (a bug) keeps its traceback.

    Examples
    --------
    >>> @refusing
    ... def main(argv=None):
    ...     raise MapFormatError("maps/x.yaml: not a map")
    >>> import contextlib, io
    >>> with contextlib.redirect_stderr(io.StringIO()):
    ...     main()
    2
    """

    @functools.wraps(main)
    def command(*args, **kwargs) -> int:
        try:
            return main(*args, **kwargs)
        except REFUSALS as e:
            return refuse(e)

    return command


__all__ = [
    "EXIT_REFUSED",
    "REFUSALS",
    "refusal_line",
    "refuse",
    "refusing",
    "DicppError",
    "InputError",
    "ConfigError",
    "MapError",
    "LevelShapeError",
    "HeightsError",
    "DepotError",
    "ZoneOverlapError",
    "ZoneCoverageError",
    "ZoneTypeError",
    "UnreachableCellError",
    "UncoverableCellError",
    "MapTooLargeError",
    "PlanInputError",
    "NotDividedError",
    "CoverInputError",
    "MergeInputError",
    "TspInputError",
    "FileFormatError",
    "MapFormatError",
    "ResultsFileError",
    "WaypointFileError",
    "McapLogError",
    "ReportInputError",
    "MissingDependencyError",
    "PlanningError",
    "TourValidationError",
]
