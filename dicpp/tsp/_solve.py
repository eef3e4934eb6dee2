"""``solve_tsp``: one entry point over the exact, heuristic and bounding engines."""

from __future__ import annotations

import math
import time

import numpy as np

from dicpp.tsp import _gurobi, _highs
from dicpp.tsp._common import (
    OPT_TOL,
    TspInputError,
    TspMethod,
    TspResult,
    canonical,
    tour_cost,
    validate_matrix,
)
from dicpp.tsp.bound import held_karp_bound
from dicpp.tsp.heuristic import default_budget, heuristic_tour

METHODS = tuple(TspMethod)

#: Wall-clock budget of ``method="auto"`` when ``time_limit`` is None, in seconds.
#: HiGHS proves optimality within it on the bench instances up to n = 150 (and usually
#: beyond); past it, the tour comes with its certified gap. See experiments/bench_tsp.py.
DEFAULT_AUTO_BUDGET = 10.0


def _result(A, order, lb, optimal, solver, status, t0) -> TspResult:
    order = canonical(order) if len(order) else np.asarray(order, dtype=np.int64)
    cost = tour_cost(A, order)
    tol = OPT_TOL * max(abs(cost), 1.0)
    lb = min(float(lb), cost)
    if optimal or cost - lb <= tol:
        optimal, lb, gap = True, cost, 0.0
    else:
        gap = (cost - lb) / lb if lb > 0 else math.inf
    return TspResult(
        order=np.asarray(order, dtype=np.int64),
        cost=cost,
        lower_bound=lb,
        gap=gap,
        optimal=bool(optimal),
        solver=solver,
        status=status,
        seconds=time.perf_counter() - t0,
    )


def _same_tour(a, b) -> bool:
    """Whether two orders spell the same cyclic tour (either direction, any rotation)."""
    return np.array_equal(canonical(a), canonical(b))


def solve_tsp(D, *, method: str = "auto", time_limit: float | None = None, seed: int = 0):
    """Shortest closed tour through all nodes of ``D``, from and back to the depot 0.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric, finite, non-negative distances (the diagonal is ignored). Node 0 is
        the depot.
    method : {"auto", "gurobi", "highs", "heuristic"}
        ``gurobi``: DFJ with lazy subtour cuts (thesis §4.1.3); ``highs``: licence-free
        exact branch and cut; ``heuristic``: fast_tsp (or the built-in local search)
        certified by the Held–Karp bound; ``auto``: gurobi when its licence takes the
        model, else highs, within the time budget, and the heuristic tour with its
        bound when that runs out. When gurobi cannot run, ``method="gurobi"`` returns
        the heuristic tour and says why in ``status``; it does not raise.
    time_limit : float, optional
        Wall-clock budget in seconds for the whole call (approximate: an engine is
        stopped at its own clock). None means ``DEFAULT_AUTO_BUDGET`` for ``auto``,
        no limit for ``gurobi``/``highs`` and :func:`default_budget` for ``heuristic``.
    seed : int
        Seeds the heuristic and Gurobi.

    Returns
    -------
    TspResult

    Raises
    ------
    TspInputError
        If ``D`` is malformed or ``method`` unknown.

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[0, 0], [3, 0], [3, 4], [0, 4], [1, 2]], dtype=float)
    >>> D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    >>> r = solve_tsp(D)
    >>> int(r.order[0]), r.optimal, r.gap
    (0, True, 0.0)
    """
    t0 = time.perf_counter()
    if method not in METHODS:
        raise TspInputError(f"method: unknown TSP method {method!r}, expected one of {METHODS}")
    if time_limit is not None and not (time_limit >= 0):
        raise TspInputError(f"time_limit: must be >= 0 seconds, got {time_limit}")
    A = validate_matrix(D)
    n = A.shape[0]
    if n <= 3:
        order = np.arange(n, dtype=np.int64)
        return _result(A, order, tour_cost(A, order), True, "trivial", "optimal (n <= 3)", t0)

    budget = DEFAULT_AUTO_BUDGET if (time_limit is None and method == "auto") else time_limit
    deadline = math.inf if budget is None else t0 + float(budget)

    h_budget = default_budget(n)
    if method == "heuristic" and time_limit is not None:
        h_budget = 0.8 * float(time_limit)
    elif budget is not None:
        h_budget = min(h_budget, 0.2 * float(budget))
    order, engine = heuristic_tour(A, time_limit=h_budget, seed=seed)
    cost = tour_cost(A, order)
    left = deadline - time.perf_counter()
    bnd = held_karp_bound(
        A, upper_bound=cost, time_limit=max(left, 0.05) if budget is not None else None
    )
    lb = bnd.value
    if cost - lb <= OPT_TOL * max(cost, 1.0):
        return _result(A, order, lb, True, engine, "optimal (Held-Karp bound meets the tour)", t0)
    heur_status = f"heuristic {engine}, certified by the Held-Karp bound"
    if method == "heuristic":
        return _result(A, order, lb, False, engine, heur_status, t0)

    notes: list[str] = []
    if method in ("auto", "gurobi"):
        left = deadline - time.perf_counter()
        out = _gurobi.solve_gurobi(
            A,
            order,
            time_limit=None if budget is None else max(left, 0.0),
            lower_bound=lb,
            seed=seed,
        )
        if out.order is not None:
            solver = "gurobi" if not _same_tour(out.order, order) else engine
            return _result(A, out.order, out.lower_bound, out.optimal, solver, out.status, t0)
        notes.append(out.status)
        if method == "gurobi":
            return _result(A, order, lb, False, engine, "; ".join([*notes, heur_status]), t0)

    if not _highs.available():
        notes.append("highs unavailable: highspy not importable")
        return _result(A, order, lb, False, engine, "; ".join([*notes, heur_status]), t0)
    left = deadline - time.perf_counter()
    out = _highs.solve_highs(
        A, order, time_limit=None if budget is None else max(left, 0.0), lower_bound=lb
    )
    solver = "highs" if not _same_tour(out.order, order) else engine
    notes.append(f"highs: {out.status}")
    return _result(A, out.order, out.lower_bound, out.optimal, solver, "; ".join(notes), t0)
