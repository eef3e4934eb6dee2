"""Missions out: a planned tour as files a ground station, an autopilot or a GIS loads.

`build_mission` turns a tour (voxel polyline and kinds) of a geo-referenced map
(`dicpp.world.georef`) into a `Mission`: the flown path of `dicpp.planning.flight`
(vertical takeoff above the depot, the tour, return above the depot, landing), its
check (the takeoff column above the depot must be free up to the first altitude,
and likewise the other extra legs; a blocked one becomes a warning in the files'
metadata, a log line on ``dicpp.io.missions`` and ``Mission.takeoff_free`` False),
its flight-time estimate, WGS84 coordinates of every vertex and its `Fence` (the
map's extent as an inclusion polygon, a ceiling at the top of the map's airspace, a
rally point above the depot). The writers:

=========  ==========  ================================================================
format     suffix      content
=========  ==========  ================================================================
plan       .plan       QGroundControl JSON plan, mission version 2, with the geofence
                       and rally point (`_mavlink`)
wpl        .waypoints  ``QGC WPL 110`` text, the same items (`_mavlink`)
kml        .kml        Google Earth: the tour as a 3D line, covering points and their
                       ground footprints, the geofence and rally point (`_gis`)
kmz        .kmz        the same KML zipped as ``doc.kml`` (`_gis`)
geojson    .geojson    QGIS: the same content as RFC 7946 features (`_gis`)
=========  ==========  ================================================================

Every writer replaces its file atomically (`dicpp._atomic`) and returns whether the
takeoff column is free.

Examples
--------
>>> import json, tempfile, pathlib
>>> import numpy as np
>>> from dicpp.world import Environment
>>> from dicpp.world.georef import GeoOrigin
>>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0, name="tiny",
...                   geo=GeoOrigin(45.5, 9.25, 120.0))
>>> m = build_mission(env, [[0, 0, 0], [1, 2, 2], [0, 0, 0]], [0, 1, 0], alpha_deg=60)
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> write_mission(m, "plan", d / "tiny.plan")
True
>>> [i["command"] for i in json.loads((d / "tiny.plan").read_text())["mission"]["items"]]
[22, 16, 2000, 16, 20]
"""

from __future__ import annotations

import os

from dicpp.errors import InputError
from dicpp.io.missions._gis import (
    geojson_dict,
    kml_bytes,
    kmz_bytes,
    write_geojson,
    write_kml,
    write_kmz,
)
from dicpp.io.missions._mavlink import mission_items, plan_dict, wpl_text, write_plan, write_wpl
from dicpp.io.missions._mission import NO_GEO_HINT, Fence, Mission, build_mission

__all__ = [
    "FORMATS",
    "Fence",
    "NO_GEO_HINT",
    "Mission",
    "build_mission",
    "check_formats",
    "geojson_dict",
    "kml_bytes",
    "kmz_bytes",
    "mission_items",
    "plan_dict",
    "wpl_text",
    "write_geojson",
    "write_kml",
    "write_kmz",
    "write_mission",
    "write_plan",
    "write_wpl",
]

#: Format name -> (file suffix, writer).
FORMATS = {
    "plan": (".plan", write_plan),
    "wpl": (".waypoints", write_wpl),
    "kml": (".kml", write_kml),
    "kmz": (".kmz", write_kmz),
    "geojson": (".geojson", write_geojson),
}


def check_formats(formats, field: str = "export", error: type[InputError] = InputError):
    """``formats`` (names, or one comma-separated string) as a tuple of known names.

    >>> check_formats("plan,kml"), check_formats(["wpl"])
    (('plan', 'kml'), ('wpl',))
    >>> check_formats("gpx")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    dicpp.errors.InputError: export: unknown format 'gpx'; known formats are plan, wpl, kml, ...
    """
    if isinstance(formats, str):
        formats = [f for f in formats.split(",") if f.strip()]
    out = []
    for f in formats:
        name = str(f).strip().lower()
        if name not in FORMATS:
            raise error(
                f"{field}: unknown format {f!r}; known formats are {', '.join(FORMATS)}"
            )
        if name not in out:
            out.append(name)
    return tuple(out)


def write_mission(m: Mission, fmt: str, path: str | os.PathLike) -> bool:
    """Write ``m`` in format ``fmt`` (a key of `FORMATS`); return whether the takeoff is free."""
    (name,) = check_formats([fmt], "format")
    return FORMATS[name][1](m, path)
