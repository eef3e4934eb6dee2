"""The ``import`` subcommand of ``dicpp`` (and of ``python -m dicpp.world``): real maps in.

Usage::

    python -m dicpp.world import geotiff DSM.tif [--roof-bottom ROOF.tif] [--ground M] --out DIR
    python -m dicpp.world import footprints B.geojson [--cell 2] [--extent X0 Y0 X1 Y1] --out DIR
    python -m dicpp.world import ros L0.yaml [L1.yaml ...] --out DIR
    python -m dicpp.world import ros MAP.yaml --height-image H.png [--height-scale 0.1] --out DIR
    ... [--alt-amsl M]                          # footprints, ros: the ground's altitude
    ... [--lat DEG --lon DEG [--yaw-deg DEG]]   # ros: where the map frame's origin lies

Every source takes ``--heights`` (levels in metres, default 0,2,4,6,8,10), ``--depot
ROW,COL``, ``--name``, ``--split col=N|row=N|auto`` (two zones; the roofed side is type
2) and ``--unreachable error|obstacle``: with ``--alt-amsl``, these flags become one
`dicpp.world.importers.ImportOptions` (`import_options`, the one place that reads
them), handed to whichever importer runs. The map folder is written by
`dicpp.world.save` (atomically); the command prints it, the map's size and its origin
on stdout, and the importer's notes (features skipped, voxels filled, an altitude
assumed) on stderr. Errors and hints name the flags, not the importers' keywords.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from dicpp.errors import InputError

if TYPE_CHECKING:
    from dicpp.world.importers import ImportOptions

__all__ = ["FLAGS", "add_import_parser", "import_options", "run_import"]

#: The fields of `ImportOptions` and the importers' keywords, and the flags that set
#: them, for their messages (`dicpp.world.importers.options.Names`).
FLAGS = {
    "heights_m": "--heights", "name": "--name", "depot": "--depot", "split": "--split",
    "unreachable": "--unreachable", "ground_m": "--ground", "cell_m": "--cell",
    "extent": "--extent", "default_height_m": "--default-height",
    "level_height_m": "--level-height", "alt_amsl": "--alt-amsl", "lat": "--lat",
    "lon": "--lon", "yaw_deg": "--yaw-deg", "height_image": "--height-image",
    "height_scale_m": "--height-scale",
}


def _heights(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        msg = f"expected metres separated by commas, got {text!r}"
        raise argparse.ArgumentTypeError(msg) from None


def _depot(text: str) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected ROW,COL, got {text!r}") from None
    return r, c


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, required=True, help="map folder to write (replaced)")
    p.add_argument("--heights", type=_heights, default=None,
                   help="level heights in metres above the ground (default 0,2,4,6,8,10)")
    p.add_argument("--name", help="the map's name (default: the --out folder's name)")
    p.add_argument("--depot", type=_depot, help="depot ROW,COL (default: first free ground cell)")
    p.add_argument("--split", default=None,
                   help="divide into two zones at col=N or row=N, or auto (the roofed side is "
                        "type 2); default: undivided (plan it with merge=whole_map)")
    p.add_argument("--unreachable", choices=("error", "obstacle"), default="error",
                   help="free voxels the UAV cannot reach: refuse (default) or make obstacles")


def _alt_amsl(p: argparse.ArgumentParser) -> None:
    p.add_argument("--alt-amsl", type=float,
                   help="ground altitude above mean sea level for the map's geo (default 0, "
                        "with a warning)")


def add_import_parser(sub) -> None:
    """Add ``import`` with its three sources to the subparsers ``sub``."""
    imp = sub.add_parser("import", help="write a dicpp map folder from a real map",
                         description=__doc__.split("\n")[0])
    src = imp.add_subparsers(dest="source", required=True)
    g = src.add_parser("geotiff", help="a GeoTIFF surface model (needs rasterio)")
    g.add_argument("raster", type=Path, help="surface heights, metres (band 1)")
    g.add_argument("--roof-bottom", type=Path,
                   help="GeoTIFF on the same grid: roof undersides, nodata where no roof")
    g.add_argument("--ground", type=float, help="ground height in metres (default: raster min)")
    _common(g)
    f = src.add_parser("footprints", help="GeoJSON building footprints with heights")
    f.add_argument("geojson", type=Path, help="Polygon/MultiPolygon features")
    f.add_argument("--cell", type=float, default=2.0, help="cell side in metres (default 2)")
    f.add_argument("--extent", type=float, nargs=4, metavar=("X0", "Y0", "X1", "Y1"),
                   help="ground extent in the projected CRS (default: footprints + margin)")
    f.add_argument("--margin", type=float, default=6.0, help="margin around them (default 6 m)")
    f.add_argument("--level-height", type=float, default=3.0,
                   help="metres per building:levels storey (default 3)")
    f.add_argument("--default-height", type=float,
                   help="height of features with neither height nor building:levels")
    f.add_argument("--src-crs", help="CRS of the coordinates (default: file's crs, else WGS84)")
    _alt_amsl(f)
    f.add_argument("--all-touched", action="store_true",
                   help="a cell belongs to every footprint its outline touches (default: centre)")
    _common(f)
    r = src.add_parser("ros", help="ROS map_server / Nav2 maps: one per level, or one + heights")
    r.add_argument("maps", type=Path, nargs="+", help="map YAML files, level 0 first")
    r.add_argument("--height-image", type=Path, help="heights of the occupied pixels (one map)")
    r.add_argument("--height-scale", type=float, default=0.1,
                   help="metres per unit of the height image (default 0.1)")
    r.add_argument("--lat", type=float,
                   help="WGS84 latitude of the map frame's origin (x = y = 0), for the map's geo")
    r.add_argument("--lon", type=float, help="WGS84 longitude of the map frame's origin")
    r.add_argument("--yaw-deg", type=float,
                   help="compass bearing of the map frame's +y axis, degrees clockwise from "
                        "north (default 0: x east, y north, as REP 103)")
    _alt_amsl(r)
    _common(r)


def import_options(args) -> ImportOptions:
    """The `ImportOptions` of the parsed flags ``args``, spelled by `FLAGS` in messages.

    The one place that maps the shared flags to the importers' options; ``--name``
    defaults to the ``--out`` folder's name, ``--alt-amsl`` to None where a source has
    no such flag (geotiff).

    Examples
    --------
    >>> import argparse
    >>> args = argparse.Namespace(heights=[0.0, 2.0], name=None, out=Path("maps/yard"),
    ...                           depot=None, split="auto", unreachable="error")
    >>> o = import_options(args)
    >>> o.heights_m, o.name, o.split, o.alt_amsl, o.names["depot"]
    ((0.0, 2.0), 'yard', 'auto', None, '--depot')
    """
    from dicpp.world.importers import THESIS_HEIGHTS_M, ImportOptions, parse_split

    return ImportOptions(heights_m=args.heights or THESIS_HEIGHTS_M,
                         name=args.name or args.out.name, depot=args.depot,
                         split=parse_split(args.split), unreachable=args.unreachable,
                         alt_amsl=getattr(args, "alt_amsl", None), names=FLAGS)


def _imported(args, options):
    from dicpp.world import importers

    if args.source == "geotiff":
        return importers.import_geotiff(args.raster, roof_bottom=args.roof_bottom,
                                        ground_m=args.ground, options=options)
    if args.source == "footprints":
        return importers.import_footprints(
            args.geojson, cell_m=args.cell, extent=args.extent, margin_m=args.margin,
            level_height_m=args.level_height, default_height_m=args.default_height,
            src_crs=args.src_crs, all_touched=args.all_touched, options=options)
    return importers.import_ros(args.maps, height_image=args.height_image,
                                height_scale_m=args.height_scale, lat=args.lat, lon=args.lon,
                                yaw_deg=args.yaw_deg, options=options)


def run_import(args) -> int:
    """Import, write the map folder, print what was written; return the exit status."""
    from dicpp.world.mapfolder import save

    if args.out.name in ("", ".", ".."):
        raise InputError(f"--out {args.out}: give a folder name for the map")
    imp = _imported(args, import_options(args))
    save(imp.env, args.out)
    for note in imp.notes:
        print(note, file=sys.stderr)
    env = imp.env
    zones = ", ".join(f"{z.name} (type {z.type})" for z in env.zones())
    print(f"{args.out}: {env.shape[0]}x{env.shape[1]} cells of {env.cell_m:g} m, "
          f"{env.n_levels} levels, depot {env.depot}, zones: {zones}")
    print(f"origin: {imp.origin.describe()}"
          + (f", ground {imp.ground_m:g} m" if imp.ground_m is not None else ""))
    if env.geo is not None:
        g = env.geo
        print(f"geo: lat {g.lat:.7f}, lon {g.lon:.7f}, alt_amsl {g.alt_amsl:g} m, "
              f"yaw_deg {g.yaw_deg:.4f} (written to map.yaml)")
    return 0
