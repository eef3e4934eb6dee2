"""The thesis's formulation (§4.1.3): DFJ with lazy subtour cuts in a Gurobi callback.

Gurobi is optional. Whatever goes wrong before a tour exists — gurobipy missing, disabled
by ``DICPP_DISABLE_GUROBI=1``, no licence, or a model over the size-limited pip licence
(GurobiError 10010: more than 2000 variables or constraints, i.e. n >= 64) — comes back
as an :class:`Outcome` without a tour and with the reason in ``status``; it never raises.
"""

from __future__ import annotations

import math
import time

import numpy as np

from dicpp._solvers.gurobi import PIP_LICENCE_LIMIT, GurobiModel, LicenceMemo, Refusal, Why
from dicpp.tsp._common import (
    OPT_TOL,
    Outcome,
    TspSettings,
    components,
    cycle_from_edges,
    degree_matrix,
    edge_data,
    tour_cost,
)

# Smallest variable count the licence has refused in this process: building a larger
# model again only to hear error 10010 again would waste time in every campaign solve.
LICENCE = LicenceMemo()


def solve_gurobi(
    A: np.ndarray,
    start: np.ndarray,
    *,
    settings: TspSettings | None = None,
    deadline: float | None = None,
    lower_bound: float = 0.0,
    seed: int = 0,
) -> Outcome:
    """Solve the TSP on the validated matrix ``A`` (n >= 4) with Gurobi, from ``start``.

    One thread and a deterministic ``WorkLimit`` (``settings.gurobi_work_limit``) make
    the answer reproducible; ``deadline`` (a ``time.perf_counter()`` value) adds a
    ``TimeLimit`` safety net. ``Outcome.order`` is None when Gurobi could not run;
    ``status`` says why.
    """
    limits = settings if settings is not None else TspSettings()
    n = A.shape[0]
    iu, ju, colmap = edge_data(n)
    with GurobiModel("dfj", size=iu.size, memo=LICENCE, seed=seed) as run:
        if run.model is not None:
            return _solve(run.gp, run.model, A, start, (iu, ju, colmap), limits, deadline,
                          lower_bound)
    return Outcome(None, lower_bound, False, _words(run.refusal, n, iu.size))


def _solve(gp, model, A, start, edges, limits: TspSettings, deadline, lower_bound) -> Outcome:
    """DFJ with lazy subtour cuts on the open (one-thread, seeded) ``model``."""
    iu, ju, colmap = edges
    n = A.shape[0]
    x = model.addMVar(iu.size, vtype=gp.GRB.BINARY, obj=A[iu, ju])
    model.addMConstr(degree_matrix(n, iu, ju), x, "=", np.full(n, 2.0))
    model.Params.LazyConstraints = 1
    model.Params.MIPGap = OPT_TOL
    model.Params.WorkLimit = float(limits.gurobi_work_limit)
    if deadline is not None:
        model.Params.TimeLimit = max(deadline - time.perf_counter(), 0.0)
    start_x = np.zeros(iu.size)
    start_x[colmap[start, np.roll(start, -1)]] = 1.0
    x.Start = start_x
    xvars = x.tolist()

    def lazy(m, where):
        if where != gp.GRB.Callback.MIPSOL:
            return
        vals = np.asarray(m.cbGetSolution(xvars))
        comps = components(n, iu, ju, vals, tol=0.5)
        if len(comps) == 1:
            return
        for S in comps:
            sub = colmap[np.ix_(S, S)][np.triu_indices(len(S), 1)]
            m.cbLazy(gp.quicksum(xvars[e] for e in sub) <= len(S) - 1)

    model.optimize(lazy)
    status = model.Status
    work = {"lp_iterations": int(model.IterCount), "mip_nodes": int(model.NodeCount)}
    if model.SolCount == 0:
        return Outcome(None, lower_bound, False, f"gurobi: no solution (status {status})",
                       **work)
    xs = np.asarray(model.getAttr("X", xvars))
    order = cycle_from_edges(n, iu, ju, xs)
    if order is None:
        return Outcome(None, lower_bound, False, "gurobi: incumbent is not a tour", **work)
    bound = float(model.ObjBound)
    cost = tour_cost(A, order)
    lb = max(lower_bound, bound if math.isfinite(bound) else 0.0)
    optimal = status == gp.GRB.OPTIMAL or cost - lb <= OPT_TOL * max(abs(cost), 1.0)
    clock = not optimal and status == gp.GRB.TIME_LIMIT
    words = {gp.GRB.TIME_LIMIT: "time limit (stopped by the clock)",
             gp.GRB.WORK_LIMIT: f"work limit (settings.gurobi_work_limit = "
                                f"{limits.gurobi_work_limit:g})"}
    word = "optimal" if optimal else words.get(status, f"status {status}")
    lb = cost if optimal else min(lb, cost)
    return Outcome(order, lb, optimal, f"gurobi: {word}", clock, **work)


def _words(refusal: Refusal, n: int, nvars: int) -> str:
    """The ``status`` of an `Outcome` without a tour: why Gurobi did not run."""
    if refusal.why is Why.disabled:
        return "gurobi unavailable: disabled by DICPP_DISABLE_GUROBI"
    if refusal.why is Why.missing:
        return f"gurobi unavailable: gurobipy not importable ({refusal.detail})"
    if refusal.why is Why.known_too_large:
        return _too_large(n, nvars) + ", known from an earlier try"
    if refusal.why is Why.too_large:
        return _too_large(n, nvars)
    return f"gurobi unavailable: GurobiError {refusal.errno}: {refusal.detail}"


def _too_large(n: int, nvars: int) -> str:
    return (
        f"gurobi: model too large for the size-limited licence (GurobiError 10010; "
        f"n={n} needs {nvars} variables, the pip licence allows {PIP_LICENCE_LIMIT})"
    )
