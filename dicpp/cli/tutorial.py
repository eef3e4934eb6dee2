"""``dicpp tutorial``: the tutorial's surface model from the installed package, and its steps.

Usage::

    dicpp tutorial [--out DIR]        (default ./tutorial; also python -m dicpp.cli tutorial)

Writes ``DIR/dsm.tif`` and ``DIR/roof.tif`` and prints their paths, then the commands
that take them to a flight plan (`steps`, the ones docs/grid-to-flight.md walks
through). Needs rasterio (``pip install 'dicpp-uav[geo]'``); without it, one
``error:`` line naming that extra and exit status 2.

The surface model (`surface_model`): 30 x 40 cells of 2 m, a plain 120 m above mean
sea level near Milan, north-up in UTM zone 32N (EPSG:32632); in the west three solid
buildings (6 m, 4 m and a 9 m tower), in the east a shed whose roof, 3.5 m to 5 m
above the ground, rests on four corner pillars. `write_rasters` writes it as the two
GeoTIFFs the tutorial imports (``dsm.tif``, the surface; ``roof.tif``, the shed roof's
underside, NaN elsewhere). Every height is fixed here, so the map ``dicpp import
geotiff`` makes from these rasters is the same on every machine. The model lives with
its command, not in `dicpp.world`: it is data for a walk-through, not a map the
planners ship (and the stage cache's code key, `dicpp.campaign.cache`, stays as it is).

Examples
--------
>>> steps("tut")[0]
'dicpp import geotiff tut/dsm.tif --roof-bottom tut/roof.tif --split auto --out tut/farm'
>>> dsm, roof = surface_model()
>>> dsm.shape, float(dsm.min()), float(dsm.max() - GROUND_AMSL)
((30, 40), 120.0, 9.0)
>>> int((~np.isnan(roof)).sum()) == 10 * 9 - 4   # the shed's roof, less its four pillars
True
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

from dicpp import install_hint
from dicpp.cli._help import plain_help
from dicpp.errors import MissingDependencyError, refusing

__all__ = ["STEPS", "main", "steps", "surface_model", "write_rasters"]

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


def write_rasters(out: str | os.PathLike) -> tuple[Path, Path]:
    """Write ``out/dsm.tif`` and ``out/roof.tif`` (folder made if needed); their paths.

    Raises
    ------
    MissingDependencyError
        rasterio is not installed.
    """
    try:
        from rasterio.transform import from_origin
    except ImportError as e:
        raise MissingDependencyError(
            f"the tutorial's rasters need rasterio ({e}); {install_hint('geo')}") from None
    from dicpp.world.importers.geotiff import write_raster

    transform = from_origin(*CORNER, CELL_M, CELL_M)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    dsm, roof = surface_model()
    paths = out / "dsm.tif", out / "roof.tif"
    write_raster(paths[0], dsm, transform, CRS, nodata=NODATA)
    write_raster(paths[1], roof, transform, CRS, nodata=NODATA)
    return paths


#: The commands of the tutorial after the rasters, ``{d}`` the tutorial's folder.
STEPS = (
    "dicpp import geotiff {d}/dsm.tif --roof-bottom {d}/roof.tif --split auto --out {d}/farm",
    "dicpp show {d}/farm --out {d}/farm.png",
    "dicpp plan env=custom env.path={d}/farm fov=85 merge=2 export=plan,kml "
    "paths.results_dir={d}/results",
    "dicpp report {d}/results/runs/default --out {d}/report",
    "dicpp export {d}/results/runs/default/farm-fov85-merge2 --formats wpl,kmz,geojson",
)


def steps(folder: str) -> list[str]:
    """The tutorial's commands for the folder ``folder`` (as the user typed it)."""
    d = folder.rstrip("/") or "/"
    return [s.format(d=d) for s in STEPS]


def _parser(prog: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n")[0])
    p.add_argument("--out", default="tutorial",
                   help="folder for the rasters and the tutorial's files (default tutorial)")
    return plain_help(p)


@refusing
def main(argv: list[str] | None = None, prog: str = "python -m dicpp.cli tutorial") -> int:
    """Run the command line (named ``prog`` in its help and errors); return the exit status."""
    args = _parser(prog).parse_args(argv)
    dsm, roof = write_rasters(Path(args.out))
    print(f"{dsm}: {ROWS}x{COLS} cells of {CELL_M:g} m, {CRS}, ground {GROUND_AMSL:g} m AMSL")
    print(f"{roof}: shed roof underside {SHED['bottom']:g} m above the ground")
    print("next, from this folder:")
    for line in steps(args.out):
        print(f"  {line}")
    return 0
