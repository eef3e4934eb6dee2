"""The per-offset test lists of `dicpp.geometry._sensing_kernels`, evaluated on the 64
viewpoints of a row word at once.

64 viewpoints at once
---------------------
A list names its cells relative to the viewpoint, so it holds for every viewpoint of
the level: `dicpp.geometry._sensing_kernels._coverage_csr_words` evaluates it on the
64 viewpoints (i, 64 w + q), q = 0 .. 63, of a row word at once. For every distinct
levels mask m of the lists, the columns whose mask meets m are packed into a bit plane
(bit c + pad of row i); an entry (cell offset (ri, rj) from the viewpoint, mask m) then
blocks the rays whose bit is set in the 64 bits of plane m's row i + ri from column
64 w + rj: one shifted load, one AND-NOT. A word's rays start as the free in-map
ground cells at the offset (the ground plane's bits) intersected with the call's
viewpoints, and its list stops when none is left, so a word costs about as much as its
slowest ray instead of all 64. Each bit is the per-viewpoint test of the same entries,
so the CSR is the same, bit for bit.

Memory: the results, (row words) x (disc offsets) uint64, are made in passes of at
most ``_sensing_kernels._WORD_RESULT_BYTES``; the tables are the lists as (row, col,
mask index) int32 triples (12 bytes an entry, about 6 MB at a radius of 57 cells) and
the planes (one bit per cell per distinct mask: about 20 masks on six levels), kept
while a level's chunks come. ``_sensing_kernels.coverage_csr`` uses these kernels when
the viewpoints fill at least ``_MIN_WORD_FILL`` bits of their words on average
(`use_words`: a full level does, a sample of viewpoints does not), and the lists one
viewpoint at a time otherwise.

Kernels only: `dicpp.geometry._sensing_kernels._coverage_csr_words` builds the tables
(the lists, as `decode_tests` gives them, and the packed planes, `packed`) and calls
`words_chunk` on its viewpoints; the tests check the CSR against the other kernels and
the plain-Python definition.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from dicpp._jit import kernel

__all__ = ["decode_tests", "packed", "use_words", "words_chunk"]

_M1 = np.uint64(0x5555555555555555)
_M2 = np.uint64(0x3333333333333333)
_M4 = np.uint64(0x0F0F0F0F0F0F0F0F)
_H01 = np.uint64(0x0101010101010101)


@kernel(inline="always")
def _popcount(x):
    x = x - ((x >> np.uint64(1)) & _M1)
    x = (x & _M2) + ((x >> np.uint64(2)) & _M2)
    x = (x + (x >> np.uint64(4))) & _M4
    return np.int64((x * _H01) >> np.uint64(56))


@kernel
def decode_tests(first, cell, mask, rm, c):
    # The entries of `_ray_tests(..., rm, zv, c)` as the tested voxel's (row, col) offset
    # from the viewpoint and the index of its levels mask among the distinct masks
    # (first appearance order). ``c`` exceeds twice every |column offset| from the ground
    # cell, so ``cell = ri * c + rj`` decodes uniquely.
    n = cell.shape[0]
    erow = np.empty(n, dtype=np.int32)
    ecol = np.empty(n, dtype=np.int32)
    emid = np.empty(n, dtype=np.int32)
    found = [np.uint64(0) for _ in range(0)]
    for o in range(first.shape[0] - 1):
        for s in range(first[o], first[o + 1]):
            x = np.int64(cell[s])
            ri = (x + c // 2) // c
            erow[s] = rm[o, 0] + ri
            ecol[s] = rm[o, 1] + x - ri * c
            k = -1
            for q in range(len(found)):
                if found[q] == mask[s]:
                    k = q
                    break
            if k < 0:
                k = len(found)
                found.append(mask[s])
            emid[s] = k
    masks = np.empty(len(found), dtype=np.uint64)
    for q in range(len(found)):
        masks[q] = found[q]
    return erow, ecol, emid, masks


@kernel(inline="always")
def _window(plane, row, bp):
    # Bits bp .. bp + 63 of a packed row.
    q = bp >> 6
    r = bp & 63
    if r == 0:
        return plane[row, q]
    return (plane[row, q] >> np.uint64(r)) | (plane[row, q + 1] << np.uint64(64 - r))


@kernel(parallel=True)
def _cast_words(planes, ground, gi, gw, gbits, first, di, dj, erow, ecol, emid, pad, res):
    # res[g, o]: bit q set when viewpoint (gi[g], 64 gw[g] + q), one of ``gbits[g]``,
    # sees the ground cell at offset o: free ground there (``ground``), and no entry of
    # o's list meets an occupied voxel (bit of ``planes[m]``: cm & masks[m] != 0). Rows
    # are packed with ``pad`` zero columns on the left, so that every tested column of an
    # in-map ray, and of the out-of-map rays sharing its word, is a bit of the row.
    rows = ground.shape[0]
    for g in prange(gi.shape[0]):
        i = gi[g]
        j0 = 64 * gw[g] + pad
        for o in range(first.shape[0] - 1):
            res[g, o] = 0
            ti = i + di[o]
            if ti < 0 or ti >= rows:  # the whole word's targets are off the map
                continue
            need = gbits[g] & _window(ground, ti, j0 + dj[o])
            for s in range(first[o], first[o + 1]):
                if need == 0:
                    break
                need &= ~_window(planes[emid[s]], i + erow[s], j0 + ecol[s])
            res[g, o] = need


@kernel(parallel=True)
def _word_hits(res, owner, hits):
    # hits[owner[g, q]]: the set bits q of group g over all offsets.
    for g in prange(res.shape[0]):
        c = np.zeros(64, dtype=np.int64)
        for o in range(res.shape[1]):
            x = res[g, o]
            while x:
                low = x & (~x + np.uint64(1))
                c[_popcount(low - np.uint64(1))] += 1
                x ^= low
        for q in range(64):
            if owner[g, q] >= 0:
                hits[owner[g, q]] = c[q]


@kernel(parallel=True)
def _words_to_csr(res, owner, gi, gw, di, dj, gidx, indptr, indices):
    # Each group's bits, offset by offset in row-major order (so sorted columns when
    # gidx numbers the ground row-major, as `dicpp.geometry.sensing` does; other
    # numberings are sorted here), into the rows of their viewpoints.
    for g in prange(res.shape[0]):
        pos = np.zeros(64, dtype=np.int64)
        for q in range(64):
            if owner[g, q] >= 0:
                pos[q] = indptr[owner[g, q]]
        i = gi[g]
        j0 = 64 * gw[g]
        for o in range(res.shape[1]):
            x = res[g, o]
            while x:
                low = x & (~x + np.uint64(1))
                q = _popcount(low - np.uint64(1))
                indices[pos[q]] = gidx[i + di[o], j0 + q + dj[o]]
                pos[q] += 1
                x ^= low
        for q in range(64):
            v = owner[g, q]
            if v >= 0:
                row = indices[indptr[v] : indptr[v + 1]]
                for k in range(1, row.shape[0]):
                    if row[k] < row[k - 1]:
                        row.sort()
                        break


def packed(flags: np.ndarray, pad: int) -> np.ndarray:
    """(..., rows, cols) bool as (..., rows, words) uint64: column c at bit c + pad,
    with at least ``pad`` + 64 zero bits after the last column.

    Examples
    --------
    >>> packed(np.array([[True, False, True]]), 2).tolist()
    [[20, 0]]
    """
    nbits = 64 * ((2 * pad + flags.shape[-1] + 64 + 63) // 64)
    p = np.zeros((*flags.shape[:-1], nbits), dtype=bool)
    p[..., pad : pad + flags.shape[-1]] = flags
    return np.ascontiguousarray(np.packbits(p, axis=-1, bitorder="little").view("<u8"))


def words_chunk(planes, ground, vp, first, di, dj, erow, ecol, emid, pad, gidx):
    nw = (gidx.shape[1] + 63) // 64
    groups, vg = np.unique(vp[:, 0] * nw + vp[:, 1] // 64, return_inverse=True)
    vg = vg.reshape(-1)
    bit = (vp[:, 1] % 64).astype(np.int64)
    gbits = np.zeros(len(groups), dtype=np.uint64)
    np.bitwise_or.at(gbits, vg, np.left_shift(np.uint64(1), bit.astype(np.uint64)))
    owner = np.full((len(groups), 64), -1, dtype=np.int64)
    owner[vg, bit] = np.arange(len(vp))
    gi, gw = groups // nw, groups % nw
    res = np.empty((len(groups), len(di)), dtype=np.uint64)
    _cast_words(planes, ground, gi, gw, gbits, first, di, dj, erow, ecol, emid, pad, res)
    hits = np.zeros(len(vp), dtype=np.int64)
    _word_hits(res, owner, hits)
    indptr = np.zeros(len(vp) + 1, dtype=np.int64)
    np.cumsum(hits, out=indptr[1:])
    indices = np.empty(indptr[-1], dtype=np.int32)
    _words_to_csr(res, owner, gi, gw, di, dj, gidx, indptr, indices)
    return indptr, indices


def use_words(vp: np.ndarray, cols: int, fill: int) -> bool:
    """Whether the bit-parallel lists pay: the viewpoints, all distinct, fill on average
    at least ``fill`` bits of the row words they occupy.

    Examples
    --------
    >>> row = np.stack([np.zeros(40, np.int64), np.arange(40)], axis=1)
    >>> use_words(row, 70, 8), use_words(row[::8], 70, 8), use_words(np.repeat(row, 2, 0), 70, 8)
    (True, False, False)
    """
    cell = vp[:, 0] * cols + vp[:, 1]
    words = vp[:, 0] * ((cols + 63) // 64) + vp[:, 1] // 64
    if len(np.unique(cell)) != len(vp):  # a repeated viewpoint owns no bit of its own
        return False
    return len(vp) >= fill * len(np.unique(words))
