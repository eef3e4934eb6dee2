"""Building footprints in (dicpp.world.importers.footprints), on GeoJSON written here.

Thesis levels with 2 m cells: slab lower bounds 0, 1, 3, 5, 7, 9 m and upper bounds
1, 3, 5, 7, 9, 11 m. Over the extent (0, 0, 24, 12), row i has its centre at
y = 11 - 2i and column j at x = 2j + 1, so a footprint [4, 8] x [4, 8] takes rows 2, 3
and columns 2, 3 (a cell belongs when its centre is inside).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
pyproj = pytest.importorskip("pyproj")

from dicpp.errors import InputError, MapFormatError  # noqa: E402
from dicpp.world.importers import import_footprints  # noqa: E402


def _square(x0, y0, x1, y1):
    return {"type": "Polygon", "coordinates": [[[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]]}


def _fc(features, crs="EPSG:32632"):
    fc = {"type": "FeatureCollection",
          "features": [{"type": "Feature", "properties": p, "geometry": g} for g, p in features]}
    if crs:
        fc["crs"] = {"type": "name", "properties": {"name": crs}}
    return fc


VILLAGE = [
    (_square(4, 4, 8, 8), {"height": "7 m"}),                      # slabs 0..3
    (_square(10, 4, 14, 8), {"building:levels": 1}),               # 3 m: slabs 0, 1
    (_square(12, 4, 14, 6), {"height": 9}),                        # taller part: slabs 0..4
    (_square(16, 4, 20, 8), {"height": 5, "min_height": 3.5}),     # a roof: slab 2
]


def test_footprints_to_voxels_by_hand(tmp_path):
    path = tmp_path / "village.geojson"
    path.write_text(json.dumps(_fc(VILLAGE)))
    imp = import_footprints(path, cell_m=2.0, extent=(0, 0, 24, 12))
    env = imp.env
    assert env.shape == (6, 12) and env.name == "village"
    col = {c: env.occ[:, c[0], c[1]].astype(int).tolist()
           for c in [(2, 2), (3, 3), (2, 5), (2, 6), (3, 6), (3, 5), (2, 8), (3, 9), (0, 0)]}
    assert col == {
        (2, 2): [1, 1, 1, 1, 0, 0], (3, 3): [1, 1, 1, 1, 0, 0],
        (2, 5): [1, 1, 0, 0, 0, 0], (2, 6): [1, 1, 0, 0, 0, 0], (3, 5): [1, 1, 0, 0, 0, 0],
        (3, 6): [1, 1, 1, 1, 1, 0],
        (2, 8): [0, 0, 1, 0, 0, 0], (3, 9): [0, 0, 1, 0, 0, 0],
        (0, 0): [0, 0, 0, 0, 0, 0],
    }
    assert int(env.occ.sum()) == 4 * 4 + 3 * 2 + 1 * 5 + 4 * 1
    assert (imp.origin.crs, imp.origin.x, imp.origin.y, imp.ground_m) == ("EPSG:32632", 0, 12, None)


def test_level_height_and_default_height():
    fc = _fc([(_square(4, 4, 8, 8), {"building:levels": 2}), (_square(10, 4, 14, 8), {})])
    env = import_footprints(fc, extent=(0, 0, 24, 12), level_height_m=2.5,
                            default_height_m=0.5).env
    assert env.occ[:, 2, 2].astype(int).tolist() == [1, 1, 1, 0, 0, 0]    # 5 m: 5 > 3, not 5
    assert env.occ[:, 2, 5].astype(int).tolist() == [1, 0, 0, 0, 0, 0]    # 0.5 m


def test_default_extent_is_the_bounds_grown_and_snapped():
    imp = import_footprints(_fc([(_square(4, 4, 8, 8), {"height": 2})]), margin_m=2.0)
    assert (imp.origin.x, imp.origin.y, imp.env.shape) == (2.0, 10.0, (4, 4))
    assert imp.env.occ[0].astype(int).tolist() == [[0, 0, 0, 0], [0, 1, 1, 0],
                                                   [0, 1, 1, 0], [0, 0, 0, 0]]


def test_all_touched_takes_cells_the_outline_crosses():
    fc = _fc([(_square(4.5, 4.5, 7.5, 7.5), {"height": 2})])   # centres 5 and 7 still inside
    assert import_footprints(fc, extent=(0, 0, 12, 12)).env.occ[0].sum() == 4
    wide = import_footprints(fc, extent=(0, 0, 12, 12), all_touched=True).env.occ[0]
    assert wide.sum() == 4                                      # the outline stays in 4 cells
    fc = _fc([(_square(3.5, 3.5, 8.5, 8.5), {"height": 2})])
    assert import_footprints(fc, extent=(0, 0, 12, 12)).env.occ[0].sum() == 4
    assert import_footprints(fc, extent=(0, 0, 12, 12), all_touched=True).env.occ[0].sum() == 16


def test_lon_lat_footprints_are_projected_to_utm():
    utm = pyproj.Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)
    x0, y0 = 515000.0, 5040000.0                                  # near Milan, zone 32N
    ring = [utm.transform(x0 + dx, y0 + dy) for dx, dy in
            [(10, 10), (30, 10), (30, 30), (10, 30), (10, 10)]]
    fc = {"type": "FeatureCollection", "features": [{"type": "Feature",
          "properties": {"height": 4}, "geometry": {"type": "Polygon", "coordinates": [ring]}}]}
    imp = import_footprints(fc, extent=(x0, y0, x0 + 40, y0 + 40))
    assert imp.origin.crs == "EPSG:32632"
    footprint = imp.env.occ[0]
    assert footprint.sum() == 100 and footprint[5:15, 5:15].all()


@pytest.mark.parametrize("props, geom, match", [
    ({}, _square(4, 4, 8, 8), r"features\[0\]: no height or building:levels"),
    ({"height": "tall"}, _square(4, 4, 8, 8), r"features\[0\]\.height: expected a number"),
    ({"height": -3}, _square(4, 4, 8, 8), r"height: must be a finite height >= 0"),
    ({"height": 4, "min_height": 4}, _square(4, 4, 8, 8), "min_height 4 m is not below"),
    ({"height": 4}, {"type": "Point", "coordinates": [1, 2]},
     r"no building footprints among 1 features \(Point 1\)"),
    ({"height": 4}, {"type": "Circle", "coordinates": [1, 2]},
     r"features\[0\]: geometry must be a GeoJSON geometry .* got 'Circle'"),
    ({"height": 4}, "Polygon", r"features\[0\]: geometry must be a GeoJSON geometry object "
                               r"or null, got a str"),
    ({"building:levels": "three"}, _square(4, 4, 8, 8),
     r"features\[0\]\.building:levels: expected a number of levels, got 'three'"),
    ({"building:levels": "3 m"}, _square(4, 4, 8, 8), "expected a number of levels"),
    ({"building:levels": -1}, _square(4, 4, 8, 8), "must be a finite number of levels >= 0"),
    ({"height": 4, "building:min_level": "x"}, _square(4, 4, 8, 8),
     r"building:min_level: expected a number of levels"),
])
def test_bad_features(props, geom, match):
    with pytest.raises(MapFormatError, match=match):
        import_footprints(_fc([(geom, props)]), extent=(0, 0, 12, 12))


def test_bad_files_and_arguments(tmp_path):
    (tmp_path / "x.geojson").write_text("{not json")
    with pytest.raises(MapFormatError, match=r"x.geojson: invalid JSON at line 1"):
        import_footprints(tmp_path / "x.geojson")
    with pytest.raises(MapFormatError, match="unknown CRS 'EPSG:nope'"):
        import_footprints(_fc(VILLAGE, crs="EPSG:nope"))
    with pytest.raises(InputError, match="extent: .* is empty"):
        import_footprints(_fc(VILLAGE), extent=(5, 0, 5, 12))
    with pytest.raises(InputError, match="cell_m: must be a positive"):
        import_footprints(_fc(VILLAGE), cell_m=0.0)
    assert np.isfinite(import_footprints(_fc(VILLAGE)).origin.x)
