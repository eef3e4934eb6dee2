"""The TSP engine: exact where it can be, certified where it cannot.

``solve_tsp(D, method=...)`` orders covering points (node 0 is the depot) with one of:

- ``gurobi``: DFJ with lazy subtour cuts (thesis §4.1.3), when gurobipy and a licence
  that takes the model are present: the pip licence accepts up to n = 63
  (refuses n >= 64);
- ``highs``: licence-free branch and cut on HiGHS;
- ``heuristic``: a deterministic iterated local search (2-opt, Or-opt, Or-3opt; numba),
  certified by the Held–Karp 1-tree bound;
- ``local`` (default): the heuristic with its bound, and an exact engine only where a
  proof is cheap (up to `TspSettings.local_exact_n` = 63 nodes, Gurobi's licence size);
- ``certified``: exact under deterministic work limits (`TspSettings`), else the
  heuristic tour certified within 1 % by HiGHS;
- ``exact``: the thesis's regime, optimality proved at every size within generous counts.

No clock decides a result unless ``time_limit`` is given (a safety net; the result then
says ``stopped_by_clock``): the same ``(D, method, settings, seed)`` gives the same tour.

Set the environment variable ``DICPP_DISABLE_GUROBI=1`` to make dicpp behave as if
gurobipy were not installed (same answers, from HiGHS).

Examples
--------
>>> import numpy as np
>>> from dicpp.tsp import solve_tsp
>>> P = np.random.default_rng(0).random((12, 2))
>>> D = np.linalg.norm(P[:, None] - P[None], axis=-1)
>>> r = solve_tsp(D)
>>> r.optimal, r.gap, int(r.order[0])
(True, 0.0, 0)
"""

from dicpp._solvers.gurobi import available as gurobi_available
from dicpp._solvers.gurobi import disabled as gurobi_disabled
from dicpp.tsp._common import (
    HeuristicEngine,
    TspInputError,
    TspMethod,
    TspResult,
    TspSettings,
    default_iterations,
    tour_cost,
)
from dicpp.tsp._solve import METHODS, solve_tsp
from dicpp.tsp.bound import OneTreeBound, held_karp_bound
from dicpp.tsp.brute import brute_force_tsp
from dicpp.tsp.heuristic import HeuristicTour, LocalSearchTour, heuristic_tour, local_search

__all__ = [
    "METHODS",
    "HeuristicEngine",
    "HeuristicTour",
    "LocalSearchTour",
    "OneTreeBound",
    "TspInputError",
    "TspMethod",
    "TspResult",
    "TspSettings",
    "brute_force_tsp",
    "default_iterations",
    "gurobi_available",
    "gurobi_disabled",
    "heuristic_tour",
    "held_karp_bound",
    "local_search",
    "solve_tsp",
    "tour_cost",
]
