"""The searches behind `dicpp.planning.lazy`: Merge 2 best-first, and a neighbour-list descent.

Both work on integer node ids (0 is the depot), their cell coordinates ``xyz`` (the
Euclidean lower bound of every distance) and ``d(u, v)``, the exact distance asked of
`dicpp.planning.lazy.LazyDistances` only when a bound cannot settle a comparison.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable

import numpy as np
from scipy.spatial import cKDTree

Dist = Callable[[int, int], float]

# A bound is scaled down by this much so that rounding never lifts it above the exact
# value it bounds (a free straight segment's Theta* length is its Euclidean length,
# computed by another kernel in another order of operations).
_SLACK = 1.0 - 1e-12
# Bytes of the float arrays of one chunk of candidates.
_CHUNK_BYTES = 48 << 20
# Candidates up to which `min_change_bound` scans every one.
_DENSE_PAIRS = 1 << 16
# A move must gain more than this (cell units) to be applied.
_EPS = 1e-9


def _norms(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(len(p), len(q)) Euclidean distances, scaled by `_SLACK`."""
    diff = p[:, None, :] - q[None, :, :]
    return np.sqrt((diff * diff).sum(axis=2)) * _SLACK


def _box_bounds(pts: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Distance of every point to the bounding box of ``box``, a little below."""
    lo, hi = box.min(axis=0), box.max(axis=0)
    out = np.maximum(np.maximum(lo - pts, pts - hi), 0.0)
    return np.sqrt((out * out).sum(axis=1)) * (1.0 - 1e-9)


def _lb_delta(xyz, e, ext_edges, b, poly_edges, rows: np.ndarray) -> np.ndarray:
    """Lower bounds (len(rows), m, 2) of the change of every candidate at those edges.

    Same arithmetic as `dicpp.planning.merge._insertion` with each added distance
    replaced by its bound, so that a bound <= distance gives a change bound <= change.
    """
    to_b = _norms(xyz[e[rows]], xyz[b])  # |e_i - b_j|
    from_b = _norms(xyz[e[rows + 1]], xyz[b])  # |b_j - e_i+1|
    removed = ext_edges[rows][:, None] + poly_edges[None, :]
    s1 = to_b + np.roll(from_b, 1, axis=1)  # e_i -> b_j, b_j-1 -> e_i+1
    s2 = np.roll(to_b, 1, axis=1) + from_b  # e_i -> b_j-1, b_j -> e_i+1
    return np.stack([s1, s2], axis=-1) - removed[:, :, None]


def lower_bounds(xyz: np.ndarray) -> Dist:
    """``bound(u, v)``: the scaled Euclidean lower bound of the distance of nodes u, v.

    On Python floats: the descent asks it for every move it scans, and a (1, 1) numpy
    pass costs ten times as much (two rows are converted per call: a merge asks three
    bounds of a long tour, so converting the whole array would cost more). The sum runs
    in `_norms`'s order; either way it is a bound by `_SLACK`, and a bound only decides
    which exact distances are asked.
    """
    xyz = np.asarray(xyz, dtype=np.float64)

    def bound(u: int, v: int) -> float:
        p, q = xyz[u].tolist(), xyz[v].tolist()
        dx, dy, dz = p[0] - q[0], p[1] - q[1], p[2] - q[2]
        return math.sqrt(dx * dx + dy * dy + dz * dz) * _SLACK

    return bound


def min_change_bound(a, ext_edges, b, poly_edges, xyz) -> float:
    """The smallest change bound over every Merge 2 candidate (as `best_insertion`'s).

    Equal to `_dense_min_change_bound`, without its (len(a) + 1) x len(b) pass when that
    is large (the swapped roles of a merge: a cycle external, the long running tour its
    polygon). A candidate joins both polygon ends of its edge j to external points, so
    one whose bound is at most a candidate's bound ``m0`` has an end within
    ``m0 + ext_i + poly_j`` of ``e_i``: a KD-tree ball per external edge finds every such
    candidate among the short polygon edges, the few long ones are scanned whole, and
    each candidate is computed with `_lb_delta`'s operations (the same bits).
    """
    if len(b) == 0:
        return 0.0
    e = np.concatenate([[0], a, [0]]).astype(np.int64)
    m, n_rows = len(b), len(e) - 1
    if n_rows * m <= _DENSE_PAIRS:
        return _dense_min_change_bound(a, ext_edges, b, poly_edges, xyz)
    rows = np.arange(n_rows)
    tree = cKDTree(xyz[b])
    _, near = tree.query(xyz[e[:-1]])
    m0 = float(min(_lb_pairs(xyz, e, ext_edges, b, poly_edges, rows, near).min(),
                   _lb_pairs(xyz, e, ext_edges, b, poly_edges, rows, (near + 1) % m).min()))
    cut = float(np.partition(poly_edges, int(0.98 * (m - 1)))[int(0.98 * (m - 1))])
    long_j = np.flatnonzero(poly_edges > cut)
    r_all, j_all = [rows], [near]
    if len(long_j):
        r_all.append(np.repeat(rows, len(long_j)))
        j_all.append(np.tile(long_j, n_rows))
    reach = (m0 + ext_edges + cut) * (1.0 + 1e-9) + 1e-6
    for i, found in enumerate(tree.query_ball_point(xyz[e[:-1]], np.maximum(reach, 0.0) / _SLACK)):
        if found:
            p = np.asarray(found, dtype=np.int64)
            j = np.unique(np.concatenate([p, (p + 1) % m]))  # b_j = p, or b_j-1 = p
            r_all.append(np.full(len(j), i))
            j_all.append(j)
    low = _lb_pairs(xyz, e, ext_edges, b, poly_edges, np.concatenate(r_all), np.concatenate(j_all))
    return min(m0, float(low.min()))


def _lb_pairs(xyz, e, ext_edges, b, poly_edges, r, j) -> np.ndarray:
    """`_lb_delta` of the candidates (r[n], j[n]), the smaller strategy, elementwise."""
    jp = (j - 1) % len(b)

    def norm(p, q):  # `_norms`, elementwise
        diff = xyz[p] - xyz[q]
        return np.sqrt((diff * diff).sum(axis=1)) * _SLACK

    removed = ext_edges[r] + poly_edges[j]
    s1 = norm(e[r], b[j]) + norm(e[r + 1], b[jp])
    s2 = norm(e[r], b[jp]) + norm(e[r + 1], b[j])
    return np.minimum(s1 - removed, s2 - removed)


def _dense_min_change_bound(a, ext_edges, b, poly_edges, xyz) -> float:
    """`min_change_bound` over every candidate, in chunks of `_CHUNK_BYTES`."""
    e = np.concatenate([[0], a, [0]]).astype(np.int64)
    step = max(1, _CHUNK_BYTES // (8 * 8 * len(b)))
    low = np.inf
    for start in range(0, len(e) - 1, step):
        rows = np.arange(start, min(start + step, len(e) - 1))
        low = min(low, float(_lb_delta(xyz, e, ext_edges, b, poly_edges, rows).min()))
    return low


def best_insertion(
    a: np.ndarray, ext_edges: np.ndarray, b: np.ndarray, poly_edges: np.ndarray, xyz, d: Dist
) -> tuple[np.ndarray, np.ndarray]:
    """Merge 2 of external ``a`` and polygon ``b``: the new sequence and its edge lengths.

    ``ext_edges[i]`` is the length of external edge i (depot, a..., depot; one edge
    ``(0, 0)`` of length 0 when ``a`` is empty), ``poly_edges[j]`` that of polygon edge
    ``(b_j-1, b_j)``. The chosen candidate is the dense argmin (first minimum in the
    order (i, j, strategy)); the cycle length is ``float(edges.sum())``, summed in flight
    order as the dense version sums it.
    """
    if len(b) == 0:
        return a.copy(), ext_edges.copy()
    e = np.concatenate([[0], a, [0]]).astype(np.int64)
    m = len(b)
    # Whole external edges that cannot hold the best candidate are skipped at once.
    near = _box_bounds(xyz[e], xyz[b])
    edge_lb = near[:-1] + near[1:] - ext_edges - poly_edges.max() - 1e-6
    by_edge = np.argsort(edge_lb, kind="stable")
    seed = by_edge[:32]
    lb = _lb_delta(xyz, e, ext_edges, b, poly_edges, seed)
    k = int(np.argmin(lb))  # the seed's best bound; its exact change bounds the best
    i0, j0, s0 = np.unravel_index(k, lb.shape)
    best_f = (int(seed[i0]) * m + int(j0)) * 2 + int(s0)
    best = _exact(best_f, e, ext_edges, b, poly_edges, d, m)
    cand_f, cand_lb = _collect(xyz, e, ext_edges, b, poly_edges, edge_lb, best)
    for n in np.lexsort((cand_f, cand_lb)):
        if cand_lb[n] > best:
            break
        f = int(cand_f[n])
        delta = _exact(f, e, ext_edges, b, poly_edges, d, m)
        if delta < best or (delta == best and f < best_f):
            best, best_f = delta, f
    return _splice(best_f, a, e, ext_edges, b, poly_edges, d, m)


def _collect(xyz, e, ext_edges, b, poly_edges, edge_lb, bound: float):
    """Flat indices and bounds of every candidate whose bound is <= ``bound``."""
    m = len(b)
    rows_all = np.flatnonzero(edge_lb <= bound)
    step = max(1, _CHUNK_BYTES // (8 * 8 * m))
    fs, lbs = [], []
    for start in range(0, len(rows_all), step):
        rows = rows_all[start : start + step]
        lb = _lb_delta(xyz, e, ext_edges, b, poly_edges, rows)
        r, j, s = np.nonzero(lb <= bound)
        fs.append((rows[r] * m + j) * 2 + s)
        lbs.append(lb[r, j, s])
    if not fs:
        return np.zeros(0, np.int64), np.zeros(0)
    return np.concatenate(fs).astype(np.int64), np.concatenate(lbs)


def _ends(f: int, e, b, m: int) -> tuple[int, int, int, int, int, int]:
    """(i, j, s, e_i, first stop of the polygon path, last stop, e_i+1) of candidate f."""
    i, rest = divmod(f, 2 * m)
    j, s = divmod(rest, 2)
    bj, bp = int(b[j]), int(b[j - 1])
    first, last = (bj, bp) if s == 0 else (bp, bj)
    return i, j, s, int(e[i]), first, last, int(e[i + 1])


def _exact(f: int, e, ext_edges, b, poly_edges, d: Dist, m: int) -> float:
    i, j, _, u, first, last, v = _ends(f, e, b, m)
    removed = float(ext_edges[i]) + float(poly_edges[j])
    return (d(u, first) + d(last, v)) - removed


def _splice(f: int, a, e, ext_edges, b, poly_edges, d: Dist, m: int):
    i, j, s, u, first, last, v = _ends(f, e, b, m)
    path = np.concatenate([b[j:], b[:j]])  # b_j .. b_m b_1 .. b_j-1
    inner = np.roll(poly_edges, -j)[1:]  # (b_j, b_j+1), ..., (b_j-2, b_j-1)
    if s == 1:
        path, inner = path[::-1], inner[::-1]
    seq = np.concatenate([a[:i], path, a[i:]]).astype(np.int64)
    edges = np.concatenate([ext_edges[:i], [d(u, first)], inner, [d(last, v)],
                            ext_edges[i + 1 :]])  # fmt: skip
    return seq, edges.astype(np.float64)


# -- the descent ---------------------------------------------------------------------------


class _Cycle:
    """A cyclic order with positions, and the moves of the descent."""

    def __init__(self, t: np.ndarray) -> None:
        self.t = np.array(t, dtype=np.int64)
        self.n = len(self.t)
        self.pos = np.empty(self.n, dtype=np.int64)
        self.pos[self.t] = np.arange(self.n)
        self.lb: Dist = lambda u, v: 0.0  # the distance bound (`lower_bounds`)

    def succ(self, v: int) -> int:
        return int(self.t[(self.pos[v] + 1) % self.n])

    def pred(self, v: int) -> int:
        return int(self.t[(self.pos[v] - 1) % self.n])

    def reverse(self, u: int, v: int) -> None:
        """Reverse the stretch from u forward to v (or, the same cycle, its complement)."""
        i, j = int(self.pos[u]), int(self.pos[v])
        length = (j - i) % self.n + 1
        if 2 * length > self.n:
            i, length = (j + 1) % self.n, self.n - length
        idx = (i + np.arange(length)) % self.n
        self.t[idx] = self.t[idx[::-1]]
        self.pos[self.t[idx]] = idx

    def move(self, seg: list[int], c: int, after: bool, flip: bool) -> None:
        """Take the stretch ``seg`` out and put it after (or before) c, maybe reversed."""
        keep = np.ones(self.n, bool)
        keep[self.pos[seg]] = False
        rest = self.t[keep]
        at = int(np.flatnonzero(rest == c)[0]) + (1 if after else 0)
        piece = np.array(seg[::-1] if flip else seg, dtype=np.int64)
        self.t = np.concatenate([rest[:at], piece, rest[at:]])
        self.pos[self.t] = np.arange(self.n)


def descend(t0: np.ndarray, xyz: np.ndarray, d: Dist, k: int) -> np.ndarray:
    """2-opt and Or-opt (segments of 1-3) over k-nearest neighbour lists, to a local optimum.

    A move's gain is first bounded above with the Euclidean bounds of its new edges
    (its removed edges are tour edges, already measured), and the new edges are measured
    only when that bound gains: most of them are pairs out of sight, a search each.
    """
    cyc = _Cycle(t0)
    cyc.lb = lower_bounds(xyz)
    n = cyc.n
    dd, nn = cKDTree(xyz).query(xyz, k=min(k + 1, n))
    queue, inq = deque(int(v) for v in cyc.t), np.ones(n, bool)
    moves, cap = 0, 100 * n
    while queue and moves < cap:
        a = queue.popleft()
        inq[a] = False
        touched = _two_opt(cyc, a, dd[a], nn[a], d) or _or_opt(cyc, a, dd, nn, d)
        if touched:
            moves += 1
            for v in (a, *touched):
                if not inq[v]:
                    queue.append(v)
                    inq[v] = True
    return cyc.t


def _two_opt(cyc: _Cycle, a: int, da, na, d: Dist):
    for forward in (True, False):
        an = cyc.succ(a) if forward else cyc.pred(a)
        d_aan = d(a, an)
        for e_ab, b in zip(da.tolist(), na.tolist(), strict=True):
            if b == a:
                continue
            if d_aan - e_ab * _SLACK <= _EPS:
                break  # the list is sorted: no farther b can gain on this side
            bn = cyc.succ(b) if forward else cyc.pred(b)
            if b == an or bn == a:
                continue
            if d_aan + d(b, bn) - e_ab * _SLACK - cyc.lb(an, bn) <= _EPS:
                continue  # even the bounds of the new edges gain nothing
            g1 = d_aan - d(a, b)
            if g1 <= _EPS:
                continue
            if g1 + d(b, bn) - d(an, bn) > _EPS:
                if forward:
                    cyc.reverse(an, b)  # a b ... an bn
                else:
                    cyc.reverse(b, an)  # bn an ... b a
                return (an, b, bn)
    return None


def _or_opt(cyc: _Cycle, a: int, dd, nn, d: Dist):
    n = cyc.n
    for length in (1, 2, 3):
        if n < length + 3:
            break
        seg = [a]
        for _ in range(length - 1):
            seg.append(cyc.succ(seg[-1]))
        p, q = cyc.pred(seg[0]), cyc.succ(seg[-1])
        gain_out = d(p, seg[0]) + d(seg[-1], q) - d(p, q)
        if gain_out <= _EPS:
            continue
        inside = set(seg)
        for end, other in ((seg[0], seg[-1]), (seg[-1], seg[0])):
            for e_c, c in zip(dd[end].tolist(), nn[end].tolist(), strict=True):
                if c in inside:
                    continue
                if gain_out - e_c * _SLACK <= _EPS:
                    break
                hit = _or_place(cyc, seg, end, other, c, p, q, gain_out, d)
                if hit:
                    return hit
    return None


def _or_place(cyc: _Cycle, seg, end, other, c, p, q, gain_out, d: Dist):
    """Try ``end`` next to c on either side of c; apply the first gaining placement."""
    for after in (True, False):
        cn = cyc.succ(c) if after else cyc.pred(c)
        if cn in seg or (after and c == p) or (not after and c == q):
            continue
        if gain_out - (cyc.lb(c, end) + cyc.lb(other, cn) - d(c, cn)) <= _EPS:
            continue  # even the bounds of the new edges gain nothing
        added = d(c, end) + d(other, cn) - d(c, cn)
        if gain_out - added > _EPS:
            # after c: c end .. other cn; before c: cn other .. end c
            flip = (end != seg[0]) if after else (end == seg[0])
            cyc.move(list(seg), c, after, flip)
            return (p, q, c, cn)
    return None


# -- one Merge 2 of the running tour and a cycle (`dicpp.planning.lazy.merge_cycles`) ----


def merge_pair(seq, edges, cyc, xyz, d, both_roles: bool):
    """Merge 2 of the running sequence (external) and a cycle (internal), dense-exact.

    ``edges`` are the running tour's edge lengths from the depot back to it; the result
    is the new sequence and its edges.
    """
    if len(cyc) == 0:
        return seq, edges
    m = len(cyc)
    poly = np.array([d(int(cyc[j - 1]), int(cyc[j])) for j in range(m)])  # j = 0 closes
    new, new_edges = best_insertion(seq, edges, cyc, poly, xyz, d)
    cost = float(new_edges.sum())
    if both_roles and not _swap_cannot_win(seq, edges, cyc, poly, xyz, cost):
        ext2 = np.concatenate([[d(0, int(cyc[0]))], poly[1:], [d(int(cyc[-1]), 0)]])
        closing = [d(int(seq[-1]), int(seq[0]))] if len(seq) else []
        poly2 = np.concatenate([closing, edges[1:-1]]) if len(seq) else np.zeros(0)
        new2, edges2 = best_insertion(cyc, ext2, seq, poly2, xyz, d)
        # the dense cost sums the same edge lengths in the same (flight) order
        if float(edges2.sum()) < cost:
            new, new_edges = new2, edges2
    return new, new_edges


def _swap_cannot_win(seq, edges, cyc, poly, xyz, cost: float) -> bool:
    """Whether the swapped roles' Euclidean bound already shows a cost >= ``cost``.

    With the cycle external its two depot edges are new (far from the depot they are
    the costliest searches of the merge) and so is the running tour's closing edge.
    Every candidate's length is a sum of edges, each >= its bound, so the cheapest sum
    of bounds is a lower bound of the swapped cost, and no exact distance is needed
    unless it comes within rounding of ``cost``.
    """
    if len(seq) == 0:
        return False  # the first merge: both roles are cheap, compare them exactly
    bound = lower_bounds(xyz)
    ext2 = np.concatenate([[bound(0, int(cyc[0]))], poly[1:], [bound(int(cyc[-1]), 0)]])
    poly2 = np.concatenate([[bound(int(seq[-1]), int(seq[0]))], edges[1:-1]])
    low = float(ext2.sum()) + float(poly2.sum()) + min_change_bound(cyc, ext2, seq, poly2, xyz)
    return low > cost + 1e-9 * max(1.0, abs(cost))
