"""Plain-Python twins of the kernels in :mod:`dicpp.tsp._kernels`, for the tests.

Same steps, same order, same tie-breaking, so on small inputs the results agree exactly.
"""

import math

import numpy as np


def one_tree(D: np.ndarray, pi: np.ndarray) -> tuple[float, np.ndarray]:
    """Reference :func:`dicpp.tsp._kernels.one_tree`."""
    n = D.shape[0]
    degree = np.zeros(n, dtype=np.int64)
    in_tree = [False] * n
    best = [math.inf] * n
    parent = [-1] * n
    best[1] = 0.0
    total = 0.0
    for _ in range(n - 1):
        v, bv = -1, math.inf
        for u in range(1, n):
            if not in_tree[u] and best[u] < bv:
                v, bv = u, best[u]
        in_tree[v] = True
        if parent[v] >= 0:
            total += bv
            degree[v] += 1
            degree[parent[v]] += 1
        for u in range(1, n):
            if not in_tree[u]:
                w = D[v, u] + pi[v] + pi[u]
                if w < best[u]:
                    best[u], parent[u] = w, v
    a = b = -1
    wa = wb = math.inf
    for u in range(1, n):
        w = D[0, u] + pi[0] + pi[u]
        if w < wa:
            b, wb, a, wa = a, wa, u, w
        elif w < wb:
            b, wb = u, w
    total += wa + wb
    degree[0] += 2
    degree[a] += 1
    degree[b] += 1
    return total - 2.0 * float(np.sum(pi)), degree


def stoer_wagner_cuts(W: np.ndarray, threshold: float):
    """Reference :func:`dicpp.tsp._kernels.stoer_wagner_cuts`."""
    n = W.shape[0]
    A = W.astype(float).copy()
    group = list(range(n))
    active = [True] * n
    masks, values = [], []
    min_value, min_mask = math.inf, np.zeros(n, dtype=bool)
    for phase in range(n - 1):
        m = n - phase
        w = [0.0] * n
        added = [False] * n
        prev = last = -1
        cut = 0.0
        for k in range(m):
            v, bv = -1, -math.inf
            for u in range(n):
                if active[u] and not added[u] and w[u] > bv:
                    v, bv = u, w[u]
            added[v] = True
            prev, last = last, v
            if k == m - 1:
                cut = bv
            for u in range(n):
                if active[u] and not added[u]:
                    w[u] += A[v, u]
        side = np.array([g == last for g in group])
        if cut < min_value:
            min_value, min_mask = cut, side.copy()
        if cut < threshold:
            masks.append(side)
            values.append(cut)
        for u in range(n):
            A[prev, u] += A[last, u]
            A[u, prev] = A[prev, u]
        A[prev, prev] = 0.0
        active[last] = False
        group = [prev if g == last else g for g in group]
    return min_value, min_mask, masks, values


def local_search(D: np.ndarray, tour: np.ndarray, eps: float) -> int:
    """Reference :func:`dicpp.tsp._kernels.local_search` (in place on ``tour``)."""
    n = len(tour)
    moves = 0
    if n < 4:
        return 0
    t = [int(x) for x in tour]
    while True:
        if _two_opt(D, t, eps) or _or_opt(D, t, eps):
            moves += 1
            continue
        break
    tour[:] = t
    return moves


def _two_opt(D, t, eps):
    n = len(t)
    for i in range(n - 2):
        a, b = t[i], t[i + 1]
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            c, d = t[j], t[(j + 1) % n]
            if D[a, c] + D[b, d] - D[a, b] - D[c, d] < -eps:
                t[i + 1 : j + 1] = t[i + 1 : j + 1][::-1]
                return True
    return False


def _or_opt(D, t, eps):
    n = len(t)
    for L in range(1, 4):
        if L > n - 3:
            break
        for i in range(n):
            p, s0 = t[(i - 1) % n], t[i]
            s1, nx = t[(i + L - 1) % n], t[(i + L) % n]
            gain = D[p, s0] + D[s1, nx] - D[p, nx]
            rest = [t[(i + L + q) % n] for q in range(n - L)]
            for k in range(n - L - 1):
                u, v = rest[k], rest[k + 1]
                fwd = D[u, s0] + D[s1, v] - D[u, v]
                rev = D[u, s1] + D[s0, v] - D[u, v]
                if min(fwd, rev) - gain < -eps:
                    seg = [t[(i + q) % n] for q in range(L)]
                    if rev < fwd:
                        seg.reverse()
                    t[:] = rest[: k + 1] + seg + rest[k + 1 :]
                    return True
    return False


# -- Deterministic iterated local search (twin of the kernels' ILS) --------------------

_M64 = (1 << 64) - 1


def next_random(state) -> int:
    """Reference :func:`dicpp.tsp._kernels.next_random` (``state``: one-element list)."""
    s = (state[0] + 0x9E3779B97F4A7C15) & _M64
    state[0] = s
    z = ((s ^ (s >> 30)) * 0xBF58476D1CE4E5B9) & _M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _M64
    return z ^ (z >> 31)


def _randint(state, m: int) -> int:
    return (next_random(state) >> 11) % m


class _Queue:
    """The kernels' circular queue of dirty nodes, with its membership flags."""

    def __init__(self, n: int):
        self.items: list[int] = []
        self.inq = [False] * n

    def push(self, v: int) -> None:
        if not self.inq[v]:
            self.items.append(v)
            self.inq[v] = True

    def pop(self) -> int:
        v = self.items.pop(0)
        self.inq[v] = False
        return v


def _reverse(t, pos, i, j):
    n = len(t)
    m = (j - i) % n + 1
    if 2 * m > n:
        i, j, m = (j + 1) % n, (i - 1) % n, n - m
    for k in range(m // 2):
        a, b = (i + k) % n, (j - k) % n
        t[a], t[b] = t[b], t[a]
        pos[t[a]], pos[t[b]] = a, b


def _move_segment(t, pos, i, L, u, rev):
    n = len(t)
    seg = [t[(i + q) % n] for q in range(L)]
    gf = (pos[u] - (i + L - 1)) % n
    gb = n - L - gf
    if gf <= gb:
        for q in range(gf):
            t[(i + q) % n] = t[(i + L + q) % n]
            pos[t[(i + q) % n]] = (i + q) % n
        start = (i + gf) % n
    else:
        for q in range(gb):
            src = (i - 1 - q) % n
            t[(src + L) % n] = t[src]
            pos[t[src]] = (src + L) % n
        start = (i - gb) % n
    if rev:
        seg.reverse()
    for q, w in enumerate(seg):
        t[(start + q) % n] = w
        pos[w] = (start + q) % n


def _try_two_opt(D, neigh, t, pos, a, queue, eps):
    n = len(t)
    for step in (1, -1):
        pa = pos[a]
        b = t[(pa + step) % n]
        dab = D[a, b]
        for c in neigh[a]:
            dac = D[a, c]
            if dab - dac <= eps:
                break
            pc = pos[c]
            d = t[(pc + step) % n]
            if c == b or d == a:
                continue
            delta = dac + D[b, d] - dab - D[c, d]
            if delta < -eps:
                if step == 1:
                    _reverse(t, pos, pos[b], pc)
                else:
                    _reverse(t, pos, pa, pos[d])
                for w in (a, b, c, d):
                    queue.push(w)
                return delta
    return 0.0


def _try_or_opt(D, neigh, t, pos, a, queue, eps):
    n = len(t)
    for L in (1, 2, 3):
        for side in range(2 if L > 1 else 1):
            i = pos[a] if side == 0 else (pos[a] - L + 1) % n
            s1, s2 = t[i], t[(i + L - 1) % n]
            p, nx = t[(i - 1) % n], t[(i + L) % n]
            g = D[p, s1] + D[s2, nx] - D[p, nx]
            if g <= eps:
                continue
            for end in range(2 if L > 1 else 1):
                e = s1 if end == 0 else s2
                for c in neigh[e]:
                    if g - D[e, c] <= eps:
                        break
                    if (pos[c] - i) % n < L:
                        continue
                    for opt in (0, 1):
                        if opt == 0:
                            u, v = c, t[(pos[c] + 1) % n]
                        else:
                            u, v = t[(pos[c] - 1) % n], c
                        if (pos[u] - i) % n < L or (pos[v] - i) % n < L:
                            continue
                        rev = (end == 1) if opt == 0 else (end == 0)
                        if rev:
                            delta = D[u, s2] + D[s1, v] - D[u, v] - g
                        else:
                            delta = D[u, s1] + D[s2, v] - D[u, v] - g
                        if delta < -eps:
                            _move_segment(t, pos, i, L, u, rev)
                            for w in (a, s1, s2, p, nx, u, v):
                                queue.push(w)
                            return delta
    return 0.0


def _improve(D, neigh, t, pos, queue, eps):
    total = 0.0
    while queue.items:
        a = queue.pop()
        d = _try_two_opt(D, neigh, t, pos, a, queue, eps)
        if d == 0.0:
            d = _try_or_opt(D, neigh, t, pos, a, queue, eps)
        total += d
    return total


def _kick(D, t, pos, state, max_len, queue):
    n = len(t)
    cap = min(max_len, (n - 2) // 2)
    i = _randint(state, n)
    L1 = 1 + _randint(state, cap)
    L2 = 1 + _randint(state, cap)
    a, b0, b1 = t[i], t[(i + 1) % n], t[(i + L1) % n]
    c0, c1, nx = t[(i + L1 + 1) % n], t[(i + L1 + L2) % n], t[(i + L1 + L2 + 1) % n]
    delta = D[a, c0] + D[c1, b0] + D[b1, nx] - D[a, b0] - D[b1, c0] - D[c1, nx]
    block = [t[(i + 1 + q) % n] for q in range(L1 + L2)]
    for q, w in enumerate(block[L1:] + block[:L1]):
        t[(i + 1 + q) % n] = w
        pos[w] = (i + 1 + q) % n
    for w in (a, b0, b1, c0, c1, nx):
        queue.push(w)
    return delta


def tour_length(D, t) -> float:
    """Reference :func:`dicpp.tsp._kernels.tour_length`."""
    n = len(t)
    total = 0.0
    for k in range(n):
        total += D[t[k], t[(k + 1) % n]]
    return total


def _positions(t):
    pos = [0] * len(t)
    for k, v in enumerate(t):
        pos[v] = k
    return pos


def polish(D, neigh, tour, eps) -> float:
    """Reference :func:`dicpp.tsp._kernels.polish` (in place on ``tour``)."""
    t = [int(v) for v in tour]
    nb = [[int(c) for c in row] for row in neigh]
    queue = _Queue(len(t))
    for v in t:
        queue.push(v)
    cost = tour_length(D, t) + _improve(D, nb, t, _positions(t), queue, eps)
    tour[:] = t
    return cost
