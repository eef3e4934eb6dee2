"""SingleHeight and TwoHeights on one zone (thesis Algorithms 3 and 4), the whole-map baseline.

Each function plans *one* tour, for one level (SingleHeight) or one pair of levels
(TwoHeights): the thesis's loops over the levels and its choice of the cheapest tour
are done by `dicpp.planning.configuration`, which needs every tour of the loop anyway (they are the
rows and columns of the thesis tables).

* ``single_height(env, zone, h, alpha)`` -- the "2phases" of Algorithm 3: Art Gallery
  at level ``h`` over the free ground cells of ``zone``, Theta* distances between the
  chosen points and the depot, TSP from the depot.
* ``two_heights(env, zone, h, alpha, K=1)`` -- one pass of Algorithm 4's loop: Art
  Gallery at ``h``, then Art Gallery at ``K`` on the ground cells ``h`` left
  uncovered, Theta*, TSP over the union. ``h == K`` is the tour at ``K`` alone
  (the tables' "h1" column).
* ``whole_map(env, h, alpha, K=1)`` -- `two_heights` over ``env.whole_zone()``,
  the "CPP on the entire map" baseline.

A level that cannot see every free ground cell of the zone gives an infeasible
`ZonePlan` (``feasible=False``, the reason and the number of uncovered cells), not
an exception, so a table can show "—" there.

`PlanningContext` is shared by every call of one configuration (one environment and
one field of view): it computes each level's coverage sets once, each Art Gallery
once, and keeps one `dicpp.planning.tour.PointTable` whose Theta* rows every tour and every
merge reuse.

Seeds
-----
One ``seed`` drives every random choice. Each random step gets its own sub-seed,
``subseed(seed, *parts)`` = the first 32-bit word of
``np.random.SeedSequence([seed, *parts])``, where string parts enter as their
CRC-32. The Art Gallery at level ``h`` of zone ``z`` uses
``subseed(seed, "art_gallery", z, h)`` (so TwoHeights at (h, K) starts from exactly
the points SingleHeight chooses at ``h``); its completion at ``K`` uses
``subseed(seed, "art_gallery_k", z, h, K)``; the TSP of the tour uses
``subseed(seed, "tsp", algorithm, z, h, K)``. The same seed therefore gives the same
covering points and, when the TSPs are proven optimal, the same tours; an unproven
TSP (a heuristic stopped by its clock) may differ between runs.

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

import time
import zlib
from dataclasses import dataclass, field

import numpy as np

from dicpp._validators import check_alpha, check_level
from dicpp.errors import PlanInputError
from dicpp.geometry.sensing import Coverage, coverage
from dicpp.planning.artgallery import ArtGalleryResult, art_gallery
from dicpp.planning.tour import PointTable, Tour, tour_from_sequence
from dicpp.tsp import solve_tsp
from dicpp.world.environment import Environment, Zone

__all__ = [
    "CoveringSet",
    "PlanInputError",
    "PlanningContext",
    "ZonePlan",
    "single_height",
    "subseed",
    "two_heights",
    "whole_map",
]


def subseed(seed: int, *parts: int | str) -> int:
    """Deterministic 32-bit sub-seed of ``seed`` for the step named by ``parts``.

    Examples
    --------
    >>> subseed(0, "tsp", "west", 3) == subseed(0, "tsp", "west", 3)
    True
    >>> subseed(0, "tsp", "west", 3) != subseed(1, "tsp", "west", 3)
    True
    """
    words = [int(seed)]
    for p in parts:
        words.append(zlib.crc32(p.encode()) if isinstance(p, str) else int(p))
    return int(np.random.SeedSequence(words).generate_state(1)[0])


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

    @property
    def cost(self) -> float:
        """Tour cost (thesis eq. 3.1), nan when infeasible."""
        return self.tour.cost if self.tour is not None else float("nan")


@dataclass(frozen=True, eq=False)
class CoveringSet:
    """The covering points of one zone plan before ordering (the Art Gallery phase).

    Attributes
    ----------
    zone : Zone
    algorithm : str
        "single_height" or "two_heights".
    level, K : int
        The plan's level and (TwoHeights) fixed level; ``K`` is 0 for SingleHeight.
    levels : tuple of int
    points : ndarray of int64, shape (n, 3)
        (level, row, col), level-``h`` points first, in Art Gallery choice order.
    uncovered : ndarray of int64, shape (u, 2)
        Free ground cells of the zone that no chosen point sees.
    seconds : dict
        "sensing" (amortised share, see `PlanningContext`) and "art_gallery".
    """

    zone: Zone
    algorithm: str
    level: int
    K: int
    levels: tuple[int, ...]
    points: np.ndarray
    uncovered: np.ndarray
    seconds: dict[str, float]


def _zone_key(zone: Zone) -> tuple[str, int]:
    return zone.name, zlib.crc32(np.packbits(zone.mask).tobytes())


class PlanningContext:
    """Caches shared by every plan of one configuration (one environment, one alpha).

    * Coverage sets per level, computed on first use; ``coverage_seconds[level]``
      records how long each took.
    * Art Gallery results per (zone, level, targets), with the seconds of each call.
    * One `PointTable` over the depot and every covering point asked for so far
      (`ensure_points`). Points already in the table cost nothing; when new points
      appear the whole table is rebuilt over the union, rerunning Theta* from every
      point, old ones included (``n_builds`` counts builds, ``theta_seconds`` sums
      their time), so callers that know all their points first (as
      `dicpp.planning.configuration.plan_configuration` does) build it once.
    * Finished `ZonePlan` objects per (algorithm, zone, levels, options, seed), so a
      plan asked for twice is the same object with the same `Tour`.

    Stage seconds charged to one tour:

    * ``sensing``: a level's coverage is one whole-map computation; a zone's tour is
      charged, for each level it uses, the share ``n_zone / n_level`` of that level's
      seconds, where ``n_zone`` is the number of the level's viewpoints inside the
      zone and ``n_level`` all of them (the Art Gallery uses the zone's rows only).
      A whole-map tour is charged the full seconds; the shares of complementary
      zones add up to the full seconds.
    * ``art_gallery``: the seconds of the greedy calls the tour's points come from
      (a call reused by several tours is charged to each of them).
    * ``theta_star``: (points of the tour + 1) x the table's mean seconds per row.
    * ``tsp``: the tour's own TSP solve.

    Parameters
    ----------
    env : Environment
    alpha_deg : float
        Half apex angle of the camera cone, degrees.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
    >>> ctx = PlanningContext(env, 60.0)
    >>> ctx.coverage(1) is ctx.coverage(1), sorted(ctx.coverage_seconds)
    (True, [1])
    >>> len(ctx.ensure_points([[1, 0, 1], [2, 3, 3]])), ctx.n_builds
    (3, 1)
    >>> _ = ctx.ensure_points([[2, 3, 3]]); ctx.n_builds        # already there
    1
    """

    def __init__(self, env: Environment, alpha_deg: float) -> None:
        if not isinstance(env, Environment):
            raise PlanInputError(f"env: expected an Environment, got {type(env).__name__}")
        a = check_alpha(alpha_deg, error=PlanInputError)
        self.env = env
        self.alpha_deg = a
        self._coverage: dict[int, Coverage] = {}
        self.coverage_seconds: dict[int, float] = {}
        self._ag: dict[tuple, tuple[ArtGalleryResult, float]] = {}
        self._sets: dict[tuple, CoveringSet] = {}
        self.plans: dict[tuple, ZonePlan] = {}
        self.table: PointTable | None = None
        self.n_builds = 0
        self.theta_seconds = 0.0

    def sibling(self) -> PlanningContext:
        """A context sharing this one's coverage sets, with its own table and plans.

        For planning a different point set (e.g. the whole-map baseline beside a
        divided configuration) without rebuilding one table over both.
        """
        other = PlanningContext(self.env, self.alpha_deg)
        other._coverage = self._coverage
        other.coverage_seconds = self.coverage_seconds
        return other

    # -- sensing ---------------------------------------------------------------
    def check_level(self, level, what: str = "level") -> int:
        """``level`` as an int in 1 .. K-1, else `PlanInputError`."""
        return check_level(level, self.env.n_levels, what, PlanInputError)

    def coverage(self, level: int) -> Coverage:
        """Coverage sets of ``level`` (computed on first use, then cached)."""
        k = self.check_level(level)
        cov = self._coverage.get(k)
        if cov is None:
            t0 = time.perf_counter()
            cov = coverage(self.env, k, self.alpha_deg)
            self.coverage_seconds[k] = time.perf_counter() - t0
            self._coverage[k] = cov
        return cov

    def sensing_seconds(self, zone: Zone, level: int) -> float:
        """Share of ``level``'s coverage seconds charged to a tour of ``zone`` (class doc)."""
        cov = self.coverage(level)
        n = len(cov.viewpoints)
        if n == 0:
            return 0.0
        inside = int(zone.mask[cov.viewpoints[:, 0], cov.viewpoints[:, 1]].sum())
        return self.coverage_seconds[int(level)] * inside / n

    # -- Art Gallery -----------------------------------------------------------
    def _art_gallery(self, zone: Zone, level: int, targets, seed: int, key) -> tuple:
        full = (_zone_key(zone), level, key, seed)
        hit = self._ag.get(full)
        if hit is None:
            cov = self.coverage(level)
            t0 = time.perf_counter()
            res = art_gallery(cov, zone.mask, targets=targets, seed=seed)
            hit = (res, time.perf_counter() - t0)
            self._ag[full] = hit
        return hit

    def covering_set(self, zone: Zone, level: int, K: int | None = None, *, seed: int = 0):
        """Covering points of SingleHeight (``K=None``) or TwoHeights (h=level, K) on ``zone``.

        Cached; see the module docstring for the sub-seeds.

        Returns
        -------
        CoveringSet
        """
        h = self.check_level(level)
        k = None if K is None else self.check_level(K, "K")
        seed = _check_seed(seed)
        key = (_zone_key(zone), h, k, seed)
        cs = self._sets.get(key)
        if cs is not None:
            return cs
        first, t_first = self._art_gallery(
            zone, h, None, subseed(seed, "art_gallery", zone.name, h), "all"
        )
        points = [first.viewpoints]
        ag_seconds = t_first
        sensing = self.sensing_seconds(zone, h)
        uncovered = first.uncovered
        if k is None:
            algorithm, kk, levels = "single_height", 0, (h,)
        else:
            algorithm, kk, levels = "two_heights", k, tuple(sorted({h, k}))
            if k != h and len(first.uncovered):
                # Algorithm 4: U = F(0) \ C(S), covered at K.
                left = np.zeros(self.env.shape, dtype=bool)
                left[first.uncovered[:, 0], first.uncovered[:, 1]] = True
                second, t_second = self._art_gallery(
                    zone, k, left, subseed(seed, "art_gallery_k", zone.name, h, k), ("left", h)
                )
                points.append(second.viewpoints)
                ag_seconds += t_second
                sensing += self.sensing_seconds(zone, k)
                uncovered = second.uncovered
        cs = CoveringSet(
            zone=zone,
            algorithm=algorithm,
            level=h,
            K=kk,
            levels=levels,
            points=np.concatenate(points).astype(np.int64).reshape(-1, 3),
            uncovered=np.asarray(uncovered, dtype=np.int64).reshape(-1, 2),
            seconds={"sensing": sensing, "art_gallery": ag_seconds},
        )
        self._sets[key] = cs
        return cs

    # -- Theta* ----------------------------------------------------------------
    def ensure_points(self, points) -> PointTable:
        """The table, rebuilt over the union if some of ``points`` are not in it yet."""
        pts = np.asarray(points, dtype=np.int64).reshape(-1, 3)
        table = self.table
        if table is not None and all((int(p[0]), int(p[1]), int(p[2])) in table.index for p in pts):
            return table
        old = table.dm.points if table is not None else np.zeros((0, 3), np.int64)
        table = PointTable.build(self.env, np.concatenate([old, pts]))
        self.table = table
        self.n_builds += 1
        self.theta_seconds += table.seconds
        return table

    def row_seconds(self) -> float:
        """Mean Theta* seconds per row of the current table (0 before any build)."""
        if self.table is None or len(self.table) == 0:
            return 0.0
        return self.table.seconds / len(self.table)


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise PlanInputError(f"seed: expected a non-negative integer, got {seed!r}")
    return int(seed)


def _context(env: Environment, alpha_deg: float, ctx: PlanningContext | None) -> PlanningContext:
    if ctx is None:
        return PlanningContext(env, alpha_deg)
    if not isinstance(ctx, PlanningContext):
        raise PlanInputError(f"ctx: expected a PlanningContext, got {type(ctx).__name__}")
    if ctx.env is not env or ctx.alpha_deg != float(alpha_deg):
        raise PlanInputError(
            f"ctx: the context is for environment {ctx.env.name!r} at {ctx.alpha_deg:g} deg, "
            f"not {env.name!r} at {float(alpha_deg):g} deg"
        )
    return ctx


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


def _plan(
    ctx: PlanningContext,
    cs: CoveringSet,
    *,
    perception: float,
    tsp_method: str,
    tsp_time_limit: float | None,
    seed: int,
) -> ZonePlan:
    key = (
        cs.algorithm,
        _zone_key(cs.zone),
        cs.level,
        cs.K,
        float(perception),
        tsp_method,
        tsp_time_limit,
        seed,
    )
    plan = ctx.plans.get(key)
    if plan is not None:
        return plan
    name = cs.zone.name
    if len(cs.uncovered):
        where = f"level {cs.level}" if cs.K in (0, cs.level) else f"levels {cs.level} and {cs.K}"
        plan = ZonePlan(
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
        )
        ctx.plans[key] = plan
        return plan
    table = ctx.ensure_points(cs.points)
    rows = table.rows(cs.points)
    sub = np.concatenate([[0], rows]).astype(np.int64)
    D = table.D[np.ix_(sub, sub)]
    seconds = dict(cs.seconds)
    seconds["theta_star"] = (len(rows) + 1) * ctx.row_seconds()
    if not np.isfinite(D).all():
        # Row 0 is the depot: its first infinite entry is a point the depot cannot reach.
        cut = np.flatnonzero(~np.isfinite(D[0]))
        bad = int(cut[0]) if cut.size else int(np.argwhere(~np.isfinite(D))[0][1])
        plan = ZonePlan(
            feasible=False,
            tour=None,
            zone=name,
            levels=cs.levels,
            reason=f"covering point {tuple(int(v) for v in table.dm.points[sub[bad]])} of zone "
            f"{name!r} is not connected to the depot",
            seconds=seconds,
            algorithm=cs.algorithm,
        )
        ctx.plans[key] = plan
        return plan
    res = solve_tsp(
        D,
        method=tsp_method,
        time_limit=tsp_time_limit,
        seed=subseed(seed, "tsp", cs.algorithm, name, cs.level, cs.K),
    )
    seconds["tsp"] = res.seconds
    order = np.asarray(res.order, dtype=np.int64)
    tour = tour_from_sequence(
        table,
        sub[order[1:]],
        perception=perception,
        zone=name,
        levels=cs.levels,
        seconds=seconds,
        tsp_solver=res.solver,
        tsp_gap=res.gap,
        tsp_optimal=res.optimal,
    )
    plan = ZonePlan(
        feasible=True,
        tour=tour,
        zone=name,
        levels=cs.levels,
        seconds=dict(seconds),
        algorithm=cs.algorithm,
    )
    ctx.plans[key] = plan
    return plan


def single_height(
    env: Environment,
    zone: Zone | str,
    level: int,
    alpha_deg: float,
    *,
    ctx: PlanningContext | None = None,
    perception: float = 0.0,
    tsp_method: str = "auto",
    tsp_time_limit: float | None = None,
    seed: int = 0,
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
    ctx : PlanningContext, optional
        Shared caches of the configuration (a fresh one when None).
    perception : float
        Perception cost P per covering point (thesis eq. 3.1).
    tsp_method, tsp_time_limit :
        Passed to `dicpp.tsp.solve_tsp`.
    seed : int
        Drives the Art Gallery tie-breaks and the TSP (module docstring).

    Returns
    -------
    ZonePlan
        Infeasible (not raised) when some free ground cell of the zone is not seen
        from ``level``.

    Raises
    ------
    PlanInputError
        On a bad level, zone, seed or context.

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
    ctx = _context(env, alpha_deg, ctx)
    z = _zone(env, zone)
    cs = ctx.covering_set(z, level, None, seed=seed)
    return _plan(
        ctx,
        cs,
        perception=perception,
        tsp_method=tsp_method,
        tsp_time_limit=tsp_time_limit,
        seed=_check_seed(seed),
    )


def two_heights(
    env: Environment,
    zone: Zone | str,
    level: int,
    alpha_deg: float,
    *,
    K: int = 1,
    ctx: PlanningContext | None = None,
    perception: float = 0.0,
    tsp_method: str = "auto",
    tsp_time_limit: float | None = None,
    seed: int = 0,
) -> ZonePlan:
    """One pair (h = ``level``, ``K``) of TwoHeights (thesis Algorithm 4).

    Art Gallery at ``level``; Art Gallery at ``K`` on the free ground cells of the
    zone that ``level`` leaves uncovered; Theta* and TSP over the union.
    ``level == K`` gives the tour at ``K`` alone (the thesis tables' "h1" column).
    Parameters as in `single_height`; ``K`` is the fixed level (thesis: the lowest
    flight level, 1).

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
    >>> plan = two_heights(env, Zone("z", 2, np.ones((4, 4), bool)), 2, 30.0, K=1)
    >>> plan.feasible, plan.levels, sorted(set(plan.tour.points[:, 0].tolist()))
    (True, (1, 2), [1, 2])
    """
    ctx = _context(env, alpha_deg, ctx)
    z = _zone(env, zone)
    cs = ctx.covering_set(z, level, ctx.check_level(K, "K"), seed=seed)
    return _plan(
        ctx,
        cs,
        perception=perception,
        tsp_method=tsp_method,
        tsp_time_limit=tsp_time_limit,
        seed=_check_seed(seed),
    )


def whole_map(
    env: Environment,
    level: int,
    alpha_deg: float,
    *,
    K: int = 1,
    ctx: PlanningContext | None = None,
    perception: float = 0.0,
    tsp_method: str = "auto",
    tsp_time_limit: float | None = None,
    seed: int = 0,
) -> ZonePlan:
    """TwoHeights at (``level``, ``K``) over the undivided map: "CPP on the entire map".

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
    return two_heights(
        env,
        env.whole_zone(),
        level,
        alpha_deg,
        K=K,
        ctx=ctx,
        perception=perception,
        tsp_method=tsp_method,
        tsp_time_limit=tsp_time_limit,
        seed=seed,
    )
