"""Compiled kernels of the TSP engine's bounds: the 1-tree and the Stoer–Wagner cuts.

Each kernel has a plain-Python twin in :mod:`dicpp.tsp._reference` that follows the
same steps in the same order; the tests check that both give the same answer. The
heuristic's search kernels are in :mod:`dicpp.tsp._search_kernels`.

"""

import numpy as np

from dicpp._jit import kernel


@kernel
def one_tree(D, pi):
    """Minimum 1-tree of ``D[i, j] + pi[i] + pi[j]`` with node 0 as the special node.

    Returns ``(value, degree)`` where ``value`` is the Held–Karp dual value
    ``w(1-tree) - 2 * sum(pi)`` and ``degree`` the node degrees in the tree.
    """
    n = D.shape[0]
    degree = np.zeros(n, dtype=np.int64)
    total = 0.0
    # Prim's algorithm on nodes 1..n-1, dense because D is dense. The scan that lowers
    # the keys also finds the next node (the first of smallest key, as a separate scan
    # after it would), so each step reads the remaining nodes once.
    in_tree = np.zeros(n, dtype=np.bool_)
    best = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    best[1] = 0.0
    v = 1
    for _ in range(n - 1):
        in_tree[v] = True
        if parent[v] >= 0:
            total += best[v]
            degree[v] += 1
            degree[parent[v]] += 1
        pv = pi[v]
        nxt = -1
        bv = np.inf
        for u in range(1, n):
            if not in_tree[u]:
                w = D[v, u] + pv + pi[u]
                if w < best[u]:
                    best[u] = w
                    parent[u] = v
                if best[u] < bv:
                    bv = best[u]
                    nxt = u
        v = nxt
    # The two cheapest edges from the special node close the 1-tree.
    a = -1
    b = -1
    wa = np.inf
    wb = np.inf
    for u in range(1, n):
        w = D[0, u] + pi[0] + pi[u]
        if w < wa:
            b = a
            wb = wa
            a = u
            wa = w
        elif w < wb:
            b = u
            wb = w
    total += wa + wb
    degree[0] += 2
    degree[a] += 1
    degree[b] += 1
    total -= 2.0 * pi.sum()
    return total, degree


@kernel
def stoer_wagner_cuts(W, threshold):
    """Stoer–Wagner minimum cut, also collecting every cut of a phase below ``threshold``.

    Every cut of a phase is a genuine cut of the input graph, so each one lighter than
    ``threshold`` is a violated subtour constraint for the separation routine.

    Returns ``(min_value, min_mask, masks, values, count)``: the global minimum cut
    (as a membership mask of one side), and the first ``count`` rows of
    ``masks``/``values`` hold the phase cuts lighter than ``threshold``.
    """
    n = W.shape[0]
    A = W.copy()
    group = np.arange(n)
    active = np.ones(n, dtype=np.bool_)
    masks = np.zeros((max(n - 1, 1), n), dtype=np.bool_)
    values = np.zeros(max(n - 1, 1))
    count = 0
    min_value = np.inf
    min_mask = np.zeros(n, dtype=np.bool_)
    for phase in range(n - 1):
        m = n - phase
        w = np.zeros(n)
        added = np.zeros(n, dtype=np.bool_)
        prev = -1
        last = -1
        cut = 0.0
        for k in range(m):
            v = -1
            bv = -np.inf
            for u in range(n):
                if active[u] and not added[u] and w[u] > bv:
                    bv = w[u]
                    v = u
            added[v] = True
            prev = last
            last = v
            if k == m - 1:
                cut = bv
            for u in range(n):
                if active[u] and not added[u]:
                    w[u] += A[v, u]
        side = group == last
        if cut < min_value:
            min_value = cut
            min_mask[:] = side
        if cut < threshold:
            masks[count, :] = side
            values[count] = cut
            count += 1
        for u in range(n):
            A[prev, u] += A[last, u]
            A[u, prev] = A[prev, u]
        A[prev, prev] = 0.0
        active[last] = False
        for u in range(n):
            if group[u] == last:
                group[u] = prev
    return min_value, min_mask, masks, values, count
