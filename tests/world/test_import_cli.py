"""``python -m dicpp.world import ...``: the map folder written, its origin printed, bad input."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from dicpp.cli.world import main
from dicpp.errors import DepotError, UnreachableCellError
from dicpp.world import load

_ROOT = str(Path(__file__).resolve().parents[2])


def test_import_ros_writes_a_map_folder(tmp_path, capsys):
    Image.fromarray(np.array([[254, 254, 0], [254, 254, 254]], np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 2.0\norigin: [0, 0, 0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    out = tmp_path / "maps" / "lab"
    args = ["import", "ros", str(tmp_path / "m.yaml"), str(tmp_path / "m.yaml"),
            "--heights", "0,2", "--depot", "1,0", "--out", str(out)]
    assert main(args) == 0
    env = load(out)
    assert env.name == "lab" and env.depot == (1, 0) and env.cell_m == 2.0
    assert env.occ.astype(int).tolist() == [[[0, 0, 1], [0, 0, 0]]] * 2
    printed = capsys.readouterr().out
    assert f"{out}: 2x3 cells of 2 m, 2 levels, depot (1, 0)" in printed
    assert "origin: local frame, corner (0.000, 4.000), yaw 0 deg" in printed


def test_import_footprints_with_a_split(tmp_path, capsys):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    sq = [[[4, 4], [8, 4], [8, 8], [4, 8], [4, 4]]]
    shed = [[[16, 4], [20, 4], [20, 8], [16, 8], [16, 4]]]
    fc = {"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "EPSG:3857"}},
          "features": [
              {"type": "Feature", "properties": {"height": 7},
               "geometry": {"type": "Polygon", "coordinates": sq}},
              {"type": "Feature", "properties": {"height": 5, "min_height": 3.5},
               "geometry": {"type": "Polygon", "coordinates": shed}}]}
    (tmp_path / "b.geojson").write_text(json.dumps(fc))
    out = tmp_path / "town"
    assert main(["import", "footprints", str(tmp_path / "b.geojson"), "--extent", "0", "0",
                 "24", "12", "--split", "auto", "--out", str(out)]) == 0
    env = load(out)
    assert [(z.name, z.type) for z in env.division] == [("west", 1), ("east", 2)]
    assert "zones: west (type 1), east (type 2)" in capsys.readouterr().out


def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 1\n")
    out = tmp_path / "never"
    assert main(["import", "ros", str(tmp_path / "m.yaml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "origin: missing" in err
    assert not out.exists()
    assert main(["import", "ros", str(tmp_path / "m.yaml"), "--split", "diag",
                 "--out", str(out)]) == 2
    assert "--split: expected col=N, row=N or auto" in capsys.readouterr().err


def test_help_lists_the_options(capsys):
    with pytest.raises(SystemExit):
        main(["import", "geotiff", "--help"])
    text = capsys.readouterr().out
    for opt in ("--roof-bottom", "--ground", "--heights", "--depot", "--split", "--unreachable",
                "--out", "--name"):
        assert opt in text


# --- real data as users meet it (issue 26): the `dicpp import` command, output by hand ---

def _feature(fid, props, geom):
    f = {"type": "Feature", "properties": props, "geometry": geom}
    if fid is not None:
        f["id"] = fid
    return f


def _square(x0, y0, x1, y1, hole=None):
    rings = [[[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]]
    if hole:
        a, b, c, d = hole
        rings.append([[a, b], [a, d], [c, d], [c, b], [a, b]])
    return {"type": "Polygon", "coordinates": rings}


def _osm(features):
    """A FeatureCollection as osmtogeojson writes it (with a legacy crs, for metres by hand)."""
    return {"type": "FeatureCollection", "features": features,
            "crs": {"type": "name", "properties": {"name": "EPSG:32632"}}}


def _osm_village(**change):
    """Over the extent (0, 0, 24, 12) with 2 m cells: row i at y = 11 - 2i, col j at x = 2j + 1."""
    props = {
        "way/1": {"building": "yes", "height": "7"},            # rows 2-3, cols 2-3: slabs 0..3
        "way/2": {"building": "house", "building:levels": "1"},  # 3 m, cols 5-6: slabs 0, 1
        "way/3": {"building": "no", "height": 20},               # not a building: skipped
        "way/4": {"landuse": "grass"},                           # no building tag: skipped
        "relation/7": {"@id": "relation/7", "building": "yes", "height": 2},  # (1, 10): 0, 1
    }
    for k, v in change.items():
        props[k.replace("_", "/")].update(v)
    square7 = _square(20, 8, 22, 10)
    return _osm([
        _feature("way/1", props["way/1"], _square(4, 4, 8, 8)),
        _feature("way/2", props["way/2"], _square(10, 4, 14, 8)),
        _feature("way/3", props["way/3"], _square(16, 4, 20, 8)),
        _feature("way/4", props["way/4"], _square(0, 0, 24, 2)),
        _feature("node/5", {"amenity": "bench"}, {"type": "Point", "coordinates": [1, 1]}),
        _feature("way/6", {"highway": "residential"},
                 {"type": "LineString", "coordinates": [[0, 11], [24, 11]]}),
        _feature(None, props["relation/7"],
                 {"type": "MultiPolygon", "coordinates": [square7["coordinates"]]}),
    ])


def _write(tmp_path, data, name="osm.geojson"):
    (tmp_path / name).write_text(json.dumps(data))
    return str(tmp_path / name)


def test_osm_export_skips_what_is_no_building(tmp_path, capsys):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    from dicpp.cli import main as dicpp

    src = _write(tmp_path, _osm_village())
    out = tmp_path / "village"
    assert dicpp(["import", "footprints", src, "--extent", "0", "0", "24", "12",
                  "--out", str(out)]) == 0
    env = load(out)
    expect = np.zeros((6, 6, 12), bool)
    expect[:4, 2:4, 2:4] = True         # way/1, 7 m
    expect[:2, 2:4, 5:7] = True         # way/2, one storey of 3 m
    expect[:2, 1, 10] = True            # relation/7, 2 m
    assert (env.occ == expect).all()
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"note: {src}: skipped 4 of 7 features that are no building footprints: Point 1, "
        "LineString 1, polygon not a building 2 (the file tags buildings, so a polygon "
        "without `building`, or with building=no, is not one)",
        f"warning: {src}: the ground's altitude is assumed 0 m above sea level "
        "(geo.alt_amsl, the altitude of home in the missions); give --alt-amsl M",
    ]
    assert yaml.safe_load((out / "map.yaml").read_text())["geo"]["alt_amsl"] == 0


def test_footprints_without_building_tags_take_every_polygon(tmp_path, capsys):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    from dicpp.cli import main as dicpp

    src = _write(tmp_path, _osm([
        _feature(None, {"height": 5}, _square(4, 4, 8, 8)),
        _feature(None, {"name": "a bench"}, {"type": "Point", "coordinates": [1, 1]})]))
    out = tmp_path / "plain"
    assert dicpp(["import", "footprints", src, "--extent", "0", "0", "12", "12",
                  "--alt-amsl", "120", "--out", str(out)]) == 0
    assert int(load(out).occ.sum()) == 4 * 3          # 5 m: slabs 0..2 (lower bounds 0, 1, 3)
    assert capsys.readouterr().err.splitlines() == [
        f"note: {src}: skipped 1 of 2 features that are no building footprints: Point 1"]
    assert yaml.safe_load((out / "map.yaml").read_text())["geo"]["alt_amsl"] == 120


@pytest.mark.parametrize("change, message", [
    ({"way_2": {"building:levels": "two"}},
     "feature way/2.building:levels: expected a number of levels, got 'two'"),
    ({"relation_7": {"height": "high"}},
     "feature relation/7.height: expected a number of metres, got 'high'"),
    ({"way_1": {"height": None}},
     "feature way/1: no height or building:levels (give a default height, --default-height)"),
])
def test_osm_errors_name_the_feature_id(tmp_path, capsys, change, message):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    from dicpp.cli import main as dicpp

    src = _write(tmp_path, _osm_village(**change))
    assert dicpp(["import", "footprints", src, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {src}: {message}\n"


def _courtyard(tmp_path):
    """A 12 m ring of buildings, 2 cells thick, round a 4 x 4 cell courtyard (rows, cols 4-7)."""
    ring = _square(4, 4, 20, 20, hole=(8, 8, 16, 16))
    return _write(tmp_path, _osm([_feature("way/1", {"building": "yes", "height": 12}, ring)]))


def test_a_block_taller_than_the_top_level_suggests_heights(tmp_path, capsys):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    from dicpp.cli import main as dicpp

    src = _courtyard(tmp_path)
    args = ["import", "footprints", src, "--extent", "0", "0", "24", "24", "--alt-amsl", "0"]
    assert dicpp([*args, "--out", str(tmp_path / "no")]) == 2
    err = capsys.readouterr().err
    # 16 courtyard cells x 6 levels; 8 x 8 - 4 x 4 ring cells; 12 m fills level 12 (12 > 11)
    # but not level 14 (12 < 13): those are the levels that let the UAV over the ring
    assert err.startswith(f"error: {src}: 96 free voxels cannot be reached")
    assert err.count("\n") == 1
    assert "give `--unreachable obstacle` to treat them as obstacles" in err
    assert ("48 cells hold obstacles up to 12 m, taller than the top level (10 m), so the UAV "
            "cannot fly over them: `--heights 0,2,4,6,8,10,12,14` adds the levels") in err
    out = tmp_path / "tall"
    assert dicpp([*args, "--heights", "0,2,4,6,8,10,12,14", "--out", str(out)]) == 0
    env = load(out)
    assert not env.occ[:, 4:8, 4:8].any() and env.occ[:7, 2:10, 2:10].sum() == 48 * 7


def test_unreachable_obstacle_says_how_many_voxels_it_filled(tmp_path, capsys):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    from dicpp.cli import main as dicpp

    src = _courtyard(tmp_path)
    out = tmp_path / "filled"
    assert dicpp(["import", "footprints", src, "--extent", "0", "0", "24", "24", "--alt-amsl",
                  "0", "--unreachable", "obstacle", "--out", str(out)]) == 0
    env = load(out)
    assert env.occ[:, 4:8, 4:8].all() and int(env.occ.sum()) == 48 * 6 + 96
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(
        "note: --unreachable obstacle: filled 96 free voxels the UAV cannot reach from the "
        "depot (closed yards or rooms) as obstacles; 48 cells hold obstacles up to 12 m")


def test_hints_name_the_flags_the_user_typed(tmp_path, capsys):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    from dicpp.cli import main as dicpp
    from dicpp.world.importers import ImportOptions, import_footprints

    src = _courtyard(tmp_path)
    assert dicpp(["import", "footprints", src, "--extent", "0", "0", "24", "24",
                  "--depot", "3,3", "--out", str(tmp_path / "x")]) == 2
    assert capsys.readouterr().err == (
        f"error: {src}: --depot: (3, 3) is on an obstacle at the ground\n")
    assert dicpp(["import", "footprints", src, "--cell", "0", "--out", str(tmp_path / "x")]) == 2
    assert "error: --cell: must be a positive number of metres" in capsys.readouterr().err
    assert dicpp(["import", "footprints", src, "--heights", "2,4",
                  "--out", str(tmp_path / "x")]) == 2
    assert f"error: {src}: --heights: must start at 0" in capsys.readouterr().err
    # called from Python, the same checks name the keywords
    with pytest.raises(DepotError, match=r"osm.geojson: depot: \(3, 3\) is on an obstacle"):
        import_footprints(src, extent=(0, 0, 24, 24), options=ImportOptions(depot=(3, 3)))
    with pytest.raises(UnreachableCellError, match='pass `unreachable="obstacle"`'):
        import_footprints(src, extent=(0, 0, 24, 24))


def test_every_flag_named_in_hints_is_an_import_option(capsys):
    from dicpp.cli.importing import FLAGS

    options = set()
    for source in ("geotiff", "footprints", "ros"):
        with pytest.raises(SystemExit):
            main(["import", source, "--help"])
        options |= set(re.findall(r"--[a-z-]+", capsys.readouterr().out))
    assert set(FLAGS.values()) <= options


def _ros_map(tmp_path, origin="[-10.0, -5.0, 0.0]", rows=4, cols=6):
    Image.fromarray(np.full((rows, cols), 254, np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(f"image: m.pgm\nresolution: 1.0\norigin: {origin}\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return str(tmp_path / "m.yaml")


def test_a_ros_map_alone_names_height_image(tmp_path, capsys):
    m = _ros_map(tmp_path)
    assert main(["import", "ros", m, "--out", str(tmp_path / "x")]) == 2
    assert capsys.readouterr().err == (
        "error: maps: 1 ROS map for 6 levels (--heights 0,2,4,6,8,10); a ROS map alone is a "
        "footprint: give its heights with --height-image, or give one map per level\n")


@pytest.mark.parametrize("origin, corner, yaw_deg", [
    ("[-10.0, -5.0, 0.0]", (-10.0, -1.0), 30.0),            # top-left = lower-left + 4 rows
    (f"[1.0, 2.0, {math.pi / 2}]", (-3.0, 2.0), -60.0),      # rows run along +x: 4 m west
])
def test_import_ros_takes_a_geodetic_origin(tmp_path, capsys, origin, corner, yaw_deg):
    pyproj = pytest.importorskip("pyproj")
    m = _ros_map(tmp_path, origin)
    out = tmp_path / "geo"
    assert main(["import", "ros", m, m, "--heights", "0,2", "--lat", "45.5", "--lon", "9.25",
                 "--yaw-deg", "30", "--alt-amsl", "120", "--out", str(out)]) == 0
    assert capsys.readouterr().err == ""
    geo = yaml.safe_load((out / "map.yaml").read_text())["geo"]
    # the frame's +y axis points at bearing 30, so a frame vector (x, y) points at
    # 30 + atan2(x, y) degrees; the image's up direction is +y turned by the origin's yaw
    az, _, dist = pyproj.Geod(ellps="WGS84").inv(9.25, 45.5, geo["lon"], geo["lat"])
    # (the map's plane lies at alt_amsl, 120 m above the ellipsoid the geodesic runs on:
    # lengths on the ground are shorter by R / (R + 120), 1 - 1.9e-5, see dicpp.world.georef)
    assert dist == pytest.approx(math.hypot(*corner) * 6.371e6 / (6.371e6 + 120), rel=1e-6)
    want = 30.0 + math.degrees(math.atan2(corner[0], corner[1]))
    assert (az - want + 180) % 360 - 180 == pytest.approx(0.0, abs=1e-5)
    assert geo["alt_amsl"] == 120 and geo["yaw_deg"] == pytest.approx(yaw_deg)


def test_import_ros_geo_needs_lat_and_lon_and_warns_of_sea_level(tmp_path, capsys):
    m = _ros_map(tmp_path)
    args = ["import", "ros", m, m, "--heights", "0,2"]
    assert main([*args, "--lat", "45.5", "--yaw-deg", "10", "--out", str(tmp_path / "x")]) == 2
    assert capsys.readouterr().err == (
        "error: --lat and --lon: give both, the WGS84 position of the map frame's origin "
        "(--yaw-deg need them)\n")
    out = tmp_path / "sea"
    assert main([*args, "--lat", "45.5", "--lon", "9.25", "--out", str(out)]) == 0
    assert capsys.readouterr().err == (
        f"warning: {m}: the ground's altitude is assumed 0 m above sea level (geo.alt_amsl, the "
        "altitude of home in the missions); give --alt-amsl M\n")
    assert yaml.safe_load((out / "map.yaml").read_text())["geo"]["alt_amsl"] == 0
    local = tmp_path / "local"
    assert main([*args, "--out", str(local)]) == 0
    assert capsys.readouterr().err == ""                    # no geo, no altitude to assume
    assert "geo" not in yaml.safe_load((local / "map.yaml").read_text())


def test_osm_import_as_a_command_keeps_results_and_notes_apart(tmp_path):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    src = _write(tmp_path, _osm_village())
    run = subprocess.run([sys.executable, "-m", "dicpp.cli", "import", "footprints", src,
                          "--alt-amsl", "35", "--out", "village"], capture_output=True, text=True,
                         cwd=tmp_path, env={**os.environ, "PYTHONPATH": _ROOT}, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("village: ") and "geo: lat" in run.stdout
    assert run.stderr.splitlines() == [
        f"note: {src}: skipped 4 of 7 features that are no building footprints: Point 1, "
        "LineString 1, polygon not a building 2 (the file tags buildings, so a polygon "
        "without `building`, or with building=no, is not one)"]
