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

`segment_free_from_end` walks the same cells from the far end back and gives the same
answer. Where a blocked cell is expected near the far end it is found in a few steps
instead of after the whole free stretch: Theta* tests a parent against a neighbour of
a vertex the parent already sees, and a view from above is mostly hidden by what stands
near the ground cell. Both directions compute the height
of every crossing from the start point, ``z0 + t * dz`` with ``t = (2m - 1) / (2 ax)``
evaluated the same way, so each cell is tested on the same floats: the two agree bit
for bit, not just up to rounding.
"""

from __future__ import annotations

import numpy as np

from dicpp._jit import kernel

__all__ = ["Z_EPS", "segment_free", "segment_free_from_end"]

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


@kernel(inline="always")
def _walk(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1, backward):
    # The cells the segment touches, from (i0, j0) or, when ``backward``, from (i1, j1).
    di = i1 - i0
    dj = j1 - j0
    ay = abs(di)
    ax = abs(dj)
    sy = 1 if di > 0 else -1
    sx = 1 if dj > 0 else -1
    dz = z1 - z0
    # Line m (n) is crossed at t = (2m-1)/(2ax) ((2n-1)/(2ay)); the crossing
    # order is decided on the integers lx = (2m-1)*ay and ly = (2n-1)*ax.
    hx = 0.5 / ax if ax else 0.0
    hy = 0.5 / ay if ay else 0.0
    if backward:
        ci, cj, z_enter, z_last = i1, j1, z1, z0
        m, n, dm = ax, ay, -1
        sy, sx = -sy, -sx
    else:
        ci, cj, z_enter, z_last = i0, j0, z0, z1
        m, n, dm = 1, 1, 1
    rx = ax  # crossings left
    ry = ay
    while rx > 0 or ry > 0:
        if ry == 0:
            step = 0
        elif rx == 0:
            step = 1
        else:
            lx = (2 * m - 1) * ay
            ly = (2 * n - 1) * ax
            if lx == ly:
                step = 2
            elif (lx < ly) != backward:  # backward, the later crossing comes first
                step = 0
            else:
                step = 1
        t = (2 * m - 1) * hx if step != 1 else (2 * n - 1) * hy
        z_cross = z0 + t * dz
        if _cell_blocked(colmask, zlo, zhi, ci, cj, z_enter, z_cross):
            return False
        if step == 0:
            cj += sx
            m += dm
            rx -= 1
        elif step == 1:
            ci += sy
            n += dm
            ry -= 1
        else:
            # Through a grid corner: the two side cells touch the segment at one point.
            if _cell_blocked(colmask, zlo, zhi, ci, cj + sx, z_cross, z_cross):
                return False
            if _cell_blocked(colmask, zlo, zhi, ci + sy, cj, z_cross, z_cross):
                return False
            ci += sy
            cj += sx
            m += dm
            n += dm
            rx -= 1
            ry -= 1
        z_enter = z_cross
    return not _cell_blocked(colmask, zlo, zhi, ci, cj, z_enter, z_last)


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
    return _walk(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1, False)


@kernel
def segment_free_from_end(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1):
    """`segment_free`'s answer, walking from (i1, j1) back to (i0, j0).

    Examples
    --------
    >>> import numpy as np
    >>> colmask = np.zeros((3, 3), np.uint64); colmask[1, 1] = 3   # a pillar, levels 0-1
    >>> lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.5])
    >>> segment_free_from_end(colmask, lo, hi, 0, 0, 1.0, 2, 2, 1.0)   # through the pillar
    False
    >>> segment_free_from_end(colmask, lo, hi, 0, 0, 0.2, 0, 2, 1.3)   # along the top row
    True
    """
    return _walk(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1, True)
