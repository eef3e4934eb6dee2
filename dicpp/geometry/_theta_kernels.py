"""Compiled kernels of the 3D any-angle search: Basic Theta* and 26-connected Dijkstra.

The public API is `dicpp.geometry.thetastar`; this module works on plain arrays so that
numba can compile it. Its plain-Python twin `dicpp.geometry._theta_reference` has
`move_masks`, `theta_star_from` and `dijkstra26_from` with the same names and
arguments, written from the paper's pseudocode (heapq, exact segment test); the tests
run both on the same cases.

Grid representation (`dicpp.geometry.grid`)
-------------------------------------------
Voxels are addressed by their flat index ``v = (k * R + i) * C + j`` into a
(K, R, C) grid. ``moves[k, i, j]`` is a uint32 whose bit ``n`` is set when the
straight move from voxel (k, i, j) to its ``n``-th neighbour (``OFFSETS[n]``) is
free by `dicpp.geometry._segment_kernels.segment_free`; it is computed once per grid
(`dicpp.geometry.grid.VoxelGrid.moves`) and shared by every search, so a search
never repeats the 26 neighbour segment tests. ``sat`` are the summed-area tables of
the occupied voxels of every level.

Search rule (Daniel et al. 2010, Basic Theta*, no goal, no heuristic)
---------------------------------------------------------------------
Expanding ``s`` with parent ``p``, each free neighbour ``t`` is offered
``g(p) + |p t|`` when ``p`` sees ``t`` (path 2) and otherwise ``g(s) + |s t|``
(path 1); the source has no parent and offers path 1. Two deliberate points:

* Re-opening. Path 2 can give a neighbour a key below the key being expanded,
  so vertices are not popped in order of their final ``g``. Any vertex whose
  ``g`` strictly drops is pushed again, even after it was expanded. When the
  queue empties, ``g(t) <= g(s) + |s t|`` holds for every free move, hence
  ``g`` never exceeds the 26-connected Dijkstra distance.
* Consistent lengths. A vertex keeps ``g(t) >= g(parent) + |parent t|``; the
  inequality is strict only when the parent improved after ``t`` was labelled.
  A final pass sets ``g`` to the exact length of the parent chain (never more
  than before), so ``g`` is the length of the path that `parent` describes; a
  search with goals does so for the goals and their chains only (the other
  voxels keep their upper bounds), the same bits at the goals for less work.

Goals. A search given goal voxels stops when every goal has a finite ``g`` and the
smallest open key is at least the largest goal ``g``. That keeps the Dijkstra bound at
the goals: a vertex stays closed only after offering every neighbour ``g(s) + |s t|``,
so along a shortest 26-connected path to a goal, the first vertex not closed is open
with ``g`` at most its Dijkstra distance; the smallest open key is below that, hence
each goal's ``g`` is too. (Without goals the search runs until the queue is empty.)

Skipping line-of-sight tests: path 1 is never shorter than path 2 (triangle
inequality), so if ``g(p) + |p t| >= g(t)`` neither path can improve ``t`` and
the test is skipped. The segment from ``p`` to ``s`` is free, so the test walks the
segment from ``t`` back (`dicpp.geometry._segment_kernels.segment_free_from_end`, the
same answers as `segment_free`), where a blocked cell usually is; and each voxel
remembers the last parent that could not see it, whose test would fail again. Neither
changes an answer, only how fast it comes. Heap ties are broken by the flat index, so
the expansion order, and the result, is fully determined by the grid and the source.
(The module passes 500 lines: the search, its helpers and its work counters are compiled
together, and numba inlines the helpers only from this module.)

Work counts
-----------
A search counts its *expansions* (vertices popped from the queue, a re-opened vertex
once per pop) and its *line-of-sight tests* (parent-to-neighbour tests actually made:
not those skipped because path 2 cannot improve the neighbour, nor those answered by
the last parent that could not see it). Both follow from the grid, the source and the
goals alone, so they are the same on every machine and thread count; the twin
`dicpp.geometry._theta_reference.theta_star_counted` counts the same two things.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from dicpp._jit import kernel
from dicpp.geometry._heap_kernels import _pop, _push_or_decrease
from dicpp.geometry._segment_kernels import Z_EPS, segment_free, segment_free_from_end

__all__ = [
    "OFFSETS",
    "move_masks",
    "move_masks_serial",
    "theta_star_from",
    "theta_star_counted",
    "dijkstra26_from",
    "theta_star_rows",
    "dijkstra26_rows",
    "path_chains",
    "sight_matrix",
    "euclidean_matrix",
]


def _offsets() -> np.ndarray:
    out = [
        (dk, di, dj)
        for dk in (-1, 0, 1)
        for di in (-1, 0, 1)
        for dj in (-1, 0, 1)
        if (dk, di, dj) != (0, 0, 0)
    ]
    return np.array(out, dtype=np.int64)


OFFSETS = _offsets()
"""(26, 3) int64 neighbour offsets (dk, di, dj); bit n of a move mask is OFFSETS[n]."""


@kernel(inline="always")
def _box_free(sat, zlo, zhi, i0, j0, z0, i1, j1, z1):
    # True when no occupied voxel lies in the cell bounding box of the segment at any
    # level its z range meets. Every voxel segment_free may test is in that set (the
    # wider 2 * Z_EPS margin covers its own tolerance), so True implies segment_free
    # is True: a free-segment fast path that never changes an answer.
    za = min(z0, z1) - 2.0 * Z_EPS
    zb = max(z0, z1) + 2.0 * Z_EPS
    ia = min(i0, i1)
    ib = max(i0, i1) + 1
    ja = min(j0, j1)
    jb = max(j0, j1) + 1
    for k in range(zlo.shape[0]):
        if zhi[k] >= za and zlo[k] <= zb:
            if sat[k, ib, jb] - sat[k, ia, jb] - sat[k, ib, ja] + sat[k, ia, ja] != 0:
                return False
    return True


@kernel(inline="always")
def _line_of_sight(colmask, sat, zlo, zhi, i0, j0, z0, i1, j1, z1):
    if _box_free(sat, zlo, zhi, i0, j0, z0, i1, j1, z1):
        return True
    return segment_free(colmask, zlo, zhi, i0, j0, z0, i1, j1, z1)


@kernel(inline="always")
def _move_mask_row(colmask, zlo, zhi, free, z, offsets, out, k, i):
    # Row (k, i) of `move_masks`; both the parallel and the serial kernel run this.
    nk, nr, nc = free.shape
    for j in range(nc):
        if not free[k, i, j]:
            continue
        m = np.uint32(0)
        for n in range(offsets.shape[0]):
            k2 = k + offsets[n, 0]
            i2 = i + offsets[n, 1]
            j2 = j + offsets[n, 2]
            if k2 < 0 or k2 >= nk or i2 < 0 or i2 >= nr or j2 < 0 or j2 >= nc:
                continue
            if not free[k2, i2, j2]:
                continue
            if segment_free(colmask, zlo, zhi, i, j, z[k], i2, j2, z[k2]):
                m |= np.uint32(1) << np.uint32(n)
        out[k, i, j] = m


@kernel(parallel=True)
def move_masks(colmask, zlo, zhi, free, z, offsets):
    """(K, R, C) uint32: bit n set when the move to neighbour ``offsets[n]`` is free.

    A move needs both voxels free and the segment between their centres free.
    """
    nk, nr, nc = free.shape
    out = np.zeros((nk, nr, nc), dtype=np.uint32)
    for ki in prange(nk * nr):
        _move_mask_row(colmask, zlo, zhi, free, z, offsets, out, ki // nr, ki % nr)
    return out


@kernel
def move_masks_serial(colmask, zlo, zhi, free, z, offsets):
    """`move_masks` on the calling thread: for small grids, where waking numba's
    threads costs more than the work (tens of milliseconds on a loaded machine)."""
    nk, nr, nc = free.shape
    out = np.zeros((nk, nr, nc), dtype=np.uint32)
    for ki in range(nk * nr):
        _move_mask_row(colmask, zlo, zhi, free, z, offsets, out, ki // nr, ki % nr)
    return out


@kernel(inline="always")
def _dist(k0, i0, j0, k1, i1, j1, z):
    # The same float operations as the reference, so that results agree bit for bit.
    dx = float(j1 - j0)
    dy = float(i1 - i0)
    dz = z[k1] - z[k0]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@kernel
def _chain_lengths(g, parent, nr, nc, z, source, goals):
    # g := exact length of each parent chain (see module docstring): of every voxel, or
    # with goals, of the goals and the voxels on their chains only. A voxel's new g is
    # computed once, from its parent's new g, so it depends on its chain alone, not on
    # which chains are walked: the goals' values are the same bits either way, and a
    # search with goals is read only at its goals (theta_star_rows).
    n = g.shape[0]
    done = np.zeros(n, dtype=np.uint8)
    done[source] = 1
    stack = np.empty(n, dtype=np.int64)
    rc = nr * nc
    n_walk = goals.shape[0] if goals.shape[0] > 0 else n
    for q in range(n_walk):
        v = goals[q] if goals.shape[0] > 0 else q
        if done[v] or parent[v] < 0:
            continue
        top = 0
        u = v
        while not done[u]:
            stack[top] = u
            top += 1
            u = parent[u]
        while top > 0:
            top -= 1
            w = stack[top]
            p = parent[w]
            kp = p // rc
            ip = (p % rc) // nc
            jp = p % nc
            kw = w // rc
            iw = (w % rc) // nc
            jw = w % nc
            g[w] = g[p] + _dist(kp, ip, jp, kw, iw, jw, z)
            done[w] = 1


@kernel
def _flat_steps(offsets, nr, nc):
    """The flat-index step of each neighbour offset in an (nk, nr, nc) grid."""
    step = np.empty(offsets.shape[0], dtype=np.int64)
    for o in range(offsets.shape[0]):
        step[o] = offsets[o, 0] * nr * nc + offsets[o, 1] * nc + offsets[o, 2]
    return step


@kernel
def _start(n, source, g, parent):
    """Reset ``g`` and ``parent`` for a search from ``source``; its heap holding the source."""
    hv = np.empty(n, dtype=np.int64)
    hk = np.empty(n, dtype=np.float64)
    pos = np.full(n, -1, dtype=np.int64)
    g[:] = np.inf
    parent[:] = -1
    g[source] = 0.0
    size = _push_or_decrease(hv, hk, pos, 0, source, 0.0)
    return hv, hk, pos, size


@kernel
def _goals_settled(hk, size, g, goals, bound):
    """Whether the search may stop: every goal reached and no open key below their ``g``.

    ``bound`` is an upper bound of ``max g(goals)`` from an earlier call (g only
    decreases); returns (stop, the new bound).
    """
    if size == 0:
        return True, bound
    if hk[0] < bound:
        top = 0.0
        for q in range(goals.shape[0]):
            top = max(top, g[goals[q]])
        bound = top
    return hk[0] >= bound, bound


@kernel
def _theta_search(colmask, sat, zlo, zhi, moves, z, offsets, source, g, parent, goals, work):
    # ``work`` (int64, 2): the search adds its expansions and line-of-sight tests to it
    # (module docstring, "Work counts"); locals in the loop, written once at the end.
    nk, nr, nc = moves.shape
    mv = moves.reshape(-1)
    n = mv.shape[0]
    rc = nr * nc
    n_off = offsets.shape[0]
    step = _flat_steps(offsets, nr, nc)
    hv, hk, pos, size = _start(n, source, g, parent)
    # The last parent found not to see each voxel: t's neighbours that share a parent
    # would otherwise repeat the same failing test (two in five of all tests).
    blocked_from = np.full(n, -1, dtype=np.int32)
    bound = np.inf
    pops = 0
    n_exp = 0
    n_los = 0
    while size > 0:
        # With goals, stop once no open vertex can improve them (module docstring).
        pops += 1
        if goals.shape[0] > 0 and (pops & 255) == 0:
            stop, bound = _goals_settled(hk, size, g, goals, bound)
            if stop:
                break
        s, size = _pop(hv, hk, pos, size)
        n_exp += 1
        gs = g[s]
        ks = s // rc
        i_s = (s % rc) // nc
        js = s % nc
        p = parent[s]
        gp = 0.0
        kp = ip = jp = 0
        if p >= 0:
            gp = g[p]
            kp = p // rc
            ip = (p % rc) // nc
            jp = p % nc
        m = mv[s]
        for o in range(n_off):
            if not (m >> np.uint32(o)) & np.uint32(1):
                continue
            t = s + step[o]
            kt = ks + offsets[o, 0]
            it = i_s + offsets[o, 1]
            jt = js + offsets[o, 2]
            if p >= 0:
                cand = gp + _dist(kp, ip, jp, kt, it, jt, z)
                if cand >= g[t]:
                    continue
                # p sees s: a blocked cell lies near t, so the walk starts there
                # (written out here: numba compiles it faster than as a helper).
                zp = z[kp]
                zt = z[kt]
                if blocked_from[t] != p:
                    n_los += 1
                    if _box_free(sat, zlo, zhi, ip, jp, zp, it, jt, zt) or segment_free_from_end(
                        colmask, zlo, zhi, ip, jp, zp, it, jt, zt
                    ):
                        g[t] = cand
                        parent[t] = p
                        size = _push_or_decrease(hv, hk, pos, size, t, cand)
                        continue
                    blocked_from[t] = p
            cand = gs + _dist(ks, i_s, js, kt, it, jt, z)
            if cand < g[t]:
                g[t] = cand
                parent[t] = s
                size = _push_or_decrease(hv, hk, pos, size, t, cand)
    work[0] += n_exp
    work[1] += n_los
    _chain_lengths(g, parent, nr, nc, z, source, goals)


@kernel
def _dijkstra_search(moves, z, offsets, source, g, parent):
    nk, nr, nc = moves.shape
    mv = moves.reshape(-1)
    n = mv.shape[0]
    rc = nr * nc
    n_off = offsets.shape[0]
    step = _flat_steps(offsets, nr, nc)
    hv, hk, pos, size = _start(n, source, g, parent)
    while size > 0:
        s, size = _pop(hv, hk, pos, size)
        gs = g[s]
        ks = s // rc
        i_s = (s % rc) // nc
        js = s % nc
        m = mv[s]
        for o in range(n_off):
            if not (m >> np.uint32(o)) & np.uint32(1):
                continue
            t = s + step[o]
            cand = gs + _dist(
                ks, i_s, js, ks + offsets[o, 0], i_s + offsets[o, 1], js + offsets[o, 2], z
            )
            if cand < g[t]:
                g[t] = cand
                parent[t] = s
                size = _push_or_decrease(hv, hk, pos, size, t, cand)


@kernel
def theta_star_from(colmask, sat, zlo, zhi, moves, z, offsets, source_flat):
    """Basic Theta* from one voxel: (g, parent) over the flat grid.

    ``g`` is float64 (inf where unreachable), ``parent`` int32 flat indices
    (-1 for the source and unreached voxels).
    """
    g, parent, _ = theta_star_counted(colmask, sat, zlo, zhi, moves, z, offsets, source_flat)
    return g, parent


@kernel
def theta_star_counted(colmask, sat, zlo, zhi, moves, z, offsets, source_flat):
    """`theta_star_from` and its work: (g, parent, work), ``work`` = int64
    [expansions, line-of-sight tests] (module docstring, "Work counts")."""
    n = moves.size
    g = np.empty(n, dtype=np.float64)
    parent = np.empty(n, dtype=np.int32)
    work = np.zeros(2, dtype=np.int64)
    _theta_search(colmask, sat, zlo, zhi, moves, z, offsets, source_flat, g, parent,
                  np.zeros(0, dtype=np.int64), work)
    return g, parent, work


@kernel
def dijkstra26_from(moves, z, offsets, source_flat):
    """26-connected Dijkstra over the same free moves: (g, parent) over the flat grid."""
    n = moves.size
    g = np.empty(n, dtype=np.float64)
    parent = np.empty(n, dtype=np.int32)
    _dijkstra_search(moves, z, offsets, source_flat, g, parent)
    return g, parent


@kernel(parallel=True)
def theta_star_rows(colmask, sat, zlo, zhi, moves, z, offsets, sources, targets, need):
    """Theta* from every source in parallel: D[a, b] = g_a(targets[b]) and the parents.

    ``need[a, b]`` marks the targets row a must get right: the search from
    ``sources[a]`` stops once no open vertex can shorten any of them (the module
    docstring), so the other entries of the row (and ``parents`` beyond the needed
    chains) are upper bounds only. A row with no needed target is not searched (inf).

    Returns ``D`` (len(sources), len(targets)) float64, ``parents``
    (len(sources), n_voxels) int32 and ``work`` (len(sources), 2) int64, each row's
    [expansions, line-of-sight tests] (zero for a row not searched).
    """
    n = moves.size
    m = sources.shape[0]
    nt = targets.shape[0]
    dist = np.full((m, nt), np.inf, dtype=np.float64)
    parents = np.full((m, n), -1, dtype=np.int32)
    work = np.zeros((m, 2), dtype=np.int64)
    for a in prange(m):
        k = 0
        for b in range(nt):
            if need[a, b]:
                k += 1
        if k == 0:
            continue
        goals = np.empty(k, dtype=np.int64)
        k = 0
        for b in range(nt):
            if need[a, b]:
                goals[k] = targets[b]
                k += 1
        g = np.empty(n, dtype=np.float64)
        _theta_search(colmask, sat, zlo, zhi, moves, z, offsets, sources[a], g, parents[a],
                      goals, work[a])
        for b in range(nt):
            dist[a, b] = g[targets[b]]
    return dist, parents, work


@kernel(parallel=True)
def sight_matrix(colmask, sat, zlo, zhi, z, points):
    """(n, n) bool: the straight segment between points a and b (voxel centres) is free.

    Tested from the lower-indexed point to the other and mirrored, so the matrix is
    symmetric; the diagonal is True.
    """
    n = points.shape[0]
    out = np.zeros((n, n), dtype=np.bool_)
    for a in prange(n):
        out[a, a] = True
        ka, ia, ja = points[a, 0], points[a, 1], points[a, 2]
        for b in range(a + 1, n):
            kb, ib, jb = points[b, 0], points[b, 1], points[b, 2]
            free = _line_of_sight(colmask, sat, zlo, zhi, ia, ja, z[ka], ib, jb, z[kb])
            out[a, b] = free
            out[b, a] = free
    return out


@kernel(parallel=True)
def euclidean_matrix(z, points):
    """(n, n) float64 straight-line lengths in cell units between voxel centres."""
    n = points.shape[0]
    out = np.zeros((n, n), dtype=np.float64)
    for a in prange(n):
        for b in range(n):
            out[a, b] = _dist(points[a, 0], points[a, 1], points[a, 2],
                              points[b, 0], points[b, 1], points[b, 2], z)
    return out


@kernel(parallel=True)
def dijkstra26_rows(moves, z, offsets, sources, targets):
    """26-connected Dijkstra from every source in parallel (same outputs as theta_star_rows)."""
    n = moves.size
    m = sources.shape[0]
    dist = np.empty((m, targets.shape[0]), dtype=np.float64)
    parents = np.empty((m, n), dtype=np.int32)
    for a in prange(m):
        g = np.empty(n, dtype=np.float64)
        _dijkstra_search(moves, z, offsets, sources[a], g, parents[a])
        for b in range(targets.shape[0]):
            dist[a, b] = g[targets[b]]
    return dist, parents


@kernel
def path_chains(parents, targets, keep):
    """Parent chains target -> source of the kept (row a, target b) pairs.

    ``keep[a, b]`` must be False where ``targets[b]`` is unreached from row a.
    Returns ``counts`` (m, n) int64 (0 for pairs not kept) and the
    concatenated chains ``nodes`` (int32 flat indices, each chain from the
    target back to the source, row-major over (a, b)).
    """
    m = parents.shape[0]
    nt = targets.shape[0]
    counts = np.zeros((m, nt), dtype=np.int64)
    total = 0
    for a in range(m):
        for b in range(nt):
            if not keep[a, b]:
                continue
            c = 1
            u = parents[a, targets[b]]
            while u >= 0:
                c += 1
                u = parents[a, u]
            counts[a, b] = c
            total += c
    nodes = np.empty(total, dtype=np.int32)
    w = 0
    for a in range(m):
        for b in range(nt):
            if counts[a, b] == 0:
                continue
            u = targets[b]
            while u >= 0:
                nodes[w] = u
                w += 1
                u = parents[a, u]
    return counts, nodes
