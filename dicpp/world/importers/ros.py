"""ROS ``map_server`` / Nav2 occupancy maps -> dicpp map.

A ROS map is a YAML file beside an image::

    image: level0.pgm          # relative to the YAML file
    resolution: 0.5            # metres per pixel (the map's cell_m)
    origin: [-10.0, -5.0, 0.0] # pose (x, y, yaw) of the lower-left pixel in the map frame
    negate: 0
    occupied_thresh: 0.65
    free_thresh: 0.196
    mode: trinary              # optional: trinary (default), scale or raw

Pixels are read as map_server reads them: the mean of the colour channels ``c``
(alpha left out), ``255 - c`` if ``negate``; then in ``trinary`` and ``scale`` mode
the occupancy ``p = (255 - c) / 255`` is occupied above ``occupied_thresh``, free
below ``free_thresh`` and unknown in between (``scale`` would grade the cells in
between; a binary voxel grid cannot, so they are unknown too); in ``raw`` mode ``c``
is the occupancy in percent, values above 100 unknown. Unknown cells are obstacles
for flight, hence never targets of the coverage.

Two layouts (`import_ros`):

* one map per level, ``heights_m[k]`` for the k-th YAML (level 0 first); all share
  the resolution, the image size and the origin;
* one footprint map and a height image of the same size: an occupied pixel stands
  ``value * height_scale_m`` metres tall (at least the ground voxel), a free pixel is
  free at every level, an unknown one an obstacle at every level; the heights become
  voxels by the surface rule of `dicpp.world.importers._common`.

Row 0 of the images is row 0 of the map (the image's top, the map frame's largest
y). The origin is the map frame's (crs None), at the image's top-left corner.

A ROS map frame is local. Given the WGS84 position ``lat``, ``lon`` of the map
frame's origin (the point x = y = 0 of the frame, e.g. the datum of
robot_localization's navsat_transform), the ground's ``alt_amsl`` there, and
``yaw_deg``, the compass bearing (clockwise from true north) of the frame's +y axis
(default 0: x east, y north, the ENU map frame of REP 103), the map gets a ``geo``
origin: the image's top-left corner placed by the topocentric frame of
`dicpp.world.georef` about the frame's origin, and the bearing of the image's up
direction, ``yaw_deg`` less the origin's yaw.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from PIL import Image
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> img = np.full((3, 4), 254, np.uint8); img[1, 2] = 0; img[0, 3] = 205
>>> Image.fromarray(img).save(d / "m.pgm")
>>> _ = (d / "m.yaml").write_text("image: m.pgm\\nresolution: 2\\norigin: [0, 0, 0]\\n"
...      "negate: 0\\noccupied_thresh: 0.65\\nfree_thresh: 0.196\\n")
>>> imp = import_ros([d / "m.yaml", d / "m.yaml"], options=ImportOptions(heights_m=[0, 2]))
>>> imp.env.occ[0].astype(int).tolist(), imp.origin.y
([[0, 0, 0, 1], [0, 0, 1, 0], [0, 0, 0, 0]], 6.0)
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from PIL import Image, UnidentifiedImageError

from dicpp.errors import InputError, LevelShapeError, MapFormatError
from dicpp.world.importers._common import (
    Imported,
    MapOrigin,
    finish,
    sea_level_warning,
    surface_voxels,
)
from dicpp.world.importers.options import ImportOptions, Names, spell

__all__ = ["RosMap", "import_ros", "read_ros_map"]

_MODES = ("trinary", "scale", "raw")
_REQUIRED = ("image", "resolution", "origin", "occupied_thresh", "free_thresh")


@dataclass(frozen=True)
class RosMap:
    """One ROS map: ``state`` is (R, C) int8, 0 free, 1 occupied, -1 unknown."""

    state: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    path: Path


def _number(data: dict, key: str, path: Path) -> float:
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise MapFormatError(f"{path}: {key}: expected a number, got {v!r}")
    return float(v)


def _fields(path: Path) -> dict[str, Any]:
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise MapFormatError(f"{path}: cannot read the file ({e})") from None
    except yaml.YAMLError as e:
        raise MapFormatError(f"{path}: invalid YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise MapFormatError(f"{path}: expected a ROS map YAML mapping (image, resolution, ...)")
    for key in _REQUIRED:
        if key not in data:
            raise MapFormatError(f"{path}: {key}: missing (a ROS map needs {', '.join(_REQUIRED)})")
    res, occ_t, free_t = (_number(data, k, path)
                          for k in ("resolution", "occupied_thresh", "free_thresh"))
    if res <= 0:
        raise MapFormatError(f"{path}: resolution: must be positive, got {res:g}")
    if not 0 <= free_t < occ_t <= 1:
        raise MapFormatError(f"{path}: thresholds: need 0 <= free_thresh < occupied_thresh <= 1, "
                             f"got {free_t:g} and {occ_t:g}")
    origin = data["origin"]
    if (not isinstance(origin, list) or len(origin) != 3
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in origin)):
        raise MapFormatError(f"{path}: origin: expected [x, y, yaw], got {origin!r}")
    mode = data.get("mode", "trinary")
    if mode not in _MODES:
        raise MapFormatError(f"{path}: mode: expected one of {', '.join(_MODES)}, got {mode!r}")
    negate = data.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapFormatError(f"{path}: negate: expected 0 or 1, got {negate!r}")
    return dict(image=path.parent / str(data["image"]), resolution=res, occ_t=occ_t,
                free_t=free_t, origin=tuple(float(v) for v in origin), mode=mode,
                negate=bool(negate))


def _channels_mean(path: Path) -> np.ndarray:
    """Mean of the colour channels of an image (alpha left out), float64."""
    try:
        with Image.open(path) as im:
            im.load()
            bands = im.getbands()
            if im.mode == "P":
                im = im.convert("RGBA")
                bands = im.getbands()
            a = np.asarray(im, dtype=np.float64)
    except FileNotFoundError:
        raise MapFormatError(f"{path}: image not found") from None
    except (OSError, UnidentifiedImageError) as e:
        raise MapFormatError(f"{path}: cannot read the image ({e})") from None
    if a.ndim == 2:
        return a
    colour = [n for n, b in enumerate(bands) if b != "A"]
    return a[..., colour].mean(axis=2)


def read_ros_map(path: str | os.PathLike) -> RosMap:
    """Read one ROS map (YAML and image) into free / occupied / unknown cells."""
    path = Path(path)
    f = _fields(path)
    c = _channels_mean(f["image"])
    if f["negate"]:
        c = 255.0 - c
    if f["mode"] == "raw":
        p, unknown = c / 100.0, c > 100
    else:
        p, unknown = (255.0 - c) / 255.0, np.zeros(c.shape, bool)
    state = np.full(c.shape, -1, np.int8)
    state[(p > f["occ_t"]) & ~unknown] = 1
    state[(p < f["free_t"]) & ~unknown] = 0
    return RosMap(state, f["resolution"], f["origin"], path)


def _same_grid(maps: list[RosMap]) -> None:
    m0 = maps[0]
    for m in maps[1:]:
        if m.state.shape != m0.state.shape:
            raise LevelShapeError(f"{m.path}: image is {m.state.shape[1]}x{m.state.shape[0]} "
                                  f"pixels but {m0.path.name}'s is "
                                  f"{m0.state.shape[1]}x{m0.state.shape[0]}")
        if not (np.isclose(m.resolution, m0.resolution) and np.allclose(m.origin, m0.origin)):
            raise MapFormatError(f"{m.path}: resolution and origin differ from {m0.path.name}'s "
                                 f"({m.resolution:g} {list(m.origin)} vs "
                                 f"{m0.resolution:g} {list(m0.origin)})")


def _origin(m: RosMap) -> MapOrigin:
    """The top-left corner of the image in the map frame (ROS gives the lower-left one)."""
    x, y, yaw = m.origin
    up = m.state.shape[0] * m.resolution
    return MapOrigin(None, x - up * math.sin(yaw), y + up * math.cos(yaw), math.degrees(yaw))


def _footprint_voxels(m: RosMap, height_image, scale: float, heights_m,
                      names: Names | None) -> tuple[np.ndarray, np.ndarray]:
    """The voxels of a footprint map with heights, and the obstacles' tops in metres."""
    if not (math.isfinite(scale) and scale > 0):
        raise InputError(f"{spell(names, 'height_scale_m')}: must be a positive number, "
                         f"got {scale!r}")
    h = _channels_mean(Path(height_image)) * scale
    if h.shape != m.state.shape:
        raise LevelShapeError(f"{height_image}: image is {h.shape[1]}x{h.shape[0]} pixels but "
                              f"{m.path.name}'s map is {m.state.shape[1]}x{m.state.shape[0]}")
    top = np.where(m.state == 1, h, 0.0)
    top[m.state == -1] = np.nan
    occ = surface_voxels(top, None, heights_m, m.resolution)
    occ[0] |= m.state == 1          # an occupied pixel is an obstacle, however low
    return occ, top


def _geo(origin: MapOrigin, lat, lon, alt_amsl, yaw_deg, names: Names | None):
    """The `GeoOrigin` of the image's top-left corner, from the map frame's origin on Earth."""
    given = {k: v for k, v in dict(lat=lat, lon=lon, alt_amsl=alt_amsl, yaw_deg=yaw_deg).items()
             if v is not None}
    if not given:
        return None
    if lat is None or lon is None:
        extra = ", ".join(spell(names, k) for k in given if k not in ("lat", "lon"))
        raise InputError(f"{spell(names, 'lat')} and {spell(names, 'lon')}: give both, the "
                         "WGS84 position of the map frame's origin"
                         + (f" ({extra} need them)" if extra else ""))
    from dicpp.world.georef import GeoOrigin, to_geodetic

    beta = math.radians(yaw_deg or 0.0)
    # The corner in East-North metres from the frame's origin: the frame's +y axis
    # points at bearing beta, its +x axis 90 degrees clockwise from it.
    e = origin.x * math.cos(beta) + origin.y * math.sin(beta)
    n = -origin.x * math.sin(beta) + origin.y * math.cos(beta)
    at = GeoOrigin(float(lat), float(lon), float(alt_amsl or 0.0), 0.0)
    clat, clon, _ = to_geodetic(at, e, -n, 0.0)   # yaw 0: x_m east, y_m south
    up = ((yaw_deg or 0.0) - origin.yaw_deg + 180.0) % 360.0 - 180.0
    return GeoOrigin(float(clat), float(clon), float(alt_amsl or 0.0), up)


def import_ros(
    maps: str | os.PathLike | list,
    *,
    height_image: str | os.PathLike | None = None,
    height_scale_m: float = 0.1,
    lat: float | None = None,
    lon: float | None = None,
    yaw_deg: float | None = None,
    options: ImportOptions = ImportOptions(),
) -> Imported:
    """One ROS map per level, or one footprint map with ``height_image`` (see the module).

    ``height_scale_m`` is metres per unit of the height image (default 0.1 m, so an
    8-bit image spans 0..25.5 m). ``lat``, ``lon`` (the map frame's origin, WGS84
    degrees), ``options.alt_amsl`` (metres; None takes 0 m with a warning in the
    result's ``notes``) and ``yaw_deg`` (bearing of the frame's +y axis, default 0)
    geo-reference the map (see the module); without them the map has no ``geo``.
    ``options`` (`ImportOptions`) gives the levels, one per map in the per-level layout,
    the name (default the first YAML file's stem), the depot, the division, the rule for
    unreachable voxels and how messages spell them.
    """
    names, heights_m, alt_amsl = options.names, options.heights_m, options.alt_amsl
    paths = [Path(maps)] if isinstance(maps, str | os.PathLike) else [Path(p) for p in maps]
    if not paths:
        raise InputError("maps: no ROS map given")
    rmaps = [read_ros_map(p) for p in paths]
    _same_grid(rmaps)
    top = None
    hflag = spell(names, "height_image")
    if height_image is not None:
        if len(rmaps) != 1:
            raise InputError(f"maps: {hflag} goes with one footprint map, got {len(rmaps)} maps")
        occ, top = _footprint_voxels(rmaps[0], height_image, height_scale_m, heights_m, names)
    else:
        if len(rmaps) != len(heights_m):
            levels = ",".join(f"{h:g}" for h in heights_m)
            one = ("a ROS map alone is a footprint: give its heights with "
                   f"{hflag}, or " if len(rmaps) == 1 else "")
            raise InputError(f"maps: {len(rmaps)} ROS map{'s' if len(rmaps) > 1 else ''} for "
                             f"{len(heights_m)} levels ({spell(names, 'heights_m')} {levels}); "
                             f"{one}give one map per level")
        occ = np.stack([m.state != 0 for m in rmaps])
    origin = _origin(rmaps[0])
    geo = _geo(origin, lat, lon, alt_amsl, yaw_deg, names)
    notes = ()
    if geo is not None and alt_amsl is None:
        notes = (sea_level_warning(str(paths[0]), names),)
    return finish(occ, rmaps[0].resolution, options=options, default_name=paths[0].stem,
                  source=str(paths[0]), origin=origin, geo=geo, top_m=top, notes=notes)
