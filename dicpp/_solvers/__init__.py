"""The two MIP solvers' lifecycles, shared by every engine that solves with them.

The TSP's exact engines (`dicpp.tsp`) and the exact Art Gallery cover
(`dicpp.planning.setcover`) both solve with HiGHS and, where its licence takes the
model, Gurobi. Results must repeat and the library must not print, so each solver is
made in one place:

* `dicpp._solvers.highs` - `new_highs`: a silent, one-thread, seeded ``Highs``;
* `dicpp._solvers.gurobi` - `GurobiModel`: a silent, one-thread, seeded model with its
  Env, disposed on exit; whether gurobipy is usable (``DICPP_DISABLE_GUROBI``); and the
  memo of the smallest model the size-limited licence refused.

Examples
--------
>>> from dicpp._solvers.highs import new_highs
>>> new_highs(seed=1).getOptionValue("threads")[1]
1
"""
