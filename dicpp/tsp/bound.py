"""Held–Karp 1-tree lower bound by subgradient optimisation.

For any node penalties ``pi``, the minimum 1-tree of ``D[i, j] + pi[i] + pi[j]`` minus
``2 * sum(pi)`` is a lower bound on every tour, because a tour is a 1-tree in which each
node has degree 2. The subgradient method moves ``pi`` towards degree 2 everywhere.

The number of steps is capped, never a clock: the bound is a pure function of ``D``,
``upper_bound`` and ``max_iter``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dicpp.tsp._common import tour_cost, validate_matrix
from dicpp.tsp._kernels import one_tree


@dataclass(frozen=True)
class OneTreeBound:
    """Result of :func:`held_karp_bound`.

    Attributes
    ----------
    value : float
        The best lower bound found (a valid bound on every tour of ``D``).
    pi : numpy.ndarray
        The node penalties that gave it.
    iterations : int
        Subgradient steps taken.
    tight : bool
        True when the best 1-tree is itself a tour (all degrees 2), so ``value`` is
        the optimal tour length.
    """

    value: float
    pi: np.ndarray
    iterations: int
    tight: bool


def default_bound_iterations(n: int) -> int:
    """Default cap on subgradient steps: ``max(100, 10 * n)``, at most 3000.

    Examples
    --------
    >>> default_bound_iterations(50), default_bound_iterations(1000)
    (500, 3000)
    """
    return min(3000, max(100, 10 * n))


def held_karp_bound(
    D,
    *,
    upper_bound: float | None = None,
    max_iter: int | None = None,
) -> OneTreeBound:
    """Held–Karp lower bound on the length of every tour of ``D``.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric non-negative distances.
    upper_bound : float, optional
        Length of a known tour; sets the step sizes (Held, Wolfe and Crowder). Without
        it, 1.05 times the plain 1-tree value is used as a guess, which only slows
        convergence, never invalidates the bound.
    max_iter : int, optional
        Cap on subgradient steps (default :func:`default_bound_iterations`).

    Returns
    -------
    OneTreeBound

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[0, 0], [0, 1], [1, 1], [1, 0]], dtype=float)
    >>> D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    >>> round(held_karp_bound(D).value, 9)
    4.0
    """
    A = validate_matrix(D)
    n = A.shape[0]
    if n <= 3:
        # At most one tour exists; its length is the bound.
        return OneTreeBound(tour_cost(A, np.arange(n)), np.zeros(n), 0, True)
    if max_iter is None:
        max_iter = default_bound_iterations(n)
    pi = np.zeros(n)
    best_value, deg = one_tree(A, pi)
    best_pi = pi.copy()
    if np.all(deg == 2):
        return OneTreeBound(float(best_value), best_pi, 0, True)
    ub = float(upper_bound) if upper_bound is not None else 1.05 * best_value + 1e-9
    scale = max(float(A.max()), 1e-300)
    lam = 2.0
    period = max(n // 2, 30)
    since_improve = 0
    prev_g = np.zeros(n)
    it = 0
    tight = False
    value = best_value
    while it < max_iter:
        it += 1
        g = (deg - 2).astype(np.float64)
        # Blend with the previous direction (Volgenant and Jonker) to damp zig-zagging.
        d = 0.7 * g + 0.3 * prev_g
        prev_g = g
        norm2 = float(d @ d)
        if norm2 == 0.0:
            break
        step = lam * max(ub - value, 1e-6 * scale) / norm2
        pi = pi + step * d
        value, deg = one_tree(A, pi)
        if value > best_value + 1e-12 * scale:
            best_value = value
            best_pi = pi.copy()
            since_improve = 0
            if np.all(deg == 2):
                tight = True
                break
        else:
            since_improve += 1
            if since_improve >= period:
                lam *= 0.5
                since_improve = 0
                pi = best_pi.copy()
                value, deg = one_tree(A, pi)
                if lam < 1e-5:
                    break
        if best_value >= ub * (1 - 1e-12):
            break
    return OneTreeBound(float(best_value), best_pi, it, tight)
