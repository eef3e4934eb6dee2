"""SingleHeight and TwoHeights on one zone (thesis Algorithms 3 and 4), the whole-map baseline.

Each function plans *one* tour, for one level (SingleHeight) or one pair of levels
(TwoHeights): the thesis's loops over the levels and its choice of the cheapest tour
are done by `dicpp.planning.configuration`, which needs every tour of the loop anyway
(they are the rows and columns of the thesis tables).

* ``single_height(env, zone, h, alpha)`` -- the "2phases" of Algorithm 3: Art Gallery
  at level ``h`` over the free ground cells of ``zone``, Theta* distances between the
  chosen points and the depot, TSP from the depot.
* ``two_heights(env, zone, h, alpha, options=PlanOptions(K=1))`` -- one pass of
  Algorithm 4's loop: Art Gallery at ``h``, then Art Gallery at ``K`` on the ground
  cells ``h`` left uncovered, Theta*, TSP over the union. ``h == K`` is the tour at
  ``K`` alone (the tables' "h1" column).
* ``whole_map(env, h, alpha)`` -- `two_heights` over ``env.whole_zone()``, the "CPP
  on the entire map" baseline.

Every planner takes the same `dicpp.planning.options.PlanOptions` (K, perception
cost, TSP engine and time limit, seed) and an optional shared
`dicpp.planning.context.PlanningContext` (coverage sets, Art Gallery runs, one
Theta* table; sub-seeds are described there).

A level that cannot see every free ground cell of the zone gives an infeasible
`ZonePlan` (``feasible=False``, the reason and the number of uncovered cells), not
an exception, so a table can show "—" there. Each plan computed (not one read back
from the context) is logged at INFO on this module's logger, one line with its cost
and number of points or the reason it is infeasible.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment, Zone
>>> env = Environment(np.zeros((3, 6, 6), bool), [0, 2, 4], cell_m=2.0)
>>> zone = Zone("all", 1, np.ones((6, 6), bool))
>>> plan = single_height(env, zone, 2, 80.0)       # radius 11 cells: one point
>>> plan.feasible, plan.tour.n_points, plan.levels
(True, 1, (2,))
>>> p = plan.tour.points[0]
>>> bool(np.isclose(plan.tour.cost, 2 * np.hypot(np.hypot(p[2], p[1]), 2.0)))
True
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from dicpp.errors import NotDividedError, PlanInputError
from dicpp.planning.context import CoveringSet, PlanningContext, planning_context, subseed, zone_key
from dicpp.planning.options import DEFAULT_OPTIONS, PlanOptions
from dicpp.planning.tour import Tour, tour_from_sequence
from dicpp.tsp import solve_tsp
from dicpp.world.environment import Environment, Zone

__all__ = [
    "ZonePlan", "agp_kwargs", "check_divided", "covering_sets", "order_covering_set",
    "single_height", "two_heights", "whole_map",
]  # fmt: skip

logger = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class ZonePlan:
    """One SingleHeight or TwoHeights tour of a zone, or why there is none.

    Attributes
    ----------
    feasible : bool
        False when some free ground cell of the zone is seen from none of the levels.
    tour : Tour or None
        The tour (None when infeasible).
    zone : str
    levels : tuple of int
        (h,) for SingleHeight; (K, h) sorted for TwoHeights, (K,) when h == K.
    reason : str
        Why the plan is infeasible ("" when feasible).
    n_uncovered : int
        Free ground cells of the zone left uncovered (0 when feasible).
    seconds : dict of str to float
        Stage times (see `PlanningContext`); the tour's own ``seconds`` when feasible.
    work : dict of str to int
        Stage work counts, as ``seconds`` (`dicpp.planning.options.WORK_KEYS`).
    algorithm : str
        "single_height" or "two_heights".
    uncovered : ndarray of int64, shape (n_uncovered, 2)
        (row, col) of the uncovered cells.
    """

    feasible: bool
    tour: Tour | None
    zone: str
    levels: tuple[int, ...]
    reason: str = ""
    n_uncovered: int = 0
    seconds: dict[str, float] = field(default_factory=dict)
    algorithm: str = ""
    uncovered: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    work: dict[str, int] = field(default_factory=dict)

    @property
    def cost(self) -> float:
        """Tour cost (thesis eq. 3.1), nan when infeasible."""
        return self.tour.cost if self.tour is not None else float("nan")

    def summary(self) -> str:
        """``cost 12.3456, 4 points``, or the reason when infeasible (the log lines' tail)."""
        if not self.feasible:
            return self.reason
        return f"cost {self.cost:.4f}, {self.tour.n_points} points"


def agp_kwargs(options: PlanOptions) -> dict:
    """The keyword arguments of `PlanningContext.covering_set` that ``options`` decides.

    >>> agp_kwargs(PlanOptions(seed=2, agp="exact"))
    {'seed': 2, 'agp': <AgpMethod.exact: 'exact'>, 'agp_node_limit': 10000}
    """
    return {"seed": options.seed, "agp": options.agp, "agp_node_limit": options.agp_node_limit}


def _zone(env: Environment, zone: Zone | str) -> Zone:
    if isinstance(zone, str):
        for z in env.zones():
            if z.name == zone:
                return z
        if zone == "map":
            return env.whole_zone()
        raise PlanInputError(
            f"zone: no zone named {zone!r}; zones are {[z.name for z in env.zones()]}"
        )
    if not isinstance(zone, Zone):
        raise PlanInputError(f"zone: expected a Zone or a zone name, got {type(zone).__name__}")
    if zone.mask.shape != env.shape:
        raise PlanInputError(f"zone {zone.name!r}: mask is {zone.mask.shape}, map is {env.shape}")
    return zone


# -- one plan from its covering set --------------------------------------------------------


def _uncovered_plan(cs: CoveringSet) -> ZonePlan:
    name = cs.zone.name
    where = f"level {cs.level}" if cs.K in (0, cs.level) else f"levels {cs.level} and {cs.K}"
    return ZonePlan(
        feasible=False,
        tour=None,
        zone=name,
        levels=cs.levels,
        reason=f"{len(cs.uncovered)} free ground cells of zone {name!r} are not seen "
        f"from {where} (first: {tuple(int(v) for v in cs.uncovered[0])})",
        n_uncovered=len(cs.uncovered),
        seconds=dict(cs.seconds),
        algorithm=cs.algorithm,
        uncovered=cs.uncovered,
        work=dict(cs.work),
    )


def _ordered_plan(ctx: PlanningContext, cs: CoveringSet, options: PlanOptions) -> ZonePlan:
    """Theta* distances over the depot and the covering points, then the TSP (or why not)."""
    name = cs.zone.name
    table = ctx.ensure_points(cs.points)
    rows = table.rows(cs.points)
    sub = np.concatenate([[0], rows]).astype(np.int64)
    D = table.D[np.ix_(sub, sub)]
    seconds = dict(cs.seconds)
    seconds["theta_star"] = (len(rows) + 1) * ctx.row_seconds()
    work = {**cs.work, **table.work}  # the whole table's searches (`SHARED_WORK`)
    if not np.isfinite(D).all():
        # Row 0 is the depot: its first infinite entry is a point the depot cannot reach.
        cut = np.flatnonzero(~np.isfinite(D[0]))
        bad = int(cut[0]) if cut.size else int(np.argwhere(~np.isfinite(D))[0][1])
        return ZonePlan(
            feasible=False,
            tour=None,
            zone=name,
            levels=cs.levels,
            reason=f"covering point {tuple(int(v) for v in table.dm.points[sub[bad]])} of zone "
            f"{name!r} is not connected to the depot",
            seconds=seconds,
            algorithm=cs.algorithm,
            work=work,
        )
    seed = subseed(options.seed, "tsp", cs.algorithm, name, cs.level, cs.K)
    res = solve_tsp(D, **options.tsp_kwargs(seed=seed))
    seconds["tsp"] = res.seconds
    work.update({f"tsp_{k}": int(v) for k, v in res.work.items()})
    order = np.asarray(res.order, dtype=np.int64)
    tour = tour_from_sequence(
        table,
        sub[order[1:]],
        perception=options.perception,
        zone=name,
        levels=cs.levels,
        seconds=seconds,
        tsp_solver=res.solver,
        tsp_gap=res.gap,
        tsp_optimal=res.optimal,
        tsp_clock=res.stopped_by_clock,
        work=work,
    )
    return ZonePlan(
        feasible=True,
        tour=tour,
        zone=name,
        levels=cs.levels,
        seconds=dict(seconds),
        algorithm=cs.algorithm,
        work=dict(work),
    )


def order_covering_set(ctx: PlanningContext, cs: CoveringSet, options: PlanOptions) -> ZonePlan:
    """The plan of a covering set made elsewhere: Theta* and the TSP, or why there is none.

    What every zone plan does after its Art Gallery step (infeasible when ``cs`` leaves
    cells uncovered or a point is cut off from the depot), for a planner that chose
    its own covering set (`dicpp.planning.hybrid`); not cached in ``ctx.plans``.
    """
    return _uncovered_plan(cs) if len(cs.uncovered) else _ordered_plan(ctx, cs, options)


def _plan(ctx: PlanningContext, cs: CoveringSet, options: PlanOptions) -> ZonePlan:
    """The plan of ``cs`` under ``options``: from the context, else computed and logged."""
    # cs.K is in the key (the fixed level the covering set was built with, 0 for
    # SingleHeight); options.K is not, as it only chose cs. Every other option is (an
    # in-memory key of the context: nothing stored spells it).
    key = (cs.algorithm, zone_key(cs.zone), cs.level, cs.K, *options.key(without=("K",)))
    plan = ctx.plans.get(key)
    if plan is None:
        plan = _uncovered_plan(cs) if len(cs.uncovered) else _ordered_plan(ctx, cs, options)
        ctx.plans[key] = plan
        what = "whole map" if cs.zone.mask.all() else f"{cs.zone.name} (type {cs.zone.type})"
        logger.info(
            "%s %g deg %s levels %s: %s",
            ctx.env.name, ctx.alpha_deg, what, plan.levels, plan.summary(),
        )  # fmt: skip
    return plan


# -- the planners -------------------------------------------------------------------------


def single_height(
    env: Environment,
    zone: Zone | str,
    level: int,
    alpha_deg: float,
    *,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
) -> ZonePlan:
    """SingleHeight's "2phases" at one level (thesis Algorithm 3).

    Art Gallery at ``level`` over the zone's free ground cells, Theta* distances
    over the chosen points and the depot (row 0), TSP from the depot, `Tour` along
    the Theta* paths.

    Parameters
    ----------
    env : Environment
    zone : Zone or str
        The zone (or its name; "map" is the whole map).
    level : int
        Flight level 1 .. K-1.
    alpha_deg : float
        Half apex angle of the camera cone, degrees.
    options : PlanOptions
        Perception cost P per covering point (thesis eq. 3.1), the TSP engine and
        time limit (`dicpp.tsp.solve_tsp`), and the seed of the Art Gallery
        tie-breaks and the TSP (`dicpp.planning.context`); ``K`` is not used here.
    ctx : PlanningContext, optional
        Shared caches of the configuration (a fresh one when None).

    Returns
    -------
    ZonePlan
        Infeasible (not raised) when some free ground cell of the zone is not seen
        from ``level``.

    Raises
    ------
    PlanInputError
        On a bad level, zone, options or context.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment, Zone
    >>> occ = np.zeros((3, 4, 4), bool); occ[2, :, 2:] = True   # a roof over the east half
    >>> env = Environment(occ, [0, 2, 4], cell_m=2.0)
    >>> plan = single_height(env, Zone("z", 2, np.ones((4, 4), bool)), 2, 30.0)
    >>> plan.feasible, plan.n_uncovered      # column 2 is seen obliquely, column 3 is not
    (False, 4)
    """
    options = PlanOptions.check(options)
    ctx = planning_context(env, alpha_deg, ctx)
    cs = ctx.covering_set(_zone(env, zone), level, None, **agp_kwargs(options))
    return _plan(ctx, cs, options)


def two_heights(
    env: Environment,
    zone: Zone | str,
    level: int,
    alpha_deg: float,
    *,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
) -> ZonePlan:
    """One pair (h = ``level``, K = ``options.K``) of TwoHeights (thesis Algorithm 4).

    Art Gallery at ``level``; Art Gallery at ``K`` on the free ground cells of the
    zone that ``level`` leaves uncovered; Theta* and TSP over the union.
    ``level == K`` gives the tour at ``K`` alone (the thesis tables' "h1" column).
    Parameters as in `single_height`; ``options.K`` is the fixed level (thesis: the
    lowest flight level, 1).

    Returns
    -------
    ZonePlan
        ``levels`` is ``(K, level)`` sorted, or ``(K,)``; infeasible when some free
        ground cell stays uncovered after ``K``.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment, Zone
    >>> occ = np.zeros((3, 4, 4), bool); occ[2, :, 2:] = True   # a roof over the east half
    >>> env = Environment(occ, [0, 2, 4], cell_m=2.0)
    >>> plan = two_heights(env, Zone("z", 2, np.ones((4, 4), bool)), 2, 30.0)
    >>> plan.feasible, plan.levels, sorted(set(plan.tour.points[:, 0].tolist()))
    (True, (1, 2), [1, 2])
    """
    options = PlanOptions.check(options)
    ctx = planning_context(env, alpha_deg, ctx)
    z = _zone(env, zone)
    cs = ctx.covering_set(z, level, ctx.check_level(options.K, "K"), **agp_kwargs(options))
    return _plan(ctx, cs, options)


def whole_map(
    env: Environment,
    level: int,
    alpha_deg: float,
    *,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
) -> ZonePlan:
    """TwoHeights at (``level``, ``options.K``) over the undivided map: "CPP on the entire map".

    The zone is ``env.whole_zone()`` (named "map"); parameters as in `two_heights`.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 5, 5), bool), [0, 2, 4], cell_m=2.0)
    >>> plan = whole_map(env, 2, 80.0)
    >>> plan.zone, plan.levels, plan.tour.n_points
    ('map', (1, 2), 1)
    """
    return two_heights(env, env.whole_zone(), level, alpha_deg, options=options, ctx=ctx)


def check_divided(env: Environment) -> None:
    """Raise `NotDividedError` unless ``env`` is divided into at least two zones."""
    if env.division is None or len(env.division) < 2:
        what = "no division" if env.division is None else "a single zone"
        raise NotDividedError(
            f"env {env.name!r}: has {what}; plan_configuration merges zone tours, "
            "use dicpp.planning.zones.whole_map / dicpp.planning.configuration.whole_map_row "
            "for an undivided map"
        )


# -- the covering sets and the table, without any TSP ----------------------------------


def covering_sets(
    env: Environment,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
    whole: bool = False,
) -> tuple[PlanningContext, tuple[Zone, ...], tuple[int, ...], tuple[CoveringSet, ...]]:
    """The covering sets of every cell's zone plans and their one Theta* table, no TSP.

    The same sets, in the same order, and so the same table as
    `dicpp.planning.configuration.plan_zone_tours` (``whole=False``) and
    `dicpp.planning.configuration.whole_map_row` (``whole=True``) plan with, and
    `dicpp.planning.pruning` bounds before any TSP.

    Returns
    -------
    ctx : PlanningContext
        Holds the sets and the table (``ctx.table``).
    zones : tuple of Zone
        Type-1 zones first, then type-2 zones (``(env.whole_zone(),)`` when ``whole``).
    levels : tuple of int
    sets : tuple of CoveringSet
        Zone by zone, level by level.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
    >>> ctx, zones, lv, sets = covering_sets(env, 70.0, whole=True)
    >>> [z.name for z in zones], lv, len(sets), ctx.n_builds, ctx.plans
    (['map'], (1, 2), 2, 1, {})
    """
    if not whole:
        check_divided(env)
    options = PlanOptions.check(options)
    ctx = planning_context(env, alpha_deg, ctx)
    K = ctx.check_level(options.K, "K")
    lvls = ctx.check_levels(levels)
    if whole:
        zones: tuple[Zone, ...] = (env.whole_zone(),)
    else:
        zones = tuple(z for t in (1, 2) for z in env.division if z.type == t)
    sets = tuple(
        ctx.covering_set(z, lv, K if whole or z.type == 2 else None, **agp_kwargs(options))
        for z in zones
        for lv in lvls
    )
    ctx.table_for(sets)
    return ctx, zones, lvls, sets
