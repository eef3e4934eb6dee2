"""A GeoTIFF surface model -> dicpp map (needs rasterio, the ``geo`` extra).

The raster's first band holds, per cell, the height of the top of whatever stands
there (a digital surface model: ground, roofs, walls), in metres of the raster's
vertical datum. The ground is the raster's minimum, or ``ground_m`` when given
(cells below it count as ground). An optional second raster of the same grid holds
the height of a roof's underside where a roof spans free ground (a shed); elsewhere
it is nodata (or NaN), meaning solid from the ground up. Heights become voxels by the
surface rule of `dicpp.world.importers._common`; nodata cells of the surface model
are unknown, hence obstacles at every level.

The raster must be north-up (no rotation terms) with square pixels, whose side is
the map's ``cell_m``; row 0 of the raster is row 0 of the map. Its CRS and transform
give the map's origin: the top-left corner of pixel (0, 0), which becomes the map's
``geo`` (`dicpp.world.georef.GeoOrigin`: that corner's WGS84 position, the ground
height as ``alt_amsl`` - so the raster's heights should be above mean sea level - and
the true bearing of the grid's north as ``yaw_deg``). Cells keep the raster's pixel
size: a projected grid's metres differ from ground metres by its scale factor
(UTM: within 0.04 % near the central meridian, up to 0.1 % at a zone's edge).

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from rasterio.transform import Affine
>>> path = pathlib.Path(tempfile.mkdtemp()) / "dsm.tif"
>>> z = np.full((4, 6), 100.0, np.float32); z[1:3, 3:5] = 105.0   # a 5 m house
>>> write_raster(path, z, Affine(2, 0, 500000, 0, -2, 5000008), "EPSG:32632")
>>> imp = import_geotiff(path)
>>> imp.env.occ[:, 1, 3].tolist(), imp.ground_m, imp.origin.crs
([True, True, True, False, False, False], 100.0, 'EPSG:32632')
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from dicpp.errors import InputError, MapFormatError
from dicpp.world.importers._common import (
    Imported,
    MapOrigin,
    finish,
    require,
    surface_voxels,
)
from dicpp.world.importers.options import ImportOptions, spell

__all__ = ["import_geotiff", "read_raster", "write_raster"]


def read_raster(path: str | os.PathLike):
    """(heights with NaN for nodata, transform, CRS string or None) of band 1 of ``path``."""
    rasterio = require("rasterio")
    try:
        with rasterio.open(path) as src:
            band = src.read(1, masked=True).astype(np.float64)
            transform, crs = src.transform, src.crs
    except rasterio.errors.RasterioError as e:
        raise MapFormatError(f"{path}: cannot read the raster ({e})") from None
    data = np.ma.filled(band, np.nan)
    return data, transform, (crs.to_string() if crs is not None else None)


def write_raster(path: str | os.PathLike, data: np.ndarray, transform, crs: str | None,
                 nodata: float | None = None) -> None:
    """Write ``data`` as a one-band float32 GeoTIFF (what the tests and tutorial make)."""
    rasterio = require("rasterio")
    data = np.asarray(data, dtype=np.float32)
    with rasterio.open(path, "w", driver="GTiff", height=data.shape[0], width=data.shape[1],
                       count=1, dtype="float32", crs=crs, transform=transform,
                       nodata=nodata) as dst:
        dst.write(data, 1)


def _cell_size(path, transform) -> float:
    """The side of the raster's square, north-up pixels."""
    if transform.b != 0 or transform.d != 0:
        raise MapFormatError(f"{path}: the raster is rotated (transform {tuple(transform)[:6]}); "
                             "warp it north-up first (gdalwarp)")
    if transform.e >= 0:
        raise MapFormatError(f"{path}: the raster's rows run south to north (pixel height "
                             f"{transform.e:g}); dicpp needs row 0 at the north")
    if not np.isclose(transform.a, -transform.e, rtol=1e-9, atol=0):
        raise MapFormatError(f"{path}: pixels are {transform.a:g} x {-transform.e:g}, not square; "
                             "resample to square cells first")
    return float(transform.a)


def _roof_bottom(path, top_abs, transform, crs, ground: float) -> np.ndarray:
    """Roof undersides in metres above ground (0 where solid), checked against the surface."""
    rb, rt, rcrs = read_raster(path)
    if rb.shape != top_abs.shape or tuple(rt)[:6] != tuple(transform)[:6] or rcrs != crs:
        raise MapFormatError(f"{path}: the roof raster's grid ({rb.shape[0]}x{rb.shape[1]}, "
                             f"{rcrs}) differs from the surface model's "
                             f"({top_abs.shape[0]}x{top_abs.shape[1]}, {crs})")
    bottom = np.where(np.isnan(rb), 0.0, np.maximum(rb - ground, 0.0))
    bad = np.argwhere((bottom > 0) & ~(rb < top_abs))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise MapFormatError(f"{path}: roof underside {rb[i, j]:g} m at row {i} col {j} is not "
                             f"below the surface there ({top_abs[i, j]:g} m)")
    return bottom


def import_geotiff(
    path: str | os.PathLike,
    *,
    roof_bottom: str | os.PathLike | None = None,
    ground_m: float | None = None,
    options: ImportOptions = ImportOptions(),
) -> Imported:
    """Read a surface model (and roof undersides) into a validated dicpp map.

    Parameters
    ----------
    path : path-like
        GeoTIFF of surface heights (band 1), metres.
    roof_bottom : path-like, optional
        GeoTIFF on the same grid: height of a roof's underside, nodata where none.
    ground_m : float, optional
        Height of the ground in the raster's datum (the map's ``geo.alt_amsl``); default
        the raster's minimum.
    options : ImportOptions
        The levels, the map's name (default the file's stem), depot, division and what
        to do with unreachable voxels, and how messages spell them (`ImportOptions`).
        ``options.alt_amsl`` is refused: the ground height is the altitude.

    Returns
    -------
    Imported
        The environment, the origin (CRS, top-left corner), the ground height and the
        notes on what the import changed.

    Examples
    --------
    >>> import_geotiff("dsm.tif", options=ImportOptions(alt_amsl=120.0))
    Traceback (most recent call last):
    dicpp.errors.InputError: alt_amsl: a GeoTIFF's ground altitude is its ground height in \
the raster's datum; give ground_m (default the raster's minimum)
    """
    names = options.names
    if options.alt_amsl is not None:
        raise InputError(f"{spell(names, 'alt_amsl')}: a GeoTIFF's ground altitude is its ground "
                         f"height in the raster's datum; give {spell(names, 'ground_m')} "
                         "(default the raster's minimum)")
    top_abs, transform, crs = read_raster(path)
    cell = _cell_size(path, transform)
    if np.isnan(top_abs).all():
        raise MapFormatError(f"{path}: every cell is nodata")
    ground = float(np.nanmin(top_abs)) if ground_m is None else float(ground_m)
    top = np.maximum(top_abs - ground, 0.0)           # NaN (unknown) stays NaN
    bottom = None
    if roof_bottom is not None:
        bottom = _roof_bottom(roof_bottom, top_abs, transform, crs, ground)
    occ = surface_voxels(top, bottom, options.heights_m, cell)
    origin = MapOrigin(crs, float(transform.c), float(transform.f))
    return finish(occ, cell, options=options, default_name=Path(path).stem, source=str(path),
                  origin=origin, geo=origin.geo_origin(ground), ground_m=ground, top_m=top,
                  bottom_m=bottom)
