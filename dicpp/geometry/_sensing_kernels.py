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

Rays as test lists
------------------
The walk of the ray from viewpoint (i, j) at height zv down to ground cell
(i + di, j + dj) depends on the offset (di, dj) and on zv only, not on where the ray
lies: the cells it tests, relative to the ground cell, and the heights it tests them at
(``zv + t * (0 - zv)`` with t from the crossing indices) are the same for every ray of
that offset on the level. `_ray_tests` therefore walks each disc offset once, exactly
as `segment_free_from_end` does, and records every test it would make as (flat cell
offset, levels mask) with the mask from the same `_levels_mask` on the same floats.
A ray is then free when no recorded cell has an occupied level in its mask: one load
and one AND per cell, no crossing arithmetic and no branch on the crossing order. The
answer is the walk's, test for test (a cell is blocked in the walk exactly when its
column mask meets that levels mask), so the coverage is unchanged bit for bit; the
tests check it against the plain-Python twin and against `_coverage_csr_exact`, the
one-walk-per-ray kernel kept as the definition's compiled form. When the lists of a
level would exceed `_MAX_TESTS` entries (a very wide disc), `coverage_csr` walks every
ray instead.

64 viewpoints at once
---------------------
`_coverage_csr_words` evaluates each list on the 64 viewpoints of a row word at once,
with the kernels of `dicpp.geometry._sensing_words_kernels` (whose docstring says how).
"""

from __future__ import annotations

import numpy as np
from numba import prange

import dicpp.geometry._sensing_words_kernels as _sw
from dicpp._jit import kernel
from dicpp.geometry._segment_kernels import _levels_mask, segment_free_from_end

__all__ = ["coverage_csr", "disc_offsets"]

# Entries of the per-offset test lists (12 bytes each) above which `coverage_csr` walks
# every ray instead: about 100 MB. A disc of radius 57 cells needs about half a million.
_MAX_TESTS = 1 << 23
# Below this many viewpoints in a call, building the lists costs more than it saves.
_MIN_VIEWPOINTS = 4
# Viewpoints per occupied row word from which the bit-parallel lists pay (measured on the
# thesis maps; the work of a word is that of its slowest ray, shared by its viewpoints).
_MIN_WORD_FILL = 8
# Bytes of the per-(row word, offset) results of one bit-parallel pass.
_WORD_RESULT_BYTES = 1 << 26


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
def _coverage_flags_exact(colmask, zlo, zhi, vp, zv, offsets, gidx, start, flags):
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


@kernel
def _record_walk(zlo, zhi, di, dj, zv, cols, cell, mask, p, write):
    # The tests of `segment_free_from_end(colmask, zlo, zhi, 0, 0, zv, di, dj, 0.0)`,
    # i.e. of `_walk(..., backward=True)` line by line: every `_cell_blocked(ci, cj, za,
    # zb)` it would evaluate becomes the entry (flat offset of (ci - di, cj - dj) from the
    # ground cell, `_levels_mask` of [min, max] of za, zb), written from index p when
    # ``write``. Returns the index after the last entry. Only the order of the tests
    # differs from the walk's early exits, which cannot change a conjunction.
    # `_walk`'s names with (i0, j0) = (0, 0), so di = i1 - i0 and dj = j1 - j0.
    z0 = zv
    i1 = di
    j1 = dj
    z1 = 0.0
    ay = abs(di)
    ax = abs(dj)
    sy = 1 if di > 0 else -1
    sx = 1 if dj > 0 else -1
    dz = z1 - z0
    hx = 0.5 / ax if ax else 0.0
    hy = 0.5 / ay if ay else 0.0
    ci, cj, z_enter, z_last = i1, j1, z1, z0
    m, n, dm = ax, ay, -1
    sy, sx = -sy, -sx
    rx = ax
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
            elif lx > ly:  # backward: the later crossing comes first (`_walk`'s rule)
                step = 0
            else:
                step = 1
        t = (2 * m - 1) * hx if step != 1 else (2 * n - 1) * hy
        z_cross = z0 + t * dz
        p = _record(zlo, zhi, ci - i1, cj - j1, z_enter, z_cross, cols, cell, mask, p, write)
        if step == 0:
            cj += sx
            m += dm
            rx -= 1
        elif step == 1:
            ci += sy
            n += dm
            ry -= 1
        else:
            p = _record(
                zlo, zhi, ci - i1, cj + sx - j1, z_cross, z_cross, cols, cell, mask, p, write
            )
            p = _record(
                zlo, zhi, ci + sy - i1, cj - j1, z_cross, z_cross, cols, cell, mask, p, write
            )
            ci += sy
            cj += sx
            m += dm
            n += dm
            rx -= 1
            ry -= 1
        z_enter = z_cross
    return _record(zlo, zhi, ci - i1, cj - j1, z_enter, z_last, cols, cell, mask, p, write)


@kernel(inline="always")
def _record(zlo, zhi, ri, rj, za, zb, cols, cell, mask, p, write):
    # `_cell_blocked`'s swap and levels mask, kept instead of applied.
    if write:
        if za > zb:
            za, zb = zb, za
        cell[p] = ri * cols + rj
        mask[p] = _levels_mask(zlo, zhi, za, zb)
    return p + 1


@kernel(parallel=True)
def _ray_tests(zlo, zhi, offsets, zv, cols):
    """Test lists of the rays of every offset: (first, cell, mask), entries of offset o
    at ``first[o]:first[o + 1]``, nearest the ground cell first."""
    n = offsets.shape[0]
    cell0 = np.zeros(0, dtype=np.int32)
    mask0 = np.zeros(0, dtype=np.uint64)
    size = np.zeros(n, dtype=np.int64)
    for o in prange(n):
        size[o] = _record_walk(
            zlo, zhi, offsets[o, 0], offsets[o, 1], zv, cols, cell0, mask0, 0, False
        )
    first = np.zeros(n + 1, dtype=np.int64)
    for o in range(n):
        first[o + 1] = first[o] + size[o]
    cell = np.empty(first[n], dtype=np.int32)
    mask = np.empty(first[n], dtype=np.uint64)
    for o in prange(n):
        _record_walk(zlo, zhi, offsets[o, 0], offsets[o, 1], zv, cols, cell, mask, first[o], True)
    return first, cell, mask


@kernel(parallel=True)
def _disc_counts(vp, half, gfree):
    # Candidates of every viewpoint: the in-map free ground cells of its disc, row by
    # row of the disc (``half[a]``: half width of row di = a - R) from the row prefix
    # counts ``gfree[i, j]`` of free ground cells left of column j.
    rows = gfree.shape[0]
    cols = gfree.shape[1] - 1
    reach = (half.shape[0] - 1) // 2
    out = np.zeros(vp.shape[0], dtype=np.int64)
    for v in prange(vp.shape[0]):
        i = vp[v, 0]
        j = vp[v, 1]
        c = 0
        for a in range(max(0, reach - i), min(half.shape[0], rows - i + reach)):
            w = half[a]
            lo = max(j - w, 0)
            hi = min(j + w, cols - 1)
            if lo <= hi:
                c += gfree[i + a - reach, hi + 1] - gfree[i + a - reach, lo]
        out[v] = c
    return out


@kernel(parallel=True)
def _cast_by_tests(cm, vp, half, first, cell, mask, gidx, start, flags, hits):
    # flags[start[v] + c] = 1 when the c-th candidate of viewpoint v, in row-major order
    # of the disc, is visible; hits[v] counts them. ``cm`` is the column masks flattened
    # row-major, as the lists' cell offsets are; the lists of the disc's offsets are in
    # the same row-major order (``first``: of the row-major offset index).
    rows, cols = gidx.shape
    reach = (half.shape[0] - 1) // 2
    for v in prange(vp.shape[0]):
        i = vp[v, 0]
        j = vp[v, 1]
        pos = start[v]
        seen = 0
        row0 = 0  # row-major index of the first offset of disc row a
        for a in range(half.shape[0]):
            w = half[a]
            ti = i + a - reach
            if 0 <= ti < rows:
                for tj in range(max(j - w, 0), min(j + w, cols - 1) + 1):
                    if gidx[ti, tj] < 0:
                        continue
                    o = row0 + w + tj - j
                    g = ti * cols + tj
                    free = 1
                    for s in range(first[o], first[o + 1]):
                        if cm[g + cell[s]] & mask[s]:
                            free = 0
                            break
                    flags[pos] = free
                    seen += free
                    pos += 1
            row0 += 2 * w + 1
        hits[v] = seen


@kernel(parallel=True)
def _disc_flags_to_csr(vp, half, gidx, start, flags, indptr, indices):
    # `_flags_to_csr` for the row-major candidate order of `_cast_by_tests`.
    rows, cols = gidx.shape
    reach = (half.shape[0] - 1) // 2
    for v in prange(vp.shape[0]):
        i = vp[v, 0]
        j = vp[v, 1]
        pos = start[v]
        out = indptr[v]
        for a in range(max(0, reach - i), min(half.shape[0], rows - i + reach)):
            w = half[a]
            ti = i + a - reach
            for tj in range(max(j - w, 0), min(j + w, cols - 1) + 1):
                if gidx[ti, tj] < 0:
                    continue
                if flags[pos]:
                    indices[out] = gidx[ti, tj]
                    out += 1
                pos += 1
        # Row-major candidates come sorted when gidx numbers the ground row-major, as
        # `dicpp.geometry.sensing` does; other numberings are sorted here.
        row = indices[indptr[v] : out]
        for q in range(1, row.shape[0]):
            if row[q] < row[q - 1]:
                row.sort()
                break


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


def _csr(vp, offsets, gidx, cast):
    # The passes around the ray casting ``cast(start, flags)`` of `_coverage_csr_exact`.
    counts = _candidate_counts(vp, offsets, gidx)
    start = np.zeros(len(vp) + 1, dtype=np.int64)
    np.cumsum(counts, out=start[1:])
    flags = np.zeros(start[-1], dtype=np.uint8)
    cast(start, flags)
    hits = _count_flags(start, flags)
    indptr = np.zeros(len(vp) + 1, dtype=np.int64)
    np.cumsum(hits, out=indptr[1:])
    indices = np.empty(indptr[-1], dtype=np.int32)
    _flags_to_csr(vp, offsets, gidx, start, flags, indptr, indices)
    return indptr, indices


def _max_tests(offsets: np.ndarray) -> int:
    # An upper bound of the test-list entries: a walk tests |di| + |dj| + 1 cells plus
    # two per corner crossing, and there are at most min(|di|, |dj|) corners.
    return int((3 * np.abs(offsets).sum(axis=1) + 1).sum())


def _row_major_disc(offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The disc's offsets in row-major order and the half width of each of its rows.

    Examples
    --------
    >>> rm, half = _row_major_disc(disc_offsets(1.0))
    >>> rm.tolist(), half.tolist()
    ([[-1, 0], [0, -1], [0, 0], [0, 1], [1, 0]], [0, 1, 0])
    """
    rm = offsets[np.lexsort((offsets[:, 1], offsets[:, 0]))]
    reach = int(np.abs(offsets[:, 0]).max())
    half = np.zeros(2 * reach + 1, dtype=np.int64)
    np.maximum.at(half, rm[:, 0] + reach, rm[:, 1])
    return np.ascontiguousarray(rm), half


# The lists of the last level asked for: `dicpp.geometry.sensing` casts a level in
# chunks of viewpoints, each a call with the same level and disc.
_LAST_TESTS: dict = {}


def _disc_tests(zlo, zhi, offsets, zv: float, radius: float, cols: int):
    """(half, first, cell, mask) of the disc: `_row_major_disc`'s half widths and the
    `_ray_tests` lists of its row-major offsets, reused while the level stays the same."""
    key = (zlo.tobytes(), zhi.tobytes(), zv, radius, cols)
    last = _LAST_TESTS.get("entry")  # one read of (key, value): safe across threads
    if last is not None and last[0] == key:
        return last[1]
    rm, half = _row_major_disc(offsets)
    value = (half, *_ray_tests(zlo, zhi, rm, zv, cols))
    _LAST_TESTS["entry"] = (key, value)
    return value


def coverage_csr(colmask, zlo, zhi, vp, zv, radius, gidx):
    """CSR arrays (indptr, indices) of the cells visible from every viewpoint.

    ``vp`` are (n, 2) viewpoint cells at altitude ``zv``; ``gidx[i, j]`` is the
    column index of free ground cell (i, j), or -1. Rays are tested from their offsets'
    test lists (module docstring), 64 viewpoints of a row at once when the call's
    viewpoints fill their row words (`dicpp.geometry._sensing_words_kernels.use_words`), one
    viewpoint at a time otherwise; for a handful of viewpoints, or when the lists would
    be too large, every ray is walked instead. All give the same answer.
    """
    offsets = disc_offsets(radius)
    vp = np.ascontiguousarray(vp, dtype=np.int64).reshape(-1, 2)
    small = len(vp) < _MIN_VIEWPOINTS or _max_tests(offsets) > _MAX_TESTS
    if small or np.shape(colmask) != np.shape(gidx):  # the lists index the flat grid
        return _coverage_csr_exact(colmask, zlo, zhi, vp, zv, radius, gidx)
    if _sw.use_words(vp, np.shape(gidx)[1], _MIN_WORD_FILL):
        return _coverage_csr_words(colmask, zlo, zhi, vp, zv, radius, gidx)
    return _coverage_csr_lists(colmask, zlo, zhi, vp, zv, radius, gidx)


def _coverage_csr_lists(colmask, zlo, zhi, vp, zv, radius, gidx):
    """`coverage_csr` with the test lists evaluated one viewpoint at a time."""
    offsets = disc_offsets(radius)
    zlo = np.ascontiguousarray(zlo, dtype=np.float64)
    zhi = np.ascontiguousarray(zhi, dtype=np.float64)
    gidx = np.ascontiguousarray(gidx, dtype=np.int64)
    rows, cols = gidx.shape
    half, first, cell, mask = _disc_tests(zlo, zhi, offsets, float(zv), float(radius), cols)
    cm = np.ascontiguousarray(colmask, dtype=np.uint64).reshape(-1)
    gfree = np.zeros((rows, cols + 1), dtype=np.int64)
    np.cumsum(gidx >= 0, axis=1, out=gfree[:, 1:])
    start = np.zeros(len(vp) + 1, dtype=np.int64)
    np.cumsum(_disc_counts(vp, half, gfree), out=start[1:])
    flags = np.empty(start[-1], dtype=np.uint8)
    hits = np.zeros(len(vp), dtype=np.int64)
    _cast_by_tests(cm, vp, half, first, cell, mask, gidx, start, flags, hits)
    indptr = np.zeros(len(vp) + 1, dtype=np.int64)
    np.cumsum(hits, out=indptr[1:])
    indices = np.empty(indptr[-1], dtype=np.int32)
    _disc_flags_to_csr(vp, half, gidx, start, flags, indptr, indices)
    return indptr, indices


def _coverage_csr_exact(colmask, zlo, zhi, vp, zv, radius, gidx):
    """`coverage_csr` with one `segment_free_from_end` walk per ray (the former kernel)."""
    offsets = disc_offsets(radius)

    def cast(start, flags):
        _coverage_flags_exact(colmask, zlo, zhi, vp, float(zv), offsets, gidx, start, flags)

    return _csr(np.ascontiguousarray(vp, dtype=np.int64), offsets, gidx, cast)


def _word_tests(zlo, zhi, offsets, zv: float, radius: float):
    """(reach, first, di, dj, erow, ecol, emid, masks): the level's test lists, from the
    viewpoint. Target offset o = (di[o], dj[o]), row-major; its entries at
    first[o]:first[o + 1] test voxel (erow, ecol) from the viewpoint at the levels of
    ``masks[emid]`` (the `_ray_tests` lists, nearest the ground cell first)."""
    rm, _ = _row_major_disc(offsets)
    reach = int(np.floor(radius + 1e-9))
    c = 4 * reach + 3
    first, cell, mask = _ray_tests(zlo, zhi, rm, zv, c)
    erow, ecol, emid, masks = _sw.decode_tests(first, cell, mask, rm, c)
    di, dj = np.ascontiguousarray(rm[:, 0]), np.ascontiguousarray(rm[:, 1])
    return reach, first, di, dj, erow, ecol, emid, masks


_LAST_WORDS: dict = {}


def _coverage_csr_words(colmask, zlo, zhi, vp, zv, radius, gidx):
    """`coverage_csr`'s arrays, each offset's test list evaluated on 64 viewpoints at once.

    The viewpoints of a call are grouped by (row, column // 64); for each group and disc
    offset, the blocked rays are the OR over the list's entries of one shifted 64-bit
    load of a packed occupancy plane (the columns whose mask meets the entry's levels),
    stopped once every candidate of the word is blocked. Each viewpoint must appear at
    most once (`coverage_csr` checks).
    """
    offsets = disc_offsets(radius)
    zlo = np.ascontiguousarray(zlo, dtype=np.float64)
    zhi = np.ascontiguousarray(zhi, dtype=np.float64)
    gidx = np.ascontiguousarray(gidx, dtype=np.int64)
    cm = np.ascontiguousarray(colmask, dtype=np.uint64)
    # the lists and packed planes of the level, kept while the chunks of one level come
    key = (zlo.tobytes(), zhi.tobytes(), float(zv), float(radius), cm.tobytes(),
           (gidx >= 0).tobytes(), gidx.shape)  # fmt: skip
    last = _LAST_WORDS.get("entry")  # one read of (key, value): safe across threads
    if last is None or last[0] != key:
        tests = _word_tests(zlo, zhi, offsets, float(zv), float(radius))
        pad = 64 * ((tests[0] + 64) // 64)  # > reach: a ray's columns stay in the row
        masks = tests[-1]
        planes = _sw.packed((cm[None] & masks[:, None, None]) != 0, pad)
        last = (key, (*tests[1:-1], pad, planes, _sw.packed(gidx >= 0, pad)))
        _LAST_WORDS["entry"] = last
    first, di, dj, erow, ecol, emid, pad, planes, ground = last[1]
    ptrs, parts, seen = [np.zeros(1, dtype=np.int64)], [], 0
    step = max(64, _WORD_RESULT_BYTES // (8 * len(di)))  # bounds ``res`` below
    for start in range(0, len(vp), step):
        chunk = vp[start : start + step]
        ptr, idx = _sw.words_chunk(planes, ground, chunk, first, di, dj, erow, ecol, emid, pad,
                                gidx)  # fmt: skip
        ptrs.append(ptr[1:] + seen)
        parts.append(idx)
        seen += len(idx)
    if not parts:
        return np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int32)
    return np.concatenate(ptrs), np.concatenate(parts)
