"""Exception hierarchy: one subclass per kind of bad input.

Every message names the file or field at fault and what is wrong with it, so a
command-line front end can print ``str(error)`` as a single line and exit non-zero.
"""


class DicppError(Exception):
    """Base class of every error dicpp raises on bad input."""


class MapFormatError(DicppError):
    """A map file or field is missing, unreadable or of the wrong form."""


class LevelShapeError(DicppError):
    """The occupancy grids of the levels do not all have the same shape."""


class HeightsError(DicppError):
    """``heights_m`` does not start at 0 or is not strictly increasing."""


class DepotError(DicppError):
    """The depot is outside the map or on an obstacle."""


class ZoneOverlapError(DicppError):
    """Two zones of a division share a cell."""


class ZoneCoverageError(DicppError):
    """The zones of a division leave some cell of the map out."""


class ZoneTypeError(DicppError):
    """A zone's declared type (1 or 2) is contradicted by the occupancy grid."""


class UnreachableCellError(DicppError):
    """Free voxels the UAV cannot reach from the depot (a closed yard or room)."""


class UncoverableCellError(DicppError):
    """A free ground cell that no viewpoint can see."""
