"""Plain-Python twin of `dicpp.geometry._theta_kernels`: move masks, Theta*, Dijkstra.

Same names, arguments and outputs as the kernels, written from the definitions and
sharing no code with them:

* `move_masks` tests every neighbour move with the exact
  `dicpp.geometry._segment_reference.segment_free`;
* `theta_star_from` is Basic Theta* from the paper's pseudocode (Daniel et al.
  2010: line of sight from the parent first, then path 2 or path 1) on a `heapq`
  with lazy deletion, re-opening any vertex whose ``g`` drops (see the kernel
  module), and ``g`` finally set to the length of the parent chain; every line of
  sight is the exact segment test (``sat`` is accepted for the same signature and
  not used);
* `dijkstra26_from` is textbook Dijkstra over the free moves;
* `theta_star_counted` adds the kernel's work counts, from their definition (the
  kernel module's "Work counts"): pops that are not stale, and the parent-to-neighbour
  tests the kernel makes, i.e. those where path 2 would improve the neighbour and the
  parent is not the last one found not to see it (the twin's answers stay its own
  memoised exact tests; only the counting follows the kernel's memo). Like the kernel
  it offers neither path when path 2 cannot improve the neighbour (path 1 is never
  shorter): in exact arithmetic that changes nothing, and in floats it keeps the two
  searches' choices, hence their counts, the same at collinear ties.

Heap ties go to the lower flat index, as in the kernels. Slow; for small grids.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from dicpp.geometry._segment_reference import segment_free

__all__ = ["move_masks", "theta_star_from", "theta_star_counted", "dijkstra26_from"]


def _dist(a, b, z) -> float:
    # The same float operations as the kernel's, so that lengths agree bit for bit.
    dx = float(b[2] - a[2])
    dy = float(b[1] - a[1])
    dz = z[b[0]] - z[a[0]]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def move_masks(colmask, zlo, zhi, free, z, offsets) -> np.ndarray:
    """Reference of `dicpp.geometry._theta_kernels.move_masks`.

    Examples
    --------
    >>> from dicpp.geometry._theta_kernels import OFFSETS
    >>> free = np.ones((2, 1, 2), bool)
    >>> m = move_masks(np.zeros((1, 2), np.uint64), [0, .5], [.5, 1.5], free, [0, 1], OFFSETS)
    >>> [OFFSETS[n].tolist() for n in range(26) if int(m[0, 0, 0]) >> n & 1]
    [[0, 0, 1], [1, 0, 0], [1, 0, 1]]
    """
    free = np.asarray(free, dtype=bool)
    out = np.zeros(free.shape, dtype=np.uint32)
    for v in np.ndindex(free.shape):
        if not free[v]:
            continue
        bits = 0
        for n, (dk, di, dj) in enumerate(np.asarray(offsets).tolist()):
            t = (v[0] + dk, v[1] + di, v[2] + dj)
            inside = all(0 <= t[a] < free.shape[a] for a in range(3))
            if (
                inside
                and free[t]
                and segment_free(colmask, zlo, zhi, v[1], v[2], z[v[0]], t[1], t[2], z[t[0]])
            ):
                bits |= 1 << n
        out[v] = bits
    return out


class _Moves:
    """Neighbours of a voxel by its move mask, and memoised exact lines of sight."""

    def __init__(self, colmask, zlo, zhi, moves, z, offsets):
        self.colmask, self.zlo, self.zhi = colmask, zlo, zhi
        self.moves = np.asarray(moves)
        self.z = [float(v) for v in z]
        self.offsets = [tuple(o) for o in np.asarray(offsets).tolist()]
        self.shape = self.moves.shape
        self._sight: dict = {}

    def flat(self, v) -> int:
        return (v[0] * self.shape[1] + v[1]) * self.shape[2] + v[2]

    def neighbours(self, s):
        bits = int(self.moves[s])
        for n, (dk, di, dj) in enumerate(self.offsets):
            if bits >> n & 1:
                yield (s[0] + dk, s[1] + di, s[2] + dj)

    def sees(self, a, b) -> bool:
        key = (a, b) if a <= b else (b, a)
        if key not in self._sight:
            (k0, i0, j0), (k1, i1, j1) = key
            z = self.z
            self._sight[key] = segment_free(
                self.colmask, self.zlo, self.zhi, i0, j0, z[k0], i1, j1, z[k1]
            )
        return self._sight[key]

    def dist(self, a, b) -> float:
        return _dist(a, b, self.z)


def _chain_lengths(grid: _Moves, parent: dict) -> dict:
    """Length of every voxel's parent chain back to the source."""
    length: dict = {}
    for v in parent:
        chain = [v]
        while chain[-1] not in length and parent[chain[-1]] is not None:
            chain.append(parent[chain[-1]])
        if chain[-1] not in length:
            length[chain[-1]] = 0.0  # the source
        for w in reversed(chain[:-1]):
            length[w] = length[parent[w]] + grid.dist(parent[w], w)
    return length


def _flat(grid: _Moves, g: dict, parent: dict) -> tuple[np.ndarray, np.ndarray]:
    """(g, parent) as flat arrays over the grid: inf and -1 where unreached."""
    n = int(np.prod(grid.shape))
    out_g = np.full(n, np.inf)
    out_parent = np.full(n, -1, dtype=np.int32)
    for v, p in parent.items():
        out_g[grid.flat(v)] = g[v]
        if p is not None:
            out_parent[grid.flat(v)] = grid.flat(p)
    return out_g, out_parent


def _source(grid: _Moves, source_flat) -> tuple[int, int, int]:
    k, i, j = np.unravel_index(int(source_flat), grid.shape)
    return int(k), int(i), int(j)


def theta_star_from(colmask, sat, zlo, zhi, moves, z, offsets, source_flat):
    """Reference of `dicpp.geometry._theta_kernels.theta_star_from`: (g, parent), flat.

    Examples
    --------
    >>> from dicpp.geometry._theta_kernels import OFFSETS
    >>> colmask = np.zeros((1, 3), np.uint64); colmask[0, 1] = 2        # level 1 blocked
    >>> lo, hi, z = [0, .5], [.5, 1.5], [0.0, 1.0]
    >>> free = np.ones((2, 1, 3), bool); free[1, 0, 1] = False
    >>> moves = move_masks(colmask, lo, hi, free, z, OFFSETS)
    >>> g, parent = theta_star_from(colmask, None, lo, hi, moves, z, OFFSETS, 3)
    >>> g.tolist(), parent.tolist()        # from (1, 0, 0) down, along the ground, up
    ([1.0, 2.0, 3.0, 0.0, inf, 4.0], [3, 0, 0, -1, -1, 2])
    """
    g, parent, _ = theta_star_counted(colmask, sat, zlo, zhi, moves, z, offsets, source_flat)
    return g, parent


def theta_star_counted(colmask, sat, zlo, zhi, moves, z, offsets, source_flat):
    """Reference of `dicpp.geometry._theta_kernels.theta_star_counted`: (g, parent, work).

    ``work`` is int64 [expansions, line-of-sight tests].

    Examples
    --------
    >>> from dicpp.geometry._theta_kernels import OFFSETS
    >>> free = np.ones((1, 1, 2), bool)
    >>> moves = move_masks(np.zeros((1, 2), np.uint64), [0], [.5], free, [0.0], OFFSETS)
    >>> theta_star_counted(None, None, [0], [.5], moves, [0.0], OFFSETS, 0)[2].tolist()
    [2, 0]
    """
    grid = _Moves(colmask, zlo, zhi, moves, z, offsets)
    source = _source(grid, source_flat)
    g = {source: 0.0}
    parent = {source: None}
    blocked_from: dict = {}  # the kernel's memo, for counting its tests only
    expansions = tests = 0
    heap = [(0.0, grid.flat(source), source)]
    while heap:
        gs, _, s = heapq.heappop(heap)
        if gs > g[s]:
            continue  # a stale entry: s was improved after this push
        expansions += 1
        p = parent[s]
        for t in grid.neighbours(s):
            if p is not None:
                cand = g[p] + grid.dist(p, t)  # path 2
                if cand >= g.get(t, math.inf):
                    # neither path improves t (path 1 is never shorter than path 2);
                    # skipped as the kernel does, which keeps float ties the same
                    continue
                if blocked_from.get(t) != p:
                    tests += 1
                if grid.sees(p, t):
                    g[t] = cand
                    parent[t] = p
                    heapq.heappush(heap, (cand, grid.flat(t), t))
                    continue
                blocked_from[t] = p
            cand = gs + grid.dist(s, t)  # path 1
            if cand < g.get(t, math.inf):
                g[t] = cand
                parent[t] = s
                heapq.heappush(heap, (cand, grid.flat(t), t))
    g_out, parent_out = _flat(grid, _chain_lengths(grid, parent), parent)
    return g_out, parent_out, np.array([expansions, tests], dtype=np.int64)


def dijkstra26_from(moves, z, offsets, source_flat):
    """Reference of `dicpp.geometry._theta_kernels.dijkstra26_from`: (g, parent), flat."""
    grid = _Moves(None, None, None, moves, z, offsets)
    source = _source(grid, source_flat)
    g = {source: 0.0}
    parent = {source: None}
    heap = [(0.0, grid.flat(source), source)]
    while heap:
        gs, _, s = heapq.heappop(heap)
        if gs > g[s]:
            continue
        for t in grid.neighbours(s):
            cand = gs + grid.dist(s, t)
            if cand < g.get(t, math.inf):
                g[t] = cand
                parent[t] = s
                heapq.heappush(heap, (cand, grid.flat(t), t))
    return _flat(grid, g, parent)
