"""A tour made ready to fly: its flown path in WGS84, the checks, the flight time.

`build_mission` is what every writer of `dicpp.io.missions` starts from: it takes a
tour's voxel polyline and kinds (a `Tour`, or the rows of a waypoint table), turns
it into the flown path of `dicpp.planning.flight` (vertical takeoff above the depot,
the tour's vertices, return above the depot), checks the extra legs, estimates the
flight time, and converts every vertex to latitude, longitude and altitude with the
map's geodetic origin (`dicpp.world.georef`).

It also draws the mission's `Fence`, what a ground station expects with a mission:

* an inclusion polygon, the map's extent: its four outer ground corners (x = 0 or
  columns x cell_m, y = 0 or rows x cell_m, the frame of `dicpp.world.georef`) in
  WGS84, listed top-left, top-right, bottom-right, bottom-left (clockwise seen from
  above). Every vertex of the flown path is a cell centre, so it lies at least half
  a cell inside;
* a ceiling, the top of the map's modelled airspace: the upper bound of the top
  flight level's voxel slab (`dicpp.world.environment.slab_bounds`), half a level
  spacing above the top flight level and at or above every obstacle the map holds
  (an obstacle's voxels end there at most). It is a height above the depot's
  ground, which is the map's ground (the origin's ``alt_amsl``);
* one rally (safe) point, above the depot at the mission's first altitude, the
  column the takeoff check clears.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from dicpp._validators import check_alpha
from dicpp.errors import InputError
from dicpp.planning.flight import FlightOptions, FlightTime, FlownPath, Role, flight_time
from dicpp.planning.flight import flown_path as _flown_path
from dicpp.world.environment import Environment, slab_bounds
from dicpp.world.georef import GeoOrigin, to_geodetic

__all__ = ["NO_GEO_HINT", "Fence", "Mission", "build_mission", "map_fence"]

logger = logging.getLogger("dicpp.io.missions")

#: How to give a map a geodetic origin (the one line of every "no origin" error).
NO_GEO_HINT = (
    "add `geo: {lat: ..., lon: ..., alt_amsl: ..., yaw_deg: ...}` (the top-left map "
    "corner) to its map.yaml, or give env.geo.lat=... env.geo.lon=..."
)


@dataclass(frozen=True, eq=False)
class Fence:
    """The geofence and rally point of a mission (module docstring).

    Attributes
    ----------
    lat, lon : ndarray of float64, shape (4,)
        The map's outer ground corners in WGS84 degrees: top-left, top-right,
        bottom-right, bottom-left (clockwise seen from above; the ring is not closed).
    max_alt_m : float
        The ceiling, metres above the depot's ground (home).
    max_alt_amsl : float
        The same ceiling above mean sea level.
    rally : tuple of float
        (lat, lon, metres above home) of the rally point above the depot.
    """

    lat: np.ndarray
    lon: np.ndarray
    max_alt_m: float
    max_alt_amsl: float
    rally: tuple[float, float, float]

    def summary(self) -> dict:
        """The fence as the files' headers record it, with the autopilots' own parameters.

        QGroundControl's plan has no field for a ceiling: PX4 takes it as
        ``GF_MAX_VER_DIST`` and ArduPilot as ``FENCE_ALT_MAX``, both metres above home.
        """
        return {
            "inclusion_polygon": "map extent",
            "corners_lat_lon": [[float(a), float(b)] for a, b in zip(self.lat, self.lon,
                                                                     strict=True)],
            "max_alt_m": round(self.max_alt_m, 6),
            "max_alt_amsl": round(self.max_alt_amsl, 6),
            "max_alt_parameters": {"PX4": {"GF_MAX_VER_DIST": round(self.max_alt_m, 6)},
                                   "ArduPilot": {"FENCE_ALT_MAX": round(self.max_alt_m, 6)}},
            "rally_point": list(self.rally),
        }  # fmt: skip


def map_fence(env: Environment, geo: GeoOrigin, rally: tuple[float, float, float]) -> Fence:
    """The `Fence` of ``env`` placed by ``geo``, with ``rally`` (lat, lon, metres above home).

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 2, 3), bool), [0, 2, 4], cell_m=2.0)
    >>> f = map_fence(env, GeoOrigin(45.5, 9.25, 120.0), (45.5, 9.25, 2.0))
    >>> f.max_alt_m, f.max_alt_amsl        # the top level's slab: 4 m + (4 - 3) m
    (5.0, 125.0)
    >>> round(float(f.lat[0]), 9), round(float(f.lon[0]), 9)    # top-left: the origin
    (45.5, 9.25)
    >>> bool(f.lon[1] > 9.25 and f.lat[2] < 45.5)                # then east, then south
    True
    """
    rows, cols = env.shape
    w, h = cols * env.cell_m, rows * env.cell_m
    lat, lon, _ = to_geodetic(geo, [0.0, w, w, 0.0], [0.0, 0.0, h, h], [0.0] * 4)
    ceiling = float(slab_bounds(env.heights_m)[1][-1])
    return Fence(lat=lat, lon=lon, max_alt_m=ceiling, max_alt_amsl=geo.alt_amsl + ceiling,
                 rally=tuple(float(v) for v in rally))  # fmt: skip


@dataclass(frozen=True, eq=False)
class Mission:
    """One tour as a mission (module docstring).

    Attributes
    ----------
    name : str
        What the files call the mission (map, job, row).
    env_name : str
    geo : GeoOrigin
    path : FlownPath
        The flown path in map voxels and metres, with the check of its extra legs.
    lat, lon, alt_amsl : ndarray of float64, shape (m,)
        Every vertex of the flown path in WGS84 degrees and metres above sea level.
    rel_alt : ndarray of float64, shape (m,)
        Height above the depot's ground (the altitude of MAVLink frame 3).
    footprint_m : ndarray of float64, shape (m,)
        Ground radius r = h tan(alpha) seen from a covering point (NaN elsewhere).
    alpha_deg : float
    flight : FlightTime
    options : FlightOptions
    fence : Fence
        The map's extent and ceiling, and the rally point above the depot.
    metadata : dict
        Extra facts for the files' headers (row key, cost, ...), JSON-able.
    """

    name: str
    env_name: str
    geo: GeoOrigin
    path: FlownPath
    lat: np.ndarray
    lon: np.ndarray
    alt_amsl: np.ndarray
    rel_alt: np.ndarray
    footprint_m: np.ndarray
    alpha_deg: float
    flight: FlightTime
    options: FlightOptions
    fence: Fence
    metadata: dict = field(default_factory=dict)

    @property
    def roles(self) -> tuple[Role, ...]:
        return self.path.roles

    @property
    def takeoff_free(self) -> bool:
        """Whether the column above the depot is free up to the first altitude."""
        return self.path.takeoff_free

    @property
    def warnings(self) -> tuple[str, ...]:
        """One line per blocked extra leg of the flown path (empty when flyable)."""
        return tuple(f"not flyable as written: {b}" for b in self.path.blocked)

    @property
    def covers(self) -> np.ndarray:
        """Indices of the covering points among the flown path's vertices."""
        return np.array([n for n, r in enumerate(self.roles) if r == Role.cover], np.int64)

    def summary(self) -> dict:
        """The facts every file records: flight time, distances, checks, origin."""
        f = self.flight
        return {
            "mission": self.name,
            "env": self.env_name,
            "origin": dict(vars(self.geo)),
            "origin_is": "top-left outer corner of the map at ground level",
            "alpha_deg": self.alpha_deg,
            "n_photos": f.n_photos,
            "flight_s": round(f.seconds, 3),
            "flight_length_m": round(f.length_m, 3),
            "horizontal_m": round(f.horizontal_m, 3),
            "climb_m": round(f.climb_m, 3),
            "descent_m": round(f.descent_m, 3),
            "flight_options": dict(vars(self.options)),
            "takeoff_free": self.takeoff_free,
            "flyable": self.path.flyable,
            "warnings": list(self.warnings),
            "fence": self.fence.summary(),
            **self.metadata,
        }


def build_mission(
    env: Environment,
    polyline,
    kinds,
    *,
    alpha_deg: float,
    geo: GeoOrigin | None = None,
    options: FlightOptions | None = None,
    name: str = "",
    metadata: Mapping | None = None,
) -> Mission:
    """The `Mission` of a tour's polyline (voxels, depot to depot) and kinds.

    Parameters
    ----------
    env : Environment
        The planned map.
    polyline, kinds
        `Tour.polyline` and `Tour.kinds` (or `dicpp.io.results.tour_from_waypoints`).
    alpha_deg : float
        Half apex angle of the camera cone (for the ground footprints).
    geo : GeoOrigin, optional
        The map's origin; default ``env.geo``.
    options : FlightOptions, optional
        Speeds and hold of the flight-time estimate.
    name : str
        The mission's name in the files (default: the map's name).
    metadata : mapping, optional
        JSON-able facts added to the files' headers.

    Raises
    ------
    InputError
        When the map has no geodetic origin (the message says how to add one).
    PlanInputError
        When the polyline is not a closed tour from the depot.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.world.georef import GeoOrigin
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny",
    ...                   geo=GeoOrigin(45.5, 9.25, 120.0))
    >>> m = build_mission(env, [[0, 0, 0], [1, 2, 2], [0, 0, 0]], [0, 1, 0], alpha_deg=45)
    >>> [str(r) for r in m.roles], m.rel_alt.tolist(), m.takeoff_free
    (['home', 'takeoff', 'cover', 'return', 'home'], [0.0, 2.0, 2.0, 2.0, 0.0], True)
    >>> round(float(m.footprint_m[2]), 9)      # 2 m x tan 45 deg
    2.0
    """
    geo = geo if geo is not None else env.geo
    if geo is None:
        raise InputError(f"map {env.name!r} has no geodetic origin: {NO_GEO_HINT}")
    alpha = check_alpha(alpha_deg, "alpha_deg", InputError)
    opts = options or FlightOptions()
    fp = _flown_path(env, polyline, kinds)
    lat, lon, alt = to_geodetic(geo, fp.xyz_m[:, 0], fp.xyz_m[:, 1], fp.xyz_m[:, 2])
    cover = np.array([r == Role.cover for r in fp.roles])
    radius = np.where(cover, fp.xyz_m[:, 2] * math.tan(math.radians(alpha)), np.nan)
    mission = Mission(
        name=name or env.name, env_name=env.name, geo=geo, path=fp,
        lat=lat, lon=lon, alt_amsl=alt, rel_alt=fp.xyz_m[:, 2].copy(), footprint_m=radius,
        alpha_deg=alpha, flight=flight_time(fp.xyz_m, cover, opts), options=opts,
        fence=map_fence(env, geo, (lat[0], lon[0], fp.xyz_m[1, 2])), metadata=dict(metadata or {}),
    )  # fmt: skip
    for w in mission.warnings:
        logger.warning("%s: %s", mission.name, w)
    return mission
