"""What every importer shares: the surface rule, the depot, the division and the origin.

Surface rule. A source gives, per ground cell, the top ``t`` of the obstacle standing
on it (metres above the ground) and, for a roof over free ground, the height ``b`` of
the roof's underside (``b = 0``: solid from the ground up). Voxel (k, i, j) is the
slab ``[lo_k, hi_k]`` of `dicpp.world.slab_bounds` (in metres: the midpoints between
the levels, level 0 from the ground). The voxel is an obstacle when the obstacle
reaches into the slab: ``t > lo_k`` and ``b < hi_k``. An obstacle whose top lies at or
above a slab's lower boundary therefore fills that slab, and a roof whose underside is
at or below a slab's upper boundary fills it too. This is the conservative reading of
the grid: the union of the occupied voxel boxes contains every obstacle, so a tour
that is free in the grid is free in the source data. (The built-in maps' description
format uses the plane-cut rule of `dicpp.world.buildings` instead; on the thesis
heights both agree for boxes whose heights are whole metres but odd, e.g. 3 or 5 m.)

Unknown cells (no data in a raster, ROS's unknown value) are obstacles at every level:
the UAV must not fly through what nobody observed, and cells that are obstacles at
the ground are never targets of the coverage.

Examples
--------
>>> import numpy as np
>>> top = np.array([[0.0, 1.0, 3.0, 4.0]]); bottom = np.array([[0.0, 0.0, 0.0, 3.0]])
>>> surface_voxels(top, bottom, [0, 2, 4], cell_m=2.0).astype(int)[:, 0].tolist()
[[0, 1, 1, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Literal

import numpy as np

from dicpp.errors import DepotError, InputError, MapError, MissingDependencyError
from dicpp.world.environment import Division, Environment, Zone, overhang_columns, slab_bounds
from dicpp.world.validate import validate_map

__all__ = [
    "THESIS_HEIGHTS_M",
    "Imported",
    "MapOrigin",
    "choose_depot",
    "divide",
    "finish",
    "parse_split",
    "require",
    "surface_voxels",
]

#: The thesis's levels (section 5.2), the default of every importer.
THESIS_HEIGHTS_M = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0)

Split = tuple[Literal["col", "row"], int] | Literal["auto"] | None
_SPLIT_RE = re.compile(r"(col|row)=(\d+)")


def require(module: str, extra: str = "geo"):
    """Import an optional dependency, or raise `MissingDependencyError` saying how to get it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise MissingDependencyError(
            f"{module}: cannot import ({e}); install it with `pip install dicpp[{extra}]`"
        ) from None


@dataclass(frozen=True)
class MapOrigin:
    """Where the map lies in its source's frame: the outer corner of cell (0, 0).

    Parameters
    ----------
    crs : str or None
        The source's coordinate reference system (``"EPSG:32632"``, or WKT), None for
        a local frame (a ROS map's ``map`` frame).
    x, y : float
        Coordinates of the top-left corner of the map (row 0, column 0) in ``crs``.
    yaw_deg : float
        Angle of the map's column axis (x, east in a north-up raster) from the
        frame's x axis, counter-clockwise in degrees (ROS's origin yaw).

    Examples
    --------
    >>> o = MapOrigin("EPSG:32632", 500000.0, 5000000.0)
    >>> o.cell_corner(2, 3, cell_m=2.0)
    (500006.0, 4999996.0)
    """

    crs: str | None
    x: float
    y: float
    yaw_deg: float = 0.0

    def cell_corner(self, row: int, col: int, cell_m: float) -> tuple[float, float]:
        """Frame coordinates of the top-left corner of cell (row, col); y grows northward."""
        a = math.radians(self.yaw_deg)
        u, v = col * cell_m, -row * cell_m
        return (self.x + u * math.cos(a) - v * math.sin(a),
                self.y + u * math.sin(a) + v * math.cos(a))

    def lonlat(self) -> tuple[float, float] | None:
        """WGS84 (lon, lat) of the corner, or None for a local frame (needs pyproj)."""
        if self.crs is None:
            return None
        pyproj = require("pyproj")
        tr = pyproj.Transformer.from_crs(self.crs, "EPSG:4326", always_xy=True)
        lon, lat = tr.transform(self.x, self.y)
        return float(lon), float(lat)

    def geo_origin(self, alt_amsl: float = 0.0):
        """The `dicpp.world.georef.GeoOrigin` of the map, or None for a local frame.

        ``yaw_deg`` is the true bearing of the map's up direction (the source grid's
        north, turned by ``yaw_deg``), measured with pyproj's geodesic between the
        corner and a point 100 units up the grid: a projected grid's north differs from
        true north by the meridian convergence.
        """
        if self.crs is None:
            return None
        pyproj = require("pyproj")
        from dicpp.world.georef import GeoOrigin

        a = math.radians(self.yaw_deg)
        tr = pyproj.Transformer.from_crs(self.crs, "EPSG:4326", always_xy=True)
        lon0, lat0 = tr.transform(self.x, self.y)
        lon1, lat1 = tr.transform(self.x - 100.0 * math.sin(a), self.y + 100.0 * math.cos(a))
        bearing, _, _ = pyproj.Geod(ellps="WGS84").inv(lon0, lat0, lon1, lat1)
        return GeoOrigin(float(lat0), float(lon0), float(alt_amsl), float(bearing))

    def describe(self) -> str:
        """One line for the command line: frame, corner and, when known, WGS84."""
        where = f"corner ({self.x:.3f}, {self.y:.3f})"
        if self.crs is None:
            return f"local frame, {where}, yaw {self.yaw_deg:g} deg"
        ll = self.lonlat()
        return f"{self.crs}, {where} = lat {ll[1]:.7f}, lon {ll[0]:.7f}"


@dataclass(frozen=True)
class Imported:
    """An imported map: the environment, its origin, and the ground height it rests on.

    ``ground_m`` is the height of the map's ground in the source's vertical datum
    (the surface model's metres, usually above mean sea level), or None when the
    source has none (footprints, ROS maps).
    """

    env: Environment
    origin: MapOrigin
    ground_m: float | None = None


def surface_voxels(top_m, bottom_m, heights_m, cell_m: float) -> np.ndarray:
    """(K, R, C) bool voxels of obstacles from ``bottom_m`` to ``top_m`` above the ground.

    NaN in ``top_m`` marks an unknown cell (an obstacle at every level); a
    ``bottom_m`` of 0 means solid from the ground up. See the module's surface rule.

    Examples
    --------
    >>> surface_voxels(np.array([[np.nan, 0.5]]), None, [0, 2], 2.0).astype(int).tolist()
    [[[1, 1]], [[1, 0]]]
    """
    top = np.asarray(top_m, dtype=np.float64)
    bottom = np.zeros_like(top) if bottom_m is None else np.asarray(bottom_m, np.float64)
    lo, hi = slab_bounds(np.asarray(heights_m, np.float64) / cell_m)
    lo, hi = lo * cell_m, hi * cell_m
    unknown = np.isnan(top)
    top = np.where(unknown, 0.0, top)
    occ = (top[None] > lo[:, None, None]) & (bottom[None] < hi[:, None, None])
    occ[:, unknown] = True
    return occ


def choose_depot(occ: np.ndarray, depot: tuple[int, int] | None) -> tuple[int, int]:
    """``depot``, or the first free ground cell in reading order (row by row)."""
    if depot is not None:
        return int(depot[0]), int(depot[1])
    free = np.argwhere(~occ[0] & ~occ[1])
    if not free.size:
        raise DepotError("depot: the imported map has no free ground cell under a free level 1")
    return int(free[0][0]), int(free[0][1])


def parse_split(text: str | None) -> Split:
    """``"col=N"``, ``"row=N"``, ``"auto"`` or None (no division) from the command line.

    Examples
    --------
    >>> parse_split("col=12"), parse_split("auto"), parse_split(None)
    (('col', 12), 'auto', None)
    """
    if text is None or text == "auto":
        return text
    m = _SPLIT_RE.fullmatch(text.strip())
    if not m:
        raise InputError(f"--split: expected col=N, row=N or auto, got {text!r}")
    return m.group(1), int(m.group(2))


def divide(occ: np.ndarray, split: Split) -> Division | None:
    """Two zones on either side of a column (or row) boundary, typed by their geometry.

    The side holding every roofed column (a free voxel under an occupied one) is the
    type-2 zone, the other side the type-1 zone, as in the thesis's maps. ``"auto"``
    takes the boundary nearest the middle that leaves all roofs on one side (columns
    tried before rows).

    Examples
    --------
    >>> occ = np.zeros((3, 2, 6), bool); occ[2, :, 5] = True   # a roof over column 5
    >>> [(z.name, z.type, z.n_cells) for z in divide(occ, "auto")]
    [('west', 1, 6), ('east', 2, 6)]
    """
    if split is None:
        return None
    roofs = overhang_columns(occ)
    if not roofs.any():
        raise MapError("--split: the map has no roof (no free level under an obstacle), so "
                       "it has no type-2 zone; import it without --split and plan merge=whole_map")
    if split == "auto":
        split = _auto_split(roofs)
    axis, n = split
    size = roofs.shape[1] if axis == "col" else roofs.shape[0]
    if not 0 < n < size:
        raise InputError(f"--split: {axis}={n} must lie strictly between 0 and {size}")
    first = np.zeros(roofs.shape, bool)
    if axis == "col":
        first[:, :n] = True
    else:
        first[:n, :] = True
    in_first, in_second = bool((roofs & first).any()), bool((roofs & ~first).any())
    if in_first and in_second:
        raise MapError(f"--split: {axis}={n} leaves roofs on both sides; choose a boundary "
                       "with every roof on one side")
    names = ("west", "east") if axis == "col" else ("north", "south")
    types = (2, 1) if in_first else (1, 2)
    return Division((Zone(names[0], types[0], first), Zone(names[1], types[1], ~first)))


def _auto_split(roofs: np.ndarray) -> tuple[Literal["col", "row"], int]:
    for axis, prof in (("col", roofs.any(axis=0)), ("row", roofs.any(axis=1))):
        idx = np.nonzero(prof)[0]
        lo, hi = int(idx[0]), int(idx[-1]) + 1       # roofs span [lo, hi)
        cands = [n for n in range(1, prof.size) if n <= lo or n >= hi]
        if cands:
            mid = prof.size / 2
            return axis, min(cands, key=lambda n: (abs(n - mid), n))
    raise MapError("--split auto: roofs span the whole map in both directions; give "
                   "--split col=N or row=N, or import without --split")


def finish(
    occ: np.ndarray,
    heights_m,
    cell_m: float,
    *,
    name: str,
    depot: tuple[int, int] | None,
    split: Split,
    unreachable: Literal["error", "obstacle"],
    source: str,
    geo=None,
) -> Environment:
    """The validated `Environment` of imported voxels; errors start with ``source``.

    ``geo`` is the map's `dicpp.world.georef.GeoOrigin` (None: not geo-referenced).
    """
    from dicpp.errors import DicppError
    from dicpp.world._loading import prefixed

    try:
        env = Environment(occ, heights_m, cell_m=cell_m, depot=choose_depot(occ, depot),
                          name=name, division=divide(occ, split), geo=geo)
        return validate_map(env, unreachable=unreachable)
    except DicppError as e:
        raise prefixed(e, source) from None
