"""Compiled kernels shared by sensing and flight: the free-segment test and ray casting.

Everything here works on plain arrays so that numba can compile it; the public
API is in `dicpp.geometry.sensing` and `dicpp.geometry.thetastar`. A plain-Python reference of the
segment test, written independently (exact rational box intersection), is in
`dicpp.geometry._segment_reference`, and the tests compare the two.

Grid representation
-------------------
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
from numba import njit, prange

from dicpp.errors import MapError

Z_EPS = 1e-9
MAX_LEVELS = 64


def column_masks(occ: np.ndarray) -> np.ndarray:
    """(R, C) uint64 bitmasks of the occupied levels of every column.

    Examples
    --------
    >>> occ = np.zeros((3, 1, 1), bool); occ[0] = occ[2] = True
    >>> int(column_masks(occ)[0, 0])
    5
    """
    occ = np.asarray(occ, dtype=bool)
    if occ.shape[0] > MAX_LEVELS:
        raise MapError(f"at most {MAX_LEVELS} levels are supported, got {occ.shape[0]}")
    weights = np.left_shift(np.uint64(1), np.arange(occ.shape[0], dtype=np.uint64))
    return np.tensordot(weights, occ.astype(np.uint64), axes=(0, 0)).astype(np.uint64)


@njit(cache=True, inline="always")
def _levels_mask(zlo, zhi, za, zb):
    # Bits of the levels whose closed slab meets [za, zb] (za <= zb); a branch-free
    # loop over the few levels compiles to faster code than an early-exit search.
    m = np.uint64(0)
    for k in range(zlo.shape[0]):
        if zhi[k] >= za - Z_EPS and zlo[k] <= zb + Z_EPS:
            m |= np.uint64(1) << np.uint64(k)
    return m


@njit(cache=True, inline="always")
def _cell_blocked(colmask, zlo, zhi, i, j, za, zb):
    cm = colmask[i, j]
    if cm == 0:  # most columns of a map are free at every level: skip the z test
        return False
    if za > zb:
        za, zb = zb, za
    return (cm & _levels_mask(zlo, zhi, za, zb)) != 0


@njit(cache=True)
def segment_free(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1):
    """True when the segment from the centre of cell (i0, j0) at height z0 to the
    centre of cell (i1, j1) at height z1 touches no occupied voxel."""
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


def disc_offsets(radius: float) -> np.ndarray:
    """(n, 2) int64 offsets (di, dj) with di^2 + dj^2 <= radius^2 (+1e-9), nearest first.

    Examples
    --------
    >>> disc_offsets(1.0).tolist()
    [[0, 0], [-1, 0], [0, -1], [0, 1], [1, 0]]
    """
    r = int(np.floor(radius + 1e-9))
    d = np.arange(-r, r + 1)
    di, dj = np.meshgrid(d, d, indexing="ij")
    keep = (di * di + dj * dj) <= radius * radius + 1e-9
    off = np.stack([di[keep], dj[keep]], axis=1).astype(np.int64)
    order = np.lexsort((off[:, 1], off[:, 0], (off**2).sum(axis=1)))
    return off[order]


@njit(cache=True, parallel=True)
def _coverage_flags(colmask, zlo, zhi, vp, zv, offsets, gidx, start, flags):
    # flags[start[v] + c] = 1 when the c-th in-map free ground candidate of
    # viewpoint v (in offset order) is visible.
    rows, cols = gidx.shape
    for v in prange(vp.shape[0]):
        i = vp[v, 0]
        j = vp[v, 1]
        pos = start[v]
        for o in range(offsets.shape[0]):
            ti = i + offsets[o, 0]
            tj = j + offsets[o, 1]
            if ti < 0 or ti >= rows or tj < 0 or tj >= cols or gidx[ti, tj] < 0:
                continue
            if segment_free(colmask, zlo, zhi, i, j, zv, ti, tj, 0.0):
                flags[pos] = 1
            pos += 1


@njit(cache=True, parallel=True)
def _candidate_counts(vp, offsets, gidx):
    rows, cols = gidx.shape
    out = np.zeros(vp.shape[0], dtype=np.int64)
    for v in prange(vp.shape[0]):
        c = 0
        for o in range(offsets.shape[0]):
            ti = vp[v, 0] + offsets[o, 0]
            tj = vp[v, 1] + offsets[o, 1]
            if 0 <= ti < rows and 0 <= tj < cols and gidx[ti, tj] >= 0:
                c += 1
        out[v] = c
    return out


@njit(cache=True, parallel=True)
def _count_flags(start, flags):
    out = np.zeros(start.shape[0] - 1, dtype=np.int64)
    for v in prange(out.shape[0]):
        c = 0
        for p in range(start[v], start[v + 1]):
            c += flags[p]
        out[v] = c
    return out


@njit(cache=True, parallel=True)
def _flags_to_csr(vp, offsets, gidx, start, flags, indptr, indices):
    rows, cols = gidx.shape
    for v in prange(vp.shape[0]):
        pos = start[v]
        out = indptr[v]
        for o in range(offsets.shape[0]):
            ti = vp[v, 0] + offsets[o, 0]
            tj = vp[v, 1] + offsets[o, 1]
            if ti < 0 or ti >= rows or tj < 0 or tj >= cols or gidx[ti, tj] < 0:
                continue
            if flags[pos]:
                indices[out] = gidx[ti, tj]
                out += 1
            pos += 1
        # Offsets are sorted by distance, CSR wants sorted column indices.
        indices[indptr[v] : out].sort()


def coverage_csr(colmask, zlo, zhi, vp, zv, radius, gidx):
    """CSR arrays (indptr, indices) of the cells visible from every viewpoint.

    ``vp`` are (n, 2) viewpoint cells at altitude ``zv``; ``gidx[i, j]`` is the
    column index of free ground cell (i, j), or -1.
    """
    offsets = disc_offsets(radius)
    counts = _candidate_counts(vp, offsets, gidx)
    start = np.zeros(len(vp) + 1, dtype=np.int64)
    np.cumsum(counts, out=start[1:])
    flags = np.zeros(start[-1], dtype=np.uint8)
    _coverage_flags(colmask, zlo, zhi, vp, float(zv), offsets, gidx, start, flags)
    hits = _count_flags(start, flags)
    indptr = np.zeros(len(vp) + 1, dtype=np.int64)
    np.cumsum(hits, out=indptr[1:])
    indices = np.empty(indptr[-1], dtype=np.int32)
    _flags_to_csr(vp, offsets, gidx, start, flags, indptr, indices)
    return indptr, indices
