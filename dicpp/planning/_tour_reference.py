"""Plain-Python twins of `dicpp.planning._tour_kernels`, written from the definitions.

Same names and arguments as the kernels; every ray and segment goes through the
exact `dicpp.geometry._segment_reference.segment_free`, and `covered_mask` tries
every (point, cell) pair instead of the kernel's disc scan. Slow; for tests.
"""

from __future__ import annotations

import numpy as np

from dicpp.geometry._segment_reference import segment_free
from dicpp.planning._tour_kernels import R_EPS

__all__ = ["covered_mask", "drop_redundant", "first_blocked_segment", "seen_counts"]


def covered_mask(colmask, zlo, zhi, pts, zs, radii, required) -> np.ndarray:
    """Reference of `dicpp.planning._tour_kernels.covered_mask`.

    Examples
    --------
    >>> colmask = np.zeros((1, 3), np.uint64)
    >>> lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.5])
    >>> required = np.ones((1, 3), bool)
    >>> covered_mask(colmask, lo, hi, [[0, 0]], [1.0], [1.0], required).tolist()
    [[True, True, False]]
    """
    rows, cols = required.shape
    covered = np.zeros((rows, cols), dtype=bool)
    for (i, j), z, r in zip(np.asarray(pts).tolist(), zs, radii, strict=True):
        for ti in range(rows):
            for tj in range(cols):
                near = np.hypot(ti - i, tj - j) <= r + R_EPS
                if required[ti, tj] and near and not covered[ti, tj]:
                    covered[ti, tj] = segment_free(colmask, zlo, zhi, i, j, z, ti, tj, 0.0)
    return covered


def _seen(colmask, zlo, zhi, i, j, z, r, required) -> list[tuple[int, int]]:
    """Every required cell the point (i, j) at altitude z sees, tried pair by pair."""
    rows, cols = required.shape
    return [(ti, tj) for ti in range(rows) for tj in range(cols)
            if required[ti, tj] and np.hypot(ti - i, tj - j) <= r + R_EPS
            and segment_free(colmask, zlo, zhi, i, j, z, ti, tj, 0.0)]  # fmt: skip


def seen_counts(colmask, zlo, zhi, pts, zs, radii, required):
    """Reference of `dicpp.planning._tour_kernels.seen_counts`."""
    counts = np.zeros(required.shape, dtype=np.int32)
    per_point = np.zeros(len(pts), dtype=np.int64)
    for p, ((i, j), z, r) in enumerate(zip(np.asarray(pts).tolist(), zs, radii, strict=True)):
        for cell in _seen(colmask, zlo, zhi, i, j, z, r, required):
            counts[cell] += 1
            per_point[p] += 1
    return counts, per_point


def drop_redundant(colmask, zlo, zhi, pts, zs, radii, required, counts, order) -> np.ndarray:
    """Reference of `dicpp.planning._tour_kernels.drop_redundant` (``counts`` in place)."""
    pts = np.asarray(pts).tolist()
    dropped = np.zeros(len(pts), dtype=bool)
    for p in order:
        (i, j), z, r = pts[p], zs[p], radii[p]
        cells = _seen(colmask, zlo, zhi, i, j, z, r, required)
        if all(counts[c] >= 2 for c in cells):
            dropped[p] = True
            for c in cells:
                counts[c] -= 1
    return dropped


def first_blocked_segment(colmask, zlo, zhi, ii, jj, zz) -> int:
    """Reference of `dicpp.planning._tour_kernels.first_blocked_segment`.

    Examples
    --------
    >>> colmask = np.zeros((1, 3), np.uint64); colmask[0, 1] = 3     # a tall block
    >>> lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.5])
    >>> first_blocked_segment(colmask, lo, hi, [0, 0, 0], [0, 0, 2], [0.0, 1.0, 1.0])
    1
    """
    for s in range(len(ii) - 1):
        if not segment_free(
            colmask, zlo, zhi, ii[s], jj[s], zz[s], ii[s + 1], jj[s + 1], zz[s + 1]
        ):
            return s
    return -1
