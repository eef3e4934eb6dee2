"""A small synthetic surface model for the tutorial: a field with buildings and one shed.

    python studies/tutorial_surface_model.py --out tutorial

writes ``tutorial/dsm.tif`` (surface heights, metres above mean sea level) and
``tutorial/roof.tif`` (the shed roof's underside, nodata elsewhere): 30 x 40 cells of
2 m, north-up in UTM zone 32N (EPSG:32632) on a 120 m high plain near Milan. In the
west stand three solid buildings (6 m, 4 m and a 9 m tower); in the east a shed whose
roof, 3.5 m to 5 m above the ground, rests on four corner pillars. Every height is
fixed here, so the map ``dicpp import geotiff`` makes from these rasters is the same
on every machine. Needs rasterio (``pip install dicpp[geo]``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from rasterio.transform import Affine

from dicpp.world.importers.geotiff import write_raster

GROUND_AMSL = 120.0
CELL_M = 2.0
ROWS, COLS = 30, 40
#: Top-left corner of the raster in EPSG:32632 (easting, northing), metres.
CORNER = (515000.0, 5035060.0)
CRS = "EPSG:32632"
NODATA = -9999.0

#: (name, rows, cols, height above the ground in metres) of the solid buildings.
BUILDINGS = [
    ("house", (4, 10), (3, 11), 6.0),
    ("barn", (18, 24), (4, 9), 4.0),
    ("tower", (12, 15), (14, 17), 9.0),
]
#: The shed: footprint, roof underside and roof top above the ground, in metres.
SHED = dict(rows=(8, 18), cols=(27, 36), bottom=3.5, top=5.0)


def surface_model() -> tuple[np.ndarray, np.ndarray]:
    """(surface heights AMSL, roof undersides AMSL with NaN where no roof), float32."""
    dsm = np.full((ROWS, COLS), GROUND_AMSL, np.float32)
    for _, (i0, i1), (j0, j1), h in BUILDINGS:
        dsm[i0:i1, j0:j1] = GROUND_AMSL + h
    (i0, i1), (j0, j1) = SHED["rows"], SHED["cols"]
    dsm[i0:i1, j0:j1] = GROUND_AMSL + SHED["top"]
    roof = np.full((ROWS, COLS), np.nan, np.float32)
    roof[i0:i1, j0:j1] = GROUND_AMSL + SHED["bottom"]
    for i, j in ((i0, j0), (i0, j1 - 1), (i1 - 1, j0), (i1 - 1, j1 - 1)):
        roof[i, j] = np.nan            # the pillars: solid from the ground to the roof top
    return dsm, roof


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, default=Path("tutorial"), help="folder for the rasters")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    dsm, roof = surface_model()
    transform = Affine(CELL_M, 0.0, CORNER[0], 0.0, -CELL_M, CORNER[1])
    write_raster(args.out / "dsm.tif", dsm, transform, CRS, nodata=NODATA)
    write_raster(args.out / "roof.tif", roof, transform, CRS, nodata=NODATA)
    print(f"{args.out / 'dsm.tif'}: {ROWS}x{COLS} cells of {CELL_M:g} m, {CRS}, "
          f"ground {GROUND_AMSL:g} m AMSL")
    print(f"{args.out / 'roof.tif'}: shed roof underside {SHED['bottom']:g} m above the ground")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
