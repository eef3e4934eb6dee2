"""Ground cells no zone covered: extra viewpoints chosen on the whole map, inserted cheaply.

A zone's crop sees all of the zone's ground a whole-map plan sees, except cells that only
a viewpoint farther than the margin sees (e.g. under a roof cut by the zone's edge).
`cover_cells` groups such cells (cells closer than the widest view radius plus one go
together), and for each group computes the coverage sets of every flight level on a
crop round the group grown by that radius (exact for those pairs: the segment from a
viewpoint to a cell lies in their box) and chooses viewpoints by a greedy set cover.
`insert_points` puts each extra point into a tour order by cheapest insertion.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((3, 10, 10), bool), [0, 2, 4], cell_m=2.0)
>>> pts, left = cover_cells(env, np.array([[5, 5]]), 60.0)
>>> len(pts), len(left)
(1, 0)
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy import ndimage

from dicpp.geometry.sensing import coverage, ground_radius
from dicpp.planning.artgallery import greedy_set_cover
from dicpp.planning.context import subseed
from dicpp.world.environment import Environment

__all__ = ["cover_cells", "insert_points"]


def _group_cover(env: Environment, cells: np.ndarray, alpha_deg: float, reach: int, seed: int):
    R, C = env.shape
    r0, c0 = (max(0, int(v) - reach) for v in cells.min(axis=0))
    r1, c1 = (min(n, int(v) + reach + 1) for v, n in zip(cells.max(axis=0), (R, C), strict=True))
    crop = Environment(env.occ[:, r0:r1, c0:c1], env.heights_m, cell_m=env.cell_m,
                       depot=(int(cells[0, 0]) - r0, int(cells[0, 1]) - c0))  # fmt: skip
    mats, views = [], []
    for k in range(1, env.n_levels):
        cov = coverage(crop, k, alpha_deg)
        mats.append(cov.matrix)
        views.append(np.column_stack([np.full(len(cov.viewpoints), k), cov.viewpoints]))
        ground = cov.ground
    gidx = np.full(crop.shape, -1, dtype=np.int64)
    gidx[ground[:, 0], ground[:, 1]] = np.arange(len(ground))
    targets = np.zeros(len(ground), dtype=bool)
    targets[gidx[cells[:, 0] - r0, cells[:, 1] - c0]] = True
    res = greedy_set_cover(sp.vstack(mats).tocsr(), targets, seed=seed)
    pts = np.concatenate(views)[res.chosen].astype(np.int64).reshape(-1, 3)
    pts[:, 1] += r0
    pts[:, 2] += c0
    left = ground[res.uncovered] + np.array([r0, c0])
    return pts, left


def cover_cells(
    env: Environment, cells, alpha_deg: float, *, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Viewpoints (k, i, j) seeing the free ground ``cells`` (u, 2), and the cells none sees.

    Parameters
    ----------
    env : Environment
    cells : array_like of int, shape (u, 2)
        Free ground cells (row, col) of the map.
    alpha_deg : float
    seed : int
        Drives the set cover's tie-breaks (``subseed(seed, "cleanup", group)``).

    Returns
    -------
    points : ndarray of int64, shape (n, 3)
    left : ndarray of int64, shape (w, 2)
    """
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if not len(cells):
        return np.zeros((0, 3), np.int64), np.zeros((0, 2), np.int64)
    radius = max(ground_radius(env, k, alpha_deg) for k in range(1, env.n_levels))
    reach = int(math.ceil(radius)) + 1
    mask = np.zeros(env.shape, dtype=bool)
    mask[cells[:, 0], cells[:, 1]] = True
    near = ndimage.binary_dilation(mask, iterations=reach)
    labels, n = ndimage.label(near, structure=np.ones((3, 3), bool))
    pts, left = [np.zeros((0, 3), np.int64)], [np.zeros((0, 2), np.int64)]
    group = labels[cells[:, 0], cells[:, 1]]
    for g in range(1, n + 1):
        mine = cells[group == g]
        if len(mine):
            p, lft = _group_cover(env, mine, alpha_deg, reach, subseed(seed, "cleanup", g))
            pts.append(p)
            left.append(lft)
    return np.concatenate(pts), np.concatenate(left).astype(np.int64)


def insert_points(order: np.ndarray, points: np.ndarray, depot, dist, *, candidates: int = 8):
    """``order`` (n, 3) with each of ``points`` inserted where it lengthens the tour least.

    The tour is depot -> order -> depot. Insertion positions are screened by
    ``dist.lower_bound`` and the ``candidates`` best are priced with ``dist.distance``
    (the lazy whole-map Theta* distances).

    Examples
    --------
    >>> class Euclid:
    ...     def distance(self, a, b): return float(np.abs(np.subtract(a, b)).sum())
    ...     lower_bound = distance
    >>> insert_points(np.array([[1, 0, 0], [1, 0, 4]]), np.array([[1, 0, 2]]),
    ...               (0, 0, 0), Euclid()).tolist()
    [[1, 0, 0], [1, 0, 2], [1, 0, 4]]
    """
    seq = [tuple(int(c) for c in p) for p in np.asarray(order).reshape(-1, 3)]
    dep = tuple(int(c) for c in depot)
    for p in np.asarray(points, dtype=np.int64).reshape(-1, 3):
        q = tuple(int(c) for c in p)
        stops = [dep, *seq, dep]
        lb = [dist.lower_bound(a, q) + dist.lower_bound(q, b) - dist.distance(a, b)
              for a, b in zip(stops[:-1], stops[1:], strict=True)]  # fmt: skip
        best = None
        for i in np.argsort(lb, kind="stable")[:candidates]:
            a, b = stops[i], stops[i + 1]
            delta = dist.distance(a, q) + dist.distance(q, b) - dist.distance(a, b)
            if best is None or delta < best[0]:
                best = (delta, int(i))
        seq.insert(best[1], q)
    return np.array(seq, dtype=np.int64).reshape(-1, 3)
