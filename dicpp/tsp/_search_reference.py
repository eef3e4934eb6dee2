"""Plain-Python twins of :mod:`dicpp.tsp._search_kernels` (the ILS), for the tests.

Same steps, same order, same tie-breaking and the same random stream, so on small
inputs the tours agree move for move.
"""

import numpy as np

_M64 = (1 << 64) - 1


def next_random(state) -> int:
    """Reference :func:`dicpp.tsp._search_kernels.next_random` (``state``: one-element list)."""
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


def _reverse(t, pos, i, j, shortest):
    n = len(t)
    m = (j - i) % n + 1
    if shortest and 2 * m > n:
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
                    _reverse(t, pos, pos[b], pc, True)
                else:
                    _reverse(t, pos, pa, pos[d], True)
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


def _swap_blocks(t, pos, i, L1, L2):
    n = len(t)
    block = [t[(i + q) % n] for q in range(L1 + L2)]
    for q, w in enumerate(block[L1:] + block[:L1]):
        t[(i + q) % n] = w
        pos[w] = (i + q) % n


def _try_or3opt(D, neigh, t, pos, a, queue, eps):
    n = len(t)
    for step in (1, -1):
        b = t[(pos[a] + step) % n]
        g1 = D[a, b]
        for c in neigh[b]:
            g1c = g1 - D[b, c]
            if g1c <= eps:
                break
            if c == a:
                continue
            d = t[(pos[c] + step) % n]
            if d == a or d == b:
                continue
            span = ((pos[c] - pos[b]) * step) % n
            g2 = g1c + D[c, d]
            for e in neigh[d]:
                g3 = g2 - D[d, e]
                if g3 <= eps:
                    break
                off = ((pos[e] - pos[b]) * step) % n
                if off >= span:
                    continue
                for fs in (0, 1):
                    if fs == 1 and off == 0:
                        continue
                    f = t[(pos[e] + step) % n] if fs == 0 else t[(pos[e] - step) % n]
                    delta = D[f, a] - D[e, f] - g3
                    if delta < -eps:
                        _apply_or3opt(t, pos, b, c, e, f, step, fs, span, off)
                        for w in (a, b, c, d, e, f):
                            queue.push(w)
                        return delta
    return 0.0


def _apply_or3opt(t, pos, b, c, e, f, step, fs, span, off):
    if fs == 0:
        if step == 1:
            _swap_blocks(t, pos, pos[b], off + 1, span - off)
        else:
            _swap_blocks(t, pos, pos[c], span - off, off + 1)
        return
    if step == 1:
        i1, j1, i2, j2 = pos[b], pos[f], pos[e], pos[c]
    else:
        i1, j1, i2, j2 = pos[c], pos[e], pos[f], pos[b]
    _reverse(t, pos, i1, j1, False)
    _reverse(t, pos, i2, j2, False)


def _improve(D, neigh, t, pos, queue, eps, use_3opt):
    total = 0.0
    while queue.items:
        a = queue.pop()
        d = _try_two_opt(D, neigh, t, pos, a, queue, eps)
        if d == 0.0:
            d = _try_or_opt(D, neigh, t, pos, a, queue, eps)
        if d == 0.0 and use_3opt:
            d = _try_or3opt(D, neigh, t, pos, a, queue, eps)
        total += d
    return total


def _bridge_kick(D, t, pos, state, max_len, queue):
    n = len(t)
    cap = min(max_len, (n - 2) // 2)
    i = _randint(state, n)
    L1 = 1 + _randint(state, cap)
    L2 = 1 + _randint(state, cap)
    a, b0, b1 = t[i], t[(i + 1) % n], t[(i + L1) % n]
    c0, c1, nx = t[(i + L1 + 1) % n], t[(i + L1 + L2) % n], t[(i + L1 + L2 + 1) % n]
    delta = D[a, c0] + D[c1, b0] + D[b1, nx] - D[a, b0] - D[b1, c0] - D[c1, nx]
    _swap_blocks(t, pos, (i + 1) % n, L1, L2)
    for w in (a, b0, b1, c0, c1, nx):
        queue.push(w)
    return delta


def _shuffle_kick(D, t, pos, state, width, queue):
    n = len(t)
    W = min(width, n - 2)
    i = _randint(state, n)
    before = 0.0
    for q in range(W + 1):
        before += D[t[(i + q) % n], t[(i + q + 1) % n]]
    for q in range(W - 1, 0, -1):
        r = _randint(state, q + 1)
        x, y = (i + 1 + q) % n, (i + 1 + r) % n
        t[x], t[y] = t[y], t[x]
        pos[t[x]], pos[t[y]] = x, y
    after = 0.0
    for q in range(W + 1):
        after += D[t[(i + q) % n], t[(i + q + 1) % n]]
    for q in range(W + 2):
        queue.push(t[(i + q) % n])
    return after - before


def _kick(D, t, pos, state, max_len, width, queue):
    if width > 1 and _randint(state, 2) == 0:
        return _shuffle_kick(D, t, pos, state, width, queue)
    return _bridge_kick(D, t, pos, state, max_len, queue)


def tour_length(D, t) -> float:
    """Reference :func:`dicpp.tsp._search_kernels.tour_length`."""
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


def polish(D, neigh, tour, eps, use_3opt) -> float:
    """Reference :func:`dicpp.tsp._search_kernels.polish` (in place on ``tour``)."""
    t = [int(v) for v in tour]
    nb = [[int(c) for c in row] for row in neigh]
    queue = _Queue(len(t))
    for v in t:
        queue.push(v)
    cost = tour_length(D, t) + _improve(D, nb, t, _positions(t), queue, eps, use_3opt)
    tour[:] = t
    return cost


def ils(D, neigh, tour, best, costs, state, done, stop, total, kick, threshold, target, eps):
    """Reference :func:`dicpp.tsp._search_kernels.ils` (``state``: one-element uint64 array)."""
    n = len(tour)
    if n < 8:
        return stop
    t = [int(v) for v in tour]
    nb = [[int(c) for c in row] for row in neigh]
    rng = [int(state[0])]
    pos = _positions(t)
    queue = _Queue(n)
    saved = list(t)
    cost = float(costs[0])
    best_cost = float(costs[1])
    best_t = [int(v) for v in best]
    max_len, width, use_3opt = int(kick[0]), int(kick[1]), bool(kick[2] != 0)
    while done < stop and best_cost > target:
        trial = cost + _kick(D, t, pos, rng, max_len, width, queue)
        trial += _improve(D, nb, t, pos, queue, eps, use_3opt)
        allowed = threshold * (1.0 - done / total)
        done += 1
        if trial <= cost + eps or trial < best_cost + allowed:
            cost = trial
            saved = list(t)
            if cost < best_cost - eps:
                best_cost = cost
                best_t = list(t)
        else:
            t = list(saved)
            pos = _positions(t)
    tour[:] = t
    best[:] = best_t
    costs[0], costs[1] = cost, best_cost
    state[0] = np.uint64(rng[0])
    return done
