"""Exhaustive TSP for tiny instances: the yardstick the tests hold every engine to."""

from __future__ import annotations

import itertools

import numpy as np

from dicpp.tsp._common import TspInputError, tour_cost, validate_matrix

#: Largest n accepted: (n-1)! / 2 tours, about 180,000 at n = 10.
MAX_N = 10


def brute_force_tsp(D) -> tuple[np.ndarray, float]:
    """An optimal tour of ``D`` (starting at 0) and its length, by enumeration.

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    >>> D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    >>> order, cost = brute_force_tsp(D)
    >>> cost
    4.0
    """
    A = validate_matrix(D)
    n = A.shape[0]
    if n > MAX_N:
        raise TspInputError(f"D: brute force is limited to n <= {MAX_N}, got n = {n}")
    if n <= 3:
        order = np.arange(n, dtype=np.int64)
        return order, tour_cost(A, order)
    perms = np.array(list(itertools.permutations(range(1, n))), dtype=np.int64)
    tours = np.concatenate([np.zeros((len(perms), 1), np.int64), perms], axis=1)
    costs = A[tours, np.roll(tours, -1, axis=1)].sum(axis=1)
    k = int(np.argmin(costs))
    return tours[k], float(costs[k])
