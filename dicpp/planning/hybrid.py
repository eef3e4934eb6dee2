"""The survey grid completed to full coverage: survey lines, then Art Gallery over what they miss.

Galceran et al. (the thesis's bibliography) pair a boustrophedon sweep of the open
area with viewpoints planned for what the sweep cannot see. `plan_survey_hybrids`
does that with dicpp's own pieces, at each flight level h of the map itself (no level
is added, unlike `dicpp.planning.lawnmower.survey_environment`):

1. **Survey lines.** The photo points of `dicpp.planning.lawnmower.sweep_pattern` at
   h, in their boustrophedon order; a photo inside an obstacle voxel is dropped (a
   pilot's tool would not put one there). What they see is read from the level's
   coverage sets (`dicpp.planning.context.PlanningContext.coverage`: the same sensing
   rule, with occlusion and roofs).
2. **Art Gallery over the missed cells.** The free ground cells no photo sees are the
   targets of TwoHeights' covering step (`PlanningContext.targeted_set`): Art Gallery
   at h over them, then at K (``options.K``, thesis 1) over what h leaves uncovered;
   the points are ordered by the TSP over their Theta* distances
   (`dicpp.planning.zones.order_covering_set`).
3. **One tour.** One Theta* table over the depot and every point of every level
   (`PlanningContext.ensure_points`, built once); the survey's photos are flown in
   their order along the table's paths (a straight line where the leg is free, around
   the obstacle where it is not), and the two cycles are joined by Merge 2 (thesis
   Algorithm 6, both roles: `dicpp.planning.merge.merge2`), which keeps each cycle's
   order and splices one into the other.

The tour visits every survey photo that is not inside an obstacle and sees every free
ground cell: it validates like every planner's (`dicpp.planning.tour.validate`, the
whole ground). Where the survey sees everything (no roof, no occlusion), the Art
Gallery has no target and the tour is the survey's (Merge 2 may enter its cycle at a
cheaper point). A level is infeasible when a point is cut off from the depot or a cell
stays unseen after K.

Seconds of a tour: ``sensing`` the coverage sets of its levels, ``art_gallery`` the
placing of the photos and the Art Gallery calls, ``theta_star`` (points + 1) x the
table's mean seconds per row, ``tsp`` the solve over the Art Gallery points, ``merge``
Merge 2.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> occ = np.zeros((3, 8, 12), bool); occ[2, 2:5, 3:7] = True   # a roof at level 2
>>> env = Environment(occ, [0, 2, 4], cell_m=2.0)
>>> plan = plan_survey_hybrids(env, 60.0)[2]
>>> plan.feasible, plan.n_survey, plan.survey_coverage < 1, plan.n_agp > 0
(True, 6, True, True)
>>> from dicpp.planning.tour import validate
>>> validate(env, plan.tour, env.free_ground, alpha_deg=60.0)   # sees every cell
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from dicpp.planning.context import PlanningContext, planning_context
from dicpp.planning.lawnmower import SweepPattern, sweep_pattern
from dicpp.planning.merge import merge2
from dicpp.planning.options import DEFAULT_OPTIONS, PlanOptions, Stage
from dicpp.planning.tour import PointTable, Tour, tour_from_sequence
from dicpp.planning.zones import ZonePlan, agp_kwargs, order_covering_set
from dicpp.world.environment import Environment

__all__ = ["ALGORITHM", "HybridPlan", "plan_survey_hybrids", "survey_photos"]

logger = logging.getLogger(__name__)

#: The step name of the hybrid: its covering sets' ``algorithm`` and sub-seed part.
ALGORITHM = "survey_hybrid"
#: Zone names of the two parts (the merged tour's zone is ``"survey+missed"``).
SURVEY_ZONE, MISSED_ZONE = "survey", "missed"


@dataclass(frozen=True, eq=False)
class HybridPlan:
    """The survey lines and the Art Gallery tour of one level, and the tour joining them.

    Attributes
    ----------
    level, K : int
        The survey's level h and TwoHeights' fixed level.
    pattern : SweepPattern
        The sweep of h (every photo, also those dropped inside obstacles).
    survey : ZonePlan
        The survey photos flown in their order (zone ``"survey"``).
    agp : ZonePlan
        The Art Gallery points over the missed cells, ordered by the TSP (zone
        ``"missed"``; an empty tour when the survey sees everything).
    tour : Tour or None
        The two joined by Merge 2; None when either part is infeasible.
    survey_seen : ndarray of bool, shape (R, C)
        Free ground cells some survey photo sees.
    survey_coverage : float
        ``survey_seen`` cells / free ground cells.
    n_dropped : int
        Photos of the pattern inside an obstacle voxel (not flown).
    reason : str
        Why there is no tour ("" when there is one).
    seconds : dict of str to float
        Stage seconds of the tour (module docstring).
    """

    level: int
    K: int
    pattern: SweepPattern
    survey: ZonePlan
    agp: ZonePlan
    tour: Tour | None
    survey_seen: np.ndarray
    survey_coverage: float
    n_dropped: int = 0
    reason: str = ""
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return self.tour is not None

    @property
    def n_survey(self) -> int:
        """Survey photos flown."""
        return int(self.survey.tour.n_points) if self.survey.tour is not None else -1

    @property
    def n_agp(self) -> int:
        """Art Gallery points added for the cells the survey misses (-1: infeasible)."""
        return int(self.agp.tour.n_points) if self.agp.tour is not None else -1


def survey_photos(env: Environment, pattern: SweepPattern) -> tuple[np.ndarray, int]:
    """The pattern's photos outside obstacles, in flight order, and how many were dropped.

    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((2, 3, 9), bool); occ[1, 1, 4] = True
    >>> env = Environment(occ, [0, 2], cell_m=2.0)
    >>> photos, dropped = survey_photos(env, sweep_pattern(env, 1, 60.0))
    >>> photos[:, 2].tolist(), dropped          # the middle photo is in the obstacle
    ([1, 7], 1)
    """
    p = pattern.photos
    free = ~env.occ[p[:, 0], p[:, 1], p[:, 2]]
    return p[free].copy(), int((~free).sum())


def _seen(ctx: PlanningContext, level: int, photos: np.ndarray) -> np.ndarray:
    """(R, C) bool: the free ground cells the photos see, from the level's coverage sets."""
    cov = ctx.coverage(level)
    seen = np.zeros(ctx.env.shape, bool)
    if len(photos):
        rows = cov.viewpoint_index(ctx.env.shape)[photos[:, 1], photos[:, 2]]
        cols = np.unique(cov.matrix[rows].indices)
        seen[cov.ground[cols, 0], cov.ground[cols, 1]] = True
    return seen


def _part(name: str, levels, tour: Tour | None, reason: str = "", seconds=None) -> ZonePlan:
    return ZonePlan(feasible=tour is not None, tour=tour, zone=name, levels=tuple(levels),
                    reason=reason, seconds=dict(seconds or {}), algorithm=ALGORITHM)  # fmt: skip


def _survey_part(table: PointTable, level: int, photos: np.ndarray, options: PlanOptions,
                 seconds: dict) -> ZonePlan:
    """The survey photos flown in order along the table's paths (or the first cut off)."""
    rows = table.rows(photos) if len(photos) else np.zeros(0, np.int64)
    cut = np.flatnonzero(~np.isfinite(table.D[0, rows]))
    if cut.size:
        p = tuple(int(v) for v in photos[cut[0]])
        return _part(SURVEY_ZONE, (level,), None,
                     f"survey photo {p} is not connected to the depot", seconds)  # fmt: skip
    tour = tour_from_sequence(table, rows, perception=options.perception, zone=SURVEY_ZONE,
                              levels=(level,), seconds=seconds)  # fmt: skip
    return _part(SURVEY_ZONE, (level,), tour, seconds=seconds)


def _empty_part(table: PointTable, levels, options: PlanOptions) -> ZonePlan:
    tour = tour_from_sequence(table, [], perception=options.perception, zone=MISSED_ZONE,
                              levels=tuple(levels))  # fmt: skip
    return _part(MISSED_ZONE, levels, tour)


def plan_survey_hybrids(
    env: Environment,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    ctx: PlanningContext | None = None,
) -> dict[int, HybridPlan]:
    """The survey-plus-Art-Gallery tour of every level (module docstring), by level.

    Parameters
    ----------
    env : Environment
    alpha_deg : float
        Half apex angle of the camera, degrees.
    levels : sequence of int, optional
        The survey levels h (default: every flight level of the map).
    options : PlanOptions
        K (the Art Gallery's second level), the perception cost, the TSP engine of the
        Art Gallery points' tour, the seed (sub-seeds ``subseed(seed, "survey_hybrid",
        "map", h)`` and ``"survey_hybrid_k"``), the set cover.
    ctx : PlanningContext, optional
        Shared coverage sets (its table gets this plan's points: pass a sibling to keep
        another plan's table apart).

    Returns
    -------
    dict of int to HybridPlan
    """
    options = PlanOptions.check(options)
    ctx = planning_context(env, alpha_deg, ctx)
    K = ctx.check_level(options.K, "K")
    lvls = ctx.check_levels(levels)
    zone = env.whole_zone()
    free = env.free_ground
    parts = {}
    for h in lvls:  # every covering point first, so that the table is built once
        t0 = time.perf_counter()
        pattern = sweep_pattern(env, h, alpha_deg)
        photos, dropped = survey_photos(env, pattern)
        placed = time.perf_counter() - t0
        seen = _seen(ctx, h, photos)
        cs = ctx.targeted_set(zone, free & ~seen, h, K, step=ALGORITHM, **agp_kwargs(options))
        parts[h] = (pattern, photos, dropped, placed, seen, cs)
    ctx.ensure_points(np.concatenate(
        [p[1] for p in parts.values()]
        + [p[5].points for p in parts.values() if not len(p[5].uncovered)]))  # fmt: skip
    table = ctx.table
    per_row = ctx.row_seconds()
    n_free = max(1, int(free.sum()))
    out = {}
    for h, (pattern, photos, dropped, placed, seen, cs) in parts.items():
        used = sorted({h, *(int(p[0]) for p in cs.points)})
        sensing = sum(ctx.coverage_seconds.get(k, 0.0) for k in used)
        survey = _survey_part(table, h, photos, options, {
            Stage.art_gallery.value: placed,
            Stage.theta_star.value: (len(photos) + 1) * per_row})  # fmt: skip
        if len(cs.points) == 0 and not len(cs.uncovered):
            agp = _empty_part(table, cs.levels, options)
        else:
            agp = order_covering_set(ctx, cs, options)
        seconds = {Stage.sensing.value: sensing,
                   Stage.art_gallery.value: placed + cs.seconds["art_gallery"],
                   Stage.theta_star.value: (len(photos) + len(cs.points) + 1) * per_row,
                   Stage.tsp.value: agp.seconds.get("tsp", 0.0), Stage.merge.value: 0.0}
        tour, reason = None, "; ".join(p.reason for p in (survey, agp) if not p.feasible)
        if not reason:
            t1 = time.perf_counter()
            merged = merge2(survey.tour, agp.tour, table, both_roles=True)
            seconds[Stage.merge.value] = time.perf_counter() - t1
            tour = replace(merged, seconds=dict(seconds))
        plan = HybridPlan(level=h, K=K, pattern=pattern, survey=survey, agp=agp, tour=tour,
                          survey_seen=seen, survey_coverage=float(seen.sum() / n_free),
                          n_dropped=dropped, reason=reason, seconds=seconds)  # fmt: skip
        logger.info(
            "%s %g deg survey h%d + AGP: %d photos (%d dropped) see %.1f %%, %s",
            env.name, ctx.alpha_deg, h, len(photos), dropped, 100 * plan.survey_coverage,
            f"{plan.n_agp} points added, cost {tour.cost:.4f}" if tour is not None else reason,
        )  # fmt: skip
        out[h] = plan
    return out
