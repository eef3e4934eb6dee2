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
so a stop at any limit still returns the best tour with a certified bound.

All limits are counts (separation rounds, MIP rounds, branch-and-bound nodes per round)
and HiGHS runs on one thread, so the result is reproducible; a wall-clock deadline is
only watched when the caller gives one (``TspResult.stopped_by_clock`` then says so).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from dicpp._solvers.highs import new_highs
from dicpp.tsp._common import (
    OPT_TOL,
    Outcome,
    TspSettings,
    components,
    cycle_from_edges,
    edge_data,
    tour_cost,
)
from dicpp.tsp._kernels import stoer_wagner_cuts

logger = logging.getLogger(__name__)

#: Seconds a MIP must have run before its rounds are logged: the many small solves of a
#: campaign stay silent, a long proof (``method="exact"`` on hundreds of points) says how
#: far it is. The clock decides only what is logged, never what is computed.
_QUIET_SECONDS = 10.0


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


@dataclass
class _Search:
    """What the three steps of `solve_highs` share: the edges, the incumbent, the bound."""

    A: np.ndarray
    limits: TspSettings
    deadline: float | None
    iu: np.ndarray
    ju: np.ndarray
    colmap: np.ndarray
    cost: np.ndarray
    best: np.ndarray
    ub: float
    lb: float
    tol: float
    cert: float = math.inf
    target: float | None = None
    cap: float = math.inf
    lp: float = -math.inf
    known: set = field(default_factory=set)
    cuts: list = field(default_factory=list)
    clock: bool = False
    lp_iterations: int = 0
    mip_nodes: int = 0

    def count(self, h) -> None:
        """Add the work of the run ``h`` just made (unset counts are negative: none)."""
        info = h.getInfo()
        self.lp_iterations += max(int(info.simplex_iteration_count), 0)
        self.mip_nodes += max(int(info.mip_node_count), 0)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def closed(self) -> bool:
        """The bound meets the incumbent: the incumbent is optimal."""
        return self.ub - self.lb <= self.tol

    @property
    def certified(self) -> bool:
        """The bound reaches the caller's target (``target_gap``): no need to go on."""
        return self.lb >= self.cert

    def raise_bound(self, value: float) -> None:
        """Take a relaxation's bound; `cap` limits what a model over fewer edges proves."""
        self.lb = max(self.lb, min(value, self.cap))

    def arm_clock(self, h) -> bool:
        """Hand the time left to HiGHS; False when the deadline has passed."""
        if self.deadline is None:
            return True
        left = self.deadline - time.perf_counter()
        if left <= 0:
            self.clock = True
            return False
        h.setOptionValue("time_limit", float(left))
        return True

    def done(self, status: str, optimal: bool = False) -> Outcome:
        if self.clock:
            status += " (stopped by the clock)"
        lb = self.ub if optimal else min(self.lb, self.ub)
        return Outcome(self.best, lb, optimal, status, self.clock, self.lp_iterations,
                       self.mip_nodes)


def solve_highs(
    A: np.ndarray,
    start: np.ndarray,
    *,
    settings: TspSettings | None = None,
    deadline: float | None = None,
    lower_bound: float = 0.0,
    mip: bool = True,
    target_gap: float | None = None,
) -> Outcome:
    """Solve the TSP on the validated matrix ``A`` (n >= 4) from the start tour ``start``.

    ``settings`` gives the limits (``lp_rounds``, ``mip_rounds``, ``mip_max_nodes``);
    ``deadline`` is an optional ``time.perf_counter()`` value; ``mip=False`` stops after
    the subtour LP (its bound). With ``target_gap`` (e.g. 0.01) the search stops as soon
    as the bound certifies the start tour within that gap, and the MIP is built over
    the edges that can matter for that certificate only (`_reduced_cost_fixing`).
    Returns the best tour found with a valid lower bound; ``optimal`` when proven.
    """
    n = A.shape[0]
    iu, ju, colmap = edge_data(n)
    best = np.asarray(start, dtype=np.int64)
    ub = tour_cost(A, best)
    s = _Search(
        A=A, limits=settings if settings is not None else TspSettings(), deadline=deadline,
        iu=iu, ju=ju, colmap=colmap, cost=A[iu, ju].copy(), best=best, ub=ub,
        lb=float(lower_bound), tol=OPT_TOL * max(abs(ub), 1.0),
        cert=math.inf if target_gap is None else ub / (1.0 + target_gap), target=target_gap,
    )
    if s.closed:
        return s.done("optimal (start tour meets the bound)", True)
    if s.certified:
        return s.done(f"bound within the target gap {target_gap:.2%} before any model")
    h, x, stopped = _subtour_lp(s)
    if stopped is not None:
        return stopped
    if s.closed:
        return s.done("optimal (subtour LP bound meets the start tour)", True)
    cyc = cycle_from_edges(n, iu, ju, x)
    if cyc is not None and np.all(np.abs(x - np.rint(x)) < 1e-6):
        s.best, s.ub = cyc, tour_cost(A, cyc)
        return s.done("optimal (subtour LP is integral)", True)
    if not mip:
        return s.done("subtour LP bound (MIP skipped: settings.large_mip_rounds = 0)")
    if s.certified:
        return s.done(f"subtour LP bound within the target gap {target_gap:.2%}")
    return _mip_rounds(s, *_reduced_cost_fixing(s, np.asarray(h.getSolution().col_dual)))


def _subtour_lp(s: _Search):
    """Step 1: the subtour LP over all edges, SECs added until none is violated.

    Returns the solved model, its solution and None, or an `Outcome` as the third
    item when the LP had to stop.
    """
    import highspy

    h = new_highs()
    _load_model(h, s.cost, np.zeros(s.cost.size), np.ones(s.cost.size), s.iu, s.ju, s.n,
                integer=False)
    for _ in range(s.limits.lp_rounds):
        if not s.arm_clock(h):
            return h, None, s.done("time limit in the subtour LP")
        h.run()
        s.count(h)
        st = h.getModelStatus()
        if st == highspy.HighsModelStatus.kTimeLimit:
            s.clock = True
            return h, None, s.done("time limit in the subtour LP")
        if st != highspy.HighsModelStatus.kOptimal:
            return h, None, s.done(f"subtour LP stopped: {h.modelStatusToString(st)}")
        x = np.asarray(h.getSolution().col_value)
        s.lp = h.getInfo().objective_function_value
        s.lb = max(s.lb, s.lp)
        new = _separate(s.n, s.iu, s.ju, x, s.known)
        if not new:
            return h, x, None
        s.cuts.extend(new)
        _add_cuts(h, new, s.colmap)
    return h, None, s.done(f"subtour LP bound after {s.limits.lp_rounds} rounds "
                           "(settings.lp_rounds)")


def _reduced_cost_fixing(s: _Search, rc: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Step 2: the edges that can still be in a tour cheaper than the incumbent.

    Returns the kept edge indices, which of them are fixed to 1, and the map from a
    node pair to its column in the reduced model (-1 where dropped).
    """
    # Reduced costs bound tours against the LP's own optimum (not a bound from elsewhere);
    # the margin absorbs the LP's tolerances.
    margin = 1e-6 * max(abs(s.ub), 1.0)
    slack = s.ub - s.lp + margin
    one = rc < -slack
    if math.isfinite(s.cert):
        # A certificate needs less than optimality: every tour over a dropped edge costs
        # at least lp + rc, so dropping the edges above cert - lp leaves a model whose
        # bound is valid up to `cap` (and far fewer columns to cut and branch on).
        slack = min(slack, s.cert - s.lp + margin)
        s.cap = s.lp + slack - margin
    keep = rc <= slack
    keep[s.colmap[s.best, np.roll(s.best, -1)]] = True
    one &= keep
    kept = np.flatnonzero(keep)
    sub_map = np.full((s.n, s.n), -1, dtype=np.int64)
    sub_map[s.iu[kept], s.ju[kept]] = np.arange(kept.size)
    sub_map[s.ju[kept], s.iu[kept]] = np.arange(kept.size)
    return kept, one[kept], sub_map


def _mip_rounds(s: _Search, kept: np.ndarray, fixed: np.ndarray, sub_map: np.ndarray) -> Outcome:
    """Step 3: the MIP over the kept edges, re-solved with the SECs each round finds."""
    import highspy

    kiu, kju = s.iu[kept], s.ju[kept]
    h = new_highs()
    _load_model(h, s.cost[kept], fixed.astype(float), np.ones(kept.size), kiu, kju, s.n,
                integer=True)
    _add_cuts(h, s.cuts, sub_map)
    # With a target, HiGHS may stop once its dual bound certifies it (its gap is
    # relative to the incumbent, ours to the bound: g = t / (1 + t), a hair under).
    target = 1.0 - s.cert / s.ub if math.isfinite(s.cert) else 0.0
    h.setOptionValue("mip_rel_gap", max(OPT_TOL, 0.999 * target))
    h.setOptionValue("mip_abs_gap", s.tol)
    h.setOptionValue("mip_improving_solution_save", True)
    h.setOptionValue("mip_max_nodes", int(s.limits.mip_max_nodes))
    note = f"{kept.size}/{s.cost.size} edges kept by reduced-cost fixing"
    status = highspy.HighsModelStatus
    t_start = time.perf_counter()
    for rounds in range(1, s.limits.mip_rounds + 1):
        if time.perf_counter() - t_start > _QUIET_SECONDS:
            logger.info("TSP of %d nodes: MIP round %d of at most %d, tour %.4f, bound %.4f "
                        "(gap %.3f %%)", s.n, rounds, s.limits.mip_rounds, s.ub, s.lb,
                        100.0 * (s.ub - s.lb) / max(s.ub, 1e-12))
        if not s.arm_clock(h):
            return s.done(f"time limit in the MIP ({note}, {rounds - 1} rounds)")
        start_x = np.zeros(kept.size)
        start_x[sub_map[s.best, np.roll(s.best, -1)]] = 1.0
        h.setSolution(kept.size, np.arange(kept.size, dtype=np.int32), start_x)
        h.run()
        s.count(h)
        st = h.getModelStatus()
        new = _absorb_solutions(s, h, kiu, kju)
        if s.target is not None:  # a shorter tour needs a lower bound for the same gap
            s.cert = min(s.cert, s.ub / (1.0 + s.target))
        dual = h.getInfo().mip_dual_bound
        if st == status.kOptimal:
            s.raise_bound(min(h.getInfo().objective_function_value, dual))
        elif math.isfinite(dual):
            s.raise_bound(dual)
        if s.closed:
            return s.done(f"optimal ({note}, {rounds} MIP rounds)", True)
        if s.certified:
            return s.done(f"bound within the target gap ({note}, {rounds} MIP rounds)")
        if st == status.kTimeLimit:
            s.clock = True
            return s.done(f"time limit in the MIP ({note}, {rounds} rounds)")
        node_limit = st in (status.kSolutionLimit, status.kIterationLimit)
        if st != status.kOptimal and not node_limit:
            return s.done(f"MIP stopped: {h.modelStatusToString(st)} ({note}, {rounds} rounds)")
        if not new:
            if node_limit:
                return s.done(f"MIP node limit (settings.mip_max_nodes = "
                              f"{s.limits.mip_max_nodes}; {note}, {rounds} rounds)")
            # Optimal for the relaxation yet neither a tour nor a new cut: numerical trouble.
            return s.done(f"MIP made no progress ({note}, {rounds} rounds)")
        s.cuts.extend(new)
        _add_cuts(h, new, sub_map)
    return s.done(f"MIP round limit (settings.mip_rounds = {s.limits.mip_rounds}; {note})")


def _absorb_solutions(s: _Search, h, kiu: np.ndarray, kju: np.ndarray) -> list[np.ndarray]:
    """Take every MIP solution of a round: tours improve the incumbent, the rest give SECs."""
    sols = [np.asarray(x.col_value) for x in h.getSavedMipSolutions()]
    if h.getInfo().primal_solution_status == 2:  # feasible
        sols.append(np.asarray(h.getSolution().col_value))
    new: list[np.ndarray] = []
    for xs in sols:
        cyc = cycle_from_edges(s.n, kiu, kju, xs)
        if cyc is not None:
            c = tour_cost(s.A, cyc)
            if c < s.ub - 1e-12 * max(abs(s.ub), 1.0):
                s.best, s.ub = cyc, c
        else:
            new.extend(_separate(s.n, kiu, kju, np.rint(xs), s.known))
    return new
