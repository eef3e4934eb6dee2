"""Importers: real maps in, dicpp map folders out.

One module per source, each returning an `Imported` (the validated `Environment`,
its `MapOrigin` and the ground height) that `dicpp.world.save` writes as a map folder,
so every later step reads one format:

* `geotiff` - a GeoTIFF surface model, with an optional raster of roof undersides;
* `footprints` - GeoJSON building footprints with ``height`` or ``building:levels``;
* `ros` - ROS ``map_server`` / Nav2 occupancy maps, one per level or one footprint
  with a height image.

Each importer takes its source, the keywords of its format, and one `ImportOptions`
(``options=``) for what every import shares: the levels, the name, the depot, the
division, the rule for unreachable voxels, the ground's altitude, and the ``names``
messages use for them. Heights become voxels by one surface rule
(`dicpp.world.importers._common`). What an import assumed or changed (features
skipped, unreachable voxels filled, an altitude taken as 0 m) comes back in
`Imported.notes`. The command line is ``python -m dicpp.world import
geotiff|footprints|ros ... --out DIR``; it builds one `ImportOptions` from its flags,
with the flags as ``names``, so that messages name what the user typed.
rasterio (the ``geo`` extra) is imported only when a GeoTIFF or footprints are read.

Examples
--------
>>> from dicpp.world.importers import ImportOptions, import_ros, surface_voxels
>>> opts = ImportOptions(heights_m=[0, 2], unreachable="obstacle")
>>> callable(import_ros), surface_voxels([[2.0]], None, opts.heights_m, 2.0)[:, 0, 0].tolist()
(True, [True, True])
"""

from dicpp.world.importers._common import (
    THESIS_HEIGHTS_M,
    Imported,
    MapOrigin,
    choose_depot,
    divide,
    parse_split,
    surface_voxels,
)
from dicpp.world.importers.footprints import DEFAULT_LEVEL_HEIGHT_M, import_footprints
from dicpp.world.importers.geotiff import import_geotiff
from dicpp.world.importers.options import ImportOptions
from dicpp.world.importers.ros import import_ros

__all__ = [
    "DEFAULT_LEVEL_HEIGHT_M",
    "THESIS_HEIGHTS_M",
    "ImportOptions",
    "Imported",
    "MapOrigin",
    "choose_depot",
    "divide",
    "import_footprints",
    "import_geotiff",
    "import_ros",
    "parse_split",
    "surface_voxels",
]
