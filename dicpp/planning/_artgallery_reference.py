"""Plain-Python twin of `dicpp.planning._artgallery_kernels`: the greedy set cover in numpy.

`greedy` has the kernel's name, arguments and result. It keeps every row's gain and
tie-break priority in one integer key and takes one argmax per step; gains are
decremented through the transposed matrix of scipy, not a hand-built one. The tests
run both twins on the same cases.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["greedy"]


def _gather_ranges(indptr: np.ndarray, indices: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Concatenation of ``indices[indptr[c]:indptr[c + 1]]`` over ``cols``, vectorised."""
    starts = indptr[cols].astype(np.int64)
    lengths = indptr[cols + 1].astype(np.int64) - starts
    total = int(lengths.sum())
    if total == 0:
        return np.empty(0, dtype=indices.dtype)
    offsets = np.cumsum(lengths) - lengths
    pos = np.repeat(starts - offsets, lengths) + np.arange(total, dtype=np.int64)
    return indices[pos]


def greedy(
    indptr: np.ndarray,
    indices: np.ndarray,
    n_cols: int,
    tgt: np.ndarray,
    cand: np.ndarray,
    priority: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Reference of `dicpp.planning._artgallery_kernels.greedy`, vectorised with numpy.

    Gain and priority are packed into one integer key ``gain * n + (n - 1 - priority)``
    so that one argmax applies the tie rule. The last result is the kernel's count of
    gain updates: the (row, target) entries of the targets each choice newly covers.

    Examples
    --------
    >>> m = sp.csr_matrix(np.array([[1, 1, 0], [0, 1, 1], [0, 0, 1]], bool))
    >>> tgt, cand = np.ones(3, bool), np.ones(3, bool)
    >>> chosen, gains, unc, upd = greedy(m.indptr, m.indices, 3, tgt, cand, np.array([2, 1, 0]))
    >>> chosen.tolist(), gains.tolist(), unc.tolist()    # rows 0 and 1 tie: priority 1 wins
    ([1, 0], [2, 1], [False, False, False])
    >>> upd        # row 1 covers columns 1, 2 (2 + 2 entries), then row 0 column 0 (1)
    5
    """
    n = indptr.size - 1
    if n == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64), tgt.copy(), 0
    csr = sp.csr_matrix((np.ones(indices.size, bool), indices, indptr), shape=(n, n_cols))
    csc = csr.tocsc()
    hits = np.concatenate(([0], np.cumsum(tgt[indices], dtype=np.int64)))
    key = (hits[indptr[1:]] - hits[indptr[:-1]]) * n + (n - 1 - priority)
    # Disallowed rows start so low that decrements keep them below every allowed row.
    key[~cand] = -(n_cols + 2) * n
    unc = tgt.copy()
    chosen: list[int] = []
    gains: list[int] = []
    updates = 0
    while True:
        v = int(np.argmax(key))
        if key[v] < n:  # best gain is 0
            break
        row = indices[indptr[v] : indptr[v + 1]]
        new = row[unc[row]]
        unc[new] = False
        hit_rows = _gather_ranges(csc.indptr, csc.indices, new)
        key -= np.bincount(hit_rows, minlength=n).astype(np.int64) * n
        updates += int(hit_rows.size)
        chosen.append(v)
        gains.append(int(new.size))
    return np.asarray(chosen, np.int64), np.asarray(gains, np.int64), unc, updates
