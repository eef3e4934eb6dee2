"""Compiled checks behind `dicpp.planning.tour.validate`: a tour's coverage and free segments.

They recompute from the occupancy grid alone (the column masks of
`dicpp.geometry.grid.VoxelGrid`, through `dicpp.geometry._segment_kernels.segment_free`),
never from the planner's coverage matrices or distance tables, so a bug in those
caches cannot hide itself. Their plain-Python twins of the same names and arguments,
written from the definitions with the exact segment test, are in
`dicpp.planning._tour_reference`; the tests run both on the same cases.
"""

from __future__ import annotations

import numpy as np

from dicpp._jit import kernel
from dicpp.geometry._segment_kernels import segment_free

__all__ = ["R_EPS", "covered_mask", "drop_redundant", "first_blocked_segment", "seen_counts"]

#: Tolerance on the ground radius (design note section 2).
R_EPS = 1e-9


@kernel
def covered_mask(colmask, zlo, zhi, pts, zs, radii, required):
    """(R, C) bool: the ``required`` cells seen from at least one point.

    ``pts`` are (n, 2) viewpoint cells at altitudes ``zs`` with ground radii
    ``radii`` (cells). A cell counts as seen when its centre lies within
    ``radius + 1e-9`` of the viewpoint's horizontally and the segment from the
    viewpoint to the ground point is free. Cells already seen are skipped, so the
    cost is one ray per (point, still unseen cell in its disc).
    """
    rows, cols = required.shape
    covered = np.zeros((rows, cols), dtype=np.bool_)
    for p in range(pts.shape[0]):
        i = pts[p, 0]
        j = pts[p, 1]
        r = radii[p] + R_EPS
        rr = int(np.floor(r))
        for ti in range(max(0, i - rr), min(rows, i + rr + 1)):
            di = ti - i
            for tj in range(max(0, j - rr), min(cols, j + rr + 1)):
                if covered[ti, tj] or not required[ti, tj]:
                    continue
                dj = tj - j
                if di * di + dj * dj > r * r:
                    continue
                if segment_free(colmask, zlo, zhi, i, j, zs[p], ti, tj, 0.0):
                    covered[ti, tj] = True
    return covered


@kernel
def seen_counts(colmask, zlo, zhi, pts, zs, radii, required):
    """How many points see each ``required`` cell, and how many cells each point sees.

    The sensing rule of `covered_mask`, without its skip of cells already seen: (R, C)
    int32 counts and (n,) int64 cells per point.
    """
    rows, cols = required.shape
    counts = np.zeros((rows, cols), dtype=np.int32)
    per_point = np.zeros(pts.shape[0], dtype=np.int64)
    for p in range(pts.shape[0]):
        i = pts[p, 0]
        j = pts[p, 1]
        r = radii[p] + R_EPS
        rr = int(np.floor(r))
        for ti in range(max(0, i - rr), min(rows, i + rr + 1)):
            di = ti - i
            for tj in range(max(0, j - rr), min(cols, j + rr + 1)):
                if not required[ti, tj]:
                    continue
                dj = tj - j
                if di * di + dj * dj > r * r:
                    continue
                if segment_free(colmask, zlo, zhi, i, j, zs[p], ti, tj, 0.0):
                    counts[ti, tj] += 1
                    per_point[p] += 1
    return counts, per_point


@kernel
def drop_redundant(colmask, zlo, zhi, pts, zs, radii, required, counts, order):
    """(n,) bool: the points dropped, visited in ``order``, ``counts`` updated in place.

    A point is dropped when every ``required`` cell it sees is seen by at least one
    other point not dropped (its count is 2 or more); its cells' counts then go down
    by one. What the kept points see together is therefore what all of them saw.
    """
    rows, cols = required.shape
    dropped = np.zeros(pts.shape[0], dtype=np.bool_)
    for q in range(order.shape[0]):
        p = order[q]
        i = pts[p, 0]
        j = pts[p, 1]
        r = radii[p] + R_EPS
        rr = int(np.floor(r))
        side = 2 * rr + 1
        seen_i = np.empty(side * side, dtype=np.int64)
        seen_j = np.empty(side * side, dtype=np.int64)
        n_seen = 0
        needed = False
        for ti in range(max(0, i - rr), min(rows, i + rr + 1)):
            di = ti - i
            for tj in range(max(0, j - rr), min(cols, j + rr + 1)):
                if not required[ti, tj]:
                    continue
                dj = tj - j
                if di * di + dj * dj > r * r:
                    continue
                if segment_free(colmask, zlo, zhi, i, j, zs[p], ti, tj, 0.0):
                    if counts[ti, tj] < 2:
                        needed = True
                        break
                    seen_i[n_seen] = ti
                    seen_j[n_seen] = tj
                    n_seen += 1
            if needed:
                break
        if not needed:
            dropped[p] = True
            for s in range(n_seen):
                counts[seen_i[s], seen_j[s]] -= 1
    return dropped


@kernel
def first_blocked_segment(colmask, zlo, zhi, ii, jj, zz):
    """Index s of the first segment (vertex s -> s + 1) that is not free, or -1."""
    for s in range(ii.shape[0] - 1):
        if not segment_free(
            colmask, zlo, zhi, ii[s], jj[s], zz[s], ii[s + 1], jj[s + 1], zz[s + 1]
        ):
            return s
    return -1
