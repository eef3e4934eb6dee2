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
