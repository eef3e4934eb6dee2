"""Covering points made redundant by their neighbours across zone borders.

Each zone of the scalable regime is covered alone, by points that count only what they
see of their own zone. A point near a border also sees its neighbour's cells, so on the
whole map many points see nothing that no other point sees; the wider the cone, the
more of them (at 85 deg a point at the top level sees 57 cells around it).
`redundant_points` finds them on the whole map with the sensing rule of the validator
(`dicpp.planning.tour.validate`): it counts how many tour points see each free ground
cell, then visits the points, those that see the fewest cells first (ties by position
in the tour), and drops a point when every cell it sees is seen by another point still
kept. The kept points see together exactly what all of them saw, so the tour still
covers the map; its order is repaired by the caller's local search.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 3, 9), bool), [0, 4], cell_m=2.0)     # z = 2 cells
>>> pts = np.array([[1, 1, 2], [1, 1, 4], [1, 1, 6]])   # radius 3.46: columns 0-5, 1-7, 3-8
>>> redundant_points(env, pts, 60.0).tolist()   # the outer two see everything the middle one does
[False, True, False]
"""

from __future__ import annotations

import numpy as np

from dicpp._validators import check_alpha, check_choice
from dicpp.errors import PlanInputError
from dicpp.geometry.grid import voxel_grid
from dicpp.planning import _tour_kernels, _tour_reference
from dicpp.world.environment import Environment

__all__ = ["redundant_points"]

_TWINS = {"numba": _tour_kernels, "python": _tour_reference}


def redundant_points(
    env: Environment, points, alpha_deg: float, *, kernel: str = "numba"
) -> np.ndarray:
    """(n,) bool: the covering ``points`` (level, row, col) the others make redundant.

    Parameters
    ----------
    env : Environment
    points : array_like of int, shape (n, 3)
        The tour's covering points in visit order.
    alpha_deg : float
        Half apex angle of the camera cone, degrees.
    kernel : {"numba", "python"}
        The compiled checks or their plain-Python twins (tests on small maps).

    Returns
    -------
    ndarray of bool
        True for a point to drop; the kept points see every free ground cell that
        all the points see.
    """
    a = check_alpha(alpha_deg, error=PlanInputError)
    twin = _TWINS[check_choice(kernel, tuple(_TWINS), "kernel", PlanInputError)]
    pts = np.asarray(points, dtype=np.int64).reshape(-1, 3)
    if len(pts) == 0:
        return np.zeros(0, dtype=bool)
    grid = voxel_grid(env)
    required = np.ascontiguousarray(env.free_ground)
    zs = np.ascontiguousarray(env.z[pts[:, 0]], dtype=np.float64)
    radii = zs * np.tan(np.radians(a))
    cells = np.ascontiguousarray(pts[:, 1:])
    counts, per_point = twin.seen_counts(grid.colmask, grid.zlo, grid.zhi, cells, zs, radii,
                                         required)  # fmt: skip
    order = np.lexsort((np.arange(len(pts)), per_point)).astype(np.int64)
    dropped = twin.drop_redundant(grid.colmask, grid.zlo, grid.zhi, cells, zs, radii, required,
                                  counts, order)  # fmt: skip
    return np.asarray(dropped, dtype=bool)
