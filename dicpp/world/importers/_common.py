"""What every importer shares: the surface rule, the depot, the division and the origin.

The options they share (`ImportOptions`, with `Names`, `spell` and the default levels
`THESIS_HEIGHTS_M`) live in `dicpp.world.importers.options`; `finish` applies them.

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

from dicpp.errors import (
    DepotError,
    DicppError,
    InputError,
    MapError,
    MissingDependencyError,
    UnreachableCellError,
)
from dicpp.world.environment import Division, Environment, Zone, overhang_columns, slab_bounds
from dicpp.world.importers.options import THESIS_HEIGHTS_M, ImportOptions, Names, Split, spell
from dicpp.world.validate import unreachable_voxels, validate_map

__all__ = [
    "THESIS_HEIGHTS_M",
    "Imported",
    "MapOrigin",
    "Names",
    "choose_depot",
    "divide",
    "finish",
    "levels_over",
    "parse_split",
    "require",
    "sea_level_warning",
    "spell",
    "surface_voxels",
]

_SPLIT_RE = re.compile(r"(col|row)=(\d+)")

#: Environment errors that start with a keyword an importer takes, hence the caller's name.
_ENV_KEYS = ("depot", "heights_m", "cell_m")


def require(module: str, extra: str = "geo"):
    """Import an optional dependency, or raise `MissingDependencyError` saying how to get it."""
    import importlib

    from dicpp import install_hint  # the distribution's name is dicpp-uav, not dicpp

    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise MissingDependencyError(
            f"{module}: cannot import ({e}); install it with `{install_hint(extra)}`"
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
    source has none (footprints, ROS maps). ``notes`` are lines for the user about
    what the import assumed or changed (features skipped, voxels filled, an altitude
    assumed), each starting ``note:`` or ``warning:``; the command line prints them on
    stderr.
    """

    env: Environment
    origin: MapOrigin
    ground_m: float | None = None
    notes: tuple[str, ...] = ()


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


def choose_depot(occ: np.ndarray, depot: tuple[int, int] | None,
                 names: Names | None = None) -> tuple[int, int]:
    """``depot``, or the first free ground cell in reading order (row by row)."""
    if depot is not None:
        return int(depot[0]), int(depot[1])
    free = np.argwhere(~occ[0] & ~occ[1])
    if not free.size:
        raise DepotError(f"{spell(names, 'depot')}: the imported map has no free ground cell "
                         "under a free level 1")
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


def divide(occ: np.ndarray, split: Split, names: Names | None = None) -> Division | None:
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
    flag = spell(names, "split")
    roofs = overhang_columns(occ)
    if not roofs.any():
        raise MapError(f"{flag}: the map has no roof (no free level under an obstacle), so "
                       "it has no type-2 zone; import it without --split and plan merge=whole_map")
    if split == "auto":
        split = _auto_split(roofs, flag)
    axis, n = split
    size = roofs.shape[1] if axis == "col" else roofs.shape[0]
    if not 0 < n < size:
        raise InputError(f"{flag}: {axis}={n} must lie strictly between 0 and {size}")
    first = np.zeros(roofs.shape, bool)
    if axis == "col":
        first[:, :n] = True
    else:
        first[:n, :] = True
    in_first, in_second = bool((roofs & first).any()), bool((roofs & ~first).any())
    if in_first and in_second:
        raise MapError(f"{flag}: {axis}={n} leaves roofs on both sides; choose a boundary "
                       "with every roof on one side")
    names = ("west", "east") if axis == "col" else ("north", "south")
    types = (2, 1) if in_first else (1, 2)
    return Division((Zone(names[0], types[0], first), Zone(names[1], types[1], ~first)))


def _auto_split(roofs: np.ndarray, flag: str) -> tuple[Literal["col", "row"], int]:
    for axis, prof in (("col", roofs.any(axis=0)), ("row", roofs.any(axis=1))):
        idx = np.nonzero(prof)[0]
        lo, hi = int(idx[0]), int(idx[-1]) + 1       # roofs span [lo, hi)
        cands = [n for n in range(1, prof.size) if n <= lo or n >= hi]
        if cands:
            mid = prof.size / 2
            return axis, min(cands, key=lambda n: (abs(n - mid), n))
    raise MapError(f"{flag} auto: roofs span the whole map in both directions; give "
                   f"{flag} col=N or row=N, or import without {flag}")


def sea_level_warning(where: str, names: Names | None) -> str:
    """The warning of an import that puts the ground at 0 m above sea level unasked."""
    return (f"warning: {where}: the ground's altitude is assumed 0 m above sea level "
            f"(geo.alt_amsl, the altitude of home in the missions); give "
            f"{spell(names, 'alt_amsl')} M")


def levels_over(heights_m, top_m: float) -> list[float]:
    """``heights_m`` continued at its last spacing until the top level clears ``top_m``.

    By the surface rule an obstacle ``top_m`` tall stays out of the top slab when the
    slab's lower bound, the midpoint between the last two levels, is at or above it.

    Examples
    --------
    >>> levels_over([0, 2, 4, 6, 8, 10], 12.0)   # 12 m fills level 12, not level 14
    [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0]
    """
    out = [float(h) for h in heights_m]
    step = out[-1] - out[-2] if len(out) > 1 else 1.0
    while len(out) < 2 or (out[-2] + out[-1]) / 2.0 < top_m:
        out.append(out[-1] + step)
    return out


def _over_the_top(env: Environment, top_m, bottom_m, names: Names | None) -> str:
    """A hint for unreachable voxels walled in by obstacles that reach the top level.

    Empty unless levels above the tallest such obstacle (`levels_over`) would make every
    unreachable voxel reachable - checked on the map re-made with those levels.
    """
    if top_m is None:
        return ""
    top = np.asarray(top_m, np.float64)
    bottom = np.zeros_like(top) if bottom_m is None else np.asarray(bottom_m, np.float64)
    h = np.asarray(env.heights_m, np.float64)
    lo, hi = slab_bounds(h / env.cell_m)
    known = np.isfinite(top)
    reach = np.where(known, top, 0.0) > lo[-1] * env.cell_m
    tall = known & reach & (bottom < hi[-1] * env.cell_m)
    if not tall.any():
        return ""
    t_max = float(top[tall].max())
    more = levels_over(h, t_max)
    occ = surface_voxels(top, bottom, more, env.cell_m)
    occ[: env.n_levels] |= env.occ          # what the source added beyond the rule stays
    lost = unreachable_voxels(env)
    taller = Environment(occ, more, cell_m=env.cell_m, depot=env.depot)
    if (unreachable_voxels(taller)[: env.n_levels] & lost).any():
        return ""
    flag = spell(names, "heights_m")
    value = ",".join(f"{v:g}" for v in more)
    if len(more) > 30:
        value = f"<levels up to {more[-1]:g} m>"
    return (f"; {int(tall.sum())} cells hold obstacles up to {t_max:g} m, taller than the top "
            f"level ({h[-1]:g} m), so the UAV cannot fly over them: `{flag} {value}` adds the "
            "levels above them that reach every voxel")


def _spelled(err: DicppError, names: Names | None) -> DicppError:
    """``err`` with a leading keyword of the environment's checks named as the caller names it."""
    msg = str(err)
    for key in _ENV_KEYS:
        if msg.startswith(f"{key}:") and spell(names, key) != key:
            return type(err)(spell(names, key) + msg[len(key):])
    return err


def finish(
    occ: np.ndarray,
    cell_m: float,
    *,
    options: ImportOptions,
    default_name: str,
    source: str,
    origin: MapOrigin,
    geo=None,
    ground_m: float | None = None,
    top_m=None,
    bottom_m=None,
    notes: tuple[str, ...] = (),
) -> Imported:
    """The `Imported` map of the voxels ``occ``, validated; errors start with ``source``.

    ``occ`` has one level per ``options.heights_m``; the map is named ``options.name``,
    else ``default_name``, and takes the depot, division and unreachable rule of
    ``options`` (`ImportOptions`), whose ``names`` spell the options in messages.
    ``geo`` is the map's `dicpp.world.georef.GeoOrigin` (None: not geo-referenced).
    ``top_m`` and ``bottom_m`` are the heights the voxels were made of (None when the
    source gave voxels), for the hint on obstacles taller than the top level; ``notes``
    go into the result, with one more when ``unreachable="obstacle"`` filled voxels.
    """
    from dicpp.world._loading import prefixed

    names = options.names
    flag = spell(names, "unreachable")
    hint = f"give `{flag} obstacle`" if flag != "unreachable" else 'pass `unreachable="obstacle"`'
    try:
        env = Environment(occ, options.heights_m, cell_m=cell_m,
                          depot=choose_depot(occ, options.depot, names),
                          name=options.name or default_name,
                          division=divide(occ, options.split, names), geo=geo)
        checked = validate_map(env, unreachable=options.unreachable, obstacle_hint=hint)
    except UnreachableCellError as e:
        more = _over_the_top(env, top_m, bottom_m, names)
        raise prefixed(UnreachableCellError(str(e) + more), source) from None
    except DicppError as e:
        raise prefixed(_spelled(e, names), source) from None
    filled = int(checked.occ.sum()) - int(env.occ.sum())
    if filled:
        more = _over_the_top(env, top_m, bottom_m, names)
        notes = (*notes, f"note: {flag} obstacle: filled {filled} free voxels the UAV cannot "
                         f"reach from the depot (closed yards or rooms) as obstacles{more}")
    return Imported(checked, origin, ground_m, tuple(notes))
