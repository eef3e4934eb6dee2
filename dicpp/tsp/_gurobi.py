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

from dicpp.tsp._common import (
    OPT_TOL,
    Outcome,
    TspSettings,
    components,
    cycle_from_edges,
    degree_matrix,
    edge_data,
    gurobi_disabled,
    tour_cost,
)

#: Variables/constraints allowed by the size-limited licence shipped with the pip wheel.
PIP_LICENCE_LIMIT = 2000

# Smallest variable count the licence has refused in this process: building a larger
# model again only to hear error 10010 again would waste time in every campaign solve.
_refused_at: int | None = None


def _import():
    """gurobipy, or a string saying why it is not usable."""
    if gurobi_disabled():
        return None, "gurobi unavailable: disabled by DICPP_DISABLE_GUROBI"
    try:
        import gurobipy
    except ImportError as exc:
        return None, f"gurobi unavailable: gurobipy not importable ({exc})"
    return gurobipy, ""


def available() -> bool:
    """True when gurobipy is importable and not disabled (says nothing of the licence)."""
    return _import()[0] is not None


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
    gp, why = _import()
    if gp is None:
        return Outcome(None, lower_bound, False, why)
    global _refused_at
    n = A.shape[0]
    iu, ju, colmap = edge_data(n)
    if _refused_at is not None and iu.size >= _refused_at:
        why = _too_large(n, iu.size) + ", known from an earlier try"
        return Outcome(None, lower_bound, False, why)
    env = model = None
    try:
        env = gp.Env(empty=True)
        env.setParam("OutputFlag", 0)
        env.start()
        model = gp.Model("dfj", env=env)
        x = model.addMVar(iu.size, vtype=gp.GRB.BINARY, obj=A[iu, ju])
        model.addMConstr(degree_matrix(n, iu, ju), x, "=", np.full(n, 2.0))
        model.Params.LazyConstraints = 1
        model.Params.MIPGap = OPT_TOL
        # One thread and a work (not time) limit: Gurobi is then deterministic.
        model.Params.Threads = 1
        model.Params.WorkLimit = float(limits.gurobi_work_limit)
        model.Params.Seed = int(seed) % 2_000_000_000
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
        if model.SolCount == 0:
            return Outcome(None, lower_bound, False, f"gurobi: no solution (status {status})")
        xs = np.asarray(model.getAttr("X", xvars))
        order = cycle_from_edges(n, iu, ju, xs)
        if order is None:
            return Outcome(None, lower_bound, False, "gurobi: incumbent is not a tour")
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
        return Outcome(order, lb, optimal, f"gurobi: {word}", clock)
    except gp.GurobiError as exc:
        errno = getattr(exc, "errno", None)
        if errno == 10010:
            _refused_at = iu.size if _refused_at is None else min(_refused_at, iu.size)
            msg = _too_large(n, iu.size)
        else:
            msg = f"gurobi unavailable: GurobiError {errno}: {exc}"
        return Outcome(None, lower_bound, False, msg)
    finally:
        if model is not None:
            model.dispose()
        if env is not None:
            env.dispose()


def _too_large(n: int, nvars: int) -> str:
    return (
        f"gurobi: model too large for the size-limited licence (GurobiError 10010; "
        f"n={n} needs {nvars} variables, the pip licence allows {PIP_LICENCE_LIMIT})"
    )
