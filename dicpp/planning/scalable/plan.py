"""The scalable regime: bounded zones planned in parallel on their own voxels, then merged.

What it computes, and how it differs from the faithful pipeline
(`dicpp.planning.configuration.plan_configuration`):

1. `dicpp.planning.scalable.divide.divide_bounded` cuts the map into zones of bounded box.
2. Each zone is planned alone on its crop (`dicpp.planning.scalable.zone.plan_zone`):
   its covering points see its own cells only, its height is chosen by Held-Karp
   bounds before any table is built, and its Theta* table spans its points only.
   The zones run as joblib tasks (loky by default; under
   ``joblib.parallel_config(backend="dask")`` on a ``dask.distributed`` cluster).
3. Cells no crop saw get extra viewpoints chosen on the whole map
   (`dicpp.planning.scalable.cleanup`).
4. Zone points whose every seen cell another point sees are dropped (zone covers do not
   know what their neighbours see), the zones' cycles are merged with the lazy
   whole-map distances of `dicpp.planning.lazy` (a cross-zone distance is searched
   only when the merge asks for it, every zone leg is known already), the extra points
   put in by cheapest insertion, the points redundant on the whole map dropped
   (`dicpp.planning.scalable.redundant`), and the order reoptimised.
5. The tour is validated on the whole map exactly as a faithful whole-map tour is
   (`dicpp.planning.tour.validate` over ``env.free_ground``).

The result depends on the map, alpha, the options and the zone size, not on ``n_jobs``
or on timing: every seed is a `dicpp.planning.context.subseed` of the zone's name.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((3, 12, 12), bool), [0, 2, 4], cell_m=2.0)
>>> r = plan_scalable(env, 60.0, zone_cells=36)
>>> len(r.zones), r.work["zones"], r.cost == r.tour.cost
(4, 4, True)
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from joblib import Parallel, delayed

from dicpp._validators import check_alpha, check_int
from dicpp.errors import PlanInputError, UnreachableCellError
from dicpp.planning.lazy import LazyDistances, lazy_tour, merge_cycles, reoptimise_order
from dicpp.planning.options import PlanOptions
from dicpp.planning.scalable.cleanup import cover_cells, insert_points
from dicpp.planning.scalable.divide import ZONE_CELLS, divide_bounded, zone_box
from dicpp.planning.scalable.redundant import redundant_points
from dicpp.planning.scalable.zone import MARGIN, ZoneResult, plan_zone, zone_task
from dicpp.planning.tour import Tour, validate
from dicpp.world.environment import Environment, Zone

__all__ = ["ScalableResult", "ZonePlanSummary", "plan_scalable"]

logger = logging.getLogger(__name__)

#: Margin of the lazy whole-map searches of the merge (`dicpp.planning.lazy`).
LAZY_MARGIN = 8

#: The stages a `Tour`'s seconds name (the others stay in `ScalableResult.seconds`).
TOUR_STAGES = ("sensing", "art_gallery", "theta_star", "tsp", "merge")


@dataclass(frozen=True)
class ZonePlanSummary:
    """One zone's plan: where, at which level, how big, how long.

    Attributes
    ----------
    name : str
    type : int
    bbox : (int, int, int, int)
        Box of the zone's free ground cells (r0, r1, c0, c1), half-open.
    level : int
        Chosen level h.
    levels : tuple of int
        Levels of the zone's points (h, and K for TwoHeights when used).
    n_points : int
    cycle_cost : float
        The zone's cycle (length + P n) on its crop.
    levels_pruned : tuple of int
        Candidate levels whose table was never built.
    seconds : dict
        "sensing", "art_gallery", "theta_star", "tsp" of this zone.
    theta_star_points : int
        Points of the zone's largest table.
    margin : int
        The crop margin the plan needed.
    n_uncovered : int
        Zone cells its crop did not see (covered by the clean-up).
    """

    name: str
    type: int
    bbox: tuple[int, int, int, int]
    level: int
    levels: tuple[int, ...]
    n_points: int
    cycle_cost: float
    levels_pruned: tuple[int, ...]
    seconds: dict[str, float]
    theta_star_points: int
    margin: int
    n_uncovered: int


@dataclass(frozen=True, eq=False)
class ScalableResult:
    """The merged whole-map tour of the scalable regime and what it took.

    Attributes
    ----------
    tour : Tour
        Validated on the whole map.
    zones : tuple of Zone
        The zones planned (whole-map masks); they tile the map.
    zone_plans : tuple of ZonePlanSummary
    seconds : dict
        Wall seconds of "sensing", "art_gallery", "theta_star", "tsp" (the zones'
        stages, summed over zones: with ``n_jobs`` > 1 they overlap), "zones" (wall
        time of the parallel zone stage), "cleanup", "merge", "validate", "total".
    work : dict
        Deterministic counts: "zones", "covering_points" (of the tour),
        "table_points" (summed over every table built), "lazy_searches",
        "levels_evaluated", "levels_pruned", "extra_points", "dropped_points" (zone
        points left out: chosen by two crops, or redundant).
    peak_table_points : int
    """

    tour: Tour
    zones: tuple[Zone, ...]
    zone_plans: tuple[ZonePlanSummary, ...]
    seconds: dict[str, float]
    work: dict[str, int]
    peak_table_points: int

    @property
    def cost(self) -> float:
        """The tour's cost (thesis eq. 3.1)."""
        return self.tour.cost


def _run_zones(env, zones, alpha, levels, options, margin, n_jobs) -> list[tuple[ZoneResult, int]]:
    """Every zone's result and the margin it needed; margins double where Theta* needs it."""
    tasks = [zone_task(env, z, alpha, levels=levels, options=options, margin=margin) for z in zones]
    out: list[tuple[ZoneResult, int] | None] = [None] * len(zones)
    t0 = time.perf_counter()
    results = Parallel(n_jobs=n_jobs, return_as="generator")(delayed(plan_zone)(t) for t in tasks)
    for i, r in enumerate(results):
        out[i] = (r, margin)
        secs = time.perf_counter() - t0
        logger.info("zone %s (%d of %d) done after %.1f s: level %d, %d points",
                    r.name, i + 1, len(zones), secs, r.level, len(r.points))  # fmt: skip
    limit = max(env.shape)
    for i, zone in enumerate(zones):
        res, m = out[i]
        while res.unreachable:
            if m >= limit:
                raise UnreachableCellError(f"zone {zone.name!r}: two covering points are "
                                           "not connected even on the whole map")  # fmt: skip
            m *= 2
            logger.info("zone %s: a pair is not connected in its crop, margin %d", zone.name, m)
            res = plan_zone(zone_task(env, zone, alpha, levels=levels, options=options, margin=m))
        out[i] = (res, m)
    return out  # type: ignore[return-value]


def _summary(env: Environment, zone: Zone, res: ZoneResult, margin: int) -> ZonePlanSummary:
    return ZonePlanSummary(
        name=res.name, type=res.type, bbox=zone_box(np.asarray(zone.mask) & env.free_ground),
        level=res.level, levels=res.levels, n_points=len(res.points), cycle_cost=res.cost,
        levels_pruned=res.pruned, seconds=dict(res.seconds), theta_star_points=res.table_points,
        margin=margin, n_uncovered=len(res.uncovered),
    )  # fmt: skip


def _kept(results, shape, drop_redundant: bool) -> list[np.ndarray]:
    """Per zone, which of its points the tour keeps.

    Crops overlap (the margins), so two zones may choose the same voxel: a later zone
    drops it (it is visited anyway). With ``drop_redundant``, a point is then dropped
    when every ground cell it sees is seen by another point kept (points that see the
    fewest cells are tried first; a zone's cover counts its own cells only, so points
    near a zone's edge often see what a neighbour's points see too).
    """
    first: dict[tuple[int, int, int], tuple[int, int]] = {}
    keep = []
    for z, r in enumerate(results):
        keys = [tuple(int(c) for c in p) for p in r.points]
        keep.append(np.array([k not in first for k in keys], dtype=bool))
        for i, k in enumerate(keys):
            first.setdefault(k, (z, i))
    if not drop_redundant:
        return keep
    count = np.zeros(shape, dtype=np.int32)
    flat = [[c[:, 0] * shape[1] + c[:, 1] for c in r.seen] for r in results]
    # the copy kept answers for what every copy saw: each saw only its own crop, and a
    # cell outside the kept copy's crop must still count it (else it could be dropped
    # as redundant while it is that cell's only viewpoint)
    for z, r in enumerate(results):
        for i, p in enumerate(r.points):
            z0, i0 = first[tuple(int(c) for c in p)]
            if (z0, i0) != (z, i):
                flat[z0][i0] = np.union1d(flat[z0][i0], flat[z][i])
    for z, cells in enumerate(flat):
        for i, f in enumerate(cells):
            if keep[z][i]:
                np.add.at(count.reshape(-1), f, 1)
    tries = sorted((len(f), z, i) for z, cells in enumerate(flat) for i, f in enumerate(cells))
    for _, z, i in tries:
        f = flat[z][i]
        if keep[z][i] and (count.reshape(-1)[f] >= 2).all():
            keep[z][i] = False
            np.subtract.at(count.reshape(-1), f, 1)
    return keep


def _known_cycles(results, keep, dist) -> list[np.ndarray]:
    """The zones' kept points in cycle order, the legs between kept neighbours known."""
    cycles = []
    for r, kept in zip(results, keep, strict=True):
        m = len(r.points)
        for i in range(m if m > 1 else 0):
            j = (i + 1) % m
            if kept[i] and kept[j]:
                dist.add_known(r.points[i], r.points[j], r.leg_lengths[i], r.legs[i])
        if kept.any():
            cycles.append(r.points[kept])
            if r.table.shape == (m, m):  # every pair of the zone, for the local search
                dist.add_zone(r.points[kept], r.table[np.ix_(kept, kept)], r.box)
        if not kept.all():
            logger.info("zone %s: %d of %d points dropped", r.name, m - int(kept.sum()), m)
    return cycles


def _merge(env, results, dist, alpha, options, secs, drop_redundant):
    """Merged, reoptimised order with the clean-up points inserted; fills ``secs``."""
    depot = (0, int(env.depot[0]), int(env.depot[1]))
    keep = _kept(results, env.shape, drop_redundant)
    cycles = _known_cycles(results, keep, dist)
    t0 = time.perf_counter()
    left = np.concatenate([r.uncovered for r in results]).reshape(-1, 2)
    extra, missed = cover_cells(env, left, alpha, seed=options.seed)
    if len(missed):
        logger.warning("%d ground cells no viewpoint sees (first %s)", len(missed), missed[0])
    have = {tuple(int(c) for c in p) for c in cycles for p in c}
    extra = np.array([p for p in extra if tuple(int(c) for c in p) not in have],
                     dtype=np.int64).reshape(-1, 3)  # fmt: skip
    secs["cleanup"] = time.perf_counter() - t0
    logger.info("clean-up: %d cells left by the zones, %d extra points", len(left), len(extra))
    t0 = time.perf_counter()
    order = merge_cycles(cycles, depot, dist, both_roles=True)
    order = insert_points(order, extra, depot, dist)
    # second pass, on the whole map: what a point sees beyond its crop counts now (at
    # 85 deg a point sees far past the crop's margin), so more points turn out redundant
    drop = redundant_points(env, order, alpha) if drop_redundant else np.zeros(len(order), bool)
    order = reoptimise_order(order[~drop], depot, dist, neighbours=8)
    secs["merge"] = time.perf_counter() - t0
    logger.info("merge: %d zones, %d extra points, %d more points redundant on the whole map, "
                "%.1f s", len(results), len(extra), int(drop.sum()), secs["merge"])  # fmt: skip
    return order, len(extra), int(sum((~k).sum() for k in keep)) + int(drop.sum())


def plan_scalable(
    env: Environment,
    alpha_deg: float,
    *,
    options: PlanOptions | None = None,
    zone_cells: int | None = None,
    n_jobs: int = 1,
    levels: Sequence[int] | None = None,
    margin: int | None = None,
    drop_redundant: bool = True,
) -> ScalableResult:
    """Plan ``env`` at ``alpha_deg`` in the scalable regime (module docstring).

    Parameters
    ----------
    env : Environment
    alpha_deg : float
        Half apex angle of the camera cone, degrees.
    options : PlanOptions, optional
        K, P, the TSP engine, the seed, the Art Gallery cover (default: the defaults).
    zone_cells : int, optional
        Bound on a zone's box (default `dicpp.planning.scalable.divide.ZONE_CELLS`).
    n_jobs : int
        Zones planned at once (joblib; -1: every core). The result does not depend on it.
    levels : sequence of int, optional
        Candidate flight levels h (default: every flight level).
    margin : int, optional
        Cells around a zone's box in its crop (default
        `dicpp.planning.scalable.zone.MARGIN`); doubled for a zone whose points are not
        connected in its crop.
    drop_redundant : bool
        Drop zone points whose every seen cell another kept point sees: zone covers do
        not know what their neighbours see. Before the merge over what each point sees
        in its crop (``_kept``), then over the whole map
        (`dicpp.planning.scalable.redundant.redundant_points`), before the local search.

    Returns
    -------
    ScalableResult

    Raises
    ------
    PlanInputError
        On bad arguments.
    TourValidationError
        When the merged tour fails the whole-map validation (a bug, never expected).
    """
    t_all = time.perf_counter()
    if not isinstance(env, Environment):
        raise PlanInputError(f"env: expected an Environment, got {type(env).__name__}")
    alpha = check_alpha(alpha_deg, error=PlanInputError)
    options = PlanOptions.check(options)
    cells = ZONE_CELLS if zone_cells is None else zone_cells
    m = MARGIN if margin is None else check_int(margin, 1, "margin", PlanInputError)
    lv = tuple(range(1, env.n_levels)) if levels is None else tuple(int(v) for v in levels)
    for v in lv:
        if not 1 <= v < env.n_levels:
            raise PlanInputError(f"levels: {v} is not a flight level (1 .. {env.n_levels - 1})")
    zones = divide_bounded(env, cells).zones
    logger.info("%s: %d zones of at most %d cells", env.name, len(zones), cells)
    t0 = time.perf_counter()
    done = _run_zones(env, zones, alpha, lv, options, m, n_jobs)
    secs = {k: float(sum(r.seconds[k] for r, _ in done))
            for k in ("sensing", "art_gallery", "theta_star", "tsp")}  # fmt: skip
    secs["zones"] = time.perf_counter() - t0
    logger.info("%s: %d zones planned in %.1f s", env.name, len(zones), secs["zones"])
    results = [r for r, _ in done]
    dist = LazyDistances(env, margin=LAZY_MARGIN)
    order, n_extra, n_dropped = _merge(env, results, dist, alpha, options, secs, drop_redundant)
    levels_used = tuple(sorted({int(k) for k in order[:, 0]}))
    tour = lazy_tour(env, order, dist, perception=options.perception, zone="scalable",
                     levels=levels_used, seconds={k: secs[k] for k in TOUR_STAGES})  # fmt: skip
    t0 = time.perf_counter()
    validate(env, tour, env.free_ground, alpha_deg=alpha)
    secs["validate"] = time.perf_counter() - t0
    logger.info("%s: tour validated on the whole map in %.1f s", env.name, secs["validate"])
    secs["total"] = time.perf_counter() - t_all
    logger.info(
        "%s: cost %.1f, %d points, %.1f s", env.name, tour.cost, tour.n_points, secs["total"]
    )
    plans = tuple(_summary(env, z, r, mm) for z, (r, mm) in zip(zones, done, strict=True))
    evaluated = [p for r in results for p in r.per_level if p.cost is not None]
    work = {
        "zones": len(zones),
        "covering_points": tour.n_points,
        "table_points": int(sum(p.n_points for p in evaluated if p.n_points > 1)),
        "lazy_searches": int(getattr(dist, "n_searches", 0)),
        "levels_evaluated": len(evaluated),
        "levels_pruned": int(sum(len(r.pruned) for r in results)),
        "extra_points": int(n_extra),
        "dropped_points": n_dropped,
    }
    return ScalableResult(tour, tuple(zones), plans, secs, work,
                          max((r.table_points for r in results), default=0))  # fmt: skip
