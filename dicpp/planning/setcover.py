"""Smaller set covers than the greedy's: local improvement and the exact integer programme.

The thesis's Art Gallery step is a greedy set cover (`dicpp.planning.artgallery`).
Two options beside it measure how far it is from the fewest covering points (the
public entry is `dicpp.planning.artgallery.set_cover`, which validates its input and
calls these on a canonical CSR matrix):

* `improve_cover` ("reduced"): the greedy cover, then every redundant point removed
  (latest choice first) and, while one exists, a 2-for-1 swap: two chosen points
  replaced by one candidate that covers everything only they covered.
* `solve_cover` ("exact"): minimise the number of chosen candidates subject to every
  coverable target being covered, as a 0/1 integer programme. Gurobi solves it where
  its licence takes the model (the pip wheel's licence refuses more than 2000
  variables or constraints; the refusal is detected and HiGHS takes over), HiGHS
  otherwise. Both run on one thread with a branch-and-bound *node* limit (a count,
  not a clock, so the answer repeats), start from the reduced cover and keep it when
  they find nothing smaller, so exact is never larger than reduced, which is never
  larger than greedy. The solver's proven lower bound (at least the LP relaxation's
  optimum, rounded up) comes back with the cover; ``optimal`` says it is met.

Before the solve the model is made smaller without changing its optimum: duplicate
targets and candidates go, as do candidates inside another candidate and targets
whose covers include all covers of another target (the containment checks only
while their cost, a sparse product, stays under `DOMINANCE_BUDGET`).

Examples
--------
>>> m = sp.csr_matrix(np.array([[1, 1, 1, 0, 0, 0], [0, 0, 0, 1, 1, 1], [1, 0, 0, 1, 0, 0],
...                             [0, 1, 0, 0, 1, 0], [0, 0, 1, 0, 0, 1]], bool))
>>> every = np.ones(6, bool), np.ones(5, bool)
>>> solve_cover(m, *every, [2, 3, 4], np.arange(5), node_limit=10, seed=0).chosen.tolist()
[0, 1]
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from dicpp._solvers.gurobi import GurobiModel, LicenceMemo, Refusal, Why
from dicpp._solvers.highs import new_highs
from dicpp.errors import CoverInputError

__all__ = [
    "DOMINANCE_BUDGET",
    "CoverSolve",
    "improve_cover",
    "lp_relaxation",
    "presolved_shape",
    "solve_cover",
]

#: Sum of squared set sizes above which the dominance checks are skipped (their sparse
#: product would cost more than the solve it saves).
DOMINANCE_BUDGET = 30_000_000

#: Smallest model size (the larger of candidates and targets) the licence refused.
LICENCE = LicenceMemo()


class CoverSolve:
    """What `exact_set_cover` found: the chosen rows, the bound, the solver's words.

    Attributes
    ----------
    chosen : ndarray of int64
        Chosen rows of the original matrix, ascending.
    bound : int
        Proven lower bound on the number of rows of any cover (<= ``len(chosen)``).
    optimal : bool
        ``bound == len(chosen)``.
    solver : str
        "gurobi", "highs", or "start" (the start cover kept, nothing to solve).
    status : str
        One line on how the solve ended (and why Gurobi was not used, if it was not).
    nodes : int
        Branch-and-bound nodes the solver explored.
    """

    __slots__ = ("chosen", "bound", "optimal", "solver", "status", "nodes")

    def __init__(self, chosen, bound, solver, status, nodes=0):
        self.chosen = np.sort(np.asarray(chosen, dtype=np.int64))
        self.bound = int(min(bound, self.chosen.size))
        self.optimal = self.bound >= self.chosen.size
        self.solver = solver
        self.status = status
        self.nodes = int(nodes)

    def __repr__(self) -> str:
        return (f"CoverSolve(size={self.chosen.size}, bound={self.bound}, "
                f"optimal={self.optimal}, solver={self.solver!r})")  # fmt: skip


def _problem(csr: sp.csr_matrix, tgt: np.ndarray, cand: np.ndarray):
    """Allowed candidates x coverable targets as a (vars x cons) CSR, with their indices."""
    rows = np.flatnonzero(cand)
    sub = csr[rows]
    seen = np.zeros(csr.shape[1], dtype=bool)
    seen[sub.indices] = True
    cols = np.flatnonzero(tgt & seen)
    B = sub[:, cols].tocsr()
    keep = np.diff(B.indptr) > 0
    return B[keep], rows[keep], cols


def _unique_rows(B: sp.csr_matrix, order: np.ndarray) -> np.ndarray:
    """Indices of the rows to keep: the first of each group of equal rows in ``order``."""
    seen: dict[bytes, int] = {}
    for r in order:
        key = B.indices[B.indptr[r] : B.indptr[r + 1]].tobytes()
        seen.setdefault(key, int(r))
    return np.sort(np.fromiter(seen.values(), dtype=np.int64, count=len(seen)))


def _inside(B: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray] | None:
    """Pairs (v, w) of distinct rows of ``B`` with row v inside row w; None when too costly.

    The rows are distinct, so w is then strictly larger and containment has no
    cycles: the largest row of every chain is in no pair as ``v``.
    """
    col = np.diff(B.tocsc().indptr).astype(np.int64)
    if int((col * col).sum()) > DOMINANCE_BUDGET:
        return None
    Bi = B.astype(np.int32)
    S = (Bi @ Bi.T).tocoo()
    size = np.diff(B.indptr)
    hit = (S.row != S.col) & (S.data == size[S.row])
    return S.row[hit], S.col[hit]


def _presolve(B: sp.csr_matrix, rows: np.ndarray, cols: np.ndarray, priority: np.ndarray):
    """A smaller (vars x cons) model with the same optimum, and its vars' and cons' indices.

    Equal candidates keep the one of smallest priority; a candidate inside another is
    never needed (swap it for the larger); of equal targets one suffices; a target
    whose covers include all covers of another target is covered whenever that one is.
    """
    for _ in range(4):
        shape = B.shape
        keep = _unique_rows(B, np.argsort(priority[rows], kind="stable"))
        B, rows = B[keep], rows[keep]
        pairs = _inside(B)
        if pairs is not None:
            drop = np.zeros(B.shape[0], dtype=bool)
            drop[pairs[0]] = True
            B, rows = B[~drop], rows[~drop]
        T = B.T.tocsr()
        keep = _unique_rows(T, np.arange(T.shape[0]))
        T, cols = T[keep], cols[keep]
        pairs = _inside(T)
        if pairs is not None:
            drop = np.zeros(T.shape[0], dtype=bool)
            drop[pairs[1]] = True  # f inside e: covering f covers e, so e goes
            T, cols = T[~drop], cols[~drop]
        B = T.T.tocsr()
        keep = np.diff(B.indptr) > 0
        B, rows = B[keep], rows[keep]
        if B.shape == shape:
            break
    return B, rows, cols


def _lift(B: sp.csr_matrix, rows: np.ndarray, cols: np.ndarray, csr, start) -> np.ndarray:
    """0/1 start vector of the presolved model from a cover ``start`` of the original."""
    x = np.zeros(B.shape[0])
    pos = {int(r): i for i, r in enumerate(rows)}
    colpos = np.full(csr.shape[1], -1, dtype=np.int64)
    colpos[cols] = np.arange(cols.size)
    BT = B.T.tocsr()
    for r in np.asarray(start, dtype=np.int64):
        if int(r) in pos:
            x[pos[int(r)]] = 1.0
            continue
        # A dropped candidate lies inside a kept one (over the kept targets): use that.
        own = colpos[csr.indices[csr.indptr[r] : csr.indptr[r + 1]]]
        own = own[own >= 0]
        if own.size == 0:
            continue
        hits = np.bincount(BT[own].indices, minlength=B.shape[0])
        x[int(np.flatnonzero(hits == own.size)[0])] = 1.0
    return x


def _check_start(start, n: int, name: str = "start") -> np.ndarray:
    a = np.asarray(start)
    if a.ndim != 1 or (a.size and (a.dtype.kind not in "iu" or a.min() < 0 or a.max() >= n)):
        raise CoverInputError(f"{name}: must be a 1-D array of row indices in 0 .. {n - 1}")
    return a.astype(np.int64)


def _highs_model(B: sp.csr_matrix, integer: bool):
    import highspy

    n, m = B.shape
    A = B.T.tocsc()  # cons x vars, stored by column (one column per candidate)
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n, m
    lp.col_cost_ = np.ones(n)
    lp.col_lower_, lp.col_upper_ = np.zeros(n), np.ones(n)
    lp.row_lower_, lp.row_upper_ = np.ones(m), np.full(m, highspy.kHighsInf)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = A.indptr.astype(np.int32)
    lp.a_matrix_.index_ = A.indices.astype(np.int32)
    lp.a_matrix_.value_ = np.ones(A.nnz)
    if integer:
        lp.integrality_ = [highspy.HighsVarType.kInteger] * n
    return lp


def _solve_highs(B, x0, node_limit: int, seed: int):
    """(x, dual bound, nodes, status words) of the 0/1 programme with HiGHS."""
    import highspy

    h = new_highs(seed)
    h.setOptionValue("mip_max_nodes", int(node_limit))
    h.passModel(_highs_model(B, integer=True))
    sol = highspy.HighsSolution()
    sol.col_value = x0
    h.setSolution(sol)
    h.run()
    status = h.getModelStatus()
    info = h.getInfo()
    x = np.asarray(h.getSolution().col_value) if info.primal_solution_status else x0
    words = "optimal" if status == highspy.HighsModelStatus.kOptimal else (
        f"node limit ({node_limit})" if info.mip_node_count >= node_limit
        else h.modelStatusToString(status))  # fmt: skip
    bound = info.mip_dual_bound if math.isfinite(info.mip_dual_bound) else 0.0
    return x, bound, int(info.mip_node_count), f"highs: {words}"


def _solve_gurobi(B, x0, node_limit: int, seed: int):
    """As `_solve_highs` with Gurobi, or None and the reason it could not run."""
    with GurobiModel("set_cover", size=max(B.shape), memo=LICENCE, seed=seed) as run:
        if run.model is not None:
            gp, model = run.gp, run.model
            x = model.addMVar(B.shape[0], vtype=gp.GRB.BINARY, obj=1.0)
            model.addMConstr(B.T.tocsr().astype(np.float64), x, ">", np.ones(B.shape[1]))
            model.Params.NodeLimit = float(node_limit)  # a count, not a clock: it repeats
            x.Start = x0
            model.optimize()
            if model.SolCount == 0:
                return None, f"gurobi: no solution (status {model.Status})"
            words = "optimal" if model.Status == gp.GRB.OPTIMAL else (
                f"node limit ({node_limit})" if model.Status == gp.GRB.NODE_LIMIT
                else f"status {model.Status}")  # fmt: skip
            bound = model.ObjBound if math.isfinite(model.ObjBound) else 0.0
            return (np.asarray(x.X), bound, int(model.NodeCount), f"gurobi: {words}"), ""
    return None, _refusal_words(run.refusal, B.shape)


def _refusal_words(refusal: Refusal, shape: tuple[int, int]) -> str:
    """Why Gurobi did not solve the cover, as `CoverSolve.status` says it."""
    if refusal.unavailable:
        return "gurobi unavailable"
    if refusal.why is Why.known_too_large:
        return "gurobi: model too large for its licence (known from an earlier try)"
    if refusal.why is Why.too_large:
        return f"gurobi: model of {shape[0]} x {shape[1]} too large for its licence"
    return f"gurobi unavailable: GurobiError {refusal.errno}"


def _owned(csr: sp.csr_matrix, tgt: np.ndarray, v: int) -> np.ndarray:
    own = csr.indices[csr.indptr[v] : csr.indptr[v + 1]]
    return own[tgt[own]]


def _drop_redundant(csr, tgt, chosen: list[int], count: np.ndarray) -> list[int]:
    """``chosen`` without its redundant rows, latest first (``count`` updated in place)."""
    keep = list(chosen)
    for v in reversed(chosen):
        own = _owned(csr, tgt, v)
        if own.size == 0 or count[own].min() >= 2:
            count[own] -= 1
            keep.remove(v)
    return keep


def _swap(csr, tgt, by_target, chosen, count, priority):
    """The first 2-for-1 swap of ``chosen`` as (i, j, c), or None when none exists.

    Pairs are tried in list order, (0, 1), (0, 2), ...; the new row c must cover every
    target only rows i and j cover, so it covers the first private target of each:
    only candidates of both those targets are tried, smallest priority first.
    """
    owns = [_owned(csr, tgt, v) for v in chosen]
    first = []
    for own in owns:
        private = own[count[own] == 1]
        first.append(int(private[0]) if private.size else -1)
    cands = [np.sort(by_target[e]) if e >= 0 else np.zeros(0, np.int64) for e in first]
    mark = np.zeros(csr.shape[1], dtype=np.int64)
    for i in range(len(chosen)):
        for j in range(i + 1, len(chosen)):
            both = np.intersect1d(cands[i], cands[j], assume_unique=True)
            if both.size == 0:
                continue
            mark[owns[i]] += 1
            mark[owns[j]] += 1
            need = np.union1d(owns[i], owns[j])
            need = need[count[need] == mark[need]]
            mark[owns[i]] = 0
            mark[owns[j]] = 0
            for c in both[np.argsort(priority[both], kind="stable")]:
                own_c = csr.indices[csr.indptr[c] : csr.indptr[c + 1]]
                if np.isin(need, own_c, assume_unique=True).all():
                    return i, j, int(c)
    return None


def improve_cover(csr: sp.csr_matrix, tgt: np.ndarray, cand: np.ndarray,
                  chosen, priority: np.ndarray) -> np.ndarray:  # fmt: skip
    """The cover ``chosen`` made smaller: redundant rows removed, then 2-for-1 swaps.

    ``csr`` is a canonical boolean (rows x targets) CSR matrix, ``tgt`` and ``cand``
    the target and candidate masks; ``chosen`` must cover every coverable target.
    Redundant rows go latest first; each 2-for-1 swap (`_swap`) is followed by a new
    redundancy pass, until no swap exists. Deterministic for a given ``priority``.

    Examples
    --------
    >>> m = sp.csr_matrix(np.array([[1, 1, 0, 0], [0, 0, 1, 1], [1, 0, 1, 0],
    ...                             [0, 1, 0, 1], [1, 1, 1, 1]], bool))
    >>> t, c = np.ones(4, bool), np.ones(5, bool)
    >>> improve_cover(m, t, c, [0, 1, 2], np.arange(5)).tolist()    # 0 and 1 -> 4
    [4]
    """
    chosen = [int(v) for v in chosen]
    count = np.zeros(csr.shape[1], dtype=np.int64)
    for v in chosen:
        count[_owned(csr, tgt, v)] += 1
    T = csr[np.flatnonzero(cand)].T.tocsr()
    rows = np.flatnonzero(cand)
    by_target = [rows[T.indices[T.indptr[e] : T.indptr[e + 1]]] for e in range(csr.shape[1])]
    chosen = _drop_redundant(csr, tgt, chosen, count)
    while (hit := _swap(csr, tgt, by_target, chosen, count, priority)) is not None:
        i, j, c = hit
        for v in (chosen[i], chosen[j]):
            count[_owned(csr, tgt, v)] -= 1
        chosen = [v for k, v in enumerate(chosen) if k not in (i, j)] + [c]
        count[_owned(csr, tgt, c)] += 1
        chosen = _drop_redundant(csr, tgt, chosen, count)
    return np.asarray(chosen, dtype=np.int64)


def _covers(csr: sp.csr_matrix, rows: np.ndarray, need: np.ndarray) -> bool:
    seen = np.zeros(csr.shape[1], dtype=bool)
    seen[csr[rows].indices] = True
    return bool(seen[need].all())


def solve_cover(csr: sp.csr_matrix, tgt: np.ndarray, cand: np.ndarray, start,
                priority: np.ndarray, *, node_limit: int, seed: int) -> CoverSolve:  # fmt: skip
    """The fewest allowed rows covering every coverable target, within ``node_limit`` nodes.

    ``start`` (a cover of every coverable target) is the solver's first incumbent and
    the answer when it finds nothing smaller. Gurobi is tried first where it is
    installed and its licence takes the model; HiGHS otherwise.

    Examples
    --------
    >>> m = sp.csr_matrix(np.array([[1, 1, 0, 0], [0, 0, 1, 1], [1, 0, 1, 0],
    ...                             [0, 1, 0, 1]], bool))
    >>> s = solve_cover(m, np.ones(4, bool), np.ones(4, bool), [0, 1, 2], np.arange(4),
    ...                 node_limit=100, seed=0)
    >>> len(s.chosen), s.bound, s.optimal
    (2, 2, True)
    """
    start = _check_start(start, csr.shape[0])
    B, rows, cols = _problem(csr, tgt, cand)
    if B.shape[1] == 0:
        return CoverSolve(np.zeros(0, np.int64), 0, "start", "nothing to cover")
    need = cols
    B, rows, cols = _presolve(B, rows, cols, priority)
    x0 = _lift(B, rows, cols, csr, start)
    out, why = _solve_gurobi(B, x0, node_limit, seed)
    solver = "gurobi"
    if out is None:
        out, solver = _solve_highs(B, x0, node_limit, seed), "highs"
    x, bound, nodes, words = out
    pick = rows[np.asarray(x) > 0.5]
    if pick.size >= start.size or not _covers(csr, pick, need):
        pick, solver = start, f"{solver} (start kept)"
    status = words if not why or solver.startswith("gurobi") else f"{words}; {why}"
    return CoverSolve(pick, math.ceil(bound - 1e-6), solver, status, nodes)


def lp_relaxation(csr: sp.csr_matrix, tgt: np.ndarray, cand: np.ndarray) -> float:
    """Optimum of the set cover's LP relaxation (a lower bound on any cover's size).

    Computed on the presolved model, whose LP optimum is the same: a dropped candidate's
    share can move to the candidate containing it, a dropped target's row is implied.

    Examples
    --------
    >>> m = sp.csr_matrix(np.array([[1, 1, 0], [0, 1, 1], [1, 0, 1]], bool))
    >>> lp_relaxation(m, np.ones(3, bool), np.ones(3, bool))     # each row at 1/2
    1.5
    """
    B, rows, cols = _problem(csr, tgt, cand)
    if B.shape[1] == 0:
        return 0.0
    B, _, _ = _presolve(B, rows, cols, np.arange(csr.shape[0]))
    h = new_highs()
    h.setOptionValue("mip_max_nodes", 1)
    h.passModel(_highs_model(B, integer=False))
    h.run()
    return float(h.getInfo().objective_function_value)


def presolved_shape(csr: sp.csr_matrix, tgt: np.ndarray, cand: np.ndarray) -> tuple[int, int]:
    """(variables, constraints) of the integer programme `solve_cover` would hand a solver.

    >>> m = sp.csr_matrix(np.array([[1, 1, 0], [1, 1, 0], [0, 0, 1]], bool))
    >>> presolved_shape(m, np.ones(3, bool), np.ones(3, bool))    # duplicates go
    (2, 2)
    """
    B, rows, cols = _problem(csr, tgt, cand)
    if B.shape[1] == 0:
        return 0, 0
    B, _, _ = _presolve(B, rows, cols, np.arange(csr.shape[0]))
    return int(B.shape[0]), int(B.shape[1])
