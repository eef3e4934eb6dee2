"""Building footprints with heights (GeoJSON) -> dicpp map (needs rasterio and pyproj).

The file is a GeoJSON FeatureCollection (or one Feature), such as OpenStreetMap data
exported by overpass turbo or osmtogeojson. Which features are buildings:

* ``Polygon`` and ``MultiPolygon`` features are footprints; every other geometry
  (``Point``, ``LineString``, their ``Multi`` forms, a ``GeometryCollection``, none) is
  skipped, and the skipped features are counted in one note of the result;
* when any footprint of the file carries a ``building`` tag, a footprint is a building
  only if it has one whose value is not ``"no"`` (OSM's ``building=yes``, ``house``,
  ...); the others (land use, parks, ``building=no``) are skipped and counted;
* a file without any ``building`` tag (a building-only export) takes every footprint.

A building's properties give its height, OpenStreetMap style:

* ``height`` - metres (a number, or a string such as ``"12"`` or ``"12.5 m"``); else
  ``building:levels`` (a number of storeys) times ``level_height_m`` (default
  `DEFAULT_LEVEL_HEIGHT_M`, 3 m, a common storey height); else ``default_height_m``
  when given; else an error;
* ``min_height`` (metres) or ``building:min_level`` (storeys): the underside of a part
  raised above free ground (a roof on pillars, a shed), free below.

Errors name a feature by its ``id`` (the feature's own, else its ``@id`` or ``id``
property, as ``"way/123"`` in an OSM export), else by its index, ``features[3]``.

The footprints are rasterised with ``rasterio.features.rasterize`` over a ground
extent: a cell belongs to a footprint when its centre lies inside (GDAL's default;
``all_touched=True`` takes every cell the outline touches, the conservative choice
for thin walls). Where footprints overlap, the tallest wins. Heights become voxels
by the surface rule of `dicpp.world.importers._common`.

Coordinates are taken in ``src_crs``, else in the file's legacy ``crs`` member, else
in WGS84 longitude/latitude (RFC 7946). Geographic coordinates are projected to the
UTM zone of the footprints' centre, so cells are metres; the map's origin is the
top-left corner of the extent in that projected CRS, and the map's ``geo`` that
corner's WGS84 position (as in `dicpp.world.importers.geotiff`). ``extent`` is ``(xmin, ymin,
xmax, ymax)`` in the projected CRS; by default the footprints' bounds grown by
``margin_m`` on every side and snapped outward to whole cells.

Examples
--------
>>> fc = {"type": "FeatureCollection", "crs": {"type": "name",
...       "properties": {"name": "EPSG:32632"}}, "features": [{"type": "Feature",
...       "properties": {"building:levels": 2},
...       "geometry": {"type": "Polygon", "coordinates": [[[4, 4], [8, 4], [8, 8], [4, 8],
...                                                        [4, 4]]]}}]}
>>> imp = import_footprints(fc, cell_m=2.0, extent=(0, 0, 12, 12))
>>> imp.env.shape, imp.env.occ[:, 2, 2].tolist(), imp.origin.y
((6, 6), [True, True, True, True, False, False], 12.0)
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from dicpp.errors import InputError, MapFormatError
from dicpp.world.importers._common import (
    Imported,
    MapOrigin,
    finish,
    require,
    sea_level_warning,
    surface_voxels,
)
from dicpp.world.importers.options import ImportOptions, Names, spell

__all__ = ["DEFAULT_LEVEL_HEIGHT_M", "import_footprints"]

#: Metres per storey for ``building:levels`` (a common floor-to-floor height).
DEFAULT_LEVEL_HEIGHT_M = 3.0

_NUMBER = re.compile(r"\s*([-+]?\d+(?:\.\d*)?|[-+]?\.\d+)\s*(m|metres|meters)?\s*")
_COUNT = re.compile(r"\s*([-+]?\d+(?:\.\d*)?|[-+]?\.\d+)\s*")
#: GeoJSON geometries without an area: skipped, not refused (an OSM export has them).
_NOT_AREAL = ("Point", "MultiPoint", "LineString", "MultiLineString", "GeometryCollection")


def _value(value: Any, where: str, unit: str) -> float:
    """A height property as a number of ``unit`` (``"metres"`` also takes ``"12.5 m"``)."""
    if isinstance(value, bool):
        raise MapFormatError(f"{where}: expected a number of {unit}, got {value!r}")
    if isinstance(value, int | float):
        v = float(value)
    else:
        m = (_NUMBER if unit == "metres" else _COUNT).fullmatch(str(value))
        if not m:
            raise MapFormatError(f"{where}: expected a number of {unit}, got {value!r}")
        v = float(m.group(1))
    if not (math.isfinite(v) and v >= 0):
        what = "height" if unit == "metres" else "number of levels"
        raise MapFormatError(f"{where}: must be a finite {what} >= 0, got {value!r}")
    return v


def _heights(props: dict, where: str, level_h: float, default: float | None,
             names: Names | None = None):
    """(top, bottom) metres of one feature from its properties."""
    if props.get("height") is not None:
        top = _value(props["height"], f"{where}.height", "metres")
    elif props.get("building:levels") is not None:
        top = _value(props["building:levels"], f"{where}.building:levels", "levels") * level_h
    elif default is not None:
        top = default
    else:
        raise MapFormatError(f"{where}: no height or building:levels (give a default height, "
                             f"{spell(names, 'default_height_m')})")
    bottom = 0.0
    if props.get("min_height") is not None:
        bottom = _value(props["min_height"], f"{where}.min_height", "metres")
    elif props.get("building:min_level") is not None:
        bottom = _value(props["building:min_level"], f"{where}.building:min_level",
                        "levels") * level_h
    if bottom >= top and top > 0:
        raise MapFormatError(f"{where}: min_height {bottom:g} m is not below height {top:g} m")
    return top, bottom


def _read(source, where: str) -> dict:
    if isinstance(source, dict):
        return source
    try:
        data = json.loads(Path(source).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise MapFormatError(f"{where}: cannot read the file ({e})") from None
    except json.JSONDecodeError as e:
        raise MapFormatError(f"{where}: invalid JSON at line {e.lineno}: {e.msg}") from None
    if not isinstance(data, dict) or data.get("type") not in ("FeatureCollection", "Feature"):
        raise MapFormatError(f"{where}: expected a GeoJSON FeatureCollection or Feature")
    return data


def _label(f: dict, n: int) -> str:
    """How errors name feature ``n``: its id (``feature way/123``), else ``features[n]``."""
    props = f.get("properties") if isinstance(f.get("properties"), dict) else {}
    for fid in (f.get("id"), props.get("@id"), props.get("id")):
        if fid is not None and str(fid).strip():
            return f"feature {fid}"
    return f"features[{n}]"


def _is_building(props: dict) -> bool:
    v = props.get("building")
    return v is not None and str(v).strip().lower() != "no"


def _features(data: dict, where: str) -> tuple[list[tuple[dict, str]], str | None]:
    """The buildings, each with its label for errors, and a note on what was skipped."""
    feats = data["features"] if data.get("type") == "FeatureCollection" else [data]
    if not isinstance(feats, list) or not feats:
        raise MapFormatError(f"{where}: features: no building footprints")
    areal, skipped = [], {}
    for n, f in enumerate(feats):
        if not isinstance(f, dict):
            raise MapFormatError(f"{where}: features[{n}]: expected a GeoJSON Feature, got "
                                 f"a {type(f).__name__}")
        label = _label(f, n)
        g = f.get("geometry")
        if g is not None and not isinstance(g, dict):
            raise MapFormatError(f"{where}: {label}: geometry must be a GeoJSON geometry "
                                 f"object or null, got a {type(g).__name__}")
        kind = g.get("type") if isinstance(g, dict) else None
        if kind in ("Polygon", "MultiPolygon"):
            if not isinstance(f.get("properties") or {}, dict):
                raise MapFormatError(f"{where}: {label}: properties must be an object")
            areal.append((f, label))
        elif g is None or kind in _NOT_AREAL:
            kind = kind or "no geometry"
            skipped[kind] = skipped.get(kind, 0) + 1
        else:
            raise MapFormatError(f"{where}: {label}: geometry must be a GeoJSON geometry "
                                 f"(Polygon or MultiPolygon for a footprint), got {kind!r}")
    tagged = any("building" in (f.get("properties") or {}) for f, _ in areal)
    if tagged:
        kept = [(f, label) for f, label in areal if _is_building(f.get("properties") or {})]
        if len(kept) < len(areal):
            skipped["polygon not a building"] = len(areal) - len(kept)
        areal = kept
    parts = ", ".join(f"{k} {v}" for k, v in skipped.items())
    if not areal:
        raise MapFormatError(f"{where}: features: no building footprints among {len(feats)} "
                             f"features ({parts})")
    note = None
    if skipped:
        rule = (" (the file tags buildings, so a polygon without `building`, or with "
                "building=no, is not one)" if "polygon not a building" in skipped else "")
        note = (f"note: {where}: skipped {sum(skipped.values())} of {len(feats)} features "
                f"that are no building footprints: {parts}{rule}")
    return areal, note


def _source_crs(data: dict, src_crs: str | None) -> str:
    if src_crs is not None:
        return src_crs
    crs = data.get("crs")
    if isinstance(crs, dict) and isinstance(crs.get("properties"), dict):
        return str(crs["properties"].get("name"))
    return "EPSG:4326"


def _map_coords(geom: dict, fn) -> dict:
    """The geometry with every (x, y) position mapped through ``fn``."""
    def ring(r):
        xs, ys = fn([p[0] for p in r], [p[1] for p in r])
        return [[float(x), float(y)] for x, y in zip(xs, ys, strict=True)]

    if geom["type"] == "Polygon":
        return {"type": "Polygon", "coordinates": [ring(r) for r in geom["coordinates"]]}
    return {"type": "MultiPolygon",
            "coordinates": [[ring(r) for r in poly] for poly in geom["coordinates"]]}


def _projected(geoms: list[dict], crs_text: str, where: str) -> tuple[list[dict], str]:
    """Geometries in metres: unchanged if ``crs_text`` is projected, else in their UTM zone."""
    pyproj = require("pyproj")
    try:
        crs = pyproj.CRS.from_user_input(crs_text)
    except pyproj.exceptions.CRSError:
        raise MapFormatError(f"{where}: unknown CRS {crs_text!r}") from None
    if not crs.is_geographic:
        return geoms, crs.to_string()
    tr0 = pyproj.Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
    pts = np.array([p for g in geoms for p in _positions(g)], dtype=np.float64)
    lon, lat = tr0.transform(pts[:, 0].mean(), pts[:, 1].mean())
    from pyproj.aoi import AreaOfInterest
    from pyproj.database import query_utm_crs_info

    info = query_utm_crs_info(datum_name="WGS 84",
                              area_of_interest=AreaOfInterest(lon, lat, lon, lat))
    utm = pyproj.CRS.from_authority(info[0].auth_name, info[0].code)
    tr = pyproj.Transformer.from_crs(crs, utm, always_xy=True)
    return [_map_coords(g, tr.transform) for g in geoms], utm.to_string()


def _positions(geom: dict):
    polys = [geom["coordinates"]] if geom["type"] == "Polygon" else geom["coordinates"]
    for poly in polys:
        for r in poly:
            for p in r:
                yield p[0], p[1]


def _grid(geoms, cell: float, extent, margin: float,
          names: Names | None = None) -> tuple[float, float, int, int]:
    """(xmin, ymax, rows, cols) of the raster grid over ``extent`` or the grown bounds."""
    if extent is None:
        pts = np.array([p for g in geoms for p in _positions(g)], dtype=np.float64)
        x0 = math.floor((pts[:, 0].min() - margin) / cell) * cell
        y0 = math.floor((pts[:, 1].min() - margin) / cell) * cell
        x1 = math.ceil((pts[:, 0].max() + margin) / cell) * cell
        y1 = math.ceil((pts[:, 1].max() + margin) / cell) * cell
    else:
        x0, y0, x1, y1 = (float(v) for v in extent)
    if not (x1 > x0 and y1 > y0):
        raise InputError(f"{spell(names, 'extent')}: ({x0:g}, {y0:g}, {x1:g}, {y1:g}) is empty")
    return x0, y1, math.ceil((y1 - y0) / cell - 1e-9), math.ceil((x1 - x0) / cell - 1e-9)


def import_footprints(
    source: str | os.PathLike | dict,
    *,
    cell_m: float = 2.0,
    extent: tuple[float, float, float, float] | None = None,
    margin_m: float = 6.0,
    level_height_m: float = DEFAULT_LEVEL_HEIGHT_M,
    default_height_m: float | None = None,
    src_crs: str | None = None,
    all_touched: bool = False,
    options: ImportOptions = ImportOptions(),
) -> Imported:
    """Rasterise building footprints into a validated dicpp map (see the module).

    ``options`` (`ImportOptions`) gives the levels, the name (default the file's stem,
    ``footprints`` for a mapping), the depot, the division, the rule for unreachable
    voxels and how messages spell them; ``options.alt_amsl`` is the ground's altitude
    above mean sea level for the map's ``geo`` (footprints carry none): None takes 0 m
    and says so in a warning of the result's ``notes``.

    Returns
    -------
    Imported
        The environment and its origin (projected CRS, top-left corner of the extent);
        ``ground_m`` is None (footprints carry no ground height); ``notes`` count the
        features skipped and say what was assumed.
    """
    names, alt_amsl = options.names, options.alt_amsl
    where = "<geojson>" if isinstance(source, dict) else str(source)
    if not (math.isfinite(cell_m) and cell_m > 0):
        raise InputError(f"{spell(names, 'cell_m')}: must be a positive number of metres, "
                         f"got {cell_m!r}")
    data = _read(source, where)
    feats, skipped = _features(data, where)
    tops = [_heights(f.get("properties") or {}, f"{where}: {label}", level_height_m,
                     default_height_m, names) for f, label in feats]
    geoms, crs = _projected([f["geometry"] for f, _ in feats], _source_crs(data, src_crs), where)
    x0, y1, rows, cols = _grid(geoms, cell_m, extent, margin_m, names)
    require("rasterio")
    from rasterio.features import rasterize
    from rasterio.transform import Affine

    # Feature index + 1 per cell, the tallest feature drawn last so that it wins.
    order = sorted(range(len(feats)), key=lambda n: tops[n][0])
    idx = rasterize(((geoms[n], n + 1) for n in order), out_shape=(rows, cols),
                    transform=Affine(cell_m, 0.0, x0, 0.0, -cell_m, y1), fill=0,
                    all_touched=all_touched, dtype="int32")
    top = np.array([0.0] + [t for t, _ in tops])[idx]
    bottom = np.array([0.0] + [b for _, b in tops])[idx]
    occ = surface_voxels(top, bottom, options.heights_m, cell_m)
    default_name = "footprints" if isinstance(source, dict) else Path(source).stem
    origin = MapOrigin(crs, x0, y1)
    notes = [skipped] if skipped else []
    if alt_amsl is None:
        alt_amsl = 0.0
        notes.append(sea_level_warning(where, names))
    return finish(occ, cell_m, options=options, default_name=default_name, source=where,
                  origin=origin, geo=origin.geo_origin(alt_amsl), top_m=top, bottom_m=bottom,
                  notes=tuple(notes))
