"""Licence-free exact TSP with HiGHS: subtour LP, reduced-cost fixing, MIP with row generation.

1. Subtour LP over all edges: degree rows, subtour elimination constraints (SECs)
   separated exactly (support-graph components, then Stoer–Wagner minimum cuts; every
   phase cut below 2 becomes a SEC).
2. Reduced-cost fixing against the start tour (upper bound UB): an edge whose reduced
   cost exceeds UB - LB cannot be in any tour cheaper than UB, so it is dropped; one
   with reduced cost below -(UB - LB) is fixed to 1.
3. MIP over the remaining edges with every SEC found so far and the tour as start.
   highspy 1.16 never calls lazy-constraint callbacks, so the MIP is re-solved after
   adding the SECs of every improving solution HiGHS saved (row generation).

Every relaxation's optimum (and the MIP dual bound) is a valid lower bound on the TSP,
so a time limit still returns the best tour with a certified bound.
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

from dicpp.tsp._common import (
    OPT_TOL,
    Outcome,
    components,
    cycle_from_edges,
    edge_data,
    tour_cost,
)
from dicpp.tsp._kernels import stoer_wagner_cuts

_banner_silenced = False


def available() -> bool:
    """True when highspy can be imported."""
    try:
        import highspy  # noqa: F401
    except ImportError:
        return False
    return True


def _new_highs():
    """A silent ``highspy.Highs``.

    HiGHS prints a copyright banner from C on the first construction in a process,
    before any option can be set; the library must not print, so stdout's file
    descriptor is pointed at /dev/null for that one construction.
    """
    global _banner_silenced
    import highspy

    if _banner_silenced:
        h = highspy.Highs()
    else:
        sys.stdout.flush()
        saved = os.dup(1)
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 1)
            h = highspy.Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(devnull)
        _banner_silenced = True
    h.setOptionValue("output_flag", False)
    return h


def _sec_rows(cuts, colmap):
    """CSR pieces of ``sum(x_e, e inside S) <= |S| - 1`` for each S in ``cuts``."""
    starts, index, upper = [], [], []
    nnz = 0
    for S in cuts:
        sub = colmap[np.ix_(S, S)]
        cols = sub[np.triu_indices(len(S), 1)]
        cols = cols[cols >= 0]
        starts.append(nnz)
        index.append(cols)
        nnz += cols.size
        upper.append(len(S) - 1.0)
    idx = np.concatenate(index).astype(np.int32) if index else np.zeros(0, np.int32)
    return (
        np.array(starts, dtype=np.int32),
        idx,
        np.array(upper, dtype=np.float64),
    )


def _add_cuts(h, cuts, colmap):
    if not cuts:
        return
    starts, idx, upper = _sec_rows(cuts, colmap)
    lower = np.full(len(cuts), -math.inf)
    h.addRows(len(cuts), lower, upper, idx.size, starts, idx, np.ones(idx.size))


def _small_side(S: np.ndarray, n: int) -> np.ndarray:
    """The SEC of S and of its complement are equivalent under the degree rows;
    the smaller side has fewer nonzeros."""
    if len(S) <= n // 2:
        return np.sort(S)
    mask = np.ones(n, dtype=bool)
    mask[S] = False
    return np.flatnonzero(mask)


def _separate(n, iu, ju, x, known: set) -> list[np.ndarray]:
    """Violated SECs of the (fractional) point ``x``, exact: none returned means none exist."""
    comps = components(n, iu, ju, x)
    cand: list[np.ndarray] = []
    if len(comps) > 1:
        cand = list(comps)
    else:
        W = np.zeros((n, n))
        W[iu, ju] = x
        W[ju, iu] = x
        _, _, masks, _, count = stoer_wagner_cuts(W, 2.0 - 1e-6)
        cand = [np.flatnonzero(masks[k]) for k in range(count)]
    out = []
    for S in cand:
        if len(S) < 2 or len(S) > n - 2:
            continue
        T = _small_side(S, n)
        key = T.tobytes()
        if key not in known:
            known.add(key)
            out.append(T)
    return out


def _load_model(h, cost, lower, upper, iu, ju, n, integer: bool):
    import highspy

    m = cost.size
    lp = highspy.HighsLp()
    lp.num_col_ = m
    lp.num_row_ = n
    lp.col_cost_ = cost
    lp.col_lower_ = lower
    lp.col_upper_ = upper
    lp.row_lower_ = np.full(n, 2.0)
    lp.row_upper_ = np.full(n, 2.0)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.arange(0, 2 * m + 1, 2, dtype=np.int32)
    lp.a_matrix_.index_ = np.stack([iu, ju], axis=1).ravel().astype(np.int32)
    lp.a_matrix_.value_ = np.ones(2 * m)
    if integer:
        lp.integrality_ = [highspy.HighsVarType.kInteger] * m
    h.passModel(lp)


def solve_highs(
    A: np.ndarray, start: np.ndarray, *, time_limit: float | None = None, lower_bound: float = 0.0
) -> Outcome:
    """Solve the TSP on the validated matrix ``A`` (n >= 4) from the start tour ``start``.

    Returns the best tour found with a valid lower bound; ``optimal`` when proven.
    """
    import highspy

    t0 = time.perf_counter()
    deadline = math.inf if time_limit is None else t0 + float(time_limit)
    n = A.shape[0]
    iu, ju, colmap = edge_data(n)
    cost = A[iu, ju].copy()
    best = np.asarray(start, dtype=np.int64)
    ub = tour_cost(A, best)
    lb = float(lower_bound)
    tol = OPT_TOL * max(abs(ub), 1.0)
    known: set = set()
    cuts: list[np.ndarray] = []

    def done(status: str, optimal: bool = False) -> Outcome:
        return Outcome(best, ub if optimal else min(lb, ub), optimal, status)

    if ub - lb <= tol:
        return done("optimal (start tour meets the bound)", True)

    # 1. Subtour LP.
    h = _new_highs()
    _load_model(h, cost, np.zeros(cost.size), np.ones(cost.size), iu, ju, n, integer=False)
    while True:
        left = deadline - time.perf_counter()
        if left <= 0:
            return done("time limit in the subtour LP")
        h.setOptionValue("time_limit", float(min(left, 1e7)))
        h.run()
        st = h.getModelStatus()
        if st == highspy.HighsModelStatus.kTimeLimit:
            return done("time limit in the subtour LP")
        if st != highspy.HighsModelStatus.kOptimal:
            return done(f"subtour LP stopped: {h.modelStatusToString(st)}")
        x = np.asarray(h.getSolution().col_value)
        lb = max(lb, h.getInfo().objective_function_value)
        new = _separate(n, iu, ju, x, known)
        if not new:
            break
        cuts.extend(new)
        _add_cuts(h, new, colmap)
    if ub - lb <= tol:
        return done("optimal (subtour LP bound meets the start tour)", True)
    cyc = cycle_from_edges(n, iu, ju, x)
    if cyc is not None and np.all(np.abs(x - np.rint(x)) < 1e-6):
        best, ub = cyc, tour_cost(A, cyc)
        return done("optimal (subtour LP is integral)", True)

    # 2. Reduced-cost fixing against the start tour.
    rc = np.asarray(h.getSolution().col_dual)
    slack = ub - lb + 1e-6 * max(abs(ub), 1.0)
    keep = rc <= slack
    tour_edges = colmap[best, np.roll(best, -1)]
    keep[tour_edges] = True
    one = (rc < -slack) & keep
    kept = np.flatnonzero(keep)
    sub_map = np.full((n, n), -1, dtype=np.int64)
    sub_map[iu[kept], ju[kept]] = np.arange(kept.size)
    sub_map[ju[kept], iu[kept]] = np.arange(kept.size)
    kiu, kju = iu[kept], ju[kept]

    # 3. MIP with row generation.
    h = _new_highs()
    _load_model(
        h, cost[kept], one[kept].astype(float), np.ones(kept.size), kiu, kju, n, integer=True
    )
    _add_cuts(h, cuts, sub_map)
    h.setOptionValue("mip_rel_gap", OPT_TOL)
    h.setOptionValue("mip_abs_gap", tol)
    h.setOptionValue("mip_improving_solution_save", True)
    note = f"{kept.size}/{cost.size} edges kept by reduced-cost fixing"
    rounds = 0
    while True:
        left = deadline - time.perf_counter()
        if left <= 0:
            return done(f"time limit in the MIP ({note}, {rounds} rounds)")
        rounds += 1
        h.setOptionValue("time_limit", float(min(left, 1e7)))
        start_x = np.zeros(kept.size)
        start_x[sub_map[best, np.roll(best, -1)]] = 1.0
        h.setSolution(kept.size, np.arange(kept.size, dtype=np.int32), start_x)
        h.run()
        st = h.getModelStatus()
        sols = [np.asarray(s.col_value) for s in h.getSavedMipSolutions()]
        if h.getInfo().primal_solution_status == 2:  # feasible
            sols.append(np.asarray(h.getSolution().col_value))
        new: list[np.ndarray] = []
        for xs in sols:
            cyc = cycle_from_edges(n, kiu, kju, xs)
            if cyc is not None:
                c = tour_cost(A, cyc)
                if c < ub - 1e-12 * max(abs(ub), 1.0):
                    best, ub = cyc, c
            else:
                new.extend(_separate(n, kiu, kju, np.rint(xs), known))
        dual = h.getInfo().mip_dual_bound
        if st == highspy.HighsModelStatus.kOptimal:
            lb = max(lb, min(h.getInfo().objective_function_value, dual))
        elif math.isfinite(dual):
            lb = max(lb, dual)
        if ub - lb <= tol:
            return done(f"optimal ({note}, {rounds} MIP rounds)", True)
        if st == highspy.HighsModelStatus.kTimeLimit:
            return done(f"time limit in the MIP ({note}, {rounds} rounds)")
        if st != highspy.HighsModelStatus.kOptimal:
            return done(f"MIP stopped: {h.modelStatusToString(st)} ({note}, {rounds} rounds)")
        if not new:
            # Optimal for the relaxation yet neither a tour nor a new cut: numerical trouble.
            return done(f"MIP made no progress ({note}, {rounds} rounds)")
        cuts.extend(new)
        _add_cuts(h, new, sub_map)
