"""One configuration end to end: every zone tour, every merge, the best pair (thesis §5.3).

`plan_configuration` fills one thesis table: for the usual two-zone division, the
type-1 zone is planned with SingleHeight at every level (the rows h1..h5), the
type-2 zone with TwoHeights at every pair h1, h1,2 .. h1,5 (the columns; pair
(h, K) with K = 1, h = K alone), and the two tours of every (row, column) are merged
by the chosen method. `whole_map_row` gives the table's baseline row ("CPP on the
entire map"): TwoHeights over the undivided map at the same pairs.

How the work is shared (computed once per configuration):

1. the covering points of every zone plan are chosen first (coverage sets once
   per level, Art Gallery once per zone and level, see `dicpp.planning.context`);
2. one `dicpp.planning.tour.PointTable` (Theta*) is built over the depot and all of them;
3. each zone plan's TSP runs once on its sub-matrix of the table;
4. every combination of zone tours is merged on the same table, with the same
   `Tour` objects (a row's type-1 tour is the same object in every column).

Steps 1-3 are `plan_zone_tours` (what the campaign's stage cache stores, shared by
the three merge methods); `plan_configuration` adds step 4.

Divisions with more than two zones, or two zones of the same type: every zone is
planned at every option of its type (type 1: SingleHeight at each level; type 2:
TwoHeights at each pair), and every combination is merged with
`dicpp.planning.merge.merge_zones`, which orders the tours by their distance from the depot
(nearest first) and merges the running tour with the next. The cost array then has
one axis per zone, type-1 zones first, then type-2 zones, each group in division
order (`ConfigurationResult.zones`). With exactly two zones the merge functions are
called directly, with the first axis's tour as ``t1`` / ``t_ext``.

Progress goes to this module's logger at INFO, one line per merged grid (its number
of tours and its best cell); each Theta* table built and each zone plan computed
are logged by `dicpp.planning.context` and `dicpp.planning.zones`.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Division, Environment, Zone
>>> occ = np.zeros((3, 4, 8), bool); occ[2, 1:3, 5:7] = True     # a roof in the east
>>> west = np.zeros((4, 8), bool); west[:, :4] = True
>>> div = Division((Zone("west", 1, west), Zone("east", 2, ~west)))
>>> env = Environment(occ, [0, 2, 4], cell_m=2.0, division=div)
>>> res = plan_configuration(env, 70.0, "merge2")
>>> res.single_levels, res.two_pairs, res.costs.shape
((1, 2), ((1, 1), (2, 1)), (2, 2))
>>> key, cost = res.best
>>> bool(cost == np.nanmin(res.costs)), res.tours[key].zone
(True, 'west+east')
"""

from __future__ import annotations

import itertools
import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from dicpp.errors import PlanInputError
from dicpp.planning import merge as _merge
from dicpp.planning.context import CoveringSet, PlanningContext
from dicpp.planning.grid import ThesisGrid, pair_label, single_label
from dicpp.planning.options import (
    DEFAULT_OPTIONS,
    Method,
    PlanOptions,
    Stage,
    add_work,
    merge_method,
)
from dicpp.planning.reopt import reoptimise
from dicpp.planning.tour import PointTable, Tour
from dicpp.planning.zones import (
    ZonePlan,
    check_divided,
    covering_sets,
    single_height,
    two_heights,
    whole_map,
)
from dicpp.world.environment import Environment, Zone

__all__ = [
    "BaselineRow",
    "ConfigurationResult",
    "ZoneTours",
    "check_divided",
    "merge_tours",
    "plan_configuration",
    "plan_zone_tours",
    "whole_map_row",
]

logger = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class ConfigurationResult:
    """One thesis table: every merged tour of one (environment, alpha, merge method).

    Attributes
    ----------
    env_name : str
    alpha_deg : float
    merge : Method
        One of `dicpp.planning.options.ALL_MERGES` (equal to their names).
    K : int
        TwoHeights' fixed level.
    zones : tuple of str
        Zone of each axis of ``costs``: type-1 zones first, then type-2 zones.
    zone_types : tuple of int
    single_levels : tuple of int
        Options of a type-1 axis: the SingleHeight levels (the table's rows).
    two_pairs : tuple of (int, int)
        Options of a type-2 axis: the TwoHeights pairs (h, K) (the table's
        columns; (K, K) is "h1").
    costs : ndarray of float
        One axis per zone, ``costs[i, j]`` the merged cost of option i of zone 0 and
        option j of zone 1 (for two zones: rows = type-1 levels, columns = type-2
        pairs); nan where a zone plan is infeasible.
    tours : dict of tuple of int to Tour
        Merged tour of every finite cell, keyed by the level h of each axis (the
        SingleHeight level, or the h of the pair (h, K)), e.g. ``tours[(5, 4)]``.
    zone_plans : dict of str to dict of int to ZonePlan
        Every zone plan, by zone and level h.
    best : ((int, ...), float) or None
        Key and cost of the cheapest finite cell (None if every cell is nan).
    seconds : dict of str to float
        "sensing" (coverage of the levels used, each once), "art_gallery" (every
        greedy call, each once), "theta_star" (the table), "tsp" (every zone
        plan's solve), "merge" (every merge call, including tsp_union's solves),
        "total" (their sum) and "wall" (this call's wall time, which is less when a
        shared context already held some of the work).
    table : PointTable
        The Theta* table of every tour.
    work : dict of str to dict of str to int
        Work counts per stage, each computation once, as ``seconds``
        (`dicpp.planning.context.PlanningContext.stage_work`; tsp_union's solves under
        "tsp", the merges' evaluations under "merge").
    """

    env_name: str
    alpha_deg: float
    merge: Method
    K: int
    zones: tuple[str, ...]
    zone_types: tuple[int, ...]
    single_levels: tuple[int, ...]
    two_pairs: tuple[tuple[int, int], ...]
    costs: np.ndarray
    tours: dict[tuple[int, ...], Tour]
    zone_plans: dict[str, dict[int, ZonePlan]]
    best: tuple[tuple[int, ...], float] | None
    seconds: dict[str, float] = field(default_factory=dict)
    table: PointTable | None = None
    work: dict[str, dict[str, int]] = field(default_factory=dict)

    def options(self, axis: int) -> tuple:
        """Labels of ``axis``: levels for a type-1 zone, (h, K) pairs for a type-2 zone."""
        return self.single_levels if self.zone_types[axis] == 1 else self.two_pairs

    def grid(self) -> ThesisGrid:
        """The two-zone table as a `dicpp.planning.grid.ThesisGrid`, the best cell marked.

        Raises
        ------
        PlanInputError
            When the result has more than two zones (no table layout).
        """
        if self.costs.ndim != 2:
            raise PlanInputError(
                f"grid: the thesis layout needs two zones, this result has {self.costs.ndim}"
            )
        rows, cols = self.options(0), self.options(1)
        at = None
        if self.best is not None:
            levels = [[_level(o) for o in rows], [_level(o) for o in cols]]
            at = (levels[0].index(self.best[0][0]), levels[1].index(self.best[0][1]))
        return ThesisGrid(
            str(self.merge),
            tuple(_label(o, self.zone_types[0]) for o in rows),
            tuple(_label(o, self.zone_types[1]) for o in cols),
            self.costs,
            best=at,
        )

    def markdown(self, digits: int = 4) -> str:
        """The two-zone table in the thesis layout (rows SingleHeight, columns TwoHeights).

        Infeasible cells show "—"; the best cell is bold.
        """
        return self.grid().markdown(digits)


@dataclass(frozen=True, eq=False)
class BaselineRow:
    """The "CPP on the entire map" row: TwoHeights over the whole map at each pair.

    Attributes
    ----------
    pairs : tuple of (int, int)
        (h, K); (K, K) is "h1".
    costs : ndarray of float, shape (n,)
        nan where infeasible.
    plans : dict of int to ZonePlan
        By level h.
    best : ((int, int), float) or None
    seconds : dict of str to float
        As in `ConfigurationResult` (no "merge").
    work : dict of str to dict of str to int
        As in `ConfigurationResult`.
    """

    pairs: tuple[tuple[int, int], ...]
    costs: np.ndarray
    plans: dict[int, ZonePlan]
    best: tuple[tuple[int, int], float] | None
    seconds: dict[str, float] = field(default_factory=dict)
    work: dict[str, dict[str, int]] = field(default_factory=dict)

    def grid(self) -> ThesisGrid:
        """The row as a one-row `dicpp.planning.grid.ThesisGrid`, the best pair marked."""
        at = None if self.best is None else (0, self.pairs.index(self.best[0]))
        cols = tuple(pair_label(h, k) for h, k in self.pairs)
        return ThesisGrid("whole map", ("TwoHeights",), cols, self.costs[None, :], best=at)

    def markdown(self, digits: int = 4) -> str:
        """One-row Markdown table, thesis header "cost h1 .. cost h1,5"."""
        return self.grid().markdown(digits)


def _level(option) -> int:
    return int(option[0]) if isinstance(option, tuple) else int(option)


def _label(option, zone_type: int) -> str:
    return single_label(option) if zone_type == 1 else pair_label(*option)


# -- steps shared by the grid and the baseline row ----------------------------------------


def _with_totals(seconds: dict[str, float], t_wall: float) -> dict[str, float]:
    seconds["total"] = float(sum(seconds.values()))
    seconds["wall"] = time.perf_counter() - t_wall
    return seconds


# -- steps 1-3: the zone tours ----------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ZoneTours:
    """Every zone plan of a divided configuration (steps 1-3 of the module docstring).

    Attributes
    ----------
    ctx : PlanningContext
        Holds the covering sets, the Theta* table and the plans.
    zones : tuple of Zone
        Type-1 zones first, then type-2 zones, each group in division order.
    levels : tuple of int
        The levels h of every zone's options.
    sets : tuple of CoveringSet
        Zone by zone, level by level.
    plans : dict of str to dict of int to ZonePlan
        By zone name and level h.
    """

    ctx: PlanningContext
    zones: tuple[Zone, ...]
    levels: tuple[int, ...]
    sets: tuple[CoveringSet, ...]
    plans: dict[str, dict[int, ZonePlan]]


def _zone_plan(env, zone: Zone, lv: int, alpha_deg, options, ctx) -> ZonePlan:
    planner = single_height if zone.type == 1 else two_heights
    return planner(env, zone, lv, alpha_deg, options=options, ctx=ctx)


def plan_zone_tours(
    env: Environment,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
) -> ZoneTours:
    """Every zone plan of a divided configuration, on one Theta* table (no merge yet).

    Parameters as in `plan_configuration`. The plans are kept in the context, so
    `plan_configuration` with the same context, levels and options merges them
    without planning again.

    Returns
    -------
    ZoneTours

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Division, Environment, Zone
    >>> west = np.zeros((4, 8), bool); west[:, :4] = True
    >>> div = Division((Zone("west", 1, west), Zone("east", 1, ~west)))
    >>> env = Environment(np.zeros((3, 4, 8), bool), [0, 2, 4], cell_m=2.0, division=div)
    >>> zt = plan_zone_tours(env, 70.0, levels=[2])
    >>> [z.name for z in zt.zones], zt.plans["east"][2].feasible, zt.ctx.n_builds
    (['west', 'east'], True, 1)
    """
    options = PlanOptions.check(options)
    ctx, zones, lvls, sets = covering_sets(env, alpha_deg, levels=levels, options=options,
                                           ctx=ctx)  # fmt: skip
    plans = {z.name: {lv: _zone_plan(env, z, lv, alpha_deg, options, ctx) for lv in lvls}
             for z in zones}  # fmt: skip
    return ZoneTours(ctx, zones, lvls, sets, plans)


# -- step 4: the merges --------------------------------------------------------------------


def merge_tours(tours: Sequence[Tour], table, merge: Method, options: PlanOptions) -> Tour:
    """The zone ``tours`` joined by ``merge`` on ``table`` (the one call every grid cell makes).

    Two tours: the thesis's merge functions, the first tour as ``t1`` / ``t_ext``; more:
    `dicpp.planning.merge.merge_zones`; an ``_opt`` method re-optimises its base's tour.
    """
    if merge.reoptimised:  # the base merge's tour, then a local search on its order
        return reoptimise(merge_tours(tours, table, merge.base, options), table)
    if len(tours) == 2:
        t1, t2 = tours
        if merge is Method.merge1:
            return _merge.merge1(t1, t2, table)
        if merge is Method.merge2:
            return _merge.merge2(t1, t2, table, both_roles=True)
        return _merge.tsp_union(t1, t2, table, options=options)
    return _merge.merge_zones(list(tours), table, merge, options=options)


def _merge_all(zt: ZoneTours, merge: Method, options: PlanOptions):
    """Merged tour and cost of every combination of feasible zone plans, and the seconds."""
    lvls, table = zt.levels, zt.ctx.table
    costs = np.full((len(lvls),) * len(zt.zones), np.nan)
    tours: dict[tuple[int, ...], Tour] = {}
    merge_s = 0.0
    merge_work: list[dict] = []
    for idx in itertools.product(range(len(lvls)), repeat=len(zt.zones)):
        key = tuple(lvls[i] for i in idx)
        parts = [zt.plans[z.name][lv] for z, lv in zip(zt.zones, key, strict=True)]
        if not all(p.feasible for p in parts):
            continue
        t0 = time.perf_counter()
        merged = merge_tours([p.tour for p in parts], table, merge, options)
        merge_s += time.perf_counter() - t0
        merge_work.append(_merge.merged_work(merged, parts))
        tours[key] = merged
        costs[idx] = merged.cost
    return costs, tours, merge_s, add_work(*merge_work)



def _best(costs: np.ndarray, lvls: Sequence[int]) -> tuple[tuple[int, ...], float] | None:
    if not np.isfinite(costs).any():
        return None
    idx = np.unravel_index(int(np.nanargmin(costs)), costs.shape)
    return tuple(lvls[i] for i in idx), float(costs[idx])


def plan_configuration(
    env: Environment,
    alpha_deg: float,
    merge: Method | str,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
) -> ConfigurationResult:
    """Every zone tour and every merged tour of one configuration: one thesis table.

    Parameters
    ----------
    env : Environment
        A divided environment (at least two zones).
    alpha_deg : float
        Half apex angle of the camera, degrees.
    merge : Method or {"merge1", "merge2", "tsp_union", "merge1_opt", "merge2_opt"}
        Thesis Algorithm 5, Algorithm 6 (both roles) or the TSP over the union
        (§5.3.5, solved with the options' TSP engine and time limit); the ``_opt``
        methods re-optimise Merge 1's or Merge 2's tour by a local search
        (`dicpp.planning.reopt.reoptimise`), its time counted as merge time.
    levels : sequence of int, optional
        The levels h of the rows and of the pairs (h, K); default 1 .. K_max - 1
        (all flight levels).
    options : PlanOptions
        TwoHeights' fixed level K (thesis: 1), the perception cost P per covering
        point, the TSP engine and time limit of every zone tour (and `tsp_union`),
        and the seed of every random choice (sub-seeds: `dicpp.planning.context`).
    ctx : PlanningContext, optional
        Shared caches; pass the same context to plan the other merge methods of the
        configuration without recomputing the zone tours.

    Returns
    -------
    ConfigurationResult

    Raises
    ------
    NotDividedError
        If ``env`` has no division (use `dicpp.planning.zones.whole_map` or `whole_map_row`).
    PlanInputError
        On a bad merge name, level list, options or context.
    """
    t_wall = time.perf_counter()
    method = merge_method(merge)
    options = PlanOptions.check(options)
    zt = plan_zone_tours(env, alpha_deg, levels=levels, options=options, ctx=ctx)
    costs, tours, merge_s, merge_work = _merge_all(zt, method, options)
    best = _best(costs, zt.levels)
    logger.info(
        "%s %g deg %s: %d merged tours, best %s", env.name, zt.ctx.alpha_deg, method, len(tours),
        best,
    )  # fmt: skip
    all_plans = [p for zp in zt.plans.values() for p in zp.values()]
    seconds = zt.ctx.stage_seconds(zt.sets, all_plans)
    seconds[Stage.merge.value] = merge_s
    work = zt.ctx.stage_work(zt.sets, all_plans, extra=merge_work)
    return ConfigurationResult(
        env_name=env.name,
        alpha_deg=float(alpha_deg),
        merge=method,
        K=options.K,
        zones=tuple(z.name for z in zt.zones),
        zone_types=tuple(z.type for z in zt.zones),
        single_levels=zt.levels,
        two_pairs=tuple((lv, options.K) for lv in zt.levels),
        costs=costs,
        tours=tours,
        zone_plans=zt.plans,
        best=best,
        seconds=_with_totals(seconds, t_wall),
        table=zt.ctx.table,
        work=work,
    )


# -- the baseline row ----------------------------------------------------------------------


def whole_map_row(
    env: Environment,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
) -> BaselineRow:
    """The baseline row of a thesis table: `dicpp.planning.zones.whole_map` at every pair (h, K).

    Works on divided and undivided environments alike (the division is ignored).
    Parameters as in `plan_configuration`; one Theta* table over every pair's points.
    To share the coverage sets of a divided configuration without mixing the two
    point sets in one table, pass ``ctx=config_ctx.sibling()``.

    Returns
    -------
    BaselineRow

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
    >>> row = whole_map_row(env, 70.0)
    >>> row.pairs, bool(np.isfinite(row.costs).all())
    (((1, 1), (2, 1)), True)
    """
    t_wall = time.perf_counter()
    options = PlanOptions.check(options)
    ctx, _, lvls, sets = covering_sets(env, alpha_deg, levels=levels, options=options,
                                       ctx=ctx, whole=True)  # fmt: skip
    K = ctx.check_level(options.K, "K")
    plans = {lv: whole_map(env, lv, alpha_deg, options=options, ctx=ctx) for lv in lvls}
    costs = np.array([plans[lv].cost for lv in lvls], dtype=float)
    best = None
    if np.isfinite(costs).any():
        n = int(np.nanargmin(costs))
        best = ((lvls[n], K), float(costs[n]))
    return BaselineRow(
        pairs=tuple((lv, K) for lv in lvls),
        costs=costs,
        plans=plans,
        best=best,
        seconds=_with_totals(ctx.stage_seconds(sets, list(plans.values())), t_wall),
        work=ctx.stage_work(sets, list(plans.values())),
    )
