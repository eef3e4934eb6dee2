"""The geodetic origin of a map, and conversions between map coordinates and WGS84.

A map may carry ``geo: {lat, lon, alt_amsl, yaw_deg}`` in its ``map.yaml``:

* ``lat``, ``lon`` (degrees, WGS84): where the **top-left outer corner** of the map
  (x = y = 0 of the environment's cell frame, the corner of cell (0, 0)) lies on the
  ground;
* ``alt_amsl`` (metres, optional, default 0): the ground's altitude there above mean
  sea level;
* ``yaw_deg`` (degrees, optional, default 0): the compass bearing, clockwise from true
  north, of the map's *up* direction (towards row 0, the top of the images). With 0
  the rows run south and the columns east.

Frames. The environment's cell frame (`dicpp.world.environment`) has x along the
columns, y along the rows (south when yaw is 0) and z up; in metres ``x_m = x *
cell_m``, ``y_m = y * cell_m`` and z_m the height above the map's ground. It is
turned by ``yaw_deg`` into local East-North-Up (ENU) about the origin::

    e = x_m cos(yaw) - y_m sin(yaw)
    n = -x_m sin(yaw) - y_m cos(yaw)
    u = z_m

and ENU into WGS84 by PROJ (pyproj) as the rigorous topocentric conversion: geodetic
-> geocentric (``+proj=cart``) -> topocentric (``+proj=topocentric``) about the
origin. It is exact and invertible (round trips agree to nanometres), and its
tangent plane is the flat ground of a map drawn on a plane: a point of the map at
height z stays z above the plane through the origin, so curvature enters only
where it truly does (1.5 mm of drop 140 m away). An azimuthal equidistant projection
would need the heights handled apart, and a geodesic (pyproj.Geod) walk gives
distances but no frame. The frame is anchored at ellipsoidal height ``alt_amsl``;
treating the AMSL altitude as ellipsoidal (the geoid lies tens of metres off) scales
horizontal distances by under 1e-5 (< 1.5 mm across a 140 m map), and every
altitude dicpp writes is relative to the origin's ground (``alt_amsl + z``).

Examples
--------
>>> o = GeoOrigin(lat=45.5, lon=9.25, alt_amsl=120.0)
>>> lat, lon, alt = to_geodetic(o, 0.0, 0.0, 10.0)
>>> round(float(lat), 9), round(float(lon), 9), round(float(alt), 6)
(45.5, 9.25, 130.0)
>>> x, y, z = from_geodetic(o, *to_geodetic(o, 100.0, 50.0, 6.0))
>>> round(float(x), 6), round(float(y), 6), round(float(z), 6)
(100.0, 50.0, 6.0)
>>> parse_geo({"lat": 45.5, "lon": 9.25}, "m/map.yaml")
GeoOrigin(lat=45.5, lon=9.25, alt_amsl=0.0, yaw_deg=0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from pyproj import Transformer

from dicpp.errors import InputError, MapFormatError

__all__ = [
    "GEO_KEYS",
    "GeoOrigin",
    "parse_geo",
    "geo_yaml",
    "override_origin",
    "local_to_enu",
    "enu_to_local",
    "to_geodetic",
    "from_geodetic",
    "cell_centre_geodetic",
]

#: The fields of ``geo:`` in map.yaml; ``lat`` and ``lon`` are required.
GEO_KEYS = ("lat", "lon", "alt_amsl", "yaw_deg")


def _number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class GeoOrigin:
    """Where a map's top-left ground corner is on Earth, and which way its top faces.

    Parameters
    ----------
    lat, lon : float
        WGS84 degrees of the top-left outer corner of cell (0, 0).
    alt_amsl : float
        Ground altitude there, metres above mean sea level.
    yaw_deg : float
        Bearing of the map's up direction (towards row 0), degrees clockwise from north.

    Raises
    ------
    InputError
        A value out of range (latitude within (-90, 90), longitude within
        [-180, 180], altitude and yaw finite).

    Examples
    --------
    >>> GeoOrigin(45.5, 9.25).yaw_deg
    0.0
    >>> GeoOrigin(91.0, 0.0)
    Traceback (most recent call last):
    ...
    dicpp.errors.InputError: geo.lat: expected degrees within (-90, 90), got 91.0
    """

    lat: float
    lon: float
    alt_amsl: float = 0.0
    yaw_deg: float = 0.0

    def __post_init__(self) -> None:
        checks = {
            "lat": (lambda v: -90.0 < v < 90.0, "degrees within (-90, 90)"),
            "lon": (lambda v: -180.0 <= v <= 180.0, "degrees within [-180, 180]"),
            "alt_amsl": (lambda v: True, "a finite number of metres"),
            "yaw_deg": (lambda v: True, "a finite number of degrees"),
        }
        for name, (ok, want) in checks.items():
            v = getattr(self, name)
            if not _number(v) or not ok(float(v)):
                raise InputError(f"geo.{name}: expected {want}, got {v!r}")
            object.__setattr__(self, name, float(v))


def parse_geo(value: Any, path) -> GeoOrigin | None:
    """The ``geo`` field of ``map.yaml`` at ``path`` (None when absent).

    Raises
    ------
    MapFormatError
        One line naming the file and the field (``geo``, ``geo.lat``, ...).

    Examples
    --------
    >>> parse_geo(None, "map.yaml") is None
    True
    >>> parse_geo({"lat": 45.5}, "m/map.yaml")
    Traceback (most recent call last):
    ...
    dicpp.errors.MapFormatError: m/map.yaml: geo: missing field 'lon'
    """
    if value is None:
        return None
    if not isinstance(value, dict):
        raise MapFormatError(
            f"{path}: geo: expected {{lat, lon, alt_amsl, yaw_deg}}, got {value!r}"
        )
    extra = sorted(str(k) for k in value if k not in GEO_KEYS)
    if extra:
        raise MapFormatError(
            f"{path}: geo: unknown field {extra[0]!r}; known fields are {list(GEO_KEYS)}"
        )
    for key in ("lat", "lon"):
        if value.get(key) is None:
            raise MapFormatError(f"{path}: geo: missing field {key!r}")
    try:
        return GeoOrigin(**{k: v for k, v in value.items() if v is not None})
    except InputError as e:
        raise MapFormatError(f"{path}: {e}") from None


def geo_yaml(origin: GeoOrigin) -> dict[str, float]:
    """The ``geo`` mapping of ``map.yaml`` for ``origin`` (integral values as ints).

    >>> geo_yaml(GeoOrigin(45.5, 9.25, 120.0))
    {'lat': 45.5, 'lon': 9.25, 'alt_amsl': 120, 'yaw_deg': 0}
    """
    return {k: (int(v) if float(v).is_integer() else v) for k, v in vars(origin).items()}


def override_origin(origin: GeoOrigin | None, **values: float | None) -> GeoOrigin | None:
    """``origin`` with the given (not None) fields replaced; values are `GeoOrigin` fields.

    A map without an origin gets one only when both ``lat`` and ``lon`` are given.

    Raises
    ------
    InputError
        An unknown field, a value out of range, or only one of lat and lon for a map
        without an origin (the message names ``env.geo.<field>``).

    Examples
    --------
    >>> override_origin(GeoOrigin(45.5, 9.25), lat=45.6, yaw_deg=None)
    GeoOrigin(lat=45.6, lon=9.25, alt_amsl=0.0, yaw_deg=0.0)
    >>> override_origin(None, lat=None, lon=None) is None
    True
    """
    unknown = sorted(set(values) - set(GEO_KEYS))
    if unknown:
        raise InputError(f"env.geo.{unknown[0]}: not a geo field; fields are {list(GEO_KEYS)}")
    given = {k: v for k, v in values.items() if v is not None}
    if origin is None:
        if not given:
            return None
        for key in ("lat", "lon"):
            if key not in given:
                raise InputError(
                    f"env.geo.{key}: the map has no geo origin, so env.geo.lat and "
                    "env.geo.lon are both needed"
                )
        base: dict[str, float] = {}
    else:
        base = dict(vars(origin))
    try:
        return GeoOrigin(**{**base, **given})
    except InputError as e:
        raise InputError(f"env.{e}") from None


# --------------------------------------------------------------------------- frames
def local_to_enu(origin: GeoOrigin, x_m, y_m, z_m) -> tuple[np.ndarray, ...]:
    """Map metres (x along columns, y along rows, z up) -> ENU metres about the origin.

    >>> e, n, u = local_to_enu(GeoOrigin(0.0, 0.0, yaw_deg=90.0), 1.0, 0.0, 2.0)
    >>> [round(float(v), 12) for v in (e, n, u)]    # columns point south at yaw 90
    [0.0, -1.0, 2.0]
    """
    x, y, z = (np.asarray(v, dtype=np.float64) for v in (x_m, y_m, z_m))
    c, s = math.cos(math.radians(origin.yaw_deg)), math.sin(math.radians(origin.yaw_deg))
    return x * c - y * s, -x * s - y * c, z + 0.0


def enu_to_local(origin: GeoOrigin, e, n, u) -> tuple[np.ndarray, ...]:
    """The inverse of `local_to_enu`.

    Examples
    --------
    >>> x, y, z = enu_to_local(GeoOrigin(0.0, 0.0, yaw_deg=30.0),
    ...                        *local_to_enu(GeoOrigin(0.0, 0.0, yaw_deg=30.0), 3.0, 4.0, 5.0))
    >>> [round(float(v), 12) for v in (x, y, z)]
    [3.0, 4.0, 5.0]
    """
    e, n, u = (np.asarray(v, dtype=np.float64) for v in (e, n, u))
    c, s = math.cos(math.radians(origin.yaw_deg)), math.sin(math.radians(origin.yaw_deg))
    return e * c - n * s, -e * s - n * c, u + 0.0


@lru_cache(maxsize=32)
def _topocentric(origin: GeoOrigin) -> Transformer:
    """lon, lat (degrees), height -> ENU metres about ``origin`` (and back, inverse)."""
    return Transformer.from_pipeline(
        "+proj=pipeline "
        "+step +proj=unitconvert +xy_in=deg +xy_out=rad "
        "+step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={origin.lat!r} +lon_0={origin.lon!r} "
        f"+h_0={origin.alt_amsl!r}"
    )


def to_geodetic(origin: GeoOrigin, x_m, y_m, z_m) -> tuple[np.ndarray, ...]:
    """Map metres -> (lat, lon, alt_amsl): degrees WGS84 and metres above sea level.

    ``z_m`` is the height above the map's ground (the origin's ``alt_amsl``).
    """
    e, n, u = local_to_enu(origin, x_m, y_m, z_m)
    lon, lat, h = _topocentric(origin).transform(e, n, u, direction="INVERSE")
    return np.asarray(lat, np.float64), np.asarray(lon, np.float64), np.asarray(h, np.float64)


def from_geodetic(origin: GeoOrigin, lat, lon, alt_amsl) -> tuple[np.ndarray, ...]:
    """(lat, lon, alt_amsl) -> map metres (x_m, y_m, z_m); the inverse of `to_geodetic`."""
    lat, lon, h = (np.asarray(v, dtype=np.float64) for v in (lat, lon, alt_amsl))
    e, n, u = _topocentric(origin).transform(lon, lat, h)
    return enu_to_local(origin, e, n, u)


def cell_centre_geodetic(origin: GeoOrigin, cell_m: float, row, col, height_m=0.0):
    """(lat, lon, alt_amsl) of the centre of cell (row, col) at ``height_m`` above ground.

    >>> o = GeoOrigin(45.5, 9.25)
    >>> lat, lon, alt = cell_centre_geodetic(o, 2.0, 0, 0)
    >>> bool(lat < 45.5 and lon > 9.25), round(float(alt), 6)    # south-east of the corner
    (True, 0.0)
    """
    row, col = np.asarray(row, np.float64), np.asarray(col, np.float64)
    return to_geodetic(origin, (col + 0.5) * cell_m, (row + 0.5) * cell_m, height_m)
