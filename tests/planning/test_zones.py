"""SingleHeight / TwoHeights / whole map on small hand-made divided maps.

Two 4-level maps of tests/maps.py (``hand_env`` and ``shed_env``, sketched there; z = 0,
1, 2, 3 cells), 12 x 16 cells, depot (0, 0), west half (columns 0..7) type 1, east half
(columns 8..15) type 2:

* ``hand`` (alpha 85 deg, radii 11.4 / 22.9 / 34.3 cells): a 2 x 2 box on the
  ground only (rows 8-9, cols 3-4) in the west, a 2 x 2 roof at levels 2-3 in the
  east's far corner (rows 10-11, cols 14-15). From level 3 a point above the box
  sees the whole west (a ray from at most 1.5 cells inside the box's edge to a cell
  centre 0.5 beyond it is at z >= 0.75 over the box, whose top is z = 0.5); from
  level 1 a point near the east's centre sees the whole east (radius 11.4 > 7.2,
  and rays from z = 1 stay below the roof's z = 1.5). So each needs one covering
  point and every tour is a sum of straight free segments (checked by hand in the
  docstrings of the tests).
* ``shed`` (alpha 60 deg, radii 1.73 / 3.46 / 5.20): a box two levels high in the
  west (rows 8-9, cols 2-3), and in the east a canopy at levels 2-3 over rows
  5..11, cols 8..15 (to the map's south and east edges), free at levels 0-1.
"""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.errors import PlanInputError
from dicpp.planning.context import PlanningContext, subseed
from dicpp.planning.options import PlanOptions
from dicpp.planning.tour import validate
from dicpp.planning.zones import single_height, two_heights, whole_map
from dicpp.world import Environment, Zone
from tests.maps import DEPOT_XYZ, HAND_SHED_SHAPE, hand_env, shed_env, voxel_xyz

R, C = HAND_SHED_SHAPE


@pytest.fixture(scope="module")
def hand():
    env = hand_env()
    return env, PlanningContext(env, 85.0)


@pytest.fixture(scope="module")
def shed():
    env = shed_env()
    return env, PlanningContext(env, 60.0)


def test_single_height_one_point_cost_is_out_and_back(hand):
    """West at level 3: one covering point p; the tour is depot -> p -> depot.

    The segment from the depot to any point near the box is at z >= 2 over the box
    (it reaches the box after more than 2/3 of its run), so Theta* is Euclidean.
    """
    env, ctx = hand
    plan = single_height(env, "west", 3, 85.0, ctx=ctx)
    assert plan.feasible and plan.reason == "" and plan.n_uncovered == 0
    assert plan.levels == (3,) and plan.algorithm == "single_height"
    t = plan.tour
    assert t.n_points == 1 and t.points[0, 0] == 3
    assert env.division.zone("west").mask[t.points[0, 1], t.points[0, 2]]
    expected = 2 * np.linalg.norm(voxel_xyz(env, t.points[0]) - DEPOT_XYZ)
    assert t.cost == pytest.approx(expected, abs=1e-9)
    validate(env, t, env.division.zone("west").mask, alpha_deg=85.0)


def test_two_heights_at_K_alone_is_one_level_one_point(hand):
    env, ctx = hand
    plan = two_heights(env, "east", 1, 85.0, options=PlanOptions(K=1), ctx=ctx)
    assert plan.feasible and plan.levels == (1,) and plan.algorithm == "two_heights"
    t = plan.tour
    assert t.n_points == 1 and t.points[0, 0] == 1
    # z <= 1 all the way, under the roof (z >= 1.5) and far from the west's box
    expected = 2 * np.linalg.norm(voxel_xyz(env, t.points[0]) - DEPOT_XYZ)
    assert t.cost == pytest.approx(expected, abs=1e-9)
    validate(env, t, env.division.zone("east").mask, alpha_deg=85.0)


def test_perception_adds_P_per_point_and_keeps_the_order(hand):
    env, ctx = hand
    base = two_heights(env, "east", 3, 85.0, ctx=ctx)
    with_p = two_heights(env, "east", 3, 85.0, ctx=ctx, options=PlanOptions(perception=2.5))
    assert with_p.tour is not base.tour
    assert np.array_equal(with_p.tour.points, base.tour.points)
    assert with_p.tour.cost == pytest.approx(base.tour.length + 2.5 * base.tour.n_points)
    validate(env, with_p.tour, env.division.zone("east").mask, alpha_deg=85.0)


def test_shed_ground_is_covered_from_level_1_only(shed):
    """Cells under the canopy at least 3.5 cells from its open (north and west) edges.

    A ray from z_k to such a cell leaves the canopy's footprint b >= 3.5 cells from
    the cell, at height z_k b / D (D its horizontal length), and must be below the
    roof's z = 1.5 there: D > 4b/3 >= 4.67 > r_2 = 3.46 at level 2, D > 2b = 7 >
    r_3 = 5.20 at level 3. No viewpoint sits on the roof. From level 1 rays stay
    below z = 1, so everything is seen.
    """
    env, ctx = shed
    east = env.division.zone("east").mask
    deep = np.zeros((R, C), bool)
    deep[8:12, 11:16] = True
    canopy = np.zeros((R, C), bool)
    canopy[5:12, 8:16] = True
    for h in (2, 3):
        plan = single_height(env, "east", h, 60.0, ctx=ctx)
        assert not plan.feasible and plan.tour is None
        assert plan.n_uncovered == len(plan.uncovered) > 0
        assert "not seen" in plan.reason
        lost = np.zeros((R, C), bool)
        lost[plan.uncovered[:, 0], plan.uncovered[:, 1]] = True
        assert (lost & ~canopy).sum() == 0  # open ground is seen from straight above
        assert (deep & ~lost).sum() == 0

        two = two_heights(env, "east", h, 60.0, ctx=ctx)
        assert two.feasible and two.levels == (1, h)
        lv = two.tour.points[:, 0]
        assert set(lv.tolist()) == {1, h}
        validate(env, two.tour, east, alpha_deg=60.0)
        # Algorithm 4 starts from SingleHeight's level-h points (same sub-seed)
        first = ctx.covering_set(env.division.zone("east"), h).points
        assert {tuple(p) for p in first} == {tuple(p) for p in two.tour.points[lv == h]}
    low = single_height(env, "east", 1, 60.0, ctx=ctx)
    assert low.feasible and set(low.tour.points[:, 0].tolist()) == {1}
    validate(env, low.tour, east, alpha_deg=60.0)


def test_two_heights_with_a_K_that_cannot_see_everything_is_infeasible(shed):
    env, ctx = shed
    plan = two_heights(env, "east", 3, 60.0, options=PlanOptions(K=2), ctx=ctx)
    assert not plan.feasible and plan.levels == (2, 3)
    assert "levels 3 and 2" in plan.reason
    ok = two_heights(env, "east", 1, 60.0, options=PlanOptions(K=2), ctx=ctx)  # 1 sees it all
    assert ok.feasible


def test_type_1_zone_is_feasible_at_every_level_and_tours_validate(shed):
    env, ctx = shed
    west = env.division.zone("west").mask
    for h in (1, 2, 3):
        plan = single_height(env, "west", h, 60.0, ctx=ctx)
        assert plan.feasible and set(plan.tour.points[:, 0].tolist()) == {h}
        assert set(plan.seconds) == {"sensing", "art_gallery", "theta_star", "tsp"}
        assert plan.tour.seconds == plan.seconds
        validate(env, plan.tour, west, alpha_deg=60.0)


def test_whole_map_covers_everything(shed):
    env, ctx = shed
    plan = whole_map(env, 3, 60.0, ctx=ctx.sibling())
    assert plan.feasible and plan.zone == "map" and plan.levels == (1, 3)
    validate(env, plan.tour, np.ones((R, C), bool), alpha_deg=60.0)


def test_same_seed_same_tours():
    """Fresh contexts, same seed: identical points, order and cost (TSPs proven optimal)."""
    runs = []
    for _ in range(2):
        env = shed_env()
        ctx = PlanningContext(env, 60.0)
        seven = PlanOptions(seed=7)
        plans = [single_height(env, "west", h, 60.0, ctx=ctx, options=seven) for h in (1, 2, 3)]
        plans += [two_heights(env, "east", h, 60.0, ctx=ctx, options=seven) for h in (1, 2, 3)]
        assert all(p.tour.tsp_optimal for p in plans)
        runs.append(plans)
    for a, b in zip(*runs, strict=True):
        assert np.array_equal(a.tour.points, b.tour.points)
        assert np.array_equal(a.tour.polyline, b.tour.polyline)
        assert a.tour.cost == b.tour.cost


def test_context_caches_and_shares(shed):
    env, ctx = shed
    z = env.division.zone("west")
    assert ctx.coverage(2) is ctx.coverage(2)
    assert ctx.covering_set(z, 2, seed=0) is ctx.covering_set(z, 2, seed=0)
    a = single_height(env, z, 2, 60.0, ctx=ctx)
    assert single_height(env, "west", 2, 60.0, ctx=ctx) is a  # same plan, same Tour
    # complementary zones' sensing shares add up to the level's full seconds
    east = env.division.zone("east")
    total = ctx.sensing_seconds(z, 2) + ctx.sensing_seconds(east, 2)
    assert total == pytest.approx(ctx.coverage_seconds[2])
    sib = ctx.sibling()
    assert sib.coverage(2) is ctx.coverage(2) and sib.table is None


def test_table_is_extended_only_for_new_points(hand):
    env = hand[0]
    ctx = PlanningContext(env, 85.0)
    single_height(env, "west", 3, 85.0, ctx=ctx)
    assert ctx.n_builds == 1 and len(ctx.table) == 2
    two_heights(env, "east", 1, 85.0, ctx=ctx)
    assert ctx.n_builds == 2 and len(ctx.table) == 3
    single_height(env, "west", 3, 85.0, ctx=ctx, options=PlanOptions(perception=1.0))  # same
    assert ctx.n_builds == 2


def test_subseeds_are_distinct_and_stable():
    a = subseed(0, "art_gallery", "west", 2)
    assert a == subseed(0, "art_gallery", "west", 2)
    others = {
        subseed(1, "art_gallery", "west", 2),
        subseed(0, "art_gallery", "east", 2),
        subseed(0, "art_gallery", "west", 3),
        subseed(0, "tsp", "west", 2),
    }
    assert a not in others and len(others) == 4


def test_bad_inputs_raise_plan_input_errors(hand):
    env, ctx = hand
    with pytest.raises(PlanInputError, match="level"):
        single_height(env, "west", 4, 85.0, ctx=ctx)
    with pytest.raises(PlanInputError, match="level"):
        single_height(env, "west", 0, 85.0, ctx=ctx)
    with pytest.raises(PlanInputError, match="K"):
        two_heights(env, "east", 2, 85.0, options=PlanOptions(K=5), ctx=ctx)
    with pytest.raises(PlanInputError, match="no zone named 'north'"):
        single_height(env, "north", 2, 85.0, ctx=ctx)
    with pytest.raises(PlanInputError, match="ctx"):
        single_height(env, "west", 2, 60.0, ctx=ctx)
    with pytest.raises(PlanInputError, match="seed"):
        single_height(env, "west", 2, 85.0, ctx=ctx, options=PlanOptions(seed=-1))
    with pytest.raises(PlanInputError, match="alpha"):
        PlanningContext(env, 90.0)
    with pytest.raises(PlanInputError, match="mask"):
        single_height(env, Zone("small", 1, np.ones((3, 3), bool)), 2, 85.0, ctx=ctx)


def test_unreachable_covering_point_is_named_in_the_reason():
    """A 1 x 9 map whose columns 3 and 5 are walls at every level (a closed box over
    column 4): built directly, without validation, so free cells east of column 3
    cannot be reached from the depot (0, 0). The reason must name one of those."""
    occ = np.zeros((3, 1, 9), bool)
    occ[:, 0, 3] = True
    occ[:, 0, 5] = True
    occ[2, 0, 4] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    zone = Zone("all", 2, np.ones((1, 9), bool))
    plan = single_height(env, zone, 1, 30.0, ctx=PlanningContext(env, 30.0))
    assert not plan.feasible
    assert "is not connected to the depot" in plan.reason
    named = plan.reason.split("covering point (")[1].split(")")[0]
    level, row, col = (int(v) for v in named.split(","))
    assert (level, row) == (1, 0)
    assert col > 3  # behind the wall at column 3, so truly cut off from the depot
    assert not occ[level, row, col]
