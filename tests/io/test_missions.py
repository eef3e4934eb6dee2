"""Tests of dicpp.io.missions: every file loads back through an independent reader."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from pyproj import Geod

from dicpp.io.missions import FORMATS, build_mission, write_mission
from dicpp.io.missions._mavlink import CMD_IMAGE_START_CAPTURE, CMD_RTL, CMD_TAKEOFF, CMD_WAYPOINT
from dicpp.planning.tour import KIND_COVER, PointTable, tour_from_sequence
from dicpp.world import Environment
from dicpp.world.georef import GeoOrigin, from_geodetic

ORIGIN = GeoOrigin(45.499, 9.2435, 120.0, 25.0)
ALPHA = 60.0


@pytest.fixture(scope="module")
def planned():
    occ = np.zeros((4, 12, 14), bool)
    occ[:3, 4:8, 5:9] = True  # a 5 m block in the middle: paths bend around it
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="block", geo=ORIGIN)
    pts = [[2, 10, 12], [1, 1, 12], [3, 6, 3], [1, 11, 1]]
    tour = tour_from_sequence(PointTable.build(env, pts), [1, 2, 3, 4], zone="all")
    return env, tour, build_mission(env, tour.polyline, tour.kinds, alpha_deg=ALPHA)


@pytest.fixture(scope="module")
def files(planned, tmp_path_factory):
    _, _, m = planned
    d = tmp_path_factory.mktemp("missions")
    out = {f: d / f"m{suffix}" for f, (suffix, _) in FORMATS.items()}
    for f, path in out.items():
        assert write_mission(m, f, path) is True
    return out


#: The ceiling of the block map's fence, by hand: levels at 0, 2, 4, 6 m, so the top
#: level's slab runs from 5 m (midway to 4 m) to 7 m (as far above 6 m as 5 m is below).
CEILING_M = 7.0


def shoelace(x, y) -> float:
    """Twice the signed area of a closed ring (positive: counter-clockwise)."""
    return float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def expected_corners(env) -> list[tuple[float, float]]:
    """(lat, lon) of the map's outer corners, top-left, top-right, bottom-right, bottom-left.

    Computed apart from `dicpp.world.georef`'s topocentric conversion: each corner is a
    geodesic (pyproj.Geod) from the origin, at the bearing and distance its map metres
    have in the tangent plane. Columns point along the bearing yaw + 90 deg, rows along
    yaw + 180 deg (map.yaml's convention); over 28 m the geodesic and the tangent plane
    part by far under a millimetre.
    """
    rows, cols = env.shape
    w, h = cols * env.cell_m, rows * env.cell_m
    geod = Geod(ellps="WGS84")
    out = []
    for x, y in ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h)):
        if x == y == 0.0:
            out.append((ORIGIN.lat, ORIGIN.lon))
            continue
        # x along bearing yaw+90, y along yaw+180: the bearing of (x, y) is yaw+90+atan2(y, x)
        az = ORIGIN.yaw_deg + 90.0 + math.degrees(math.atan2(y, x))
        lon, lat, _ = geod.fwd(ORIGIN.lon, ORIGIN.lat, az, math.hypot(x, y))
        out.append((lat, lon))
    return out


def tour_vertices(tour):
    """The tour's vertices between its two depot visits: what the waypoints are."""
    return tour.polyline[1:-1]


def local_length(origin, lat, lon, alt) -> float:
    x, y, z = from_geodetic(origin, lat, lon, alt)
    return float(np.linalg.norm(np.diff(np.stack([x, y, z], 1), axis=0), axis=1).sum())


def check_waypoints(env, tour, home, wps):
    """Waypoint count and order match the tour; the rebuilt path has the tour's length."""
    inner = tour_vertices(tour)
    assert len(wps) in (len(inner), len(inner) + 1)
    lat, lon, rel = (np.array(c) for c in zip(*wps, strict=True))
    x, y, z = from_geodetic(ORIGIN, lat, lon, ORIGIN.alt_amsl + rel)
    np.testing.assert_allclose(x[: len(inner)], (inner[:, 2] + 0.5) * env.cell_m, atol=0.01)
    np.testing.assert_allclose(y[: len(inner)], (inner[:, 1] + 0.5) * env.cell_m, atol=0.01)
    np.testing.assert_allclose(z[: len(inner)], env.heights_m[inner[:, 0]], atol=0.01)
    path = [home, *wps[: len(inner)], home]
    lat, lon, rel = (np.array(c) for c in zip(*path, strict=True))
    length = local_length(ORIGIN, lat, lon, ORIGIN.alt_amsl + rel)
    want = tour.length * env.cell_m
    assert abs(length - want) <= 0.01 * want / 1000 + 1e-9


def test_wpl_loads_through_pymavlink(planned, files):
    mavwp = pytest.importorskip("pymavlink.mavwp")
    env, tour, m = planned
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(files["wpl"]))
    items = [loader.wp(i) for i in range(loader.count())]
    assert n == len(items)
    home = items[0]
    assert (home.frame, home.command) == (0, CMD_WAYPOINT)
    assert home.x == pytest.approx(float(m.lat[0])) and home.y == pytest.approx(float(m.lon[0]))
    cmds = [it.command for it in items[1:]]
    assert cmds[0] == CMD_TAKEOFF and cmds[-1] == CMD_RTL
    assert cmds.count(CMD_IMAGE_START_CAPTURE) == tour.n_points
    # a camera trigger follows the waypoint of every covering point, in tour order
    wps = [it for it in items[1:] if it.command == CMD_WAYPOINT]
    cover_rows = [n for n, k in enumerate(tour.kinds[1:-1]) if k == KIND_COVER]
    after = [items[1:][i + 1].command for i, it in enumerate(items[1:]) if it.command == 16]
    assert [i for i, c in enumerate(after) if c == CMD_IMAGE_START_CAPTURE] == cover_rows
    assert all(it.frame == 3 for it in wps) and items[1].frame == 3
    check_waypoints(env, tour, (home.x, home.y, 0.0), [(w.x, w.y, w.z) for w in wps])


def test_plan_has_qgcs_documented_fields(planned, files):
    env, tour, m = planned
    plan = json.loads(files["plan"].read_text())
    assert (plan["fileType"], plan["version"]) == ("Plan", 1)
    mission = plan["mission"]
    for key in ("version", "firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed",
                "items", "plannedHomePosition"):  # fmt: skip
        assert key in mission, key
    assert mission["version"] == 2 and len(mission["plannedHomePosition"]) == 3
    items = mission["items"]
    for n, it in enumerate(items, start=1):
        assert it["type"] == "SimpleItem" and it["doJumpId"] == n
        assert isinstance(it["autoContinue"], bool) and len(it["params"]) == 7
        assert it["frame"] in (2, 3)
    cmds = [it["command"] for it in items]
    assert cmds[0] == 22 and cmds[-1] == 20 and cmds.count(2000) == tour.n_points
    wps = [it for it in items if it["command"] == 16]
    assert all(it["frame"] == 3 and it["Altitude"] == it["params"][6] for it in wps)
    holds = [it["params"][0] for it in wps]
    assert holds.count(m.options.hold_s) == tour.n_points
    lat0, lon0, alt0 = mission["plannedHomePosition"]
    assert alt0 == pytest.approx(120.0, abs=0.01)
    check_waypoints(env, tour, (lat0, lon0, 0.0), [tuple(w["params"][4:7]) for w in wps])
    assert items[0]["params"][6] == env.heights_m[tour.polyline[1][0]]  # the first altitude
    assert plan["dicpp"]["takeoff_free"] is True and plan["dicpp"]["warnings"] == []
    assert plan["dicpp"]["flight_s"] == pytest.approx(m.flight.seconds, abs=1e-3)


def test_plan_has_qgcs_geofence_and_rally_point(planned, files):
    # the sections as QGC's GeoFenceController / QGCFencePolygon / RallyPointController
    # load them: the keys each requires and no other, the versions each accepts
    env, tour, m = planned
    plan = json.loads(files["plan"].read_text())
    fence = plan["geoFence"]
    assert set(fence) == {"version", "circles", "polygons"} and fence["version"] == 2
    assert fence["circles"] == []
    (poly,) = fence["polygons"]
    assert set(poly) == {"version", "inclusion", "polygon"}
    assert poly["version"] == 1 and poly["inclusion"] is True
    corners = poly["polygon"]
    assert len(corners) == 4 and all(len(c) == 2 for c in corners)  # not closed, no altitude
    geod = Geod(ellps="WGS84")
    for (lat, lon), (wlat, wlon) in zip(corners, expected_corners(env), strict=True):
        assert geod.inv(lon, lat, wlon, wlat)[2] < 1e-3  # metres
    # clockwise seen from above, as QGC draws its own inclusion polygons
    ring = np.array([[lon, lat] for lat, lon in corners + corners[:1]])
    assert shoelace(ring[:, 0], ring[:, 1]) < 0
    rally = plan["rallyPoints"]
    assert set(rally) == {"version", "points"} and rally["version"] == 2
    (point,) = rally["points"]
    lat0, lon0, _ = plan["mission"]["plannedHomePosition"]
    assert point[:2] == pytest.approx([lat0, lon0], abs=1e-12)
    assert point[2] == env.heights_m[tour.polyline[1][0]]  # the checked takeoff altitude
    summary = plan["dicpp"]["fence"]
    assert summary["max_alt_m"] == CEILING_M
    assert summary["max_alt_amsl"] == pytest.approx(ORIGIN.alt_amsl + CEILING_M)
    assert summary["max_alt_parameters"] == {"PX4": {"GF_MAX_VER_DIST": CEILING_M},
                                             "ArduPilot": {"FENCE_ALT_MAX": CEILING_M}}


def test_the_flown_path_stays_inside_the_fence(planned):
    # every vertex of the flown path, in map metres, inside the corners and below the
    # ceiling; the tallest obstacle (5 m, the top of level 2's slab) is below it too
    env, _, m = planned
    x, y, _ = from_geodetic(ORIGIN, m.fence.lat, m.fence.lon, np.full(4, ORIGIN.alt_amsl))
    rows, cols = env.shape
    np.testing.assert_allclose(x, [0, cols * env.cell_m, cols * env.cell_m, 0], atol=1e-6)
    np.testing.assert_allclose(y, [0, 0, rows * env.cell_m, rows * env.cell_m], atol=1e-6)
    px, py, pz = m.path.xyz_m.T
    assert (px > 0).all() and (px < x[1]).all() and (py > 0).all() and (py < y[2]).all()
    assert pz.max() < m.fence.max_alt_m == CEILING_M and 5.0 < m.fence.max_alt_m


def test_kml_parses_strictly(planned, files):
    etree = pytest.importorskip("lxml.etree")
    env, tour, m = planned
    root = etree.fromstring(files["kml"].read_bytes(), etree.XMLParser(recover=False))
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    (line,) = root.findall(".//k:LineString", ns)
    assert line.findtext("k:altitudeMode", namespaces=ns) == "relativeToGround"
    coords = [tuple(map(float, c.split(","))) for c in line.findtext("k:coordinates",
                                                                    namespaces=ns).split()]
    assert len(coords) == len(m.roles)
    lon, lat, rel = (np.array(c) for c in zip(*coords, strict=True))
    np.testing.assert_allclose(rel, m.path.xyz_m[:, 2])
    assert local_length(ORIGIN, lat, lon, ORIGIN.alt_amsl + rel) == pytest.approx(
        m.flight.length_m, abs=0.01)
    polys = root.findall(".//k:MultiGeometry/k:Polygon", ns)  # the footprints
    assert len(polys) == tour.n_points
    geod = Geod(ellps="WGS84")
    points = root.findall(".//k:MultiGeometry/k:Point", ns)
    for pt, poly in zip(points, polys, strict=True):
        plon, plat, h = map(float, pt.findtext("k:coordinates", namespaces=ns).split(","))
        ring = poly.findtext(".//k:coordinates", namespaces=ns).split()
        rlon, rlat = zip(*[map(float, c.split(",")[:2]) for c in ring], strict=True)
        d = geod.inv([plon] * len(ring), [plat] * len(ring), rlon, rlat)[2]
        np.testing.assert_allclose(d, h * math.tan(math.radians(ALPHA)), atol=1e-3)
    data = {d.get("name"): d.findtext("k:value", namespaces=ns)
            for d in root.findall(".//k:Data", ns)}  # fmt: skip
    assert data["takeoff_free"] == "true" and float(data["flight_s"]) > 0
    # the fence: one extruded polygon at the ceiling, closed, counter-clockwise
    (fence,) = [p for p in root.findall("k:Document/k:Placemark/k:Polygon", ns)]
    assert fence.findtext("k:extrude", namespaces=ns) == "1"
    assert fence.findtext("k:altitudeMode", namespaces=ns) == "relativeToGround"
    ring = np.array([list(map(float, c.split(","))) for c in
                     fence.findtext(".//k:coordinates", namespaces=ns).split()])  # fmt: skip
    assert len(ring) == 5 and (ring[0] == ring[-1]).all()
    np.testing.assert_allclose(ring[:, 2], CEILING_M)
    assert shoelace(ring[:, 0], ring[:, 1]) > 0
    # the plan's clockwise corners, reversed: bottom-left, bottom-right, top-right, top-left
    for (lon, lat), (wlat, wlon) in zip(ring[:4, :2], expected_corners(env)[::-1], strict=True):
        assert geod.inv(lon, lat, wlon, wlat)[2] < 1e-3  # metres


def test_geojson_has_the_same_content(planned, files):
    env, tour, m = planned
    fc = json.loads(files["geojson"].read_text())
    assert fc["type"] == "FeatureCollection"
    kinds = [f["properties"]["kind"] for f in fc["features"]]
    assert kinds.count("tour") == 1 and kinds.count("home") == 1
    assert kinds.count("fence") == 1 and kinds.count("rally") == 1
    fence_f = fc["features"][kinds.index("fence")]
    assert fence_f["properties"]["max_alt_m"] == CEILING_M
    ring = fence_f["geometry"]["coordinates"][0]
    assert len(ring) == 5 and {p[2] for p in ring} == {ORIGIN.alt_amsl + CEILING_M}
    assert kinds.count("cover") == kinds.count("footprint") == tour.n_points
    tour_f = fc["features"][kinds.index("tour")]
    coords = tour_f["geometry"]["coordinates"]
    lon, lat, alt = (np.array(c) for c in zip(*coords, strict=True))
    assert local_length(ORIGIN, lat, lon, alt) == pytest.approx(m.flight.length_m, abs=0.01)
    covers = [f["properties"] for f in fc["features"] if f["properties"]["kind"] == "cover"]
    orders = [c["order"] for c in covers]
    assert orders == list(range(1, tour.n_points + 1))
    for f in fc["features"]:
        if f["geometry"]["type"] == "Polygon":
            ring = np.array(f["geometry"]["coordinates"][0])
            assert (ring[0] == ring[-1]).all()
            # RFC 7946: exterior rings counter-clockwise (positive shoelace area)
            x, y = ring[:, 0], ring[:, 1]
            assert shoelace(x, y) > 0


def test_blocked_takeoff_is_said_in_the_files(tmp_path, caplog):
    occ = np.zeros((3, 4, 4), bool)
    occ[2, 0, 0] = True  # a roof over the depot at 4 m
    env = Environment(occ, [0, 2, 4], cell_m=2.0, name="roofed", geo=ORIGIN)
    poly, kinds = [[0, 0, 0], [1, 1, 1], [2, 3, 3], [1, 1, 1], [0, 0, 0]], [0, 2, 1, 2, 0]
    m = build_mission(env, poly, kinds, alpha_deg=ALPHA)
    assert m.takeoff_free  # the first altitude is 2 m, below the roof
    poly, kinds = [[0, 0, 0], [2, 3, 3], [0, 0, 0]], [0, 1, 0]
    with caplog.at_level("WARNING", logger="dicpp.io.missions"):
        m = build_mission(env, poly, kinds, alpha_deg=ALPHA)
    assert not m.takeoff_free and "takeoff column" in caplog.text
    assert write_mission(m, "plan", tmp_path / "r.plan") is False
    plan = json.loads((tmp_path / "r.plan").read_text())
    assert plan["dicpp"]["takeoff_free"] is False
    assert any("takeoff column" in w for w in plan["dicpp"]["warnings"])
    write_mission(m, "kml", tmp_path / "r.kml")
    assert b"takeoff column" in (tmp_path / "r.kml").read_bytes()


def test_no_origin_is_refused_with_the_way_to_add_one():
    env = Environment(np.zeros((2, 3, 3), bool), [0, 2], name="plain")
    with pytest.raises(ValueError, match=r"map 'plain' has no geodetic origin: add `geo:"):
        build_mission(env, [[0, 0, 0], [1, 2, 2], [0, 0, 0]], [0, 1, 0], alpha_deg=ALPHA)


def test_kmz_holds_the_kml_as_doc_kml_and_repeats_byte_for_byte(planned, files):
    import zipfile

    from dicpp.io.missions import kmz_bytes

    _, _, m = planned
    with zipfile.ZipFile(files["kmz"]) as z:
        assert z.namelist() == ["doc.kml"]
        assert z.read("doc.kml") == files["kml"].read_bytes()
    assert kmz_bytes(m) == files["kmz"].read_bytes()


def _free_udp_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_plan_loads_through_mavsdks_qgc_importer(files):
    """MAVSDK's importer needs a vehicle: a second MAVSDK instance plays the autopilot
    over a loopback UDP link, so the plan is read by MAVSDK's own parser offline."""
    pytest.importorskip("mavsdk.mavsdk", reason="mavsdk (MAVSDK 4, in-process) not installed")
    from mavsdk.component_type import ComponentType
    from mavsdk.mavsdk import Configuration, Mavsdk
    from mavsdk.plugins.mission_raw.mission_raw import MissionRaw

    port = _free_udp_port()
    vehicle = Mavsdk(Configuration.create_with_component_type(ComponentType.AUTOPILOT))
    vehicle.add_any_connection(f"udpout://127.0.0.1:{port}")
    station = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    station.add_any_connection(f"udpin://127.0.0.1:{port}")
    system = station.first_autopilot(10.0)
    assert system is not None, "the loopback autopilot was not discovered"
    imported = MissionRaw(system).import_qgroundcontrol_mission(str(files["plan"]))
    ours = json.loads(files["plan"].read_text())["mission"]["items"]
    got = imported.mission_items
    assert [(i.command, i.frame) for i in got] == [(it["command"], it["frame"]) for it in ours]
    for i, it in zip(got, ours, strict=True):
        if it["command"] == CMD_WAYPOINT:  # MAVLink INT frames: degrees x 1e7
            assert i.x == round(it["params"][4] * 1e7) and i.y == round(it["params"][5] * 1e7)
            assert i.z == pytest.approx(it["params"][6])
    # the fence as MAVSDK uploads it: one MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
    # (5001) per corner, param 1 the vertex count; the rally point as
    # MAV_CMD_NAV_RALLY_POINT (5100) in frame 3 (altitude relative to home)
    plan = json.loads(files["plan"].read_text())
    corners = plan["geoFence"]["polygons"][0]["polygon"]
    fence = imported.geofence_items
    assert [(i.command, i.param1) for i in fence] == [(5001, 4.0)] * 4
    assert [(i.x, i.y) for i in fence] == [(round(a * 1e7), round(b * 1e7)) for a, b in corners]
    (rally,) = imported.rally_items
    lat, lon, alt = plan["rallyPoints"]["points"][0]
    assert (rally.command, rally.frame) == (5100, 3)
    assert (rally.x, rally.y, rally.z) == (round(lat * 1e7), round(lon * 1e7), pytest.approx(alt))


def test_kml_validates_against_the_ogc_kml_22_schema(files):
    # the OGC KML 2.2 schema as fastkml ships it (with the atom, xAL and gx schemas it
    # imports): the defect it catches, <ExtendedData> before <Style> in <Document>, was
    # refused by strict readers
    etree = pytest.importorskip("lxml.etree")
    fastkml = pytest.importorskip("fastkml")
    from pathlib import Path

    xsd = Path(fastkml.__file__).parent / "schema" / "ogckml22.xsd"
    schema = etree.XMLSchema(etree.parse(str(xsd)))
    doc = etree.parse(str(files["kml"]))
    assert schema.validate(doc), "\n".join(str(e) for e in schema.error_log)
