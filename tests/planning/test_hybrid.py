"""Tests of dicpp.planning.hybrid: the survey grid completed to full coverage.

The answers are recounted without the planner's coverage sets: what the survey sees by
the plain-Python sensing reference (``coverage(..., kernel="python")``), what the
tour sees by the validator's own ray casts (`dicpp.planning.tour.validate`).
"""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.errors import TourValidationError
from dicpp.geometry.sensing import coverage
from dicpp.planning.hybrid import plan_survey_hybrids, survey_photos
from dicpp.planning.lawnmower import sweep_pattern
from dicpp.planning.options import PlanOptions
from dicpp.planning.tour import validate
from dicpp.world import Environment


def _roofed() -> Environment:
    """10 x 14 cells, levels 0, 2, 4, 6 m: a shed roofed at levels 2-3 and a tower."""
    occ = np.zeros((4, 10, 14), bool)
    occ[2:, 3:6, 4:9] = True  # a roof over rows 3-5, columns 4-8, open beneath
    occ[:, 7:9, 11] = True  # a tower through every level (its photos are dropped)
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="roofed")


def _seen_by_reference(env: Environment, level: int, alpha: float, photos) -> np.ndarray:
    cov = coverage(env, level, alpha, kernel="python")
    at = {tuple(v): n for n, v in enumerate(cov.viewpoints.tolist())}
    seen = np.zeros(env.shape, bool)
    for p in photos:
        cells = cov.matrix[at[(int(p[1]), int(p[2]))]].indices
        seen[cov.ground[cells, 0], cov.ground[cells, 1]] = True
    return seen


@pytest.mark.parametrize("alpha", [60.0, 80.0])
def test_every_level_validates_on_the_whole_ground(alpha):
    env = _roofed()
    plans = plan_survey_hybrids(env, alpha)
    assert sorted(plans) == [1, 2, 3]  # the map's own flight levels, none added
    for h, plan in plans.items():
        assert plan.feasible, plan.reason
        validate(env, plan.tour, env.free_ground, alpha_deg=alpha)  # coverage 1
        assert set(plan.tour.levels) <= {1, h}


def test_the_tour_flies_every_free_survey_photo_and_sees_what_the_survey_misses():
    env, alpha = _roofed(), 60.0
    for h, plan in plan_survey_hybrids(env, alpha).items():
        pattern = sweep_pattern(env, h, alpha)
        free = [tuple(p) for p in pattern.photos.tolist() if not env.occ[tuple(p)]]
        assert plan.n_dropped == len(pattern.photos) - len(free)
        points = [tuple(p) for p in plan.tour.points.tolist()]
        assert set(free) <= set(points) and len(points) == len(set(points))
        assert plan.n_survey == len(free)
        assert plan.n_survey + plan.n_agp == plan.tour.n_points
        # the survey's share, recounted by the sensing reference
        seen = _seen_by_reference(env, h, alpha, free)
        assert np.array_equal(plan.survey_seen, seen)
        missed = env.free_ground & ~seen
        assert missed.any()  # the roof hides ground from every level
        assert plan.survey_coverage == pytest.approx(seen.sum() / env.free_ground.sum())
        # the Art Gallery tour alone sees every missed cell (the validator's ray casts)
        validate(env, plan.agp.tour, missed, alpha_deg=alpha)
        # and the survey alone does not: its tour fails on the missed cells
        with pytest.raises(TourValidationError, match="not covered"):
            validate(env, plan.survey.tour, missed, alpha_deg=alpha)


def test_the_survey_keeps_its_order_in_the_merged_tour():
    env, alpha = _roofed(), 60.0
    plan = plan_survey_hybrids(env, alpha, levels=[2])[2]
    photos, _ = survey_photos(env, sweep_pattern(env, 2, alpha))
    order = [tuple(p) for p in photos.tolist()]
    pts = [tuple(p) for p in plan.tour.points.tolist()]
    flown = [p for p in pts if p in set(order)]
    # Merge 2 splices one cycle into the other: the survey's cycle, rotated or reversed
    n = len(order)
    cycles = [order[k:] + order[:k] for k in range(n)]
    cycles += [c[::-1] for c in cycles]
    assert flown in cycles


def test_where_the_survey_sees_everything_no_art_gallery_point_is_added():
    env = Environment(np.zeros((3, 9, 13), bool), [0, 2, 4], cell_m=2.0, name="field")
    for alpha in (60.0, 85.0):
        for h, plan in plan_survey_hybrids(env, alpha).items():
            assert plan.survey_coverage == 1.0
            assert plan.n_agp == 0 and plan.n_dropped == 0
            photos = sweep_pattern(env, h, alpha).photos
            assert sorted(map(tuple, plan.tour.points.tolist())) == sorted(
                map(tuple, photos.tolist()))
            validate(env, plan.tour, env.free_ground, alpha_deg=alpha)


def test_a_level_is_infeasible_when_cells_stay_unseen():
    # a roof over level 1 too, closed on every side: nothing can see under it
    occ = np.zeros((3, 8, 8), bool)
    occ[:, 2:7, 2:7] = True
    occ[0, 3:6, 3:6] = False  # a sealed room: free ground no flight level sees
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    plans = plan_survey_hybrids(env, 60.0)
    for plan in plans.values():
        assert not plan.feasible and plan.tour is None
        assert "not seen" in plan.reason


def test_same_seed_same_tour_and_options_reach_the_art_gallery():
    env = _roofed()
    a = plan_survey_hybrids(env, 60.0, levels=[3])[3]
    b = plan_survey_hybrids(env, 60.0, levels=[3])[3]
    assert a.tour.points.tolist() == b.tour.points.tolist() and a.tour.cost == b.tour.cost
    k2 = plan_survey_hybrids(env, 60.0, levels=[3], options=PlanOptions(K=2))[3]
    assert set(k2.tour.levels) <= {2, 3}
    validate(env, k2.tour, env.free_ground, alpha_deg=60.0)
