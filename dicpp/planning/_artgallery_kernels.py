"""Compiled greedy set cover behind `dicpp.planning.artgallery.greedy_set_cover`.

Works on the CSR arrays of the (candidates x elements) matrix so that numba can
compile it. Its plain-Python twin of the same name and arguments is
`dicpp.planning._artgallery_reference.greedy`; the tests run both on the same cases.
The tie rule is documented in `dicpp.planning.artgallery`.
"""

from __future__ import annotations

import numpy as np

from dicpp._jit import kernel

__all__ = ["greedy"]


@kernel
def greedy(indptr, indices, n_cols, tgt, cand, priority):
    """Compiled greedy: transpose the target entries, then choose and decrement.

    Returns (chosen, gains, still-uncovered target mask, gain updates); the twin of
    `dicpp.planning._artgallery_reference.greedy`. Only entries in target columns are
    transposed, so a call on a few leftover targets (TwoHeights at K) costs little
    beyond one pass. The gain updates count the decrements of candidates' gains (one
    per (candidate, target) entry of each newly covered target): the kernel's work,
    the same on every machine.
    """
    n = indptr.size - 1
    gain = np.zeros(n, np.int64)
    cptr = np.zeros(n_cols + 1, np.int64)
    for p in range(indices.size):
        e = indices[p]
        if tgt[e]:
            cptr[e + 1] += 1
    for e in range(n_cols):
        cptr[e + 1] += cptr[e]
    fill = cptr[:-1].copy()
    crow = np.empty(cptr[n_cols], indices.dtype)
    for v in range(n):
        for p in range(indptr[v], indptr[v + 1]):
            e = indices[p]
            if tgt[e]:
                crow[fill[e]] = v
                fill[e] += 1
                gain[v] += 1
    unc = tgt.copy()
    chosen = np.empty(n_cols, np.int64)
    gains = np.empty(n_cols, np.int64)
    k = 0
    updates = 0
    while True:
        best = -1
        for v in range(n):
            if cand[v] and gain[v] > 0:
                if (
                    best < 0
                    or gain[v] > gain[best]
                    or (gain[v] == gain[best] and priority[v] < priority[best])
                ):
                    best = v
        if best < 0:
            break
        g = 0
        for p in range(indptr[best], indptr[best + 1]):
            e = indices[p]
            if unc[e]:
                unc[e] = False
                g += 1
                updates += cptr[e + 1] - cptr[e]
                for q in range(cptr[e], cptr[e + 1]):
                    gain[crow[q]] -= 1
        if g == 0:
            # Unreachable while the gain bookkeeping is right; guards the writes below.
            raise RuntimeError("greedy_set_cover: gain vector out of sync with coverage")
        chosen[k] = best
        gains[k] = g
        k += 1
    return chosen[:k].copy(), gains[:k].copy(), unc, updates
