"""Compiled kernels of the deterministic iterated local search (ILS) behind
``dicpp.tsp.heuristic.heuristic_tour``.

Each kernel has a plain-Python twin of the same name in
:mod:`dicpp.tsp._search_reference`; the tests check that both give the same tour after
the same kicks, move for move.

The ILS works on a tour array ``t`` with positions ``pos`` (``t[pos[v]] == v``), K-nearest
candidate lists and a FIFO queue of "dirty" nodes in place of don't-look bits: only nodes
whose tour edges changed are examined again. Its random numbers come from a splitmix64
stream kept in a one-element uint64 array, so a run is a pure function of its inputs.
"""

import numpy as np

from dicpp._jit import kernel


@kernel
def next_random(state):
    """splitmix64: advance ``state[0]`` and return the next 64-bit output."""
    s = state[0] + np.uint64(0x9E3779B97F4A7C15)
    state[0] = s
    z = (s ^ (s >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@kernel
def _randint(state, m):
    # The top 53 bits fit an int64; the modulo bias (m << 2**53) is irrelevant here.
    return np.int64(next_random(state) >> np.uint64(11)) % m


@kernel
def _push(queue, inq, qs, v):
    """Append ``v`` to the circular queue (``qs`` = head, tail, count) unless queued."""
    if not inq[v]:
        queue[qs[1]] = v
        qs[1] = (qs[1] + 1) % queue.shape[0]
        qs[2] += 1
        inq[v] = True


@kernel
def _reverse(t, pos, i, j, shortest):
    """Reverse the cyclic stretch of positions i..j; with ``shortest``, the complement
    when that is shorter (the same cycle, traversed the other way)."""
    n = t.shape[0]
    m = (j - i + n) % n + 1
    if shortest and 2 * m > n:
        i, j = (j + 1) % n, (i - 1 + n) % n
        m = n - m
    for k in range(m // 2):
        a = (i + k) % n
        b = (j - k + n) % n
        va = t[a]
        vb = t[b]
        t[a] = vb
        pos[vb] = a
        t[b] = va
        pos[va] = b


@kernel
def _move_segment(t, pos, i, L, u, rev, buf):
    """Move the L nodes at positions i..i+L-1 between ``u`` and its successor (reversed
    when ``rev``), shifting whichever side of the tour between them is shorter."""
    n = t.shape[0]
    for q in range(L):
        buf[q] = t[(i + q) % n]
    gf = (pos[u] - (i + L - 1) + n) % n  # nodes from the segment's successor to u
    gb = n - L - gf  # nodes from u's successor to the segment's predecessor
    if gf <= gb:
        for q in range(gf):
            w = t[(i + L + q) % n]
            t[(i + q) % n] = w
            pos[w] = (i + q) % n
        start = (i + gf) % n
    else:
        for q in range(gb):
            src = (i - 1 - q + 2 * n) % n
            w = t[src]
            t[(src + L) % n] = w
            pos[w] = (src + L) % n
        start = (i - gb + n) % n
    for q in range(L):
        w = buf[L - 1 - q] if rev else buf[q]
        t[(start + q) % n] = w
        pos[w] = (start + q) % n


@kernel
def _try_two_opt(D, neigh, t, pos, a, queue, inq, qs, eps):
    """First improving 2-opt move adding an edge from ``a`` to a candidate; its delta or 0."""
    n = t.shape[0]
    for side in range(2):
        step = 1 - 2 * side
        pa = pos[a]
        b = t[(pa + step + n) % n]
        dab = D[a, b]
        for k in range(neigh.shape[1]):
            c = neigh[a, k]
            dac = D[a, c]
            if dab - dac <= eps:
                break  # candidates are sorted: no later one shortens the tour either
            pc = pos[c]
            d = t[(pc + step + n) % n]
            if c == b or d == a:
                continue
            delta = dac + D[b, d] - dab - D[c, d]
            if delta < -eps:
                if step == 1:
                    _reverse(t, pos, pos[b], pc, True)
                else:
                    _reverse(t, pos, pa, pos[d], True)
                _push(queue, inq, qs, a)
                _push(queue, inq, qs, b)
                _push(queue, inq, qs, c)
                _push(queue, inq, qs, d)
                return delta
    return 0.0


@kernel
def _try_or_opt(D, neigh, t, pos, a, queue, inq, qs, buf, eps):
    """First improving move of a segment of 1-3 nodes ending at ``a`` next to a candidate
    of one of its ends (either orientation); its delta or 0."""
    n = t.shape[0]
    for L in range(1, 4):
        for side in range(2 if L > 1 else 1):
            i = pos[a] if side == 0 else (pos[a] - L + 1 + n) % n
            s1 = t[i]
            s2 = t[(i + L - 1) % n]
            p = t[(i - 1 + n) % n]
            nx = t[(i + L) % n]
            g = D[p, s1] + D[s2, nx] - D[p, nx]
            if g <= eps:
                continue
            for end in range(2 if L > 1 else 1):
                e = s1 if end == 0 else s2
                for k in range(neigh.shape[1]):
                    c = neigh[e, k]
                    if g - D[e, c] <= eps:
                        break
                    if (pos[c] - i + n) % n < L:
                        continue
                    for opt in range(2):
                        if opt == 0:
                            u = c
                            v = t[(pos[c] + 1) % n]
                        else:
                            v = c
                            u = t[(pos[c] - 1 + n) % n]
                        if (pos[u] - i + n) % n < L or (pos[v] - i + n) % n < L:
                            continue
                        rev = (end == 1) if opt == 0 else (end == 0)
                        if rev:
                            delta = D[u, s2] + D[s1, v] - D[u, v] - g
                        else:
                            delta = D[u, s1] + D[s2, v] - D[u, v] - g
                        if delta < -eps:
                            _move_segment(t, pos, i, L, u, rev, buf)
                            _push(queue, inq, qs, a)
                            _push(queue, inq, qs, s1)
                            _push(queue, inq, qs, s2)
                            _push(queue, inq, qs, p)
                            _push(queue, inq, qs, nx)
                            _push(queue, inq, qs, u)
                            _push(queue, inq, qs, v)
                            return delta
    return 0.0


@kernel
def _improve(D, neigh, t, pos, queue, inq, qs, buf, eps, use_3opt):
    """Apply improving moves around queued nodes until the queue is empty; total delta."""
    n = t.shape[0]
    total = 0.0
    while qs[2] > 0:
        a = queue[qs[0]]
        qs[0] = (qs[0] + 1) % n
        qs[2] -= 1
        inq[a] = False
        d = _try_two_opt(D, neigh, t, pos, a, queue, inq, qs, eps)
        if d == 0.0:
            d = _try_or_opt(D, neigh, t, pos, a, queue, inq, qs, buf, eps)
        if d == 0.0 and use_3opt:
            d = _try_or3opt(D, neigh, t, pos, a, queue, inq, qs, buf, eps)
        total += d
    return total


@kernel
def _swap_blocks(t, pos, i, L1, L2, buf):
    """Rewrite the adjacent stretches X = positions i..i+L1-1 and Y (next L2) as Y, X."""
    n = t.shape[0]
    for q in range(L1 + L2):
        buf[q] = t[(i + q) % n]
    for q in range(L2):
        w = buf[L1 + q]
        t[(i + q) % n] = w
        pos[w] = (i + q) % n
    for q in range(L1):
        w = buf[q]
        t[(i + L2 + q) % n] = w
        pos[w] = (i + L2 + q) % n


@kernel
def _try_or3opt(D, neigh, t, pos, a, queue, inq, qs, buf, eps):
    """First improving segment insertion (sequential 3-opt, "Or-3opt") from ``a``.

    Walking from ``a`` in either direction: drop (a, b = next a), add (b, c) for a
    candidate c, drop (c, d = next c), which closes the path b..c into a cycle; add
    (d, e) for a candidate e on that path and drop (e, f) with f next to e on it,
    closing with (f, a). The path b..c is thereby cut open at (e, f) and reinserted
    between a and d: a swap of two adjacent stretches, or two in-place reversals.
    Returns the delta or 0.
    """
    n = t.shape[0]
    K = neigh.shape[1]
    for side in range(2):
        step = 1 - 2 * side
        b = t[(pos[a] + step + n) % n]
        g1 = D[a, b]
        for kc in range(K):
            c = neigh[b, kc]
            g1c = g1 - D[b, c]
            if g1c <= eps:
                break
            if c == a:
                continue
            d = t[(pos[c] + step + n) % n]
            if d == a or d == b:
                continue
            span = ((pos[c] - pos[b]) * step + n) % n  # path b..c has span + 1 nodes
            g2 = g1c + D[c, d]
            for ke in range(K):
                e = neigh[d, ke]
                g3 = g2 - D[d, e]
                if g3 <= eps:
                    break
                off = ((pos[e] - pos[b]) * step + n) % n
                if off >= span:
                    continue  # e off the path b..c, or e == c (its edge to d just left)
                for fs in range(2):
                    if fs == 0:
                        f = t[(pos[e] + step + n) % n]
                    else:
                        if off == 0:
                            continue
                        f = t[(pos[e] - step + n) % n]
                    delta = D[f, a] - D[e, f] - g3
                    if delta < -eps:
                        _apply_or3opt(t, pos, b, c, e, f, step, fs, span, off, buf)
                        for w in (a, b, c, d, e, f):
                            _push(queue, inq, qs, w)
                        return delta
    return 0.0


@kernel
def _apply_or3opt(t, pos, b, c, e, f, step, fs, span, off, buf):
    """Carry out the move found by :func:`_try_or3opt` (positions as there)."""
    if fs == 0:
        # a [b..e][f..c] d becomes a [f..c][b..e] d (read in the walking direction).
        if step == 1:
            _swap_blocks(t, pos, pos[b], off + 1, span - off, buf)
        else:
            _swap_blocks(t, pos, pos[c], span - off, off + 1, buf)
    else:
        # a [b..f][e..c] d becomes a [f..b][c..e] d: both stretches reversed in place.
        if step == 1:
            i1, j1, i2, j2 = pos[b], pos[f], pos[e], pos[c]
        else:
            i1, j1, i2, j2 = pos[c], pos[e], pos[f], pos[b]
        _reverse(t, pos, i1, j1, False)
        _reverse(t, pos, i2, j2, False)


@kernel
def _bridge_kick(D, t, pos, state, max_len, buf, queue, inq, qs):
    """Double bridge on a local stretch: from a random position i, swap the next two
    stretches B and C (each 1 to ``max_len`` nodes). Returns the length change."""
    n = t.shape[0]
    cap = min(max_len, (n - 2) // 2)
    i = _randint(state, n)
    L1 = 1 + _randint(state, cap)
    L2 = 1 + _randint(state, cap)
    a = t[i]
    b0 = t[(i + 1) % n]
    b1 = t[(i + L1) % n]
    c0 = t[(i + L1 + 1) % n]
    c1 = t[(i + L1 + L2) % n]
    nx = t[(i + L1 + L2 + 1) % n]
    delta = D[a, c0] + D[c1, b0] + D[b1, nx] - D[a, b0] - D[b1, c0] - D[c1, nx]
    _swap_blocks(t, pos, (i + 1) % n, L1, L2, buf)
    for w in (a, b0, b1, c0, c1, nx):
        _push(queue, inq, qs, w)
    return delta


@kernel
def _shuffle_kick(D, t, pos, state, width, queue, inq, qs):
    """Shuffle (Fisher–Yates) the ``width`` nodes after a random position. Returns the
    length change."""
    n = t.shape[0]
    W = min(width, n - 2)
    i = _randint(state, n)
    before = 0.0
    for q in range(W + 1):
        before += D[t[(i + q) % n], t[(i + q + 1) % n]]
    for q in range(W - 1, 0, -1):
        r = _randint(state, q + 1)
        x = (i + 1 + q) % n
        y = (i + 1 + r) % n
        vx = t[x]
        vy = t[y]
        t[x] = vy
        pos[vy] = x
        t[y] = vx
        pos[vx] = y
    after = 0.0
    for q in range(W + 1):
        after += D[t[(i + q) % n], t[(i + q + 1) % n]]
    for q in range(W + 2):
        _push(queue, inq, qs, t[(i + q) % n])
    return after - before


@kernel
def _kick(D, t, pos, state, max_len, width, buf, queue, inq, qs):
    """A double bridge or (when ``width > 1``, with probability 1/2) a shuffle."""
    if width > 1 and _randint(state, 2) == 0:
        return _shuffle_kick(D, t, pos, state, width, queue, inq, qs)
    return _bridge_kick(D, t, pos, state, max_len, buf, queue, inq, qs)


@kernel
def tour_length(D, t):
    """Length of the closed tour ``t``, summed in tour order."""
    n = t.shape[0]
    total = 0.0
    for k in range(n):
        total += D[t[k], t[(k + 1) % n]]
    return total


@kernel
def polish(D, neigh, tour, eps, use_3opt):
    """Local search (2-opt + Or-opt over the candidate lists) from every node, in place.

    Returns the tour length, as the ILS tracks it (start length plus move deltas).
    """
    n = tour.shape[0]
    pos = np.empty(n, dtype=np.int64)
    for k in range(n):
        pos[tour[k]] = k
    queue = np.empty(n, dtype=np.int64)
    inq = np.zeros(n, dtype=np.bool_)
    qs = np.zeros(3, dtype=np.int64)
    buf = np.empty(n, dtype=np.int64)
    for k in range(n):
        _push(queue, inq, qs, tour[k])
    return tour_length(D, tour) + _improve(D, neigh, tour, pos, queue, inq, qs, buf, eps, use_3opt)


@kernel
def ils(D, neigh, tour, best, costs, state, done, stop, total, kick, threshold, target, eps):
    """Iterated local search: kicks ``done`` .. ``stop - 1`` of a run of ``total``, in place.

    ``tour`` is the current tour, ``best`` the best one, ``costs`` holds their lengths
    and ``state`` the random stream; all are updated, so calls over consecutive kick
    ranges continue one run exactly. Each kick (:func:`_kick`, ``kick`` = (longest
    bridge stretch, shuffle width, use Or-3opt)) is repaired by the local search around
    the kicked nodes; the result is kept when it is no longer than the current tour
    (ties included: the walk crosses plateaus) or shorter than the best plus a
    threshold falling linearly from ``threshold`` (a length) to 0 over the run
    (threshold accepting). Stops early once the best length is at most ``target``.

    Returns the number of kicks done so far.
    """
    n = tour.shape[0]
    if n < 8:
        return stop  # no room for two disjoint stretches plus their neighbours
    pos = np.empty(n, dtype=np.int64)
    for k in range(n):
        pos[tour[k]] = k
    queue = np.empty(n, dtype=np.int64)
    inq = np.zeros(n, dtype=np.bool_)
    qs = np.zeros(3, dtype=np.int64)
    buf = np.empty(n, dtype=np.int64)
    saved = tour.copy()
    cost = costs[0]
    while done < stop and costs[1] > target:
        trial = cost + _kick(D, tour, pos, state, kick[0], kick[1], buf, queue, inq, qs)
        trial += _improve(D, neigh, tour, pos, queue, inq, qs, buf, eps, kick[2] != 0)
        allowed = threshold * (1.0 - done / total)
        done += 1
        if trial <= cost + eps or trial < costs[1] + allowed:
            cost = trial
            saved[:] = tour
            if cost < costs[1] - eps:
                costs[1] = cost
                best[:] = tour
        else:
            tour[:] = saved
            for k in range(n):
                pos[tour[k]] = k
    costs[0] = cost
    return done
