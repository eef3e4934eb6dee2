"""Plain-Python references for the compiled kernels, written independently.

`segment_free_ref` intersects the segment with the closed box of every occupied
voxel in exact rational arithmetic (no traversal at all), so it shares no logic
with the Amanatides-Woo walk in `dicpp.geometry._segment_kernels`. Slow; for tests on small grids.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np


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


def segment_free_ref(occ, zlo, zhi, i0, j0, z0, i1, j1, z1) -> bool:
    """Exact reference of `dicpp.geometry._segment_kernels.segment_free` on a (K, R, C) bool grid.

    Examples
    --------
    >>> occ = np.zeros((2, 3, 3), bool); occ[:, 1, 1] = True
    >>> lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.5])
    >>> segment_free_ref(occ, lo, hi, 0, 0, 1.0, 2, 2, 1.0)  # through the pillar
    False
    >>> segment_free_ref(occ, lo, hi, 0, 0, 1.0, 0, 2, 1.0)  # along the top row
    True
    """
    half = Fraction(1, 2)
    p0 = (Fraction(j0) + half, Fraction(i0) + half, Fraction(float(z0)))
    p1 = (Fraction(j1) + half, Fraction(i1) + half, Fraction(float(z1)))
    for k, i, j in np.argwhere(occ):
        if min(i0, i1) - 1 <= i <= max(i0, i1) + 1 and min(j0, j1) - 1 <= j <= max(j0, j1) + 1:
            lo = (Fraction(int(j)), Fraction(int(i)), Fraction(float(zlo[k])))
            hi = (Fraction(int(j) + 1), Fraction(int(i) + 1), Fraction(float(zhi[k])))
            if _touches_box(p0, p1, lo, hi):
                return False
    return True


def coverage_ref(occ, zlo, zhi, level, z_level, radius):
    """Dense (viewpoints x ground cells) visibility by the definition, row-major orders."""
    vps = np.argwhere(~occ[level])
    ground = np.argwhere(~occ[0])
    out = np.zeros((len(vps), len(ground)), dtype=bool)
    for v, (i, j) in enumerate(vps):
        for g, (gi, gj) in enumerate(ground):
            if (gi - i) ** 2 + (gj - j) ** 2 <= radius * radius + 1e-9:
                out[v, g] = segment_free_ref(occ, zlo, zhi, i, j, z_level, gi, gj, 0.0)
    return out
