"""Draw the ``campus`` map folder from its floor plan: python studies/maps/make_campus.py

A floor plan none of the thesis's map descriptions came from: a small school campus
drawn cell by cell (2 m cells, levels at 0, 3, 6 and 9 m), turned into the map-folder
format of docs/maps.md (one PNG per level, black = obstacle, and a map.yaml whose
``zones: auto`` leaves the division to `dicpp.planning.division.search_division`).

Legend: ``#`` a building two levels high (levels 0-1), ``H`` the three-level hall
(levels 0-2), ``w`` a garden wall (level 0), ``^`` the covered walkway (a roof at
level 2 over two free levels: type-2 columns, seen from under the roof at level 1),
``c`` the bicycle shelter (a roof at level 2 on ``p`` posts, levels 0-2), ``.`` free,
``D`` the depot.
"""

from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

from dicpp._atomic import write_bytes_atomic, write_text_atomic

PLAN = """
D...............................
................................
..######.......HHHHHHHHHH.......
..######.......HHHHHHHHHH.......
..######^^^^^^^HHHHHHHHHH.......
..######^^^^^^^HHHHHHHHHH.......
..######.......HHHHHHHHHH.......
..######.......HHHHHHHHHH.......
................................
................................
wwwwwwwww.........p...p...p.....
.........w........ccccccccc.....
.........w........ccccccccc.....
.........w........p...p...p.....
..####...w......................
..####...w......................
..####...w...............######.
.........w...............######.
.........w...............######.
................................
"""

HEIGHTS_M = [0, 3, 6, 9]
# the levels each symbol occupies
LEVELS = {"#": (0, 1), "H": (0, 1, 2), "w": (0,), "^": (2,), "c": (2,), "p": (0, 1, 2)}


def occupancy() -> tuple[np.ndarray, tuple[int, int]]:
    """(levels, rows, cols) obstacle grid of `PLAN` and the depot (row, col)."""
    rows = [line for line in PLAN.strip("\n").splitlines()]
    occ = np.zeros((len(HEIGHTS_M), len(rows), len(rows[0])), bool)
    depot = None
    for i, line in enumerate(rows):
        for j, ch in enumerate(line):
            for k in LEVELS.get(ch, ()):
                occ[k, i, j] = True
            if ch == "D":
                depot = (i, j)
    return occ, depot


def write(folder: Path) -> None:
    """The map folder of `PLAN` in ``folder``: one PNG per level and map.yaml, each atomically."""
    occ, depot = occupancy()
    folder.mkdir(parents=True, exist_ok=True)
    for k in range(occ.shape[0]):
        buf = io.BytesIO()
        Image.fromarray(np.where(occ[k], 0, 255).astype(np.uint8)).save(buf, format="PNG")
        write_bytes_atomic(folder / f"h{k}.png", buf.getvalue())
    meta = {"name": "campus", "heights_m": HEIGHTS_M, "cell_m": 2, "depot": list(depot),
            "zones": "auto"}
    write_text_atomic(folder / "map.yaml", yaml.safe_dump(meta, sort_keys=False))


if __name__ == "__main__":
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "campus")
