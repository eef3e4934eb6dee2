"""The TSP engine: exact where it can be, certified where it cannot.

``solve_tsp(D, method=...)`` orders covering points (node 0 is the depot) with one of:

- ``gurobi``: DFJ with lazy subtour cuts (thesis §4.1.3), when gurobipy and a licence
  that takes the model are present: the pip licence accepts up to n = 63
  (refuses n >= 64);
- ``highs``: licence-free branch and cut on HiGHS;
- ``heuristic``: fast_tsp or a built-in 2-opt/Or-opt search, certified by the
  Held–Karp 1-tree bound;
- ``auto`` (default): exact within a time budget, else heuristic plus bound.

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

from dicpp.tsp._common import TspInputError, TspMethod, TspResult, gurobi_disabled, tour_cost
from dicpp.tsp._gurobi import available as gurobi_available
from dicpp.tsp._solve import DEFAULT_AUTO_BUDGET, METHODS, solve_tsp
from dicpp.tsp.bound import OneTreeBound, held_karp_bound
from dicpp.tsp.brute import brute_force_tsp
from dicpp.tsp.heuristic import heuristic_tour

__all__ = [
    "DEFAULT_AUTO_BUDGET",
    "METHODS",
    "OneTreeBound",
    "TspInputError",
    "TspMethod",
    "TspResult",
    "brute_force_tsp",
    "gurobi_available",
    "gurobi_disabled",
    "heuristic_tour",
    "held_karp_bound",
    "solve_tsp",
    "tour_cost",
]
