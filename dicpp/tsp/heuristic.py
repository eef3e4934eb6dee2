"""Tours without a proof: a deterministic iterated local search, or fast_tsp on request.

`local_search` is the plain descent without kicks: it improves a given tour with the
same 2-opt and Or-opt moves (Or-3opt on request) until none is left (or a count of
rounds is spent), for a caller that has a good tour already and wants it locally
optimal at little cost.

The default engine, ``ils``, is an iterated local search compiled with numba
(:mod:`dicpp.tsp._kernels`): 2-opt, Or-opt and Or-3opt (segment insertion) moves over
K-nearest candidate lists with a queue of dirty nodes, kicked by local double bridges
and shuffles drawn from a splitmix64 stream seeded by ``seed``, for a fixed number of
kicks. Its tour is a pure function of ``(D, settings, seed, start)``: no clock decides
anything unless a ``time_limit`` is given as a safety net.

``fast_tsp`` (MIT, C++) stops on a wall clock, so its tour depends on machine load; it
is kept for comparisons (``python -m benchmarks.tsp``). LKH (elkai) is not used: its
licence is academic/non-commercial only.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from dicpp._validators import check_int
from dicpp.tsp._common import (
    HeuristicEngine,
    TspInputError,
    TspSettings,
    canonical,
    default_iterations,
    tour_cost,
    validate_matrix,
)
from dicpp.tsp._search_kernels import ils, polish
from dicpp.tsp.brute import brute_force_tsp

_SCALE_MAX = 60000  # fast_tsp takes uint16 distances; keep headroom below 65535

#: Kicks per compiled call when a ``time_limit`` is watched: the clock is read between
#: calls only, and consecutive calls continue one run exactly.
CLOCK_CHUNK = 2000

#: Largest n solved by enumeration instead of the local search (2520 tours at n = 8).
BRUTE_MAX_N = 8

#: Default cap on `local_search`'s rounds: a count, never reached on the thesis maps
#: (a round applies every improving move it finds, so a handful of rounds suffices).
LOCAL_SEARCH_ROUNDS = 1000


@dataclass(frozen=True)
class HeuristicTour:
    """Result of :func:`heuristic_tour`.

    Attributes
    ----------
    order : numpy.ndarray
        The tour, starting at node 0.
    cost : float
        Its length on ``D``.
    engine : str
        ``"ils"``, ``"fast_tsp"``, ``"brute_force"`` (n <= 8) or ``"trivial"`` (n <= 3).
    kicks : int
        ILS kicks done (0 for the other engines).
    stopped_by_clock : bool
        True when a clock cut the search short (always for ``fast_tsp``).
    """

    order: np.ndarray
    cost: float
    engine: str
    kicks: int
    stopped_by_clock: bool


def default_budget(n: int) -> float:
    """fast_tsp's default wall-clock budget in seconds for ``n`` nodes."""
    return 0.05 + 0.001 * n


def neighbour_lists(A: np.ndarray, k: int) -> np.ndarray:
    """The ``k`` nearest other nodes of every node, nearest first (ties by index).

    Examples
    --------
    >>> A = np.array([[0, 1, 3], [1, 0, 1], [3, 1, 0]], dtype=float)
    >>> neighbour_lists(A, 5).tolist()
    [[1, 2], [0, 2], [1, 0]]
    """
    n = A.shape[0]
    B = A + np.diag(np.full(n, np.inf))
    idx = np.argsort(B, axis=1, kind="stable")[:, : min(k, n - 1)]
    return np.ascontiguousarray(idx, dtype=np.int64)


def start_tour(A: np.ndarray, start=None) -> np.ndarray:
    """``start`` checked and rotated to begin at 0, or the nearest-neighbour tour from 0.

    Raises
    ------
    TspInputError
        If ``start`` is not a permutation of ``0 .. n-1``.
    """
    n = A.shape[0]
    if start is None:
        return _nearest_neighbour(A)
    try:
        o = np.asarray(start, dtype=np.int64).ravel()
    except (TypeError, ValueError) as exc:
        raise TspInputError(f"start: cannot be read as node indices ({exc})") from None
    if o.shape != (n,) or not np.array_equal(np.sort(o), np.arange(n)):
        raise TspInputError(f"start: must be a permutation of 0..{n - 1}, got {o.tolist()[:12]}")
    return canonical(o)


def heuristic_tour(
    D,
    *,
    seed: int = 0,
    settings: TspSettings | None = None,
    start=None,
    target: float = -math.inf,
    time_limit: float | None = None,
) -> HeuristicTour:
    """A good tour of ``D`` starting at node 0 (no proof of optimality).

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric non-negative distances.
    seed : int
        Seeds the kicks of the ILS (and fast_tsp's node relabelling).
    settings : TspSettings, optional
        ``iterations``, ``neighbours``, ``kick_length``, ``shuffle_length``,
        ``threshold`` and ``heuristic`` apply here.
    start : sequence of int, optional
        A tour to start from; the result is never longer.
    target : float
        Stop as soon as the tour is at most this long (e.g. a proven lower bound).
    time_limit : float, optional
        Safety net in seconds; None (default) means no clock at all for ``ils``, and
        :func:`default_budget` for ``fast_tsp``.

    Returns
    -------
    HeuristicTour

    Raises
    ------
    TspInputError
        If ``D`` or ``start`` is malformed.

    Examples
    --------
    >>> P = np.array([[0, 0], [2, 2], [0, 2], [2, 0], [1, 3], [3, 1], [1, -1], [-1, 1],
    ...               [4, 4]], dtype=float)
    >>> D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    >>> a, b = heuristic_tour(D, seed=1), heuristic_tour(D, seed=1)
    >>> a.engine, bool(np.array_equal(a.order, b.order)), a.cost == b.cost
    ('ils', True, True)
    """
    A = validate_matrix(D)
    s = settings if settings is not None else TspSettings()
    n = A.shape[0]
    first = start_tour(A, start) if n > 0 else np.zeros(0, dtype=np.int64)
    if n <= 3:
        return HeuristicTour(np.arange(n, dtype=np.int64), tour_cost(A, np.arange(n)),
                             "trivial", 0, False)
    if n <= BRUTE_MAX_N:
        order, cost = brute_force_tsp(A)
        return HeuristicTour(canonical(order), tour_cost(A, canonical(order)), "brute_force",
                             0, False)
    t0 = time.perf_counter()
    if s.heuristic == HeuristicEngine.fast_tsp:
        budget = default_budget(n) if time_limit is None else max(float(time_limit), 0.01)
        order, kicks, clock = _fast_tsp(A, budget, seed, s), 0, True
    else:
        deadline = None if time_limit is None else t0 + float(time_limit)
        order, kicks, clock = _run_ils(A, first, s, seed, target, deadline)
    order = canonical(order)
    if start is not None and tour_cost(A, order) > tour_cost(A, first):
        order = first  # rounding drift of the tracked length must not cost the caller
    return HeuristicTour(order, tour_cost(A, order), str(s.heuristic), kicks, clock)


@dataclass(frozen=True)
class LocalSearchTour:
    """Result of :func:`local_search`.

    Attributes
    ----------
    order : numpy.ndarray
        The improved tour, starting at node 0 (`canonical` spelling).
    cost : float
        Its length on ``D``, never more than the start tour's.
    start_cost : float
        The start tour's length on ``D``.
    rounds : int
        Descent rounds run (each from every node, until no queued node has a move).
    local_optimum : bool
        True when the last round found no improving move, i.e. no move of the
        kinds searched over the candidate lists shortens the tour by more than rounding noise
        (with the default full lists: no 2-opt move at all); False when the count of
        rounds ran out first.
    """

    order: np.ndarray
    cost: float
    start_cost: float
    rounds: int
    local_optimum: bool


def local_search(
    D,
    start,
    *,
    neighbours: int | None = None,
    or3opt: bool = False,
    max_rounds: int = LOCAL_SEARCH_ROUNDS,
) -> LocalSearchTour:
    """Improve the tour ``start`` of ``D`` by 2-opt and Or-opt moves to a local optimum.

    The descent of the ILS (:func:`dicpp.tsp._search_kernels.polish`) without kicks:
    every node is examined for the first improving 2-opt move, then the first
    improving move of a segment of 1-3 nodes ending at it (Or-opt), then (with
    ``or3opt``) the first segment insertion of any length (Or-3opt), and the nodes
    whose edges changed are examined again until none has a move. That leaves a tour
    in which an improving move may survive around nodes whose own edges never
    changed, so rounds are repeated, each from every node, until one changes nothing.
    Deterministic: no random number and no clock, the result is a pure function of
    the arguments.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric non-negative distances.
    start : sequence of int
        A permutation of ``0 .. n-1`` (any rotation; the result starts at node 0).
    neighbours : int, optional
        Candidate-list length; None (default) takes every other node, so a local
        optimum admits no improving 2-opt move at all (an improving 2-opt move
        always adds an edge shorter than one it removes, and is found from that
        edge's end).
    or3opt : bool
        Also try segment insertions of any length (Or-3opt), as the ILS does; the
        default is 2-opt and Or-opt only.
    max_rounds : int
        Most rounds to run, >= 1 (a count, not a clock).

    Returns
    -------
    LocalSearchTour

    Raises
    ------
    TspInputError
        If ``D`` or ``start`` is malformed, or ``max_rounds`` / ``neighbours`` < 1.

    Examples
    --------
    >>> P = np.array([[0, 0], [0, 2], [2, 2], [2, 0]], dtype=float)  # a square
    >>> D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    >>> r = local_search(D, [0, 2, 1, 3])   # a bow tie: both diagonals flown
    >>> r.order.tolist(), round(r.start_cost, 4), r.cost, r.local_optimum
    ([0, 1, 2, 3], 9.6569, 8.0, True)
    """
    A = validate_matrix(D)
    n = A.shape[0]
    max_rounds = check_int(max_rounds, 1, "max_rounds", TspInputError)
    k = n - 1 if neighbours is None else check_int(neighbours, 1, "neighbours", TspInputError)
    first = start_tour(A, start)
    start_cost = tour_cost(A, first)
    if n <= 3:  # every order of three nodes is the same cycle
        return LocalSearchTour(first, start_cost, start_cost, 0, True)
    neigh = neighbour_lists(A, k)
    tour, eps = first.copy(), _eps(A)
    rounds, optimum = 0, False
    while rounds < max_rounds and not optimum:
        before = tour.copy()
        polish(A, neigh, tour, eps, bool(or3opt))
        rounds += 1
        # every move shortens the cycle, so an unchanged array means no move was made
        optimum = bool(np.array_equal(tour, before))
    order = canonical(tour)
    cost = tour_cost(A, order)
    if cost > start_cost:  # rounding drift of the tracked length must not cost the caller
        order, cost = canonical(first), start_cost
    return LocalSearchTour(order, cost, start_cost, rounds, optimum)


def _eps(A: np.ndarray) -> float:
    """Smallest improvement a move must bring: rounding noise must not drive moves."""
    return 1e-12 * max(float(A.max()), 1.0)


def _run_ils(A, first, s: TspSettings, seed: int, target: float, deadline):
    """Polish ``first``, then kick; returns ``(best tour, kicks done, stopped_by_clock)``."""
    n = A.shape[0]
    eps = _eps(A)
    neigh = neighbour_lists(A, s.neighbours)
    tour = first.copy()
    cost = polish(A, neigh, tour, eps, True)
    total = default_iterations(n) if s.iterations is None else int(s.iterations)
    best = tour.copy()
    costs = np.array([cost, cost])
    state = np.array([int(seed) % 2**64], dtype=np.uint64)
    # The threshold is in average edge lengths, so it means the same at every n.
    threshold = float(s.threshold) * cost / n
    kick = np.array([s.kick_length, s.shuffle_length, 1], dtype=np.int64)
    done = 0
    while done < total:
        if deadline is not None and time.perf_counter() >= deadline:
            return best, done, True
        stop = total if deadline is None else min(done + CLOCK_CHUNK, total)
        done_now = ils(A, neigh, tour, best, costs, state, done, stop, total, kick,
                       threshold, target, eps)
        if done_now < stop:  # the target was reached
            return best, done_now, False
        done = done_now
    return best, done, False


def _fast_tsp(A: np.ndarray, budget: float, seed: int, s: TspSettings) -> np.ndarray:
    """fast_tsp on integer-scaled distances (it takes uint16), polished on the floats."""
    import fast_tsp

    n = A.shape[0]
    perm = np.random.default_rng(seed).permutation(n)
    B = A[np.ix_(perm, perm)]
    top = float(B.max())
    S = np.rint(B * (_SCALE_MAX / top)).astype(np.int64) if top > 0 else np.zeros_like(B, int)
    tour = perm[np.asarray(fast_tsp.find_tour(S, budget, 1), dtype=np.int64)]
    polish(A, neighbour_lists(A, s.neighbours), tour, _eps(A), True)
    return tour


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
