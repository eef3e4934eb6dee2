"""A `Mission` for GIS tools: KML (Google Earth) and GeoJSON (QGIS), with the same content.

Both files hold:

* the tour as a 3D line through every vertex of the flown path (home, takeoff
  point, the tour's vertices, return point, home), altitudes relative to the ground
  (KML ``altitudeMode`` ``relativeToGround``; GeoJSON: the third coordinate is the
  altitude above sea level, alt_amsl of the origin plus the height, and every
  feature also has ``rel_alt_m``);
* every covering point as a 3D point, numbered in visiting order, with its height,
  level and the radius r = h tan(alpha) of its ground footprint;
* every footprint as a ground polygon: the geodesic circle of radius r about the
  point's ground position (64 vertices, pyproj.Geod), which is what the camera cone
  meets on flat ground;
* the geofence (`dicpp.io.missions._mission.Fence`): the map's extent as a polygon
  at the ceiling's altitude (KML: extruded to the ground, so Google Earth draws its
  walls), its ring closed and counter-clockwise, and the rally point above the depot;
* the mission's summary (flight time, distances, the takeoff check and its warnings,
  the origin, the fence): KML ``ExtendedData`` of the document, GeoJSON
  ``properties`` of the tour feature.

GeoJSON is RFC 7946: [longitude, latitude(, altitude)] positions, exterior rings
counter-clockwise. (RFC 7946 means ellipsoidal heights; dicpp writes heights above
sea level, as the map's origin gives them, off by the local geoid undulation.) KML is
OGC KML 2.2, built with lxml.
"""

from __future__ import annotations

import io
import json
import os
import zipfile

import numpy as np
from lxml import etree
from pyproj import Geod

from dicpp._atomic import write_bytes_atomic, write_text_atomic
from dicpp.io.missions._mission import Mission

__all__ = ["FOOTPRINT_VERTICES", "KML_NS", "footprint_ring", "geojson_dict", "kml_bytes",
           "write_geojson", "write_kml"]  # fmt: skip

KML_NS = "http://www.opengis.net/kml/2.2"
FOOTPRINT_VERTICES = 64
_GEOD = Geod(ellps="WGS84")


def footprint_ring(lat: float, lon: float, radius_m: float) -> list[tuple[float, float]]:
    """(lon, lat) of a closed counter-clockwise geodesic circle of ``radius_m`` about a point.

    >>> ring = footprint_ring(45.5, 9.25, 10.0)
    >>> len(ring), ring[0] == ring[-1]
    (65, True)
    """
    az = -np.linspace(0.0, 360.0, FOOTPRINT_VERTICES, endpoint=False)  # counter-clockwise
    lons, lats, _ = _GEOD.fwd(np.full_like(az, lon), np.full_like(az, lat), az,
                              np.full_like(az, radius_m))  # fmt: skip
    ring = [(float(a), float(b)) for a, b in zip(lons, lats, strict=True)]
    return ring + ring[:1]


def _fence_ring(m: Mission) -> list[tuple[float, float]]:
    """(lon, lat) of the fence's corners as a closed counter-clockwise ring.

    The fence lists them clockwise (top-left, top-right, bottom-right, bottom-left):
    reversed, they run counter-clockwise, as RFC 7946 wants an exterior ring.
    """
    ring = [(float(a), float(b)) for a, b in zip(m.fence.lon, m.fence.lat, strict=True)][::-1]
    return ring + ring[:1]


def _cover_points(m: Mission):
    """(order, vertex index) of every covering point of the flown path."""
    return list(enumerate((int(n) for n in m.covers), start=1))


def _summary_text(value) -> str:
    return value if isinstance(value, str) else json.dumps(value)


# --------------------------------------------------------------------------- KML
def _el(parent, tag: str, text=None, **attrs):
    e = etree.SubElement(parent, f"{{{KML_NS}}}{tag}", **attrs)
    if text is not None:
        e.text = str(text)
    return e


def _kml_style(doc, sid: str, line: str, width: str, poly: str | None = None) -> None:
    style = _el(doc, "Style", id=sid)
    ls = _el(style, "LineStyle")
    _el(ls, "color", line)
    _el(ls, "width", width)
    if poly is not None:
        _el(_el(style, "PolyStyle"), "color", poly)


def _kml_tour(doc, m: Mission) -> None:
    pm = _el(doc, "Placemark")
    _el(pm, "name", f"{m.name}: tour ({m.flight.seconds:.0f} s)")
    _el(pm, "styleUrl", "#tour")
    ls = _el(pm, "LineString")
    _el(ls, "altitudeMode", "relativeToGround")
    coords = " ".join(
        f"{lo!r},{la!r},{h!r}" for lo, la, h in zip(m.lon.tolist(), m.lat.tolist(),
                                                     m.rel_alt.tolist(), strict=True)
    )  # fmt: skip
    _el(ls, "coordinates", coords)


def _kml_cover(folder, m: Mission, order: int, n: int) -> None:
    lat, lon, h, r = (float(v[n]) for v in (m.lat, m.lon, m.rel_alt, m.footprint_m))
    pm = _el(folder, "Placemark")
    _el(pm, "name", str(order))
    _el(pm, "description", f"covering point {order}: {h:g} m above ground, "
                           f"footprint radius {r:.2f} m, voxel {tuple(m.path.voxels[n].tolist())}")
    _el(pm, "styleUrl", "#footprint")
    multi = _el(pm, "MultiGeometry")
    pt = _el(multi, "Point")
    _el(pt, "altitudeMode", "relativeToGround")
    _el(pt, "coordinates", f"{lon!r},{lat!r},{h!r}")
    poly = _el(multi, "Polygon")
    _el(poly, "altitudeMode", "clampToGround")
    ring = _el(_el(poly, "outerBoundaryIs"), "LinearRing")
    _el(ring, "coordinates", " ".join(f"{a!r},{b!r},0" for a, b in footprint_ring(lat, lon, r)))


def _kml_fence(doc, m: Mission) -> None:
    f = m.fence
    pm = _el(doc, "Placemark")
    _el(pm, "name", f"geofence: map extent, ceiling {f.max_alt_m:g} m")
    _el(pm, "description", "inclusion polygon of the map's extent up to the top of its "
                           f"airspace, {f.max_alt_m:g} m above home ({f.max_alt_amsl:g} m AMSL)")
    _el(pm, "styleUrl", "#fence")
    poly = _el(pm, "Polygon")
    _el(poly, "extrude", "1")
    _el(poly, "altitudeMode", "relativeToGround")
    ring = _el(_el(poly, "outerBoundaryIs"), "LinearRing")
    _el(ring, "coordinates", " ".join(f"{a!r},{b!r},{f.max_alt_m!r}" for a, b in _fence_ring(m)))
    rally = _el(doc, "Placemark")
    _el(rally, "name", "rally point")
    lat, lon, alt = f.rally
    _el(rally, "description", f"rally (safe) point {alt:g} m above the depot")
    pt = _el(rally, "Point")
    _el(pt, "altitudeMode", "relativeToGround")
    _el(pt, "coordinates", f"{lon!r},{lat!r},{alt!r}")


def kml_bytes(m: Mission) -> bytes:
    """The KML document of ``m`` (module docstring), UTF-8."""
    root = etree.Element(f"{{{KML_NS}}}kml", nsmap={None: KML_NS})
    doc = _el(root, "Document")
    _el(doc, "name", m.name)
    _el(doc, "description", "; ".join(m.warnings) or "dicpp coverage mission")
    # OGC KML 2.2 orders a feature's children: styles before ExtendedData, both before
    # the document's own features (strict readers refuse another order)
    _kml_style(doc, "tour", "ff0000ff", "3")
    _kml_style(doc, "footprint", "ff00aaff", "1", poly="3300aaff")
    _kml_style(doc, "fence", "ff0000ff", "2", poly="1a0000ff")
    data = _el(doc, "ExtendedData")
    for key, value in m.summary().items():
        _el(_el(data, "Data", name=key), "value", _summary_text(value))
    _kml_tour(doc, m)
    home = _el(doc, "Placemark")
    _el(home, "name", "home (depot)")
    pt = _el(home, "Point")
    _el(pt, "coordinates", f"{float(m.lon[0])!r},{float(m.lat[0])!r},0")
    _kml_fence(doc, m)
    folder = _el(doc, "Folder")
    _el(folder, "name", f"covering points ({m.flight.n_photos}) and footprints")
    for order, n in _cover_points(m):
        _kml_cover(folder, m, order, n)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def write_kml(m: Mission, path: str | os.PathLike) -> bool:
    """Write the KML of ``m`` atomically; return whether the takeoff is free."""
    write_bytes_atomic(path, kml_bytes(m))
    return m.takeoff_free


def kmz_bytes(m: Mission) -> bytes:
    """The KMZ of ``m``: its KML as ``doc.kml``, the first entry of a zip archive.

    Google Earth reads the first ``.kml`` entry of a KMZ as the document (KML reference,
    "KMZ files"), so the archive holds that one file, deflated, with a fixed timestamp
    so that the same mission gives the same bytes.
    """
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        info = zipfile.ZipInfo("doc.kml", date_time=(1980, 1, 1, 0, 0, 0))
        info.compress_type = zipfile.ZIP_DEFLATED
        z.writestr(info, kml_bytes(m))
    return buf.getvalue()


def write_kmz(m: Mission, path: str | os.PathLike) -> bool:
    """Write the KMZ of ``m`` atomically; return whether the takeoff is free."""
    write_bytes_atomic(path, kmz_bytes(m))
    return m.takeoff_free


# --------------------------------------------------------------------------- GeoJSON
def geojson_dict(m: Mission) -> dict:
    """The GeoJSON FeatureCollection of ``m`` (module docstring)."""
    line = [[float(lo), float(la), float(a)] for lo, la, a in zip(m.lon, m.lat, m.alt_amsl,
                                                                  strict=True)]  # fmt: skip
    tour = {
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": line},
        "properties": {"kind": "tour", "roles": [str(r) for r in m.roles],
                       "rel_alt_m": m.rel_alt.tolist(), **m.summary()},
    }  # fmt: skip
    features = [tour]
    home = [float(m.lon[0]), float(m.lat[0]), float(m.alt_amsl[0])]
    features.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": home},
                     "properties": {"kind": "home", "rel_alt_m": 0.0}})  # fmt: skip
    f = m.fence
    top = f.max_alt_amsl
    fence_props = {"kind": "fence", "inclusion": True, "max_alt_m": f.max_alt_m,
                   "max_alt_amsl": top}  # fmt: skip
    ring = [[lo, la, top] for lo, la in _fence_ring(m)]
    features.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                     "properties": fence_props})  # fmt: skip
    lat, lon, alt = f.rally
    features.append({"type": "Feature",
                     "geometry": {"type": "Point", "coordinates": [lon, lat, m.geo.alt_amsl + alt]},
                     "properties": {"kind": "rally", "rel_alt_m": alt}})  # fmt: skip
    for order, n in _cover_points(m):
        lat, lon, r = float(m.lat[n]), float(m.lon[n]), float(m.footprint_m[n])
        props = {"order": order, "level": int(m.path.voxels[n, 0]),
                 "rel_alt_m": float(m.rel_alt[n]), "footprint_radius_m": r}  # fmt: skip
        features.append({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [lon, lat, float(m.alt_amsl[n])]},
            "properties": {"kind": "cover", **props},
        })  # fmt: skip
        ring = [list(p) for p in footprint_ring(lat, lon, r)]
        features.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                         "properties": {"kind": "footprint", **props}})  # fmt: skip
    return {"type": "FeatureCollection", "name": m.name, "features": features}


def write_geojson(m: Mission, path: str | os.PathLike) -> bool:
    """Write the GeoJSON of ``m`` atomically; return whether the takeoff is free."""
    write_text_atomic(path, json.dumps(geojson_dict(m), indent=1, allow_nan=False) + "\n")
    return m.takeoff_free

