"""Plain-Python twin of `dicpp.geometry._segment_kernels`, written independently.

`segment_free` takes the same arguments as the compiled kernel (the column bit
masks of `dicpp.geometry.grid`), decodes the occupied voxels near the segment from
them and intersects the segment with the closed box of each in exact rational
arithmetic: no traversal at all, so it shares no logic with the Amanatides-Woo walk
of the kernel. Slow; for tests on small grids and for the other references.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

__all__ = ["segment_free", "segment_free_from_end"]


def _touches_box(p0, p1, lo, hi) -> bool:
    # Closed segment p0->p1 meets closed box [lo, hi] (slab method, exact).
    t0, t1 = Fraction(0), Fraction(1)
    for a, b, low, high in zip(p0, p1, lo, hi, strict=True):
        d = b - a
        if d == 0:
            if a < low or a > high:
                return False
            continue
        ta, tb = (low - a) / d, (high - a) / d
        if ta > tb:
            ta, tb = tb, ta
        t0, t1 = max(t0, ta), min(t1, tb)
        if t0 > t1:
            return False
    return True


def _occupied_near(colmask, i0, j0, i1, j1):
    """(k, i, j) of the occupied voxels whose column lies within one cell of the segment's box."""
    rows, cols = colmask.shape
    for i in range(max(0, min(i0, i1) - 1), min(rows, max(i0, i1) + 2)):
        for j in range(max(0, min(j0, j1) - 1), min(cols, max(j0, j1) + 2)):
            bits = int(colmask[i, j])
            for k in range(bits.bit_length()):
                if bits >> k & 1:
                    yield k, i, j


def segment_free(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1) -> bool:
    """Exact reference of `dicpp.geometry._segment_kernels.segment_free`.

    Examples
    --------
    >>> colmask = np.zeros((3, 3), np.uint64); colmask[1, 1] = 3   # a pillar, levels 0-1
    >>> lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.5])
    >>> segment_free(colmask, lo, hi, 0, 0, 1.0, 2, 2, 1.0)  # through the pillar
    False
    >>> segment_free(colmask, lo, hi, 0, 0, 1.0, 0, 2, 1.0)  # along the top row
    True
    """
    i0, j0, i1, j1 = (int(v) for v in (i0, j0, i1, j1))
    half = Fraction(1, 2)
    p0 = (Fraction(j0) + half, Fraction(i0) + half, Fraction(float(z0)))
    p1 = (Fraction(j1) + half, Fraction(i1) + half, Fraction(float(z1)))
    for k, i, j in _occupied_near(np.asarray(colmask), i0, j0, i1, j1):
        lo = (Fraction(j), Fraction(i), Fraction(float(zlo[k])))
        hi = (Fraction(j + 1), Fraction(i + 1), Fraction(float(zhi[k])))
        if _touches_box(p0, p1, lo, hi):
            return False
    return True


def segment_free_from_end(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1) -> bool:
    """Exact reference of `dicpp.geometry._segment_kernels.segment_free_from_end`.

    Exact arithmetic has no direction: the answer is `segment_free`'s.

    Examples
    --------
    >>> colmask = np.zeros((3, 3), np.uint64); colmask[1, 1] = 3   # a pillar, levels 0-1
    >>> lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.5])
    >>> segment_free_from_end(colmask, lo, hi, 0, 0, 1.0, 2, 2, 1.0)  # through the pillar
    False
    """
    return segment_free(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1)
