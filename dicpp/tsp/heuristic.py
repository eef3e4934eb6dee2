"""Fast tours without a proof: fast_tsp (MIT) when installed, then 2-opt/Or-opt on floats.

fast_tsp works on 16-bit integers, so ``D`` is scaled to ``[0, 60000]`` and rounded; the
tour is then polished by a float local search so that the rounding costs nothing. Without
fast_tsp, an iterated local search (2-opt/Or-opt with double-bridge kicks, seeded) runs
for the same budget. LKH (elkai) is not used: its licence is academic/non-commercial
only, and fast_tsp reached the same optima on dicpp's instances (see
``experiments/bench_tsp.py``).
"""

from __future__ import annotations

import time

import numpy as np

from dicpp.tsp._common import TspInputError, canonical, tour_cost, validate_matrix
from dicpp.tsp._kernels import local_search

_SCALE_MAX = 60000  # fast_tsp takes uint16 distances; keep headroom below 65535

ENGINES = ("auto", "fast_tsp", "local_search")


def default_budget(n: int) -> float:
    """Default heuristic wall-clock budget in seconds for ``n`` nodes.

    fast_tsp found the best tour it ever finds within 0.05 s up to n = 400 and within
    0.5 s at n = 600 on random Euclidean instances (``experiments/bench_tsp.py``).
    """
    return 0.05 + 0.001 * n


def _have_fast_tsp() -> bool:
    try:
        import fast_tsp  # noqa: F401
    except ImportError:
        return False
    return True


def heuristic_tour(
    D, *, time_limit: float | None = None, seed: int = 0, engine: str = "auto"
) -> tuple[np.ndarray, str]:
    """A good tour of ``D`` starting at node 0, and the name of the engine that made it.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric non-negative distances.
    time_limit : float, optional
        Wall-clock budget in seconds (default :func:`default_budget`).
    seed : int
        Seeds the node relabelling handed to fast_tsp and the kicks of the fallback
        search. fast_tsp stops on a clock, so two runs may still differ when it has
        not converged.
    engine : {"auto", "fast_tsp", "local_search"}
        ``auto`` uses fast_tsp when importable.

    Returns
    -------
    order : numpy.ndarray
    engine : str

    Raises
    ------
    TspInputError
        If ``D`` is malformed or ``engine`` unknown.

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[0, 0], [2, 2], [0, 2], [2, 0]], dtype=float)
    >>> D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    >>> order, _ = heuristic_tour(D)
    >>> float(tour_cost(D, order))
    8.0
    """
    if engine not in ENGINES:
        raise TspInputError(
            f"engine: unknown heuristic engine {engine!r}, expected one of {ENGINES}"
        )
    A = validate_matrix(D)
    n = A.shape[0]
    if n <= 3:
        return np.arange(n, dtype=np.int64), "trivial"
    budget = default_budget(n) if time_limit is None else max(float(time_limit), 0.01)
    if engine == "auto":
        engine = "fast_tsp" if _have_fast_tsp() else "local_search"
    eps = 1e-12 * max(float(A.max()), 1.0)
    rng = np.random.default_rng(seed)
    if engine == "fast_tsp":
        import fast_tsp

        perm = rng.permutation(n)
        B = A[np.ix_(perm, perm)]
        top = float(B.max())
        S = np.rint(B * (_SCALE_MAX / top)).astype(np.int64) if top > 0 else np.zeros_like(B, int)
        t = np.asarray(fast_tsp.find_tour(S, budget, 1), dtype=np.int64)
        tour = perm[t]
        local_search(A, tour, eps)
        return canonical(tour), "fast_tsp"
    return canonical(_iterated_local_search(A, budget, rng, eps)), "local_search"


def _iterated_local_search(A: np.ndarray, budget: float, rng, eps: float) -> np.ndarray:
    """2-opt/Or-opt from a nearest-neighbour tour, then double-bridge kicks until the budget."""
    t0 = time.perf_counter()
    n = A.shape[0]
    tour = _nearest_neighbour(A)
    local_search(A, tour, eps)
    best, best_cost = tour.copy(), tour_cost(A, tour)
    while time.perf_counter() - t0 < budget:
        i, j, k = np.sort(rng.choice(np.arange(1, n), size=3, replace=False))
        cand = np.concatenate([best[:i], best[j:k], best[i:j], best[k:]])
        local_search(A, cand, eps)
        c = tour_cost(A, cand)
        if c < best_cost - eps:
            best, best_cost = cand, c
    return best


def _nearest_neighbour(A: np.ndarray) -> np.ndarray:
    n = A.shape[0]
    seen = np.zeros(n, dtype=bool)
    order = np.empty(n, dtype=np.int64)
    cur = 0
    for k in range(n):
        order[k] = cur
        seen[cur] = True
        if k < n - 1:
            d = np.where(seen, np.inf, A[cur])
            cur = int(np.argmin(d))
    return order
