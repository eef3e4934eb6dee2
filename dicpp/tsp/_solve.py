"""``solve_tsp``: one entry point over the exact, heuristic and bounding engines."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from dicpp._solvers.highs import available as highs_available
from dicpp._validators import check_int
from dicpp.tsp import _gurobi, _highs
from dicpp.tsp._common import (
    OPT_TOL,
    TspInputError,
    TspMethod,
    TspResult,
    TspSettings,
    canonical,
    default_iterations,
    tour_cost,
    validate_matrix,
)
from dicpp.tsp.bound import held_karp_bound
from dicpp.tsp.heuristic import heuristic_tour, start_tour

METHODS = tuple(TspMethod)

#: Share of the ILS kicks run before the Held–Karp bound is computed from their tour;
#: the remaining kicks stop early if the tour meets the bound.
_FIRST_SHARE = 0.25

_CLOCK = "stopped by the clock (time_limit): not reproducible"


def _work(moves: int = 0, *outs) -> dict[str, int]:
    """`TspResult.work`: the ILS kicks and the exact engines' (``outs``) LP and MIP work."""
    return {"moves": int(moves), "lp_iterations": sum(int(o.lp_iterations) for o in outs),
            "mip_nodes": sum(int(o.mip_nodes) for o in outs)}  # fmt: skip


def _result(A, order, lb, optimal, solver, status, t0, clock=False, work=None) -> TspResult:
    order = canonical(order) if len(order) else np.asarray(order, dtype=np.int64)
    cost = tour_cost(A, order)
    tol = OPT_TOL * max(abs(cost), 1.0)
    lb = min(float(lb), cost)
    if optimal or cost - lb <= tol:
        optimal, lb, gap = True, cost, 0.0
    else:
        gap = (cost - lb) / lb if lb > 0 else math.inf
    if clock and _CLOCK not in status:
        status = f"{status}; {_CLOCK}"
    return TspResult(
        order=np.asarray(order, dtype=np.int64),
        cost=cost,
        lower_bound=lb,
        gap=gap,
        optimal=bool(optimal),
        solver=solver,
        status=status,
        seconds=time.perf_counter() - t0,
        stopped_by_clock=bool(clock),
        work=work if work is not None else _work(),
    )


def _same_tour(a, b) -> bool:
    """Whether two orders spell the same cyclic tour (either direction, any rotation)."""
    return np.array_equal(canonical(a), canonical(b))


def _check_args(method, time_limit, settings) -> TspSettings:
    if method not in METHODS:
        listed = ", ".join(m.value for m in METHODS)
        raise TspInputError(f"method: unknown TSP method {method!r}, expected one of {listed}")
    if time_limit is not None and not (time_limit >= 0):
        raise TspInputError(f"time_limit: must be >= 0 seconds or None, got {time_limit}")
    if settings is None:
        return TspSettings()
    if not isinstance(settings, TspSettings):
        raise TspInputError(f"settings: expected a TspSettings, got {type(settings).__name__}")
    return settings


def solve_tsp(
    D,
    *,
    method: str = "local",
    time_limit: float | None = None,
    seed: int = 0,
    settings: TspSettings | None = None,
    start=None,
) -> TspResult:
    """Shortest closed tour through all nodes of ``D``, from and back to the depot 0.

    Without ``time_limit`` the result is a pure function of ``(D, method, settings,
    seed, start)``: every limit is a count (kicks, subgradient steps, LP and MIP rounds,
    branch-and-bound nodes, Gurobi work units) and the engines run on one thread.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric, finite, non-negative distances (the diagonal is ignored). Node 0 is
        the depot.
    method : {"local", "certified", "gurobi", "highs", "heuristic", "exact"}
        ``local`` (default): the deterministic iterated local search
        (``settings.local_kicks_per_node`` kicks a node) with its Held–Karp bound, the
        gap whatever it is, and an exact engine only where that is cheap:
        when the bound does not meet the tour and ``n <= settings.local_exact_n`` (63,
        the largest model Gurobi's pip licence takes), Gurobi, else all HiGHS MIP
        rounds, goes on from the tour. ``heuristic``: the local search and its bound,
        never an exact engine. ``certified``: exact under work limits, gurobi when its
        licence takes the model, else highs (all MIP rounds up to
        ``settings.exact_max_n`` nodes, above it ``settings.large_mip_rounds`` for a
        bound that certifies the tour within ``settings.large_target_gap``: 1 %),
        starting from the heuristic tour; above ``settings.lp_max_n`` nodes no HiGHS
        model is built and the Held–Karp bound stands. ``gurobi``: DFJ with lazy subtour
        cuts (thesis §4.1.3); when gurobi cannot run it returns the heuristic tour and
        says why in ``status``, it does not raise. ``highs``: licence-free exact branch
        and cut. ``exact``: Gurobi where its licence takes the model, and HiGHS at
        every size Gurobi did not prove, with the generous ``settings.exact_mip_rounds``
        and ``exact_mip_max_nodes`` (the regime of the thesis, which solved every TSP to
        optimality), HiGHS until its bound is within ``settings.exact_rel_gap`` of the
        tour (Gurobi's default ``MIPGap``); it is still bounded by counts, ``optimal`` says
        whether the proof went to the end and ``gap`` how close it came.
    time_limit : float, optional
        Wall-clock safety net in seconds for the whole call (approximate: engines check
        it between steps). None (default): no clock at all. When it fires, the answer
        is still a valid tour with a valid bound, and ``TspResult.stopped_by_clock``
        and ``status`` say so.
    seed : int
        Seeds the kicks of the local search (and Gurobi).
    settings : TspSettings, optional
        Work limits; None means ``TspSettings()``.
    start : sequence of int, optional
        A tour to start from (e.g. a merged tour); the result is never longer.

    Returns
    -------
    TspResult

    Raises
    ------
    TspInputError
        If ``D``, ``method``, ``time_limit``, ``settings`` or ``start`` is malformed.

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[0, 0], [3, 0], [3, 4], [0, 4], [1, 2]], dtype=float)
    >>> D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    >>> r = solve_tsp(D)
    >>> int(r.order[0]), r.optimal, r.gap, r.stopped_by_clock
    (0, True, 0.0, False)
    """
    t0 = time.perf_counter()
    s = _check_args(method, time_limit, settings)
    seed = check_int(seed, -(2**63), "seed", TspInputError)
    A = validate_matrix(D)
    n = A.shape[0]
    first = start_tour(A, start)
    if n <= 3:
        order = np.arange(n, dtype=np.int64)
        return _result(A, order, tour_cost(A, order), True, "trivial", "optimal (n <= 3)", t0)
    deadline = None if time_limit is None else t0 + float(time_limit)
    heur, lb = _heuristic_and_bound(A, first, s, seed, deadline, method)
    order, engine, clock = heur.order, heur.engine, heur.stopped_by_clock
    kicks = f"{heur.kicks} kicks" if engine == "ils" else engine
    work = _work(heur.kicks)
    if heur.cost - lb <= OPT_TOL * max(heur.cost, 1.0):
        status = f"optimal (Held-Karp bound meets the {engine} tour, {kicks})"
        return _result(A, order, lb, True, engine, status, t0, clock, work)
    heur_status = f"heuristic {engine} ({kicks}), certified by the Held-Karp bound"
    if method == "heuristic":
        return _result(A, order, lb, False, engine, heur_status, t0, clock, work)
    if method == "local" and n > s.local_exact_n:
        status = f"{heur_status}; exact skipped: n = {n} > settings.local_exact_n = " \
                 f"{s.local_exact_n}"
        return _result(A, order, lb, False, engine, status, t0, clock, work)
    return _exact(A, order, lb, engine, heur_status, method, s, seed, deadline, clock, t0,
                  heur.kicks)


def _kicks(n: int, s: TspSettings, method: str) -> int:
    """The ILS kicks of one solve: ``settings.iterations``, else the method's default."""
    if s.iterations is not None:
        return s.iterations
    if method == TspMethod.local:
        return max(5000, s.local_kicks_per_node * n)
    return default_iterations(n)


def _heuristic_and_bound(A, first, s: TspSettings, seed: int, deadline, method: str):
    """The heuristic tour and the Held–Karp bound, the bound computed from the tour of
    the first kicks so that the rest can stop as soon as the tour meets it."""
    left = (lambda: None) if deadline is None else (lambda: max(deadline - time.perf_counter(), 0))
    iters = _kicks(A.shape[0], s, method)
    head = dataclasses.replace(s, iterations=int(math.ceil(_FIRST_SHARE * iters)))
    h1 = heuristic_tour(A, seed=seed, settings=head, start=first, time_limit=left())
    lb = held_karp_bound(A, upper_bound=h1.cost, max_iter=s.bound_iterations).value
    rest = dataclasses.replace(s, iterations=iters - head.iterations)
    if rest.iterations == 0 or h1.stopped_by_clock or s.heuristic != "ils":
        return h1, lb
    # A second run from the first's tour, on a stream seeded differently (seed + 1
    # would collide with the next seed's first run).
    h2 = heuristic_tour(A, seed=seed ^ 0x5DEECE66D, settings=rest, start=h1.order,
                        target=lb * (1 + OPT_TOL), time_limit=left())
    return dataclasses.replace(h2, kicks=h1.kicks + h2.kicks), lb


def _exact(A, order, lb, engine, heur_status, method, s, seed, deadline, clock, t0, kicks=0):
    """The exact stage of ``solve_tsp`` (gurobi, then highs), from the heuristic tour."""
    n = A.shape[0]
    notes: list[str] = []
    ran: list = []  # the engines' outcomes, for the work counts
    if method in ("local", "certified", "gurobi", "exact"):
        out = _gurobi.solve_gurobi(A, order, settings=s, deadline=deadline, lower_bound=lb,
                                   seed=seed)
        ran.append(out)
        if out.order is not None and method == "exact" and not out.optimal:
            # the exact regime wants the proof: HiGHS goes on from Gurobi's tour and bound
            order, lb = out.order, max(lb, out.lower_bound)
        elif out.order is not None:
            solver = "gurobi" if not _same_tour(out.order, order) else engine
            return _result(A, out.order, out.lower_bound, out.optimal, solver, out.status, t0,
                           clock or out.stopped_by_clock, _work(kicks, *ran))
        notes.append(out.status)
        if method == "gurobi":
            return _result(A, order, lb, False, engine, "; ".join([*notes, heur_status]), t0,
                           clock, _work(kicks, *ran))
    if not highs_available():
        notes.append("highs unavailable: highspy not importable")
        return _result(A, order, lb, False, engine, "; ".join([*notes, heur_status]), t0, clock,
                       _work(kicks, *ran))
    if method == "certified" and n > s.lp_max_n:
        notes.append(f"highs skipped: n = {n} > settings.lp_max_n = {s.lp_max_n}")
        return _result(A, order, lb, False, engine, "; ".join([*notes, heur_status]), t0, clock,
                       _work(kicks, *ran))
    target = None
    if method == "exact":
        s = dataclasses.replace(s, mip_rounds=s.exact_mip_rounds,
                                mip_max_nodes=s.exact_mip_max_nodes)
        mip = True
        target = s.exact_rel_gap or None
    elif method == "certified" and n > s.exact_max_n:
        s = dataclasses.replace(s, mip_rounds=max(s.large_mip_rounds, 1))
        mip = s.large_mip_rounds > 0
        target = s.large_target_gap or None
    else:
        mip = True
    out = _highs.solve_highs(A, order, settings=s, deadline=deadline, lower_bound=lb, mip=mip,
                             target_gap=target)
    ran.append(out)
    solver = "highs" if not _same_tour(out.order, order) else engine
    notes.append(f"highs: {out.status}")
    return _result(A, out.order, out.lower_bound, out.optimal, solver, "; ".join(notes), t0,
                   clock or out.stopped_by_clock, _work(kicks, *ran))
