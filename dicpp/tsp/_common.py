"""Shared pieces of the TSP engine: the result type, input checks, tour helpers."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components

from dicpp.errors import TspInputError

#: Relative tolerance under which ``cost - lower_bound`` counts as a proof of optimality.
#: Distances are floats; exact engines stop at this relative gap.
OPT_TOL = 1e-9

#: Relative tolerance of the symmetry check on the distance matrix.
SYM_TOL = 1e-9


@dataclass(frozen=True)
class TspResult:
    """A tour with its cost and a certified lower bound.

    Attributes
    ----------
    order : numpy.ndarray
        Node indices of the tour, starting at the depot 0, each node once (the return
        to 0 is implied).
    cost : float
        Length of the closed tour on the float matrix ``D``.
    lower_bound : float
        A proven lower bound on the optimal tour length (equal to ``cost`` when the
        tour is proven optimal).
    gap : float
        ``(cost - lower_bound) / lower_bound``; 0 when proven optimal, never negative.
    optimal : bool
        Whether the tour is proven optimal (relative gap below ``OPT_TOL``).
    solver : str
        The engine that produced the tour (``"gurobi"``, ``"highs"``, ``"fast_tsp"``,
        ``"local_search"``, ``"trivial"``).
    status : str
        What happened, including why an engine was skipped (e.g. licence limits) and
        ``"stopped by the clock"`` when ``time_limit`` fired.
    seconds : float
        Wall-clock time of the whole call (measured, never used to decide anything
        unless ``time_limit`` was given).
    stopped_by_clock : bool
        True when the ``time_limit`` safety net cut an engine short: the answer then
        depends on machine load and is not reproducible. Always False without a
        ``time_limit`` (and for the ``fast_tsp`` heuristic, which stops on its own clock,
        True).
    work : dict of str to int
        What the solve did, the same on every machine (unless the clock stopped it):
        ``"moves"``, the kicks of the iterated local search (each one perturbation
        repaired by local search, then kept or undone; 0 for brute force, n <= 3 and
        ``fast_tsp``); ``"lp_iterations"``, the simplex iterations of every HiGHS or
        Gurobi model solved (``simplex_iteration_count`` / ``IterCount``, each on one
        thread); ``"mip_nodes"``, their branch-and-bound nodes (``mip_node_count`` /
        ``NodeCount``); 0 where no exact engine ran.
    """

    order: np.ndarray
    cost: float
    lower_bound: float
    gap: float
    optimal: bool
    solver: str
    status: str
    seconds: float
    stopped_by_clock: bool = False
    work: dict = field(default_factory=dict)


@dataclass
class Outcome:
    """What one engine hands back to :func:`dicpp.tsp.solve_tsp` (internal)."""

    order: np.ndarray | None
    lower_bound: float
    optimal: bool
    status: str
    stopped_by_clock: bool = False
    lp_iterations: int = 0  # simplex iterations of the engine's models (TspResult.work)
    mip_nodes: int = 0  # their branch-and-bound nodes


class HeuristicEngine(StrEnum):
    """Tour heuristics: ``ils`` (deterministic, the default) or ``fast_tsp`` (clock-stopped)."""

    ils = "ils"
    fast_tsp = "fast_tsp"


@dataclass(frozen=True)
class TspSettings:
    """Work limits of :func:`dicpp.tsp.solve_tsp`: counts, never clocks, so that a result
    is a pure function of ``(D, method, settings, seed)``.

    Attributes
    ----------
    iterations : int, optional
        Kicks of the iterated local search; None means :func:`default_iterations`.
    neighbours : int
        Length of the candidate lists (nearest nodes) of the local search.
    kick_length : int
        Longest stretch (nodes) a double-bridge kick moves.
    shuffle_length : int
        Nodes a shuffle kick reorders; half the kicks are shuffles (0 or 1: none).
    threshold : float
        Acceptance threshold at the first kick, in average edge lengths of the best tour;
        it falls linearly to 0 at the last kick (threshold accepting).
    heuristic : HeuristicEngine
        ``ils``, or ``fast_tsp`` (stops on its clock, so never reproducible; for
        comparisons only).
    bound_iterations : int, optional
        Subgradient steps of the Held–Karp bound; None means its default.
    lp_rounds : int
        Separation rounds of the HiGHS subtour LP.
    mip_rounds : int
        Row-generation rounds (MIP re-solves) of HiGHS.
    mip_max_nodes : int
        Branch-and-bound nodes per HiGHS MIP round.
    local_kicks_per_node : int
        When ``iterations`` is None, ``local`` runs ``max(5000, local_kicks_per_node * n)``
        kicks instead of :func:`default_iterations`' ``max(5000, 100 n)``: on the thesis
        campaign the search finds its final tour well within the first third of the
        kicks, and the campaign's best costs are those of the longer search
        (``results/report/regime.md`` lists every cell where a tour differs).
    local_exact_n : int
        Largest n for which ``local`` (the default) goes on to an exact engine when the
        Held–Karp bound does not meet the local search's tour: Gurobi where its licence
        takes the model, else all ``mip_rounds`` of the HiGHS MIP. 63 is the largest
        model the pip licence of gurobipy accepts; on the thesis campaign's instances of
        that size the proof takes milliseconds to a few tenths of a second
        (``results/bench/tsp_line.md``, written by ``python -m benchmarks.tsp_line``),
        while above it the certificate costs seconds to minutes for tours that it almost
        never shortens.
    exact_max_n : int
        Largest n for which ``certified`` runs all ``mip_rounds`` of the HiGHS MIP; above
        it, ``certified`` only bounds the heuristic tour, up to ``large_mip_rounds``
        rounds and ``large_target_gap``. The methods ``highs``/``gurobi`` ignore it.
    large_mip_rounds : int
        MIP rounds of ``certified`` above ``exact_max_n`` (0: the subtour LP bound only). Most
        campaign instances are certified by the first; the rest need the subtour cuts
        of two or three more (each round over the few thousand edges the certificate
        keeps takes a second or two).
    large_target_gap : float
        Above ``exact_max_n``, ``certified`` stops bounding as soon as the tour is certified
        within this gap of its bound (0.01: 1 %); the MIP round is then built over the
        edges that certificate needs only. 0 asks for the bound the round can reach.
    lp_max_n : int
        Largest n for which ``certified`` builds a HiGHS model at all; above it the bound is
        the Held–Karp 1-tree's. The subtour LP has n (n - 1) / 2 columns (2 million at
        n = 2000), whose memory and time grow past any campaign's budget, while the
        1-tree bound is within a few tenths of a per cent of it on campaign instances.
    gurobi_work_limit : float
        Gurobi ``WorkLimit`` (deterministic work units, roughly seconds on one core).
    exact_mip_rounds, exact_mip_max_nodes : int
        The generous limits of method ``exact`` (HiGHS row-generation rounds and nodes per
        round), for proving optimality where ``certified`` settles for a certified gap.
    exact_rel_gap : float
        Method ``exact`` stops its HiGHS search once the bound certifies the tour within
        this relative gap: Gurobi's default ``MIPGap`` (1e-4), the tolerance under which
        the thesis's solver called a tour optimal. 0 asks for a proof to ``OPT_TOL``, which
        on the whole maps at 60 deg (450-640 points) takes many more rounds for the last
        hundredth of a per cent. Gurobi, which takes only the models its licence allows
        (up to 63 nodes), proves those to ``OPT_TOL`` in a fraction of a second.

    Examples
    --------
    >>> TspSettings(iterations=500).iterations
    500
    >>> TspSettings(mip_max_nodes=0)
    Traceback (most recent call last):
    ...
    dicpp.errors.TspInputError: settings.mip_max_nodes: must be a positive integer, got 0
    """

    iterations: int | None = None
    neighbours: int = 16
    kick_length: int = 50
    shuffle_length: int = 30
    threshold: float = 2.0
    heuristic: HeuristicEngine = HeuristicEngine.ils
    bound_iterations: int | None = None
    lp_rounds: int = 200
    mip_rounds: int = 8
    mip_max_nodes: int = 200
    local_kicks_per_node: int = 30
    local_exact_n: int = 63
    exact_max_n: int = 200
    large_mip_rounds: int = 8
    large_target_gap: float = 0.01
    lp_max_n: int = 800
    gurobi_work_limit: float = 30.0
    exact_mip_rounds: int = 20
    exact_mip_max_nodes: int = 2_000
    exact_rel_gap: float = 1e-4

    def __post_init__(self):
        for name in ("neighbours", "kick_length", "lp_rounds", "mip_rounds", "mip_max_nodes",
                     "local_kicks_per_node", "local_exact_n", "exact_max_n", "lp_max_n",
                     "exact_mip_rounds", "exact_mip_max_nodes"):
            _check_count(name, getattr(self, name))
        for name in ("iterations", "bound_iterations", "shuffle_length", "large_mip_rounds"):
            if getattr(self, name) is not None:
                _check_count(name, getattr(self, name), zero=True)
        for name in ("threshold", "gurobi_work_limit", "large_target_gap", "exact_rel_gap"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise TspInputError(f"settings.{name}: must be a finite number >= 0, got {v!r}")
        if self.heuristic not in tuple(HeuristicEngine):
            raise TspInputError(
                f"settings.heuristic: unknown engine {self.heuristic!r}, expected one of "
                f"{tuple(str(e) for e in HeuristicEngine)}"
            )
        object.__setattr__(self, "heuristic", HeuristicEngine(self.heuristic))


def _check_count(name: str, v, zero: bool = False) -> None:
    ok = isinstance(v, int | np.integer) and not isinstance(v, bool) and v >= (0 if zero else 1)
    if not ok:
        what = "an integer >= 0" if zero else "a positive integer"
        raise TspInputError(f"settings.{name}: must be {what}, got {v!r}")


def default_iterations(n: int) -> int:
    """Default number of ILS kicks for ``n`` nodes (measured: ``python -m benchmarks.tsp``).

    Examples
    --------
    >>> default_iterations(10), default_iterations(500)
    (5000, 50000)
    """
    return max(5000, 100 * n)


class TspMethod(StrEnum):
    """The engines `dicpp.tsp.solve_tsp` can be asked for (module docstring)."""

    local = "local"
    certified = "certified"
    gurobi = "gurobi"
    highs = "highs"
    heuristic = "heuristic"
    exact = "exact"


def validate_matrix(D) -> np.ndarray:
    """Check ``D`` and return it as a C-contiguous float64 array with a zero diagonal.

    Raises
    ------
    TspInputError
        If ``D`` is not a non-empty square matrix of finite, non-negative, symmetric
        (within ``SYM_TOL`` relative to its largest entry) numbers.
    """
    try:
        A = np.array(D, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TspInputError(f"D: cannot be read as a float matrix ({exc})") from None
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
        raise TspInputError(f"D: must be a non-empty square matrix, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        i, j = np.argwhere(~np.isfinite(A))[0]
        raise TspInputError(f"D: entry ({i}, {j}) is {A[i, j]}, distances must be finite")
    np.fill_diagonal(A, 0.0)
    if np.any(A < 0):
        i, j = np.argwhere(A < 0)[0]
        raise TspInputError(f"D: entry ({i}, {j}) is {A[i, j]}, distances must be >= 0")
    asym = np.abs(A - A.T)
    scale = max(float(A.max()), 1.0)
    if asym.max() > SYM_TOL * scale:
        i, j = np.unravel_index(int(np.argmax(asym)), asym.shape)
        raise TspInputError(
            f"D: not symmetric, D[{i},{j}]={A[i, j]} but D[{j},{i}]={A[j, i]}; "
            "symmetrise it first, e.g. (D + D.T) / 2"
        )
    # Make it exactly symmetric so that both triangles give the same costs.
    A = np.ascontiguousarray(np.triu(A) + np.triu(A, 1).T)
    return A


def tour_cost(D: np.ndarray, order) -> float:
    """Length of the closed tour ``order`` on ``D``.

    Examples
    --------
    >>> import numpy as np
    >>> tour_cost(np.array([[0, 1, 2], [1, 0, 1], [2, 1, 0]]), [0, 1, 2])
    4.0
    """
    o = np.asarray(order, dtype=np.int64)
    if o.size < 2:
        return 0.0
    return float(np.sum(D[o, np.roll(o, -1)]))


def canonical(order) -> np.ndarray:
    """Rotate a cyclic order so that it starts at node 0, and orient it so that its
    second node is smaller than its last: a symmetric tour then has one spelling, so
    the same tour found twice is reported identically.

    Examples
    --------
    >>> canonical([2, 0, 3, 1]).tolist()
    [0, 2, 1, 3]
    """
    o = np.asarray(order, dtype=np.int64)
    k = int(np.flatnonzero(o == 0)[0])
    o = np.concatenate([o[k:], o[:k]])
    if o.size > 2 and o[1] > o[-1]:
        o[1:] = o[1:][::-1].copy()
    return o


def edge_data(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Column indexing of the ``n (n - 1) / 2`` undirected edges shared by the exact engines.

    Returns ``(iu, ju, colmap)``: edge ``e`` joins ``iu[e] < ju[e]`` (upper-triangle
    order), and ``colmap[i, j] == colmap[j, i]`` is the edge of ``i != j`` (-1 on the
    diagonal).

    Examples
    --------
    >>> iu, ju, colmap = edge_data(3)
    >>> iu.tolist(), ju.tolist(), int(colmap[2, 0])
    ([0, 0, 1], [1, 2, 2], 1)
    """
    iu, ju = np.triu_indices(n, 1)
    colmap = np.full((n, n), -1, dtype=np.int64)
    colmap[iu, ju] = np.arange(iu.size)
    colmap[ju, iu] = np.arange(iu.size)
    return iu, ju, colmap


def degree_matrix(n: int, iu: np.ndarray, ju: np.ndarray) -> csr_matrix:
    """Sparse node-edge incidence matrix (n x m, two ones per column) of the degree rows.

    Built from index arrays: a dense n x n(n-1)/2 array would take ~900 MB at n = 600.

    Examples
    --------
    >>> iu, ju, _ = edge_data(3)
    >>> degree_matrix(3, iu, ju).toarray().astype(int).tolist()
    [[1, 1, 0], [1, 0, 1], [0, 1, 1]]
    """
    m = iu.size
    cols = np.arange(m)
    rows = np.concatenate([iu, ju])
    M = coo_matrix((np.ones(2 * m), (rows, np.concatenate([cols, cols]))), shape=(n, m)).tocsr()
    M.sort_indices()
    return M


def is_tour(order, n: int) -> bool:
    """True when ``order`` starts at 0 and visits each of the ``n`` nodes once."""
    o = np.asarray(order)
    return o.shape == (n,) and o[0] == 0 and np.array_equal(np.sort(o), np.arange(n))


def components(n: int, iu: np.ndarray, ju: np.ndarray, x: np.ndarray, tol: float = 1e-6):
    """Connected components of the graph of edges ``(iu[e], ju[e])`` with ``x[e] > tol``.

    Returns a list of integer arrays, one per component.
    """
    sel = x > tol
    G = coo_matrix((np.ones(int(sel.sum())), (iu[sel], ju[sel])), shape=(n, n))
    k, labels = connected_components(G, directed=False)
    return [np.flatnonzero(labels == c) for c in range(k)]


def cycle_from_edges(n: int, iu: np.ndarray, ju: np.ndarray, x: np.ndarray) -> np.ndarray | None:
    """The Hamiltonian cycle formed by the edges with ``x > 0.5``, or None if they are not one."""
    sel = x > 0.5
    a, b = iu[sel], ju[sel]
    if a.size != n:
        return None
    adj = [[] for _ in range(n)]
    for p, q in zip(a.tolist(), b.tolist(), strict=True):
        adj[p].append(q)
        adj[q].append(p)
    if any(len(v) != 2 for v in adj):
        return None
    order = [0]
    prev, cur = -1, 0
    for _ in range(n - 1):
        nxt = adj[cur][0] if adj[cur][0] != prev else adj[cur][1]
        prev, cur = cur, nxt
        if cur == 0:
            return None
        order.append(cur)
    return np.array(order, dtype=np.int64)
