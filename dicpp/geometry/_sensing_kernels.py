"""Compiled coverage sets: one ray per (viewpoint, ground cell) pair within the radius.

The public API is `dicpp.geometry.sensing`; this module works on plain arrays so that
numba can compile it, and casts its rays with
`dicpp.geometry._segment_kernels.segment_free_from_end`: `segment_free`'s answer, walked
from the ground cell up, since what blocks a view from above mostly stands near the
ground it hides.
Its plain-Python twin, `dicpp.geometry._sensing_reference`, has the same `coverage_csr`
(same name, same arguments, same result) computed by the definition; the tests run
both on the same cases.

The work is split in passes over the viewpoints, each parallel: count the in-map free
ground candidates of every viewpoint, cast their rays into one flag array, count the
hits, and write the hits as CSR column indices (sorted per row).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dicpp._jit import kernel
from dicpp.geometry._segment_kernels import segment_free_from_end

__all__ = ["coverage_csr", "disc_offsets"]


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


@kernel(parallel=True)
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
            if segment_free_from_end(colmask, zlo, zhi, i, j, zv, ti, tj, 0.0):
                flags[pos] = 1
            pos += 1


@kernel(parallel=True)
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


@kernel(parallel=True)
def _count_flags(start, flags):
    out = np.zeros(start.shape[0] - 1, dtype=np.int64)
    for v in prange(out.shape[0]):
        c = 0
        for p in range(start[v], start[v + 1]):
            c += flags[p]
        out[v] = c
    return out


@kernel(parallel=True)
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
