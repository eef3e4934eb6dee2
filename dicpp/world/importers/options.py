"""The options every importer shares, in one value: `ImportOptions`.

Each importer (`import_geotiff`, `import_footprints`, `import_ros`) takes its source and
the keywords of its format (a roof raster, a cell size, a height image), and one
``options`` value for what the map needs whatever its source: the levels, the name,
the depot, the division, what to do with unreachable voxels, the ground's altitude, and
how messages spell these (`Names`). The command line builds that value once from its
flags and hands it to whichever importer runs.

Examples
--------
>>> opts = ImportOptions(heights_m=[0, 2, 4], depot=(1, 0), names={"depot": "--depot"})
>>> opts.heights_m, spell(opts.names, "depot"), spell(opts.names, "split")
((0.0, 2.0, 4.0), '--depot', 'split')
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

from dicpp.errors import InputError

__all__ = ["THESIS_HEIGHTS_M", "ImportOptions", "Names", "Split", "spell"]

#: The thesis's levels (section 5.2), the default of every importer.
THESIS_HEIGHTS_M = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0)

#: A division of the imported map: a boundary ``("col", N)`` or ``("row", N)``,
#: ``"auto"`` (the boundary nearest the middle that leaves all roofs on one side), or
#: None (undivided). See `dicpp.world.importers._common.divide`.
Split = tuple[Literal["col", "row"], int] | Literal["auto"] | None

#: How the caller spells the importers' options in messages, keyword -> name: the
#: command line passes its flags (``{"depot": "--depot", ...}``), so that a hint names
#: what the user typed; a keyword left out is named as itself.
Names = Mapping[str, str]

_UNREACHABLE = ("error", "obstacle")


def spell(names: Names | None, key: str) -> str:
    """How the caller names option ``key`` (its flag on the command line, else the keyword).

    Examples
    --------
    >>> spell({"heights_m": "--heights"}, "heights_m"), spell(None, "depot")
    ('--heights', 'depot')
    """
    return (names or {}).get(key, key)


def _is_int(v) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


@dataclass(frozen=True)
class ImportOptions:
    """What every importer takes besides its source and its format's own keywords.

    Parameters
    ----------
    heights_m : sequence of float
        The levels in metres above the ground, level 0 (the ground, 0 m) first; default
        the thesis's 0, 2, ..., 10 (`THESIS_HEIGHTS_M`). Kept as a tuple of floats; that
        they start at 0 and increase is checked with the map
        (`dicpp.world.Environment`), whose error names the source file.
    name : str, optional
        The map's name; default the source file's stem.
    depot : (int, int), optional
        The depot's (row, col); default the first free ground cell under a free
        level 1, in reading order (`dicpp.world.importers.choose_depot`).
    split : ("col" or "row", int), "auto" or None
        Two zones on either side of a boundary, the roofed side type 2
        (`dicpp.world.importers.divide`; `dicpp.world.importers.parse_split` reads the
        command line's ``col=N``); None (default) leaves the map undivided.
    unreachable : {"error", "obstacle"}
        Free voxels the UAV cannot reach from the depot: refuse them (default) or make
        them obstacles, with a note (`dicpp.world.validate_map`).
    alt_amsl : float, optional
        The ground's altitude above mean sea level, metres, for the map's ``geo``.
        Footprints and ROS maps carry none (None: 0 m, with a warning in the notes); a
        GeoTIFF's ground altitude is its ground height, so `import_geotiff` refuses it.
    names : mapping of str to str, optional
        How messages spell the options and the importers' keywords (`Names`); kept as a
        read-only copy, and left out of the hash.

    Raises
    ------
    InputError
        A field of the wrong kind, named as ``names`` spells it.

    Examples
    --------
    >>> from dicpp.world.importers import import_ros
    >>> opts = ImportOptions(heights_m=[0, 2], split="auto", unreachable="obstacle")
    >>> opts.split, opts.unreachable, opts == ImportOptions([0.0, 2.0], None, None, "auto",
    ...                                                     "obstacle")
    ('auto', 'obstacle', True)
    >>> ImportOptions(unreachable="fill", names={"unreachable": "--unreachable"})
    Traceback (most recent call last):
    dicpp.errors.InputError: --unreachable: expected 'error' or 'obstacle', got 'fill'
    """

    heights_m: tuple[float, ...] = THESIS_HEIGHTS_M
    name: str | None = None
    depot: tuple[int, int] | None = None
    split: Split = None
    unreachable: Literal["error", "obstacle"] = "error"
    alt_amsl: float | None = None
    names: Names | None = field(default=None, hash=False)

    def __post_init__(self) -> None:
        names = self.names
        if names is not None:
            if not isinstance(names, Mapping) or not all(
                    isinstance(k, str) and isinstance(v, str) for k, v in names.items()):
                raise InputError(f"names: expected a mapping of keywords to names, got {names!r}")
            # A read-only copy: the frozen value does not change with the caller's dict.
            object.__setattr__(self, "names", MappingProxyType(dict(names)))
        self._set("heights_m", self._heights())
        if self.name is not None and not (isinstance(self.name, str) and self.name.strip()):
            raise InputError(f"{self._spell('name')}: expected a non-empty name, "
                             f"got {self.name!r}")
        if self.depot is not None:
            d = self.depot
            if isinstance(d, str) or len(d) != 2 or not all(_is_int(v) for v in d):
                raise InputError(f"{self._spell('depot')}: expected (row, col), two integers, "
                                 f"got {d!r}")
            self._set("depot", (int(d[0]), int(d[1])))
        self._check_split()
        if self.unreachable not in _UNREACHABLE:
            raise InputError(f"{self._spell('unreachable')}: expected 'error' or 'obstacle', "
                             f"got {self.unreachable!r}")
        if self.alt_amsl is not None:
            if not (_is_number(self.alt_amsl) and math.isfinite(self.alt_amsl)):
                raise InputError(f"{self._spell('alt_amsl')}: expected metres, a finite number, "
                                 f"got {self.alt_amsl!r}")
            self._set("alt_amsl", float(self.alt_amsl))

    def _spell(self, key: str) -> str:
        return spell(self.names, key)

    def _set(self, key: str, value) -> None:
        object.__setattr__(self, key, value)

    def _heights(self) -> tuple[float, ...]:
        h = self.heights_m
        bad = InputError(f"{self._spell('heights_m')}: expected a sequence of metres, got {h!r}")
        if isinstance(h, str | bytes | Mapping):
            raise bad
        try:
            values = list(h)
        except TypeError:
            raise bad from None
        if not all(_is_number(v) for v in values):
            raise bad
        return tuple(float(v) for v in values)

    def _check_split(self) -> None:
        s = self.split
        if s is None or s == "auto":
            return
        if (isinstance(s, str) or not isinstance(s, tuple | list) or len(s) != 2
                or s[0] not in ("col", "row") or not _is_int(s[1])):
            raise InputError(f"{self._spell('split')}: expected ('col', N), ('row', N), 'auto' "
                             f"or None, got {s!r}")
        self._set("split", (s[0], int(s[1])))
