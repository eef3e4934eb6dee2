"""`make bench` section 2: dicpp's TSP against OR-Tools routing and LKH (elkai).

Every instance is solved by

* dicpp ``solve_tsp(method="heuristic")`` (deterministic ILS, Held–Karp certified) and
  ``solve_tsp(method="certified")`` (exact under work limits), medians of their wall times
  (one run when the first takes over `REPEAT_UNDER` seconds);
* OR-Tools routing with guided local search, its time limit set to dicpp's measured
  time (``budget``), on the matrix scaled to integers (``round(D * scale)``);
* LKH through elkai, on the same integer matrix, with as many runs as fit in the same
  budget (measured from one run; at least one run, so on small budgets LKH may take
  longer than the budget, and the row says how long it took).

Every tour is re-evaluated on the float matrix (the row keeps each tour, ``order``), and
compared with the exact optimum where one is known: the published TSPLIB optimum, or on
a campaign instance the cost of a tour dicpp's ``certified`` proved optimal (else its
certified lower bound, marked).
"""

from __future__ import annotations

import time

import numpy as np

from dicpp.tsp import solve_tsp, tour_cost

__all__ = ["elkai_tour", "integer_matrix", "ortools_tour", "solver_row", "warmup_matrix"]


def integer_matrix(D: np.ndarray, scale: float) -> np.ndarray:
    """``round(D * scale)`` as int64 (the external solvers take integer costs).

    Examples
    --------
    >>> integer_matrix(np.array([[0.0, 1.23456], [1.23456, 0.0]]), 1000).tolist()
    [[0, 1235], [1235, 0]]
    """
    return np.rint(np.asarray(D, dtype=np.float64) * scale).astype(np.int64)


def ortools_tour(M: np.ndarray, seconds: float) -> np.ndarray:
    """OR-Tools routing, one vehicle from node 0, guided local search for ``seconds``.

    Returns the visiting order (a permutation of 0..n-1 starting at 0).
    """
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    n = len(M)
    manager = pywrapcp.RoutingIndexManager(n, 1, 0)
    routing = pywrapcp.RoutingModel(manager)
    transit = routing.RegisterTransitMatrix([[int(v) for v in row] for row in M])
    routing.SetArcCostEvaluatorOfAllVehicles(transit)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    params.time_limit.FromMilliseconds(max(1, int(round(seconds * 1000))))
    sol = routing.SolveWithParameters(params)
    if sol is None:
        raise RuntimeError(f"OR-Tools found no tour in {seconds:.3f} s (n = {n})")
    order, index = [], routing.Start(0)
    while not routing.IsEnd(index):
        order.append(manager.IndexToNode(index))
        index = sol.Value(routing.NextVar(index))
    return np.array(order, dtype=np.int64)


def elkai_tour(M: np.ndarray, runs: int) -> np.ndarray:
    """LKH (elkai) with ``runs`` runs on the integer matrix ``M``; order starting at 0."""
    import elkai

    tour = elkai.DistanceMatrix([[int(v) for v in row] for row in M]).solve_tsp(runs=int(runs))
    order = np.array(tour[:-1], dtype=np.int64)  # elkai repeats the first node at the end
    return np.roll(order, -int(np.flatnonzero(order == 0)[0]))


def _listed(order) -> list[int]:
    """A tour as plain ints, kept in the row so that its cost can be checked afterwards."""
    return [int(v) for v in np.asarray(order).tolist()]


def _timed(fn, *args, **kw):
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0


#: A dicpp solve slower than this (seconds) is not repeated: its time is one run's, which
#: keeps the benchmark near five minutes when the exact rounds take tens of seconds.
REPEAT_UNDER = 2.0


def _dicpp(D: np.ndarray, method: str, repeats: int) -> dict:
    runs = [_timed(solve_tsp, D, method=method, seed=0)]
    if runs[0][1] < REPEAT_UNDER:
        runs += [_timed(solve_tsp, D, method=method, seed=0) for _ in range(repeats - 1)]
    r = runs[0][0]
    same = all(np.array_equal(x.order, r.order) for x, _ in runs)
    return {
        "cost": float(r.cost), "seconds": float(np.median([t for _, t in runs])),
        "lower_bound": float(r.lower_bound), "optimal": bool(r.optimal), "solver": r.solver,
        "repeatable": bool(same), "runs": len(runs), "order": _listed(r.order),
    }  # fmt: skip


def _external(D: np.ndarray, M: np.ndarray, budget: float) -> dict:
    """OR-Tools and LKH at ``budget`` seconds on the integer matrix ``M``."""
    out: dict[str, dict] = {}
    try:
        order, t = _timed(ortools_tour, M, budget)
        out["ortools"] = {"cost": tour_cost(D, order), "seconds": t, "budget": budget,
                          "order": _listed(order)}
    except ImportError as e:
        out["ortools"] = {"skipped": f"ortools: {e}"}
    try:
        order, t1 = _timed(elkai_tour, M, 1)
        runs = max(1, int(budget // max(t1, 1e-6)))
        if runs > 1:
            order, t1 = _timed(elkai_tour, M, runs)
        out["lkh"] = {"cost": tour_cost(D, order), "seconds": t1, "runs": runs, "budget": budget,
                      "order": _listed(order)}
    except ImportError as e:
        out["lkh"] = {"skipped": f"elkai: {e}"}
    return out


def solver_row(name: str, D: np.ndarray, *, optimum: float | None = None, scale: float = 1000.0,
               repeats: int = 3) -> dict:
    """Every engine on one instance (module docstring); costs on the float matrix ``D``.

    ``optimum`` is a known optimal length (TSPLIB); without it the row's reference is
    dicpp ``certified``'s cost when proven optimal, else its lower bound (``reference_kind``).
    """
    D = np.asarray(D, dtype=np.float64)
    row = {"name": name, "n": int(len(D)), "scale": scale}
    row["heuristic"] = _dicpp(D, "heuristic", repeats)
    row["certified"] = _dicpp(D, "certified", repeats)
    M = integer_matrix(D, scale)
    for budget_of in ("heuristic", "certified"):
        row[f"at_{budget_of}"] = _external(D, M, row[budget_of]["seconds"])
    if optimum is not None:
        row["reference"], row["reference_kind"] = float(optimum), "published optimum"
    elif row["certified"]["optimal"]:
        row["reference"], row["reference_kind"] = row["certified"]["cost"], "proven optimum"
    else:
        row["reference"], row["reference_kind"] = row["certified"]["lower_bound"], "lower bound"
    return row


def warmup_matrix(n: int = 40, seed: int = 7) -> np.ndarray:
    """A small random Euclidean instance: one solve of it compiles every engine first."""
    P = np.random.default_rng(seed).random((n, 2)) * 50.0
    return np.linalg.norm(P[:, None] - P[None], axis=-1)
