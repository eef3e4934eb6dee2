"""Compiled checks behind `dicpp.planning.tour.validate`: a tour's coverage and free segments.

They recompute from the occupancy grid alone (through
`dicpp.geometry._segment_kernels.segment_free`), never from the planner's coverage
matrices or distance tables, so a bug in those caches cannot hide itself. Plain-Python
references written from the definitions (exact box intersection,
`dicpp.geometry._segment_reference.segment_free_ref`) sit beside each kernel; the
tests compare the two.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from dicpp.geometry._segment_kernels import segment_free
from dicpp.geometry._segment_reference import segment_free_ref

#: Tolerance on the ground radius (design note section 2).
R_EPS = 1e-9


@njit(cache=True)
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


def covered_mask_ref(occ, zlo, zhi, pts, zs, radii, required) -> np.ndarray:
    """Reference of `covered_mask`: every (point, cell) pair by the definition."""
    rows, cols = required.shape
    covered = np.zeros((rows, cols), dtype=bool)
    for (i, j), z, r in zip(np.asarray(pts).tolist(), zs, radii, strict=True):
        for ti in range(rows):
            for tj in range(cols):
                near = np.hypot(ti - i, tj - j) <= r + R_EPS
                if required[ti, tj] and near and not covered[ti, tj]:
                    covered[ti, tj] = segment_free_ref(occ, zlo, zhi, i, j, z, ti, tj, 0.0)
    return covered


@njit(cache=True)
def first_blocked_segment(colmask, zlo, zhi, ii, jj, zz):
    """Index s of the first segment (vertex s -> s + 1) that is not free, or -1."""
    for s in range(ii.shape[0] - 1):
        if not segment_free(
            colmask, zlo, zhi, ii[s], jj[s], zz[s], ii[s + 1], jj[s + 1], zz[s + 1]
        ):
            return s
    return -1


def first_blocked_segment_ref(occ, zlo, zhi, ii, jj, zz) -> int:
    """Reference of `first_blocked_segment` with the exact segment test."""
    for s in range(len(ii) - 1):
        if not segment_free_ref(
            occ, zlo, zhi, ii[s], jj[s], zz[s], ii[s + 1], jj[s + 1], zz[s + 1]
        ):
            return s
    return -1
