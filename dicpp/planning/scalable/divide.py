"""Zones of bounded size for the scalable regime: the map's division, split until small.

A zone is planned on its own voxels (`dicpp.planning.scalable.zone`): its Theta* table
and coverage sets grow with its bounding box, not with the map. `divide_bounded` keeps the
map's own division when every zone is small enough and otherwise halves the longer
side of every too-large zone's bounding box (a quadtree on boxes) until each piece's
box holds at most ``zone_cells`` cells.

A division must cover every cell of the map (`dicpp.world.Division`), so a piece with
no free ground cell (all obstacle at the ground) is not a zone of its own: its cells go
to the nearest zone (Euclidean distance transform), which has nothing to cover there.
A zone's *box* is the bounding box of its free ground cells, the cells it must cover;
that box lies inside the piece's box, so it holds at most ``zone_cells`` cells.

Zone types follow the loader's check (`dicpp.world.validate.check_zone_types`): 2 when
some column of the zone has a free voxel under an obstacle, else 1.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((3, 8, 8), bool), [0, 2, 4], cell_m=2.0)
>>> d = divide_bounded(env, 16)
>>> len(d), sorted(z.n_cells for z in d)
(4, [16, 16, 16, 16])
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from dicpp._validators import check_int
from dicpp.errors import PlanInputError
from dicpp.world.environment import Division, Environment, Zone, overhang_columns

__all__ = ["ZONE_CELLS", "divide_bounded", "zone_box"]

#: Default bound on a zone's box, in cells. Measured (results/bench/scale.md): a 50x50
#: tile of A plans its whole grid (every level's table) in about 12 s at 60 deg with a
#: table of ~600 points; the table grows with the box's area and Theta* with its
#: square, so a 64x64 box keeps each zone to tens of seconds and each table to about
#: a thousand points (a few MiB) while dividing a 1000x1000 map into ~250 tasks.
ZONE_CELLS = 64 * 64


def zone_box(mask: np.ndarray) -> tuple[int, int, int, int]:
    """(r0, r1, c0, c1), half-open, of the True cells of ``mask``.

    Examples
    --------
    >>> m = np.zeros((4, 5), bool); m[1:3, 2] = True
    >>> zone_box(m)
    (1, 3, 2, 3)
    """
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


def _box_cells(box: tuple[int, int, int, int]) -> int:
    return (box[1] - box[0]) * (box[3] - box[2])


def _split(
    mask: np.ndarray, free: np.ndarray, limit: int, name: str
) -> list[tuple[str, np.ndarray]]:
    """Pieces of ``mask`` whose free-ground boxes hold <= ``limit`` cells (quadtree halving)."""
    target = mask & free
    if not target.any():
        return [(name, mask)]  # absorbed later by the nearest zone
    box = zone_box(target)
    if _box_cells(box) <= limit:
        return [(name, mask)]
    r0, r1, c0, c1 = box
    halves = np.zeros_like(mask)
    if r1 - r0 >= c1 - c0:  # halve the longer side (rows on a tie)
        halves[: (r0 + r1) // 2] = True
    else:
        halves[:, : (c0 + c1) // 2] = True
    out = []
    for tag, half in (("0", halves), ("1", ~halves)):
        part = mask & half
        if part.any():
            out += _split(part, free, limit, f"{name}.{tag}")
    return out


def divide_bounded(env: Environment, zone_cells: int = ZONE_CELLS) -> Division:
    """Zones whose free-ground boxes hold at most ``zone_cells`` cells, tiling the map.

    Parameters
    ----------
    env : Environment
        Its division, when it has one, is the starting point (a zone small enough is
        kept as it is, with its name); else the whole map, named "map".
    zone_cells : int
        Bound on the cells of a zone's box (`zone_box` of its free ground), >= 1.

    Returns
    -------
    Division
        Every cell of the map in exactly one zone (the `Division` checks); every
        zone has a free ground cell; types as the module docstring says.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((2, 4, 6), bool); occ[0, :, 3:] = True   # the east is a block
    >>> [(z.name, z.n_cells) for z in divide_bounded(Environment(occ, [0, 2]), 8)]
    [('map.0', 12), ('map.1', 12)]
    """
    limit = check_int(zone_cells, 1, "zone_cells", PlanInputError)
    free = env.free_ground
    start = env.zones() if env.division is not None else (env.whole_zone(),)
    pieces: list[tuple[str, np.ndarray]] = []
    for zone in start:
        pieces += _split(np.asarray(zone.mask), free, limit, zone.name)
    keep = [(n, m) for n, m in pieces if (m & free).any()]
    labels = np.full(env.shape, -1, dtype=np.int64)
    for k, (_, m) in enumerate(keep):
        labels[m] = k
    if (labels < 0).any():  # cells of pieces without ground: to the nearest zone
        _, (ii, jj) = ndimage.distance_transform_edt(labels < 0, return_indices=True)
        labels = labels[ii, jj]
    over = overhang_columns(env.occ)
    zones = []
    for k, (name, _) in enumerate(keep):
        mask = labels == k
        zones.append(Zone(name, 2 if (over & mask).any() else 1, mask))
    return Division(tuple(zones))
