"""``dicpp tutorial``: the tutorial's surface model from the installed package, and its steps.

Usage::

    dicpp tutorial [--out DIR]        (default ./tutorial; also python -m dicpp.cli tutorial)

Writes ``DIR/dsm.tif`` and ``DIR/roof.tif`` (`dicpp.world.tutorial`: a 30 x 40 cell
surface model of 2 m cells with three buildings and a shed) and prints their paths,
then the commands that take them to a flight plan (`steps`, the ones
docs/grid-to-flight.md walks through). Needs rasterio (``pip install
'dicpp-uav[geo]'``); without it, one ``error:`` line naming that extra and exit
status 2.

Examples
--------
>>> steps("tut")[0]
'dicpp import geotiff tut/dsm.tif --roof-bottom tut/roof.tif --split auto --out tut/farm'
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dicpp.cli._help import plain_help
from dicpp.errors import refusing

__all__ = ["STEPS", "main", "steps"]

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
    from dicpp.world.tutorial import CELL_M, COLS, CRS, GROUND_AMSL, ROWS, SHED, write_rasters

    dsm, roof = write_rasters(Path(args.out))
    print(f"{dsm}: {ROWS}x{COLS} cells of {CELL_M:g} m, {CRS}, ground {GROUND_AMSL:g} m AMSL")
    print(f"{roof}: shed roof underside {SHED['bottom']:g} m above the ground")
    print("next, from this folder:")
    for line in steps(args.out):
        print(f"  {line}")
    return 0
