"""Height-pair pruning by certified lower bounds (thesis chapter 6): skip pairs that cannot win.

The thesis grid plans every (SingleHeight level, TwoHeights pair) cell and keeps the
cheapest; chapter 6 proposes to discard the heights that surely cannot win. This module
does so without changing the answer: `prune_configuration` (a divided map, any merge
method) and `prune_whole_map` (the whole-map baseline over its pairs) return exactly
the exhaustive search's best cell, value and key, while solving only the TSPs of the
cells whose lower bound can still beat the best cost found so far.

Why the bound is certified
--------------------------
Let a cell's *point set* be the depot and the covering points of its zone plans (the
zones are disjoint, so no point is in two plans). Every tour a cell can produce is a
Hamiltonian cycle on that set under the matrix ``D`` of the configuration's
`dicpp.planning.tour.PointTable`:

* Merge 1 and Merge 2 (and their re-optimised variants) return a sequence that visits
  every covering point of both zone tours exactly once (`dicpp.planning.merge` refuses
  a point in two tours), from the depot back to it;
* the TSP over the union, and a whole-map TwoHeights tour, are TSP tours on that set;
* a tour's cost is its polyline length, the sum of ``D`` over consecutive stops
  (`PointTable.polyline`), plus P per covering point (thesis eq. 3.1).

For any node penalties pi, the minimum 1-tree of ``D[i, j] + pi[i] + pi[j]`` minus
``2 sum(pi)`` is at most the length of every Hamiltonian cycle (a cycle is a 1-tree with
every degree 2, and the penalties add ``2 sum(pi)`` to it), so the Held-Karp value of
`dicpp.tsp.held_karp_bound` plus ``P * n`` is a lower bound of every tour the cell can
have, whatever the merge and whether or not ``D`` obeys the triangle inequality (Theta*
distances need not). The bound is lowered by a relative margin `BOUND_TOL` so that the
rounding of two different summations can never make it exceed a cost it bounds.

The search
----------
1. A cell whose covering sets leave ground uncovered, or whose points cannot reach
   the depot, is infeasible: its zone plans are made (they carry the reason) and no
   bound is needed.
2. Every other cell gets a quick bound (`held_karp_bound` with its default settings,
   which stops near 1.05 times the plain 1-tree), and the cells are taken in increasing
   order of quick bound, ties in grid order (row-major over the axes).
3. With no best yet the cell is planned. Otherwise, when the quick bound cannot beat
   the best cost, the cell is pruned; else the bound is refined (`held_karp_bound`
   aimed at the best cost, which stops as soon as it proves the cell cannot win) and
   the cell is pruned or planned on the refined bound.
4. Planning a cell makes the zone plans it needs (`dicpp.planning.zones`, cached in the
   context, so a plan serves every cell of its row or column) and merges them with
   the same call as the exhaustive grid; a zone plan's TSP seed depends only on its
   zone and levels (`dicpp.planning.context.subseed`), so its tour is digit for digit
   the exhaustive grid's. Zone plans that no planned cell needs are never solved; a
   cell planned because it cannot be bounded (a zone whose ground is not covered)
   still solves the TSPs of its other zones, as the exhaustive grid's row does.

"Cannot beat" is the exhaustive search's own rule: it keeps the first minimal cell in
grid order, so a cell is pruned when its bound exceeds the best cost, or equals it and
the cell comes after the best cell in grid order. The best is updated the same way.

(The module passes 500 lines: the argument above, the bound and the search are kept
in one place so the proof sits beside the code it covers.)

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Division, Environment, Zone
>>> west = np.zeros((6, 10), bool); west[:, :5] = True
>>> div = Division((Zone("west", 1, west), Zone("east", 1, ~west)))
>>> env = Environment(np.zeros((4, 6, 10), bool), [0, 2, 4, 6], cell_m=2.0, division=div)
>>> res = prune_configuration(env, 60.0, "merge2")
>>> from dicpp.planning.configuration import plan_configuration
>>> full = plan_configuration(env, 60.0, "merge2")
>>> res.best == full.best, sorted(res.counts().items())
(True, [('infeasible', 0), ('planned', 1), ('pruned', 8)])
"""

from __future__ import annotations

import itertools
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from dicpp.errors import PlanInputError
from dicpp.planning.configuration import merge_tours
from dicpp.planning.context import CoveringSet, PlanningContext
from dicpp.planning.merge import merged_work
from dicpp.planning.options import (
    DEFAULT_OPTIONS,
    WORK,
    Method,
    PlanOptions,
    Stage,
    add_work,
    merge_method,
)
from dicpp.planning.tour import PointTable, Tour
from dicpp.planning.zones import (
    ZonePlan,
    covering_sets,
    single_height,
    two_heights,
    whole_map,
)
from dicpp.tsp import held_karp_bound
from dicpp.world.environment import Environment

__all__ = [
    "BOUND_TOL",
    "PairOutcome",
    "PairStatus",
    "PrunedResult",
    "prune_configuration",
    "prune_whole_map",
    "quick_bounds",
    "union_bound",
]

logger = logging.getLogger(__name__)

#: Relative margin taken off every Held-Karp value before it is compared with a cost.
BOUND_TOL = 1e-9

#: The ``seconds`` key of the bounds' computation (beside the `Stage` keys).
BOUND_KEY = "bound"


class PairStatus(StrEnum):
    """What the search did with one cell."""

    planned = "planned"  # zone plans made and merged: the exhaustive grid's tour
    pruned = "pruned"  # its bound showed it cannot beat the best cell
    infeasible = "infeasible"  # a zone plan is infeasible (no bound needed)


@dataclass(frozen=True, eq=False)
class PairOutcome:
    """One cell of a pruned search.

    Attributes
    ----------
    key : tuple of int
        The level h of each axis, as the keys of `ConfigurationResult.tours`.
    status : PairStatus
    bound : float
        Certified lower bound of the cost of any tour over the cell's point set (the
        one that pruned it, for a pruned cell); nan when infeasible.
    bound_iterations : int
        Subgradient steps of the bound (quick and refined).
    bound_seconds : float
    compared : float
        The best cost the bound was compared with when the cell was pruned (nan else).
    n_points : tuple of int
        Covering points of each zone plan of the cell.
    tour : Tour or None
        The planned cell's tour (the exhaustive grid's tour of that cell).
    plans : tuple of ZonePlan
        The zone plans of a planned or infeasible cell; empty when pruned.
    seconds : dict of str to float
        A pruned cell's share of the shared stages (its covering sets' sensing and Art
        Gallery seconds, its points' share of the Theta* table) and its bound's
        seconds under "tsp"; empty for the other cells (their tour or plans carry them).
    work : dict of str to int
        A pruned cell's work counts, as ``seconds``: its covering sets' rays and covers,
        the shared table's searches, and no TSP or merge work (its bound's subgradient
        steps are ``bound_iterations``); empty for the other cells.
    """

    key: tuple[int, ...]
    status: PairStatus
    bound: float
    bound_iterations: int = 0
    bound_seconds: float = 0.0
    compared: float = float("nan")
    n_points: tuple[int, ...] = ()
    tour: Tour | None = None
    plans: tuple[ZonePlan, ...] = ()
    seconds: dict[str, float] = field(default_factory=dict)
    work: dict[str, int] = field(default_factory=dict)

    @property
    def cost(self) -> float:
        """The tour's cost, nan without a tour."""
        return self.tour.cost if self.tour is not None else float("nan")

    def message(self) -> str:
        """``lower bound 812.3 >= best 657.1`` for a pruned cell, else ''."""
        if self.status is not PairStatus.pruned:
            return ""
        return f"lower bound {self.bound:.4f} >= best {self.compared:.4f}"


@dataclass(frozen=True, eq=False)
class PrunedResult:
    """A pruned search over one configuration's cells.

    Attributes
    ----------
    method : Method
        The merge method, or `Method.whole_map`.
    zones : tuple of str
        Zone of each axis of the keys (type-1 zones first; ``("map",)`` for the baseline).
    levels : tuple of int
        The levels h of every axis.
    K : int
    pairs : dict of tuple of int to PairOutcome
        Every searched cell, in grid order.
    order : tuple of tuple of int
        The cells with a bound, in the order they were taken.
    best : ((int, ...), float) or None
        Key and cost of the best cell: the exhaustive search's best.
    n_solved : int
        Zone plans whose TSP this call solved (plans already in the context cost none).
    seconds : dict of str to float
        As `ConfigurationResult.seconds`, over the covering sets, the table and the zone
        plans the search used, plus "bound" (every bound computed).
    table : PointTable or None
    work : dict of str to dict of str to int
        Work counts per stage, as `ConfigurationResult.work` over what the search used.
    """

    method: Method
    zones: tuple[str, ...]
    levels: tuple[int, ...]
    K: int
    pairs: dict[tuple[int, ...], PairOutcome]
    order: tuple[tuple[int, ...], ...]
    best: tuple[tuple[int, ...], float] | None
    n_solved: int
    seconds: dict[str, float]
    table: PointTable | None = None
    work: dict[str, dict[str, int]] = field(default_factory=dict)

    def counts(self) -> dict[str, int]:
        """Number of cells per `PairStatus`."""
        return {s.value: sum(p.status is s for p in self.pairs.values()) for s in PairStatus}


# -- the bound ---------------------------------------------------------------------------


def _union_rows(table: PointTable, sets: Sequence[CoveringSet]) -> np.ndarray:
    return np.concatenate([[0], *(table.rows(cs.points) for cs in sets)]).astype(np.int64)


def union_bound(
    table: PointTable,
    sets: Sequence[CoveringSet],
    perception: float = 0.0,
    *,
    target: float | None = None,
    max_iter: int | None = None,
) -> tuple[float, int]:
    """Certified lower bound of every tour over the depot and the points of ``sets``.

    The Held-Karp value of the sub-matrix of ``table.D`` (module docstring), less
    `BOUND_TOL`, plus ``perception`` per covering point.

    Parameters
    ----------
    table : PointTable
        Holds the depot and every point of ``sets``.
    sets : sequence of CoveringSet
    perception : float
        P per covering point.
    target : float, optional
        A cost the caller wants to prove unbeatable: the subgradient steps aim at it and
        stop once the bound reaches it (without it, the default settings' guess).
    max_iter : int, optional
        Cap on subgradient steps (a count; default `dicpp.tsp.bound.default_bound_iterations`).

    Returns
    -------
    bound : float
        inf when some point cannot reach the others.
    iterations : int

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.planning.context import PlanningContext
    >>> from dicpp.world import Environment, Zone
    >>> env = Environment(np.zeros((2, 1, 7), bool), [0, 2], cell_m=2.0)
    >>> ctx = PlanningContext(env, 30.0)
    >>> cs = ctx.covering_set(Zone("all", 1, np.ones((1, 7), bool)), 1)
    >>> table = ctx.ensure_points(cs.points)
    >>> tour = two_heights(env, Zone("all", 1, np.ones((1, 7), bool)), 1, 30.0,
    ...                    options=PlanOptions(perception=1.0), ctx=ctx).tour
    >>> quick, _ = union_bound(table, [cs], perception=1.0)
    >>> aimed, _ = union_bound(table, [cs], perception=1.0, target=tour.cost)
    >>> bool(quick < aimed <= tour.cost), round(aimed, 6) == round(tour.cost, 6)  # tight here
    (True, True)
    """
    rows = _union_rows(table, sets)
    D = table.D[np.ix_(rows, rows)]
    if not np.isfinite(D).all():
        return float("inf"), 0
    extra = float(perception) * (len(rows) - 1)
    ub = None if target is None else float(target) - extra
    if ub is not None and ub <= 0.0:
        ub = None  # nothing to aim at: a non-positive length is beaten by any bound
    hk = held_karp_bound(D, upper_bound=ub, max_iter=max_iter)
    value = hk.value - BOUND_TOL * max(1.0, abs(hk.value))
    return float(value + extra), int(hk.iterations)


# -- the search ----------------------------------------------------------------------------


@dataclass
class _Search:
    """The mutable state of one search (its cells in grid order, the best so far).

    ``memo`` is the context's ``bounds``: a bound over the same points with the same
    arguments is the same number (`held_karp_bound` runs on counts), so it is computed
    once and charged the seconds it took then.
    """

    table: PointTable
    perception: float
    max_iter: int | None
    plan: Callable[[tuple[int, ...]], tuple[Tour | None, tuple[ZonePlan, ...]]]
    share: Callable[[Sequence[CoveringSet]], dict[str, float]]
    memo: dict = field(default_factory=dict)
    best_key: tuple[int, ...] | None = None
    best_cost: float = float("inf")
    bound_seconds: float = 0.0

    def beaten(self, bound: float, idx: int, grid: dict) -> bool:
        """Whether a cell at grid index ``idx`` with ``bound`` cannot beat the best."""
        if self.best_key is None:
            return False
        return bound > self.best_cost or (bound >= self.best_cost and idx > grid[self.best_key])

    def bound(self, sets, target=None) -> tuple[float, int, float]:
        rows = _union_rows(self.table, sets)
        key = (self.table.dm.points[rows].tobytes(), float(self.perception),
               None if target is None else float(target), self.max_iter)  # fmt: skip
        hit = self.memo.get(key)
        if hit is None:
            t0 = time.perf_counter()
            b, it = union_bound(self.table, sets, self.perception, target=target,
                                max_iter=self.max_iter)  # fmt: skip
            hit = (b, it, time.perf_counter() - t0)
            self.memo[key] = hit
        self.bound_seconds += hit[2]
        return hit

    def planned(self, key, idx: int, grid: dict, bound: float, it: int, dt: float, sets):
        tour, plans = self.plan(key)
        n = tuple(len(cs.points) for cs in sets)
        if tour is None:
            return PairOutcome(key, PairStatus.infeasible, float("nan"), it, dt, n_points=n,
                               plans=plans)  # fmt: skip
        cost = tour.cost
        if cost < self.best_cost or (cost == self.best_cost and idx < grid[self.best_key]):
            self.best_key, self.best_cost = key, cost
        return PairOutcome(key, PairStatus.planned, bound, it, dt, n_points=n, tour=tour,
                           plans=plans)  # fmt: skip

    def pruned(self, key, bound: float, it: int, dt: float, sets) -> PairOutcome:
        seconds = self.share(sets)
        seconds[Stage.tsp.value] = dt
        none = {f"{s.value}_{w}": 0 for s in (Stage.tsp, Stage.merge) for w in WORK[s]}
        work = add_work(*(cs.work for cs in sets), self.table.work, none)
        return PairOutcome(key, PairStatus.pruned, bound, it, dt, compared=self.best_cost,
                           n_points=tuple(len(cs.points) for cs in sets),
                           seconds=seconds, work=work)  # fmt: skip


def _run(search: _Search, cells: dict[tuple[int, ...], tuple[CoveringSet, ...]]):
    """Every cell's outcome (grid order) and the order of the bounded cells."""
    grid = {key: n for n, key in enumerate(cells)}
    out: dict[tuple[int, ...], PairOutcome] = {}
    quick: list[tuple[float, int, tuple, int, float]] = []
    for key, sets in cells.items():
        if any(len(cs.uncovered) for cs in sets):
            out[key] = search.planned(key, grid[key], grid, float("nan"), 0, 0.0, sets)
            continue
        b, it, dt = search.bound(sets)
        if not np.isfinite(b):
            out[key] = search.planned(key, grid[key], grid, b, it, dt, sets)
            continue
        quick.append((b, grid[key], key, it, dt))
    quick.sort(key=lambda q: (q[0], q[1]))
    for b, idx, key, it, dt in quick:
        sets = cells[key]
        if not search.beaten(b, idx, grid) and search.best_key is not None:
            b2, it2, dt2 = search.bound(sets, target=search.best_cost)
            b, it, dt = max(b, b2), it + it2, dt + dt2
        if search.beaten(b, idx, grid):
            out[key] = search.pruned(key, b, it, dt, sets)
        else:
            out[key] = search.planned(key, idx, grid, b, it, dt, sets)
    ordered = {key: out[key] for key in cells}
    return ordered, tuple(q[2] for q in quick)


def _result(method, zones, lvls, K, search, cells, ctx, plans_before, t_wall) -> PrunedResult:
    pairs, order = _run(search, cells)
    used: dict[int, ZonePlan] = {id(p): p for o in pairs.values() for p in o.plans}
    sets = tuple({id(cs): cs for s in cells.values() for cs in s}.values())
    seconds = ctx.stage_seconds(sets, list(used.values()))
    merge_s = sum(o.tour.seconds.get(Stage.merge.value, 0.0) for o in pairs.values()
                  if o.tour is not None and method is not Method.whole_map)  # fmt: skip
    union_tsp = 0.0
    if method.merges:
        # a merge's tour carries its parts' TSP seconds and, for the TSP over the union,
        # its own solve: the latter is merge-stage work (as in the exhaustive grid)
        for o in pairs.values():
            if o.tour is not None:
                parts = sum(p.seconds.get(Stage.tsp.value, 0.0) for p in o.plans)
                union_tsp += o.tour.seconds.get(Stage.tsp.value, 0.0) - parts
    seconds[Stage.merge.value] = float(merge_s + union_tsp)
    seconds[BOUND_KEY] = float(search.bound_seconds)
    seconds["total"] = float(sum(seconds.values()))
    seconds["wall"] = time.perf_counter() - t_wall
    n_solved = sum(1 for k, p in ctx.plans.items() if k not in plans_before and p.feasible)
    best = None if search.best_key is None else (search.best_key, float(search.best_cost))
    merges = [merged_work(o.tour, o.plans) for o in pairs.values()
              if o.tour is not None and method.merges]  # fmt: skip
    work = ctx.stage_work(sets, list(used.values()), extra=add_work(*merges))
    res = PrunedResult(method, tuple(z.name for z in zones), lvls, K, pairs, order, best,
                       n_solved, seconds, ctx.table, work)  # fmt: skip
    c = res.counts()
    logger.info(
        "%s %g deg %s pruned search: %d planned, %d pruned, %d infeasible, %d zone TSPs, best %s",
        ctx.env.name, ctx.alpha_deg, method, c["planned"], c["pruned"], c["infeasible"], n_solved,
        best,
    )  # fmt: skip
    return res


def _check_keys(keys, naxes: int, lvls: tuple[int, ...]) -> list[tuple[int, ...]]:
    if keys is None:
        return list(itertools.product(lvls, repeat=naxes))
    out = []
    for k in keys:
        key = tuple(int(v) for v in (k if isinstance(k, tuple | list) else (k,)))
        if len(key) != naxes or any(v not in lvls for v in key):
            raise PlanInputError(
                f"keys: {k!r} is not a cell of the grid ({naxes} axes over levels {list(lvls)})"
            )
        out.append(key)
    if not out or len(set(out)) != len(out):
        raise PlanInputError(f"keys: need distinct cells, got {list(keys)}")
    return sorted(out)


def _share(ctx: PlanningContext) -> Callable[[Sequence[CoveringSet]], dict[str, float]]:
    """The stage seconds a tour over ``sets`` would be charged (`PlanningContext` rules)."""

    def share(sets: Sequence[CoveringSet]) -> dict[str, float]:
        n = sum(len(cs.points) + 1 for cs in sets)
        return {
            Stage.sensing.value: float(sum(cs.seconds["sensing"] for cs in sets)),
            Stage.art_gallery.value: float(sum(cs.seconds["art_gallery"] for cs in sets)),
            Stage.theta_star.value: n * ctx.row_seconds(),
        }

    return share


def prune_configuration(
    env: Environment,
    alpha_deg: float,
    merge: Method | str,
    *,
    levels: Sequence[int] | None = None,
    keys: Sequence[tuple[int, ...]] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
    max_iter: int | None = None,
) -> PrunedResult:
    """The best cell of `dicpp.planning.configuration.plan_configuration`, pruning by bounds.

    Parameters
    ----------
    env, alpha_deg, merge, levels, options, ctx
        As in `plan_configuration` (the table is built over every level of ``levels``,
        as there, so planned cells get the grid's tours digit for digit).
    keys : sequence of tuple of int, optional
        The cells to search (default: every cell of the grid).
    max_iter : int, optional
        Cap on each bound's subgradient steps (a count).

    Returns
    -------
    PrunedResult

    Raises
    ------
    NotDividedError
        If ``env`` has no division.
    PlanInputError
        On a bad merge name, level list, key, options or context.
    """
    t_wall = time.perf_counter()
    method = merge_method(merge)
    options = PlanOptions.check(options)
    ctx, zones, lvls, cells = _cells(env, alpha_deg, levels, keys, options, ctx)

    def plan(key):
        plans = tuple(
            (single_height if z.type == 1 else two_heights)(
                env, z, lv, alpha_deg, options=options, ctx=ctx
            )
            for z, lv in zip(zones, key, strict=True)
        )
        if not all(p.feasible for p in plans):
            return None, plans
        # the same merge call as the exhaustive grid: the same tour, digit for digit
        return merge_tours([p.tour for p in plans], ctx.table, method, options), plans

    before = set(ctx.plans)
    search = _Search(ctx.table, options.perception, max_iter, plan, _share(ctx), ctx.bounds)
    return _result(method, zones, lvls, options.K, search, cells, ctx, before, t_wall)


def _cells(env, alpha_deg, levels, keys, options, ctx):
    """The context, zones, levels and cells (key -> covering sets) of `prune_configuration`."""
    ctx, zones, lvls, sets = covering_sets(env, alpha_deg, levels=levels, options=options,
                                           ctx=ctx)  # fmt: skip
    by = {(z.name, lv): sets[n * len(lvls) + m] for n, z in enumerate(zones)
          for m, lv in enumerate(lvls)}  # fmt: skip
    cells = {key: tuple(by[(z.name, lv)] for z, lv in zip(zones, key, strict=True))
             for key in _check_keys(keys, len(zones), lvls)}  # fmt: skip
    return ctx, zones, lvls, cells


def quick_bounds(
    env: Environment,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
    max_iter: int | None = None,
) -> PlanningContext:
    """The context of `prune_configuration` with every cell's quick bound computed already.

    The quick bounds (module docstring, step 2) depend on the cells' points, P and
    ``max_iter`` only -- not on the merge method nor on any TSP -- so a context that
    holds them (in ``ctx.bounds``) serves the pruned searches of every merge method
    with the same arguments, each computing only its refined bounds. The results are
    those of `prune_configuration` on a fresh context, digit for digit.

    Parameters
    ----------
    env, alpha_deg, levels, options, ctx, max_iter
        As in `prune_configuration` (every cell of the grid).

    Returns
    -------
    PlanningContext
        ``ctx`` (or a new context) with the covering sets, the table and the bounds.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Division, Environment, Zone
    >>> west = np.zeros((6, 10), bool); west[:, :5] = True
    >>> div = Division((Zone("west", 1, west), Zone("east", 1, ~west)))
    >>> env = Environment(np.zeros((4, 6, 10), bool), [0, 2, 4, 6], cell_m=2.0, division=div)
    >>> ctx = quick_bounds(env, 60.0)
    >>> len(ctx.bounds)                                   # one per cell: 3 x 3 levels
    9
    >>> res = prune_configuration(env, 60.0, "merge2", ctx=ctx)
    >>> res.best == prune_configuration(env, 60.0, "merge2").best
    True
    """
    options = PlanOptions.check(options)
    ctx, _, _, cells = _cells(env, alpha_deg, levels, None, options, ctx)
    search = _Search(ctx.table, options.perception, max_iter, None, None, ctx.bounds)
    for sets in cells.values():
        if not any(len(cs.uncovered) for cs in sets):  # the cells `_run` bounds
            search.bound(sets)
    return ctx


def prune_whole_map(
    env: Environment,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
    max_iter: int | None = None,
) -> PrunedResult:
    """The best pair of `dicpp.planning.configuration.whole_map_row`, pruning by bounds.

    Keys are ``(h,)`` for the pair (h, K); parameters as in `prune_configuration`.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.planning.configuration import whole_map_row
    >>> env = Environment(np.zeros((4, 8, 8), bool), [0, 2, 4, 6], cell_m=2.0)
    >>> res = prune_whole_map(env, 60.0)
    >>> row = whole_map_row(env, 60.0)
    >>> res.best == ((row.best[0][0],), row.best[1]), res.counts()["planned"] < len(row.pairs)
    (True, True)
    """
    t_wall = time.perf_counter()
    options = PlanOptions.check(options)
    ctx, zones, lvls, sets = covering_sets(env, alpha_deg, levels=levels, options=options,
                                           ctx=ctx, whole=True)  # fmt: skip
    cells = {(lv,): (cs,) for lv, cs in zip(lvls, sets, strict=True)}

    def plan(key):
        p = whole_map(env, key[0], alpha_deg, options=options, ctx=ctx)
        return p.tour, (p,)

    before = set(ctx.plans)
    search = _Search(ctx.table, options.perception, max_iter, plan, _share(ctx), ctx.bounds)
    return _result(Method.whole_map, zones, lvls, options.K, search, cells, ctx, before, t_wall)
