"""Tests of dicpp.planning.lawnmower: the survey sweep's photo points, path and coverage.

The photo points and the path lengths are hand computed from the rule in the module's
docstring; what a sweep sees is recounted by brute force over every (photo, ground
cell) pair with an exact segment-box test written here from the design note (closed
voxel boxes, rational arithmetic), without the sensing kernel.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dicpp.planning.flight import flown_path
from dicpp.planning.lawnmower import clear_level, plan_sweep, survey_environment, sweep_pattern
from dicpp.planning.tour import KIND_COVER, KIND_DEPOT, KIND_VIA, validate
from dicpp.world import Environment

# -- an independent line-of-sight test ---------------------------------------------------


def _touches(p0, p1, lo, hi) -> bool:
    """Whether the segment p0 -> p1 touches the closed box [lo, hi] (exact, Liang-Barsky)."""
    t0, t1 = Fraction(0), Fraction(1)
    for a, b, low, high in zip(p0, p1, lo, hi, strict=True):
        d = b - a
        if d == 0:
            if not low <= a <= high:
                return False
            continue
        ta, tb = (low - a) / d, (high - a) / d
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
        if t0 > t1:
            return False
    return True


def _slabs(env: Environment) -> list[tuple[Fraction, Fraction]]:
    z = [Fraction(float(h)) / Fraction(float(env.cell_m)) for h in env.heights_m]
    mids = [(a + b) / 2 for a, b in zip(z[:-1], z[1:], strict=True)]
    top = z[-1] + (z[-1] - mids[-1])
    return list(zip([Fraction(0), *mids], [*mids, top], strict=True))


def _free(env: Environment, p0, p1) -> bool:
    slabs = _slabs(env)
    for k, i, j in np.argwhere(env.occ).tolist():
        zlo, zhi = slabs[k]
        box = (Fraction(j), Fraction(i), zlo), (Fraction(j + 1), Fraction(i + 1), zhi)
        if _touches(p0, p1, *box):
            return False
    return True


def _centre(env: Environment, k: int, i: int, j: int):
    z = Fraction(float(env.heights_m[k])) / Fraction(float(env.cell_m))
    return (Fraction(2 * j + 1, 2), Fraction(2 * i + 1, 2), z)


def brute_seen(env: Environment, photos, alpha_deg: float) -> np.ndarray:
    """Free ground cells within r of some photo with a free line of sight (design note 2)."""
    seen = np.zeros(env.shape, bool)
    for k, i, j in np.asarray(photos).tolist():
        r = float(env.z[k]) * math.tan(math.radians(alpha_deg)) + 1e-9
        for gi, gj in np.argwhere(env.free_ground).tolist():
            if seen[gi, gj] or (gi - i) ** 2 + (gj - j) ** 2 > r * r:
                continue
            ground = (Fraction(2 * gj + 1, 2), Fraction(2 * gi + 1, 2), Fraction(0))
            seen[gi, gj] = _free(env, _centre(env, k, i, j), ground)
    return seen


def test_the_segment_box_test_touches_edges_and_corners():
    box = ((Fraction(1), Fraction(1), Fraction(0)), (Fraction(2), Fraction(2), Fraction(1)))
    half = Fraction(1, 2)
    assert _touches((0, 0, half), (1, 1, half), *box)  # ends on the box's edge
    assert not _touches((0, 0, half), (Fraction(99, 100), 1, half), *box)
    assert _touches((0, 3, half), (3, 0, half), *box)  # through the corner (1, 2) ... (2, 1)


# -- the rule: where the photos are ------------------------------------------------------


def test_photos_are_where_the_rule_puts_them():
    # 7 x 12 open field, level 2 (z = 2), 60 deg: r = 2 tan 60 = 3.46, a = floor(r / sqrt 2)
    # = 2, spacing 5. Lines of constant row (12 columns >= 7 rows) at rows 2, min(7, 6) = 6;
    # photos at columns 2, 7, min(12, 11) = 11; the second line flown back.
    env = Environment(np.zeros((3, 7, 12), bool), [0, 2, 4], cell_m=2.0)
    p = sweep_pattern(env, 2, 60.0)
    assert (p.half, p.step, p.along_rows, p.lines) == (2, 5, True, (2, 6))
    assert p.photos.tolist() == [
        [2, 2, 2], [2, 2, 7], [2, 2, 11], [2, 6, 11], [2, 6, 7], [2, 6, 2],
    ]  # fmt: skip
    assert p.line_of.tolist() == [0, 0, 0, 1, 1, 1]


def test_a_tall_map_is_swept_along_its_columns_from_the_depot_corner():
    # 10 rows x 4 columns, depot bottom-right (9, 3); level 1 at 70 deg: r = 2.75, a = 1,
    # spacing 3. Lines of constant column (rows > columns) at columns 1, min(4, 3) = 3;
    # the one nearer the depot's column 3 first. Photos at rows 1, 4, 7, min(10, 9) = 9,
    # flown from row 9 (nearer the depot's row) on the first line.
    env = Environment(np.zeros((2, 10, 4), bool), [0, 2], cell_m=2.0, depot=(9, 3))
    p = sweep_pattern(env, 1, 70.0)
    assert (p.half, p.step, p.along_rows, p.lines) == (1, 3, False, (3, 1))
    assert p.photos[:, 1:].tolist() == [
        [9, 3], [7, 3], [4, 3], [1, 3], [1, 1], [4, 1], [7, 1], [9, 1],
    ]  # fmt: skip


def test_a_small_footprint_puts_a_photo_over_every_cell():
    # r = 2 tan 30 = 1.15 < sqrt 2: a = 0, spacing 1
    env = Environment(np.zeros((3, 2, 3), bool), [0, 2, 4], cell_m=2.0)
    p = sweep_pattern(env, 2, 30.0)
    assert p.step == 1
    assert p.photos[:, 1:].tolist() == [[0, 0], [0, 1], [0, 2], [1, 2], [1, 1], [1, 0]]


def test_the_tour_flies_climb_photos_and_descent_with_its_hand_computed_length():
    env = Environment(np.zeros((3, 7, 12), bool), [0, 2, 4], cell_m=2.0)
    plan = plan_sweep(env, 2, 60.0, perception=0.5)
    tour = plan.tour
    assert tour.polyline.tolist() == [
        [0, 0, 0], [2, 0, 0], [2, 2, 2], [2, 2, 7], [2, 2, 11], [2, 6, 11], [2, 6, 7],
        [2, 6, 2], [2, 0, 0], [0, 0, 0],
    ]  # fmt: skip
    assert tour.kinds.tolist() == [KIND_DEPOT, KIND_VIA, *[KIND_COVER] * 6, KIND_VIA, KIND_DEPOT]
    # up 2, sqrt 8 in, 5 + 4 along, 4 across, 4 + 5 back, sqrt(36 + 4) home, down 2
    length = 2 + math.sqrt(8) + 5 + 4 + 4 + 4 + 5 + math.sqrt(40) + 2
    assert tour.length == pytest.approx(length, abs=1e-12)
    assert tour.cost == pytest.approx(length + 0.5 * 6, abs=1e-12)
    assert tour.n_points == plan.n_photos == 6
    validate(env, tour, np.ones(env.shape, bool), alpha_deg=60.0)  # it covers the open field
    fp = flown_path(env, tour.polyline, tour.kinds)
    assert fp.flyable and fp.voxels.tolist() == tour.polyline.tolist()  # no extra legs


# -- coverage ------------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    rows=st.integers(1, 30), cols=st.integers(1, 30), level=st.integers(1, 3),
    alpha=st.sampled_from([20.0, 30.0, 45.0, 60.0, 70.0, 85.0]),
)  # fmt: skip
def test_an_open_field_is_seen_whole(rows, cols, level, alpha):
    env = Environment(np.zeros((4, rows, cols), bool), [0, 2, 4, 6], cell_m=2.0)
    plan = plan_sweep(env, level, alpha)
    assert plan.coverage == 1.0 and plan.seen.all()
    # and the tour validator's own ray casts agree that every cell is seen
    validate(env, plan.tour, np.ones(env.shape, bool), alpha_deg=alpha)


def test_under_a_roof_the_share_is_short_by_exactly_the_roofed_cells():
    # 9 x 9, a 3 x 3 roof at level 1 over free ground, aligned with a photo's tile. At
    # level 3 and 30 deg (r = 1.73, a = 1, spacing 3) each cell is within r of its own
    # tile's photo only, whose ray stays inside the tile; the roof's photo looks straight
    # down on it. So exactly the 9 roofed cells are missed.
    occ = np.zeros((4, 9, 9), bool)
    occ[1, 3:6, 3:6] = True
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    plan = plan_sweep(env, 3, 30.0)
    assert plan.feasible and (4, 4) in {tuple(p[1:]) for p in plan.tour.points.tolist()}
    assert plan.coverage == pytest.approx((81 - 9) / 81, abs=1e-15)
    assert plan.seen.tolist() == (~occ[1]).tolist()


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000), alpha=st.sampled_from([45.0, 60.0, 75.0]),
    density=st.sampled_from([0.1, 0.25]),
)  # fmt: skip
def test_the_share_matches_a_brute_force_recount(seed, alpha, density):
    # obstacles, roofs included, below the sweep level 3 and away from the depot column,
    # so the sweep is flyable and what it sees depends on occlusion
    rng = np.random.default_rng(seed)
    occ = np.zeros((4, 7, 9), bool)
    occ[:3] = rng.random((3, 7, 9)) < density
    occ[:, 0, 0] = False
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    plan = plan_sweep(env, 3, alpha)
    assert plan.feasible
    seen = brute_seen(env, plan.tour.points, alpha)
    assert plan.seen.tolist() == seen.tolist()
    assert plan.coverage == pytest.approx(seen.sum() / env.free_ground.sum(), abs=1e-15)
    for a, b in zip(plan.tour.polyline[:-1], plan.tour.polyline[1:], strict=True):
        assert _free(env, _centre(env, *a), _centre(env, *b))  # collision-free, recounted


# -- collisions and the clear level -------------------------------------------------------


def test_a_sweep_that_would_collide_says_where():
    occ = np.zeros((3, 7, 12), bool)
    occ[:3, 2, 9] = True  # a pillar on the first line, between the photos at columns 7, 11
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    plan = plan_sweep(env, 2, 60.0)
    assert not plan.feasible and plan.tour is None and math.isnan(plan.coverage)
    assert plan.reason == (
        "the sweep at 4 m hits an obstacle on sweep line 1 (row 2), from voxel (2, 2, 7) "
        "to (2, 2, 11), first obstacle voxel (2, 2, 9)"
    )
    zp = plan.zone_plan()
    assert (zp.feasible, zp.levels, zp.reason) == (False, (2,), plan.reason)


def test_a_roof_over_the_depot_blocks_the_climb():
    occ = np.zeros((3, 5, 5), bool)
    occ[1, 0, 0] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    plan = plan_sweep(env, 2, 45.0)
    assert plan.reason.startswith("the sweep at 4 m hits an obstacle on the climb above the depot")
    assert plan.reason.endswith("first obstacle voxel (1, 0, 0)")


def test_the_clear_level_is_added_above_a_map_whose_top_level_is_occupied():
    occ = np.zeros((3, 6, 6), bool)
    occ[:, 2, 3] = True  # a pillar through every level, on the first line (row 2)
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    assert clear_level(env) is None
    top = survey_environment(env)
    assert top.heights_m.tolist() == [0.0, 2.0, 4.0, 6.0] and clear_level(top) == 3
    assert top.zlo[:3].tolist() == env.zlo.tolist() and top.zhi[:3].tolist() == env.zhi.tolist()
    assert (top.occ[:3] == env.occ).all() and not top.occ[3].any()
    assert survey_environment(top) is top
    assert not plan_sweep(top, 2, 60.0).feasible and plan_sweep(top, 3, 60.0).feasible
