"""Plain-Python twin of `dicpp.geometry._sensing_kernels`: coverage sets by the definition.

`coverage_csr` takes the kernel's arguments and returns its (indptr, indices), but
visits, for every viewpoint, every free ground cell of the square around it, keeps
those within the radius (squared distance <= r^2 + 1e-9) and tests each ray with the
exact `dicpp.geometry._segment_reference.segment_free`. No offset table, no passes.
Slow; for tests on small grids and ``coverage(..., kernel="python")``.
"""

from __future__ import annotations

import math

import numpy as np

from dicpp.geometry._segment_reference import segment_free

__all__ = ["coverage_csr"]


def _seen_columns(colmask, zlo, zhi, i, j, zv, radius, gidx) -> list[int]:
    """Sorted ``gidx`` columns of the ground cells seen from viewpoint cell (i, j)."""
    rows, cols = gidx.shape
    reach = int(math.floor(radius + 1e-9))
    seen = []
    for ti in range(max(0, i - reach), min(rows, i + reach + 1)):
        for tj in range(max(0, j - reach), min(cols, j + reach + 1)):
            near = (ti - i) ** 2 + (tj - j) ** 2 <= radius * radius + 1e-9
            if (
                gidx[ti, tj] >= 0
                and near
                and segment_free(colmask, zlo, zhi, i, j, zv, ti, tj, 0.0)
            ):
                seen.append(int(gidx[ti, tj]))
    return sorted(seen)


def coverage_csr(colmask, zlo, zhi, vp, zv, radius, gidx):
    """Reference of `dicpp.geometry._sensing_kernels.coverage_csr`.

    Examples
    --------
    >>> colmask = np.zeros((3, 3), np.uint64)
    >>> gidx = np.arange(9).reshape(3, 3)
    >>> lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.5])
    >>> indptr, indices = coverage_csr(colmask, lo, hi, np.array([[1, 1]]), 1.0, 1.0, gidx)
    >>> indptr.tolist(), indices.tolist()      # a plus shape around the centre
    ([0, 5], [1, 3, 4, 5, 7])
    """
    rows = [
        _seen_columns(colmask, zlo, zhi, int(i), int(j), float(zv), float(radius), gidx)
        for i, j in np.asarray(vp).tolist()
    ]
    indptr = np.zeros(len(rows) + 1, dtype=np.int64)
    np.cumsum([len(r) for r in rows], out=indptr[1:])
    indices = np.array([c for r in rows for c in r], dtype=np.int32)
    return indptr, indices
