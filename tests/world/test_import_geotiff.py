"""GeoTIFF surface models in (dicpp.world.importers.geotiff), on rasters made here.

Levels are the thesis's (0, 2, ..., 10 m) with 2 m cells, so the slabs are, in metres,
[0, 1], [1, 3], [3, 5], [5, 7], [7, 9], [9, 11]: an obstacle fills every slab whose lower
bound it exceeds, a roof every slab whose upper bound exceeds its underside.
"""

from __future__ import annotations

import numpy as np
import pytest

rasterio = pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
pyproj = pytest.importorskip("pyproj")
from rasterio.transform import Affine  # noqa: E402

from dicpp.errors import (  # noqa: E402
    DepotError,
    MapError,
    MapFormatError,
    UncoverableCellError,
    UnreachableCellError,
)
from dicpp.world import environment_equal, load, save  # noqa: E402
from dicpp.world.importers import ImportOptions, import_geotiff  # noqa: E402
from dicpp.world.importers.geotiff import write_raster  # noqa: E402

CRS = "EPSG:32632"
T = Affine(2.0, 0.0, 500000.0, 0.0, -2.0, 5000010.0)   # north-up, 2 m pixels
G = 100.0   # ground height of the rasters (metres above sea level)


def _columns(env, cells):
    return {c: env.occ[:, c[0], c[1]].astype(int).tolist() for c in cells}


@pytest.fixture
def field(tmp_path):
    """A 5 x 8 field: walls of several heights, a roofed shed in the east, one nodata cell."""
    z = np.full((5, 8), G, np.float32)
    z[1, 1] = G + 1.0     # 1 m wall: slab 0 only (1 > 1 is false)
    z[1, 2] = G + 3.0     # 3 m house: slabs 0, 1
    z[1, 3] = G + 3.5     # 3.5 m: reaches into slab 2 ([3, 5])
    z[3, 1] = G + 10.0    # 10 m tower: slabs 0..5 (10 > 9)
    z[3, 3] = -9999.0     # nodata: unknown, an obstacle everywhere
    z[1:3, 6:8] = G + 5.0  # the shed's roof top
    roof = np.full((5, 8), np.nan, np.float32)
    roof[1:3, 6:8] = G + 3.5   # underside 3.5 m: slab 2 only
    roof[1, 6] = G + 3.0       # underside exactly at slab 1's top: slab 1 stays free
    dsm, rb = tmp_path / "dsm.tif", tmp_path / "roof.tif"
    write_raster(dsm, z, T, CRS, nodata=-9999.0)
    write_raster(rb, roof, T, CRS)
    return dsm, rb


def test_surface_to_voxels_by_hand(field):
    dsm, rb = field
    imp = import_geotiff(dsm, roof_bottom=rb)
    env = imp.env
    assert env.shape == (5, 8) and env.cell_m == 2.0 and env.n_levels == 6
    assert imp.ground_m == G
    assert _columns(env, [(1, 1), (1, 2), (1, 3), (3, 1), (3, 3), (1, 6), (2, 7), (0, 0)]) == {
        (1, 1): [1, 0, 0, 0, 0, 0],
        (1, 2): [1, 1, 0, 0, 0, 0],
        (1, 3): [1, 1, 1, 0, 0, 0],
        (3, 1): [1, 1, 1, 1, 1, 1],
        (3, 3): [1, 1, 1, 1, 1, 1],
        (1, 6): [0, 0, 1, 0, 0, 0],
        (2, 7): [0, 0, 1, 0, 0, 0],
        (0, 0): [0, 0, 0, 0, 0, 0],
    }
    assert int(env.occ.sum()) == 1 + 2 + 3 + 6 + 6 + 4   # nothing else is occupied
    assert env.depot == (0, 0) and env.name == "dsm"
    assert env.whole_zone().type == 2                  # the shed makes the map type 2


def test_origin_is_the_rasters_corner(field):
    imp = import_geotiff(field[0])
    assert (imp.origin.crs, imp.origin.x, imp.origin.y) == (CRS, 500000.0, 5000010.0)
    # UTM 32N: easting 500000 is the central meridian, 9 deg E; ~45.1 deg N at 5000 km.
    lon, lat = imp.origin.lonlat()
    assert lon == pytest.approx(9.0, abs=1e-9) and 45.0 < lat < 45.2


def test_given_ground_height(field):
    # 0.5 m higher ground: the 3.5 m cell stands exactly 3 m, at slab 2's lower bound.
    env = import_geotiff(field[0], ground_m=G + 0.5).env
    assert _columns(env, [(1, 1), (1, 2), (1, 3), (3, 1), (0, 0)]) == {
        (1, 1): [1, 0, 0, 0, 0, 0],
        (1, 2): [1, 1, 0, 0, 0, 0],
        (1, 3): [1, 1, 0, 0, 0, 0],
        (3, 1): [1, 1, 1, 1, 1, 1],
        (0, 0): [0, 0, 0, 0, 0, 0],
    }


def test_ground_below_the_field_leaves_no_free_cell(field):
    with pytest.raises(DepotError, match="no free ground cell"):
        import_geotiff(field[0], ground_m=G - 0.5)   # the bare field is 0.5 m tall


def test_split_auto_types_the_zones(field):
    dsm, rb = field
    env = import_geotiff(dsm, roof_bottom=rb, options=ImportOptions(split="auto")).env
    west, east = env.division
    assert (west.name, west.type, east.name, east.type) == ("west", 1, "east", 2)
    assert east.mask[:, 4:].all() and not east.mask[:, :4].any()   # the boundary nearest 4
    with pytest.raises(MapError, match="no roof"):
        import_geotiff(dsm, options=ImportOptions(split="auto"))


def test_written_folder_loads_back(field, tmp_path):
    dsm, rb = field
    env = import_geotiff(dsm, roof_bottom=rb, options=ImportOptions(split=("col", 5))).env
    save(env, tmp_path / "m")
    assert environment_equal(load(tmp_path / "m"), env)


def test_low_roof_hides_the_ground(field, tmp_path):
    z = np.full((3, 3), G, np.float32)
    z[1, 1] = G + 4.0
    roof = np.full((3, 3), np.nan, np.float32)
    roof[1, 1] = G + 2.0   # into slab 1
    write_raster(tmp_path / "z.tif", z, T, CRS)
    write_raster(tmp_path / "r.tif", roof, T, CRS)
    with pytest.raises(UncoverableCellError, match=r"z\.tif: free ground cell \(1, 1\)"):
        import_geotiff(tmp_path / "z.tif", roof_bottom=tmp_path / "r.tif")


@pytest.mark.parametrize("transform, match", [
    (Affine(2.0, 0.5, 0.0, 0.0, -2.0, 10.0), "rotated"),
    (Affine(2.0, 0.0, 0.0, 0.0, 2.0, 10.0), "south to north"),
    (Affine(2.0, 0.0, 0.0, 0.0, -1.0, 10.0), "not square"),
])
def test_grids_dicpp_cannot_take(tmp_path, transform, match):
    write_raster(tmp_path / "z.tif", np.zeros((2, 2)), transform, CRS)
    with pytest.raises(MapFormatError, match=match):
        import_geotiff(tmp_path / "z.tif")


def test_bad_roof_rasters(field, tmp_path):
    dsm, _ = field
    write_raster(tmp_path / "small.tif", np.zeros((2, 2)), T, CRS)
    with pytest.raises(MapFormatError, match="small.tif: the roof raster's grid"):
        import_geotiff(dsm, roof_bottom=tmp_path / "small.tif")
    high = np.full((5, 8), np.nan, np.float32)
    high[1, 6] = G + 6.0   # above the 5 m top
    write_raster(tmp_path / "high.tif", high, T, CRS)
    with pytest.raises(MapFormatError, match="row 1 col 6 is not below the surface"):
        import_geotiff(dsm, roof_bottom=tmp_path / "high.tif")


def test_not_a_raster(tmp_path):
    (tmp_path / "x.tif").write_text("not a tiff")
    with pytest.raises(MapFormatError, match="x.tif: cannot read the raster"):
        import_geotiff(tmp_path / "x.tif")


def test_geo_origin_places_the_map_on_earth(tmp_path):
    """The corner is where PROJ puts the raster's corner; points across the map land where
    PROJ puts their grid coordinates, within the grid's scale factor (UTM: k < 1)."""
    from dicpp.world.georef import to_geodetic

    x0, y0 = 530000.0, 5040000.0                    # 30 km east of zone 32N's meridian
    z = np.full((50, 60), 120.0, np.float32)
    z[10:14, 10:14] = 126.0
    write_raster(tmp_path / "z.tif", z, Affine(2.0, 0.0, x0, 0.0, -2.0, y0), CRS)
    env = import_geotiff(tmp_path / "z.tif").env
    tr = pyproj.Transformer.from_crs(CRS, "EPSG:4326", always_xy=True)
    lon, lat = tr.transform(x0, y0)
    assert (env.geo.lat, env.geo.lon, env.geo.alt_amsl) == pytest.approx((lat, lon, 120.0),
                                                                          abs=1e-12)
    # grid north east of the central meridian lies clockwise of true north: bearing > 0
    conv = pyproj.Proj(CRS).get_factors(lon, lat).meridian_convergence
    assert env.geo.yaw_deg == pytest.approx(abs(conv), abs=1e-4) and env.geo.yaw_deg > 0.1
    k = pyproj.Proj(CRS).get_factors(lon, lat).meridional_scale
    for row, col in [(0, 60), (50, 0), (50, 60)]:
        glat, glon, _ = to_geodetic(env.geo, col * 2.0, row * 2.0, 0.0)
        ex, ey = pyproj.Transformer.from_crs("EPSG:4326", CRS, always_xy=True).transform(
            float(glon), float(glat))
        dist = np.hypot(col, row) * 2.0
        gx, gy = x0 + col * 2.0, y0 - row * 2.0
        err = np.hypot(ex - gx, ey - gy)
        assert err == pytest.approx(abs(1 - k) * dist, abs=0.01)   # only the scale factor
    save(env, tmp_path / "m")
    assert load(tmp_path / "m").geo == env.geo


def _walled_yard(tmp_path, unknown_ring=False):
    """An 8 x 8 field: a 12 m ring (rows, cols 1-6) round a 2 x 2 yard (rows, cols 3-4)."""
    z = np.full((8, 8), G, np.float32)
    z[1:7, 1:7] = G + 12.0
    z[3:5, 3:5] = G
    if unknown_ring:                    # nodata round the yard: closed at every level
        z[2:6, 2:6] = -9999.0
        z[3:5, 3:5] = G
    z[7, 7] = -9999.0                   # a nodata cell elsewhere: no height, never "tall"
    path = tmp_path / "yard.tif"
    write_raster(path, z, T, CRS, nodata=-9999.0)
    return path


def test_a_ring_taller_than_the_top_level_suggests_the_levels_over_it(tmp_path):
    path = _walled_yard(tmp_path)
    # 4 yard cells x 6 levels, 6 x 6 - 4 ring cells; 12 m fills the slabs up to [11, 13]
    # and leaves [13, 15] free: levels 12 and 14
    with pytest.raises(UnreachableCellError,
                       match=r"24 free voxels cannot be reached .* 32 cells hold obstacles up to "
                             r"12 m, taller than the top level \(10 m\), .* `heights_m "
                             r"0,2,4,6,8,10,12,14` adds"):
        import_geotiff(path)
    env = import_geotiff(path, options=ImportOptions(heights_m=[0, 2, 4, 6, 8, 10, 12, 14])).env
    assert not env.occ[:, 3:5, 3:5].any()


def test_no_levels_suggested_when_more_levels_would_not_open_the_yard(tmp_path):
    with pytest.raises(UnreachableCellError) as e:
        import_geotiff(_walled_yard(tmp_path, unknown_ring=True))
    assert "taller than the top level" not in str(e.value)
    assert 'pass `unreachable="obstacle"`' in str(e.value)
