"""One configuration end to end: every zone tour, every merge, the best pair (thesis §5.3).

`plan_configuration` fills one thesis table: for the usual two-zone division, the
type-1 zone is planned with SingleHeight at every level (the rows h1..h5), the
type-2 zone with TwoHeights at every pair h1, h1,2 .. h1,5 (the columns; pair
(h, K) with K = 1, h = K alone), and the two tours of every (row, column) are merged
by the chosen method. `whole_map_row` gives the table's baseline row ("CPP on the
entire map"): TwoHeights over the undivided map at the same pairs.

How the work is shared (issue 4: "computed once per configuration"):

1. the covering points of every zone plan are chosen first (coverage sets once
   per level, Art Gallery once per zone and level, see `dicpp.planning.zones`);
2. one `dicpp.planning.tour.PointTable` (Theta*) is built over the depot and all of them;
3. each zone plan's TSP runs once on its sub-matrix of the table;
4. every combination of zone tours is merged on the same table, with the same
   `Tour` objects (a row's type-1 tour is the same object in every column).

Divisions with more than two zones, or two zones of the same type: every zone is
planned at every option of its type (type 1: SingleHeight at each level; type 2:
TwoHeights at each pair), and every combination is merged with
`dicpp.planning.merge.merge_zones`, which orders the tours by their distance from the depot
(nearest first) and merges the running tour with the next. The cost array then has
one axis per zone, type-1 zones first, then type-2 zones, each group in division
order (`ConfigurationResult.zones`). With exactly two zones the merge functions are
called directly, with the first axis's tour as ``t1`` / ``t_ext``.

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
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from dicpp._validators import check_level
from dicpp.errors import NotDividedError, PlanInputError
from dicpp.planning import merge as _merge
from dicpp.planning.tour import PointTable, Tour
from dicpp.planning.zones import (
    PlanningContext,
    ZonePlan,
    _context,
    single_height,
    two_heights,
    whole_map,
)
from dicpp.world.environment import Environment, Zone

__all__ = [
    "BaselineRow",
    "ConfigurationResult",
    "NotDividedError",
    "plan_configuration",
    "whole_map_row",
]

MERGES = ("merge1", "merge2", "tsp_union")


@dataclass(frozen=True, eq=False)
class ConfigurationResult:
    """One thesis table: every merged tour of one (environment, alpha, merge method).

    Attributes
    ----------
    env_name : str
    alpha_deg : float
    merge : str
        "merge1", "merge2" or "tsp_union".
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
    """

    env_name: str
    alpha_deg: float
    merge: str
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

    def options(self, axis: int) -> tuple:
        """Labels of ``axis``: levels for a type-1 zone, (h, K) pairs for a type-2 zone."""
        return self.single_levels if self.zone_types[axis] == 1 else self.two_pairs

    def markdown(self, digits: int = 4) -> str:
        """The two-zone table in the thesis layout (rows SingleHeight, columns TwoHeights).

        Infeasible cells show "—"; the best cell is bold.
        """
        if self.costs.ndim != 2:
            raise PlanInputError(
                f"markdown: the table layout needs two zones, this result has {self.costs.ndim}"
            )
        cols = [_label(o, self.zone_types[1]) for o in self.options(1)]
        rows = [_label(o, self.zone_types[0]) for o in self.options(0)]
        out = [
            f"| {self.merge} | " + " | ".join(cols) + " |",
            "|---|" + "---:|" * len(cols),
        ]
        best = self.best[0] if self.best else None
        for i, r in enumerate(rows):
            cells = []
            for j in range(len(cols)):
                key = (_level(self.options(0)[i]), _level(self.options(1)[j]))
                cells.append(_fmt(self.costs[i, j], digits, key == best))
            out.append(f"| {r} | " + " | ".join(cells) + " |")
        return "\n".join(out)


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
    """

    pairs: tuple[tuple[int, int], ...]
    costs: np.ndarray
    plans: dict[int, ZonePlan]
    best: tuple[tuple[int, int], float] | None
    seconds: dict[str, float] = field(default_factory=dict)

    def markdown(self, digits: int = 4) -> str:
        """One-row Markdown table, thesis header "cost h1 .. cost h1,5"."""
        cols = [_label(p, 2) for p in self.pairs]
        best = self.best[0] if self.best else None
        cells = [_fmt(c, digits, p == best) for p, c in zip(self.pairs, self.costs, strict=True)]
        return "\n".join(
            [
                "| whole map | " + " | ".join(cols) + " |",
                "|---|" + "---:|" * len(cols),
                "| TwoHeights | " + " | ".join(cells) + " |",
            ]
        )


def _level(option) -> int:
    return int(option[0]) if isinstance(option, tuple) else int(option)


def _label(option, zone_type: int) -> str:
    if zone_type == 1:
        return f"Single h{int(option)}"
    h, k = option
    return f"h{k}" if h == k else f"h{min(h, k)},{max(h, k)}"


def _fmt(value: float, digits: int, bold: bool) -> str:
    if not math.isfinite(value):
        return "—"
    s = f"{value:.{digits}f}"
    return f"**{s}**" if bold else s


def _levels(env: Environment, levels, K: int) -> tuple[int, ...]:
    if levels is None:
        return tuple(range(1, env.n_levels))
    out = []
    for lv in levels:
        out.append(check_level(lv, env.n_levels, "levels", PlanInputError))
    if not out or len(set(out)) != len(out):
        raise PlanInputError(f"levels: need distinct flight levels, got {list(levels)}")
    return tuple(out)


def _zone_plan(env, zone, lv, alpha, ctx, K, kw) -> ZonePlan:
    if zone.type == 1:
        return single_height(env, zone, lv, alpha, ctx=ctx, **kw)
    return two_heights(env, zone, lv, alpha, K=K, ctx=ctx, **kw)


def _stage_seconds(ctx: PlanningContext, sets, plans: Sequence[ZonePlan]) -> dict[str, float]:
    # No Art Gallery call is shared between the covering sets of one configuration
    # (each zone has one algorithm), so their seconds add up without double counting.
    used = sorted({k for cs in sets for k in cs.levels})
    return {
        "sensing": float(sum(ctx.coverage_seconds.get(k, 0.0) for k in used)),
        "art_gallery": float(sum(cs.seconds["art_gallery"] for cs in sets)),
        "theta_star": float(ctx.table.seconds) if ctx.table is not None else 0.0,
        "tsp": float(sum(p.seconds.get("tsp", 0.0) for p in plans)),
    }


def plan_configuration(
    env: Environment,
    alpha_deg: float,
    merge: str,
    *,
    levels: Sequence[int] | None = None,
    K: int = 1,
    perception: float = 0.0,
    tsp_method: str = "auto",
    tsp_time_limit: float | None = None,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
    ctx: PlanningContext | None = None,
) -> ConfigurationResult:
    """Every zone tour and every merged tour of one configuration: one thesis table.

    Parameters
    ----------
    env : Environment
        A divided environment (at least two zones).
    alpha_deg : float
        Half apex angle of the camera, degrees.
    merge : {"merge1", "merge2", "tsp_union"}
        Thesis Algorithm 5, Algorithm 6 (both roles) or the TSP over the union
        (§5.3.5, solved with ``tsp_method`` / ``tsp_time_limit``).
    levels : sequence of int, optional
        The levels h of the rows and of the pairs (h, K); default 1 .. K_max - 1
        (all flight levels).
    K : int
        TwoHeights' fixed level (thesis: 1).
    perception : float
        Perception cost P per covering point.
    tsp_method, tsp_time_limit :
        Passed to `dicpp.tsp.solve_tsp` for every zone tour (and `tsp_union`).
    seed : int
        Drives every random choice (sub-seeds: `dicpp.planning.zones`).
    progress : callable(str), optional
        Receives one line per zone plan and per merged row (the library never prints).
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
        On a bad merge name, level list or context.
    """
    t_wall = time.perf_counter()
    if merge not in MERGES:
        raise PlanInputError(f"merge: unknown merge method {merge!r}, expected one of {MERGES}")
    if env.division is None or len(env.division) < 2:
        what = "no division" if env.division is None else "a single zone"
        raise NotDividedError(
            f"env {env.name!r}: has {what}; plan_configuration merges zone tours, "
            "use dicpp.planning.zones.whole_map / dicpp.planning.configuration.whole_map_row "
            "for an undivided map"
        )
    ctx = _context(env, alpha_deg, ctx)
    lvls = _levels(env, levels, ctx.check_level(K, "K"))
    say = progress or (lambda _line: None)
    zones: list[Zone] = [z for z in env.division if z.type == 1]
    zones += [z for z in env.division if z.type == 2]
    kw = dict(
        perception=perception, tsp_method=tsp_method, tsp_time_limit=tsp_time_limit, seed=seed
    )

    # 1-2: all covering points first, then one Theta* table over all of them.
    sets = []
    for z in zones:
        for lv in lvls:
            sets.append(ctx.covering_set(z, lv, None if z.type == 1 else K, seed=seed))
    feasible_pts = [cs.points for cs in sets if not len(cs.uncovered)]
    if feasible_pts:
        ctx.ensure_points(np.concatenate(feasible_pts))
    say(f"{env.name} {alpha_deg:g} deg: {len(ctx.table) if ctx.table else 0} table rows")

    # 3: one TSP per zone plan.
    zone_plans: dict[str, dict[int, ZonePlan]] = {}
    for z in zones:
        zone_plans[z.name] = {}
        for lv in lvls:
            p = _zone_plan(env, z, lv, alpha_deg, ctx, K, kw)
            zone_plans[z.name][lv] = p
            state = f"cost {p.cost:.4f}, {p.tour.n_points} points" if p.feasible else p.reason
            say(f"  {z.name} (type {z.type}) levels {p.levels}: {state}")

    # 4: merge every combination on the same table.
    table = ctx.table
    costs = np.full((len(lvls),) * len(zones), np.nan)
    tours: dict[tuple[int, ...], Tour] = {}
    merge_s = 0.0
    for idx in itertools.product(range(len(lvls)), repeat=len(zones)):
        key = tuple(lvls[i] for i in idx)
        parts = [zone_plans[z.name][lv] for z, lv in zip(zones, key, strict=True)]
        if not all(p.feasible for p in parts):
            continue
        t0 = time.perf_counter()
        merged = _merge_tours(
            [p.tour for p in parts], table, merge, tsp_method, tsp_time_limit, seed
        )
        merge_s += time.perf_counter() - t0
        tours[key] = merged
        costs[idx] = merged.cost
    finite = np.isfinite(costs)
    best = None
    if finite.any():
        flat = int(np.nanargmin(costs))
        idx = np.unravel_index(flat, costs.shape)
        best = (tuple(lvls[i] for i in idx), float(costs[idx]))
    say(f"  {merge}: {len(tours)} merged tours, best {best}")

    all_plans = [p for zp in zone_plans.values() for p in zp.values()]
    seconds = _stage_seconds(ctx, sets, all_plans)
    seconds["merge"] = merge_s
    seconds["total"] = float(sum(seconds.values()))
    seconds["wall"] = time.perf_counter() - t_wall
    return ConfigurationResult(
        env_name=env.name,
        alpha_deg=float(alpha_deg),
        merge=merge,
        K=int(K),
        zones=tuple(z.name for z in zones),
        zone_types=tuple(z.type for z in zones),
        single_levels=lvls,
        two_pairs=tuple((lv, int(K)) for lv in lvls),
        costs=costs,
        tours=tours,
        zone_plans=zone_plans,
        best=best,
        seconds=seconds,
        table=table,
    )


def _merge_tours(tours, table, merge, tsp_method, tsp_time_limit, seed) -> Tour:
    if len(tours) == 2:
        t1, t2 = tours
        if merge == "merge1":
            return _merge.merge1(t1, t2, table)
        if merge == "merge2":
            return _merge.merge2(t1, t2, table, both_roles=True)
        return _merge.tsp_union(
            t1, t2, table, method=tsp_method, time_limit=tsp_time_limit, seed=seed
        )
    kw = {}
    if merge == "tsp_union":
        kw = dict(tsp_method=tsp_method, time_limit=tsp_time_limit, seed=seed)
    return _merge.merge_zones(list(tours), table, merge, **kw)


def whole_map_row(
    env: Environment,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    K: int = 1,
    perception: float = 0.0,
    tsp_method: str = "auto",
    tsp_time_limit: float | None = None,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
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
    ctx = _context(env, alpha_deg, ctx)
    lvls = _levels(env, levels, ctx.check_level(K, "K"))
    say = progress or (lambda _line: None)
    zone = env.whole_zone()
    sets = [ctx.covering_set(zone, lv, K, seed=seed) for lv in lvls]
    pts = [cs.points for cs in sets if not len(cs.uncovered)]
    if pts:
        ctx.ensure_points(np.concatenate(pts))
    plans: dict[int, ZonePlan] = {}
    kw = dict(
        perception=perception, tsp_method=tsp_method, tsp_time_limit=tsp_time_limit, seed=seed
    )
    for lv in lvls:
        p = whole_map(env, lv, alpha_deg, K=K, ctx=ctx, **kw)
        plans[lv] = p
        state = f"cost {p.cost:.4f}, {p.tour.n_points} points" if p.feasible else p.reason
        say(f"  whole map levels {p.levels}: {state}")
    costs = np.array([plans[lv].cost for lv in lvls], dtype=float)
    best = None
    if np.isfinite(costs).any():
        n = int(np.nanargmin(costs))
        best = ((lvls[n], int(K)), float(costs[n]))
    seconds = _stage_seconds(ctx, sets, list(plans.values()))
    seconds["total"] = float(sum(seconds.values()))
    seconds["wall"] = time.perf_counter() - t_wall
    return BaselineRow(
        pairs=tuple((lv, int(K)) for lv in lvls),
        costs=costs,
        plans=plans,
        best=best,
        seconds=seconds,
    )
