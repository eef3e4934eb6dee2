"""The compiled free-segment test shared by sensing, flight and tour validation.

Everything here works on plain arrays so that numba can compile it; the callers are
the other kernel modules (`dicpp.geometry._sensing_kernels`,
`dicpp.geometry._theta_kernels`, `dicpp.planning._tour_kernels`), which compile it
into their own code. Its plain-Python twin of the same name and signature, written
independently (exact rational box intersection), is
`dicpp.geometry._segment_reference.segment_free`; the tests run both on the same cases.

Grid representation (`dicpp.geometry.grid`)
-------------------------------------------
``colmask[i, j]`` is a uint64 whose bit k is set when voxel (k, i, j) is occupied,
so one load answers "is any level in this z-range occupied in this column".
``zlo``/``zhi`` are the slab bounds of the levels in cell units.

Segment rule (design note section 1)
------------------------------------
Segments join cell centres in x and y (x = j + 0.5, y = i + 0.5) at arbitrary z.
A segment is free when no occupied voxel's *closed* box touches it: passing exactly
through a voxel edge or corner counts as touching every voxel sharing it, so a
diagonal move never squeezes between two obstacles. In x and y the traversal is
exact integer arithmetic (Amanatides-Woo with crossing times compared by
cross-multiplication); in z, slab boundaries are compared with a 1e-9 tolerance,
which only ever makes the test more conservative.
"""

from __future__ import annotations

import numpy as np

from dicpp._jit import kernel

__all__ = ["Z_EPS", "segment_free"]

Z_EPS = 1e-9


@kernel(inline="always")
def _levels_mask(zlo, zhi, za, zb):
    # Bits of the levels whose closed slab meets [za, zb] (za <= zb); a branch-free
    # loop over the few levels compiles to faster code than an early-exit search.
    m = np.uint64(0)
    for k in range(zlo.shape[0]):
        if zhi[k] >= za - Z_EPS and zlo[k] <= zb + Z_EPS:
            m |= np.uint64(1) << np.uint64(k)
    return m


@kernel(inline="always")
def _cell_blocked(colmask, zlo, zhi, i, j, za, zb):
    cm = colmask[i, j]
    if cm == 0:  # most columns of a map are free at every level: skip the z test
        return False
    if za > zb:
        za, zb = zb, za
    return (cm & _levels_mask(zlo, zhi, za, zb)) != 0


@kernel
def segment_free(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1):
    """True when the segment from the centre of cell (i0, j0) at height z0 to the
    centre of cell (i1, j1) at height z1 touches no occupied voxel.

    Examples
    --------
    >>> import numpy as np
    >>> colmask = np.zeros((3, 3), np.uint64); colmask[1, 1] = 3   # a pillar, levels 0-1
    >>> lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.5])
    >>> segment_free(colmask, lo, hi, 0, 0, 1.0, 2, 2, 1.0)   # through the pillar
    False
    >>> segment_free(colmask, lo, hi, 0, 0, 1.0, 0, 2, 1.0)   # along the top row
    True
    """
    di = i1 - i0
    dj = j1 - j0
    ay = abs(di)
    ax = abs(dj)
    sy = 1 if di > 0 else -1
    sx = 1 if dj > 0 else -1
    dz = z1 - z0
    # Line m (n) is crossed at t = (2m-1)/(2ax) ((2n-1)/(2ay)); the crossing
    # order is decided on the integers lx = (2m-1)*ay and ly = (2n-1)*ax.
    tx_step = 1.0 / ax if ax else 0.0
    ty_step = 1.0 / ay if ay else 0.0
    tx = 0.5 * tx_step
    ty = 0.5 * ty_step
    lx = ay
    ly = ax
    ci = i0
    cj = j0
    z_enter = z0
    m = 1
    n = 1
    while m <= ax or n <= ay:
        if n > ay:
            step = 0
        elif m > ax:
            step = 1
        else:
            step = 0 if lx < ly else (1 if lx > ly else 2)
        t = tx if step == 0 else ty
        z_cross = z0 + t * dz
        if _cell_blocked(colmask, zlo, zhi, ci, cj, z_enter, z_cross):
            return False
        if step == 0:
            cj += sx
            m += 1
            tx += tx_step
            lx += 2 * ay
        elif step == 1:
            ci += sy
            n += 1
            ty += ty_step
            ly += 2 * ax
        else:
            # Through a grid corner: the two side cells touch the segment at one point.
            if _cell_blocked(colmask, zlo, zhi, ci, cj + sx, z_cross, z_cross):
                return False
            if _cell_blocked(colmask, zlo, zhi, ci + sy, cj, z_cross, z_cross):
                return False
            ci += sy
            cj += sx
            m += 1
            n += 1
            tx += tx_step
            ty += ty_step
            lx += 2 * ay
            ly += 2 * ax
        z_enter = z_cross
    return not _cell_blocked(colmask, zlo, zhi, ci, cj, z_enter, z1)
