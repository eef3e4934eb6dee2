"""The Theta* table as it was before issue 23, frozen, for bit-for-bit comparisons.

A copy of `dicpp.geometry._theta_kernels` (``_chain_lengths``, ``_theta_search``,
``theta_star_rows``) and of `dicpp.geometry.thetastar._directed_rows` as of 49543cd:
the chain pass walks every voxel and the table is searched in chunks of 32 sources.
It calls the kernels' helpers that issue 23 left alone (heap, segment test, box test,
start, stop rule). Compiled on first use without a cache (a test-only module).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import prange

from dicpp.geometry import _theta_kernels as tk
from dicpp.geometry._heap_kernels import _pop, _push_or_decrease
from dicpp.geometry._segment_kernels import segment_free_from_end
from dicpp.geometry.grid import voxel_grid
from dicpp.geometry.thetastar import _checked_points, _symmetrized, _unravel

_box_free = tk._box_free
_dist = tk._dist
_flat_steps = tk._flat_steps
_start = tk._start
_goals_settled = tk._goals_settled


@numba.njit
def _chain_lengths_v1(g, parent, nr, nc, z, source):
    n = g.shape[0]
    done = np.zeros(n, dtype=np.uint8)
    done[source] = 1
    stack = np.empty(n, dtype=np.int64)
    rc = nr * nc
    for v in range(n):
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


@numba.njit
def _theta_search_v1(colmask, sat, zlo, zhi, moves, z, offsets, source, g, parent, goals):
    nk, nr, nc = moves.shape
    mv = moves.reshape(-1)
    n = mv.shape[0]
    rc = nr * nc
    n_off = offsets.shape[0]
    step = _flat_steps(offsets, nr, nc)
    hv, hk, pos, size = _start(n, source, g, parent)
    blocked_from = np.full(n, -1, dtype=np.int32)
    bound = np.inf
    pops = 0
    while size > 0:
        pops += 1
        if goals.shape[0] > 0 and (pops & 255) == 0:
            stop, bound = _goals_settled(hk, size, g, goals, bound)
            if stop:
                break
        s, size = _pop(hv, hk, pos, size)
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
                zp = z[kp]
                zt = z[kt]
                if blocked_from[t] != p:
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
    _chain_lengths_v1(g, parent, nr, nc, z, source)


@numba.njit(parallel=True)
def theta_star_rows_v1(colmask, sat, zlo, zhi, moves, z, offsets, sources, targets, need):
    n = moves.size
    m = sources.shape[0]
    nt = targets.shape[0]
    dist = np.full((m, nt), np.inf, dtype=np.float64)
    parents = np.full((m, n), -1, dtype=np.int32)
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
        _theta_search_v1(colmask, sat, zlo, zhi, moves, z, offsets, sources[a], g, parents[a],
                         goals)
        for b in range(nt):
            dist[a, b] = g[targets[b]]
    return dist, parents


def distance_matrix_v1(env, points) -> dict[str, np.ndarray]:
    """``D``, ``kept``, ``sight``, ``ptr`` and ``nodes`` of the old `distance_matrix`."""
    pts = _checked_points(env, points)
    grid = voxel_grid(env)
    flat = np.ravel_multi_index(tuple(pts.T), grid.shape).astype(np.int64)
    sight = tk.sight_matrix(grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.z, pts)
    n = len(flat)
    need = ~sight
    directed = tk.euclidean_matrix(grid.z, _unravel(flat, grid.shape))
    counts = np.zeros((n, n), dtype=np.int32)
    node_parts = []
    searched = np.flatnonzero(need.any(axis=1))
    for start in range(0, len(searched), 32):
        rows = searched[start : start + 32]
        dist, parents = theta_star_rows_v1(
            grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.moves, grid.z, tk.OFFSETS,
            flat[rows], flat, need[rows],
        )
        directed[rows] = np.where(need[rows], dist, directed[rows])
        cnt, nodes = tk.path_chains(parents, flat, need[rows] & np.isfinite(dist))
        counts[rows] = cnt
        node_parts.append(nodes)
    nodes = np.concatenate(node_parts) if node_parts else np.zeros(0, np.int32)
    dist, kept = _symmetrized(directed, "min")
    ptr = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts.reshape(-1), out=ptr[1:])
    return {"D": dist, "kept": kept, "sight": sight, "ptr": ptr, "nodes": nodes}
