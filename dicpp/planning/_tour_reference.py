"""Plain-Python twins of `dicpp.planning._tour_kernels`, written from the definitions.

Same names and arguments as the kernels; every ray and segment goes through the
exact `dicpp.geometry._segment_reference.segment_free`, and `covered_mask` tries
every (point, cell) pair instead of the kernel's disc scan. Slow; for tests.
"""

from __future__ import annotations

import numpy as np

from dicpp.geometry._segment_reference import segment_free
from dicpp.planning._tour_kernels import R_EPS

__all__ = ["covered_mask", "first_blocked_segment"]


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
