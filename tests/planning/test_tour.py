"""Tests of dicpp.planning.tour.validate and its kernels (dicpp.planning._tour_kernels).

The kernels and their twins (dicpp.planning._tour_reference, exact rational segment
test) run the same cases. Expected answers: coverage of a tiny map worked out by hand
(the geometry is in the comments), the twins' agreement on random maps, and tours
corrupted one way at a time, each of which must be rejected by the check that names it.
"""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest

from dicpp.errors import TourValidationError
from dicpp.geometry.grid import column_masks, voxel_grid
from dicpp.geometry.sensing import coverage
from dicpp.planning import _tour_kernels as tk
from dicpp.planning import _tour_reference as tr
from dicpp.planning.artgallery import art_gallery
from dicpp.planning.tour import (
    KIND_COVER,
    KIND_DEPOT,
    KIND_VIA,
    PointTable,
    tour_from_sequence,
    validate,
)
from dicpp.world import Environment
from tests.maps import wall_with_gap

# ----------------------------------------------------------------------------- maps


def pillar_env() -> Environment:
    """5x7 map, z = 0, 1, 2; a pillar at (2, 4) occupying levels 0 and 1 (z up to 1.5)."""
    occ = np.zeros((3, 5, 7), bool)
    occ[:2, 2, 4] = True
    return Environment(occ, [0, 2, 4], cell_m=2.0, name="pillar")


def cells(*ij) -> np.ndarray:
    m = np.zeros((5, 7), bool)
    for i, j in ij:
        m[i, j] = True
    return m


# At 45 deg, r = z (cells). P1 = (1, 2, 1): r = 1, the plus around (2, 1), all in
# free space. P2 = (2, 2, 5): r = 2, offsets with di^2 + dj^2 <= 4:
#   (2, 5), (1, 5), (3, 5), (2, 6), (0, 5), (4, 5): rays in free columns -> seen;
#   (1, 6), (3, 6): the ray passes the corner (x=6, y=2|3) next to free cells -> seen;
#   (1, 4), (3, 4): the ray passes the corner (x=5, y=2|3) at z = 1, touching the
#   pillar's level-1 slab [0.5, 1.5] in cell (2, 4) -> blocked;
#   (2, 3): the ray is over cell (2, 4) for z in [0.5, 1.5] -> blocked;
#   (2, 4) is the pillar (no ground), (2, 7) is outside the map.
P1, P2 = (1, 2, 1), (2, 2, 5)
SEEN = cells(
    (2, 1), (1, 1), (3, 1), (2, 0), (2, 2),
    (2, 5), (1, 5), (3, 5), (2, 6), (0, 5), (4, 5), (1, 6), (3, 6),
)  # fmt: skip


def kernel_args(env, points, alpha):
    pts = np.ascontiguousarray(np.asarray(points, np.int64)[:, 1:])
    zs = np.ascontiguousarray(env.z[np.asarray(points, np.int64)[:, 0]])
    return pts, zs, zs * np.tan(np.radians(alpha))


def corrupt(tour, **changes):
    return dataclasses.replace(tour, **changes)


def seen_by(env, points, alpha, required):
    """Reference coverage of ``required`` from ``points`` (exact segment test)."""
    pts, zs, radii = kernel_args(env, points, alpha)
    return tr.covered_mask(column_masks(env.occ), env.zlo, env.zhi, pts, zs, radii, required)


TWINS = pytest.mark.parametrize("twin", [tk, tr], ids=["kernel", "reference"])


# ----------------------------------------------------------------------------- kernels


def test_twins_share_names_and_signatures():
    for name in tr.__all__:
        kernel = getattr(tk, name).py_func
        ref = getattr(tr, name)
        assert list(inspect.signature(kernel).parameters) == list(inspect.signature(ref).parameters)


@TWINS
def test_covered_mask_matches_hand_computed_coverage(twin):
    env = pillar_env()
    pts, zs, radii = kernel_args(env, [P1, P2], 45.0)
    required = np.ascontiguousarray(env.free_ground)
    colmask = column_masks(env.occ)
    got = twin.covered_mask(colmask, env.zlo, env.zhi, pts, zs, radii, required)
    np.testing.assert_array_equal(got, SEEN)


@TWINS
def test_covered_mask_only_reports_required_cells(twin):
    env = pillar_env()
    pts, zs, radii = kernel_args(env, [P1, P2], 45.0)
    required = cells((2, 1), (2, 3), (0, 0))
    got = twin.covered_mask(column_masks(env.occ), env.zlo, env.zhi, pts, zs, radii, required)
    np.testing.assert_array_equal(got, cells((2, 1)))


@TWINS
def test_first_blocked_segment_of_a_hand_made_polyline(twin):
    env = wall_with_gap(name="wall")  # the wall: column 4, rows 0..4, all levels
    # (1, 1, 2) -> (1, 6, 2) -> (1, 6, 6) -> (1, 1, 6) -> (1, 1, 2): the first three legs
    # go round the wall through the gap, the last one crosses it.
    verts = np.array([[1, 1, 2], [1, 6, 2], [1, 6, 6], [1, 1, 6], [1, 1, 2]])
    ii, jj = np.ascontiguousarray(verts[:, 1]), np.ascontiguousarray(verts[:, 2])
    zz = np.ascontiguousarray(env.z[verts[:, 0]])
    cm = column_masks(env.occ)
    assert twin.first_blocked_segment(cm, env.zlo, env.zhi, ii, jj, zz) == 3
    assert twin.first_blocked_segment(cm, env.zlo, env.zhi, ii[:4], jj[:4], zz[:4]) == -1
    assert twin.first_blocked_segment(cm, env.zlo, env.zhi, ii[:1], jj[:1], zz[:1]) == -1


@pytest.mark.parametrize("seed", range(6))
def test_kernels_agree_with_their_twins_on_random_maps(seed):
    rng = np.random.default_rng(seed)
    occ = rng.random((4, 6, 7)) < 0.25
    occ[0, 0, 0] = False
    env = Environment(occ, [0, 2, 3, 5], cell_m=2.0)
    free = np.argwhere(~occ[1:]) + [1, 0, 0]
    points = free[rng.choice(len(free), size=4, replace=False)]
    alpha = float(rng.uniform(20, 80))
    pts, zs, radii = kernel_args(env, points, alpha)
    required = np.ascontiguousarray(rng.random((6, 7)) < 0.8)
    colmask = column_masks(occ)
    got = tk.covered_mask(colmask, env.zlo, env.zhi, pts, zs, radii, required)
    ref = tr.covered_mask(colmask, env.zlo, env.zhi, pts, zs, radii, required)
    np.testing.assert_array_equal(got, ref)

    # Random polylines: the first blocked segment, if any, is the same.
    for _ in range(5):
        verts = np.argwhere(np.ones_like(occ))[rng.choice(occ.size, size=5)]
        ii, jj = np.ascontiguousarray(verts[:, 1]), np.ascontiguousarray(verts[:, 2])
        zz = np.ascontiguousarray(env.z[verts[:, 0]])
        assert tk.first_blocked_segment(
            colmask, env.zlo, env.zhi, ii, jj, zz
        ) == tr.first_blocked_segment(colmask, env.zlo, env.zhi, ii, jj, zz)


# ----------------------------------------------------------------------------- coverage


def test_validate_hand_computed_coverage():
    env = pillar_env()
    table = PointTable.build(env, [P1, P2])
    tour = tour_from_sequence(table, [1, 2], zone="t")
    validate(env, tour, SEEN, alpha_deg=45.0)
    with pytest.raises(TourValidationError) as e:
        validate(env, tour, SEEN | cells((2, 3)), alpha_deg=45.0)
    assert str(e.value) == (
        "tour t: ground cell (2, 3) is not covered by any of its 2 covering points "
        "(1 within range, all blocked, 1 required cells uncovered)"
    )
    with pytest.raises(TourValidationError, match=r"ground cell \(0, 0\) .* \(0 within range"):
        validate(env, tour, env.free_ground, alpha_deg=45.0)


def test_validate_ignores_obstacle_cells_in_the_mask():
    env = pillar_env()
    tour = tour_from_sequence(PointTable.build(env, [P1, P2]), [1, 2])
    validate(env, tour, SEEN | cells((2, 4)), alpha_deg=45.0)  # (2, 4) is the pillar


@pytest.fixture(scope="module")
def wall_tour():
    """An Art Gallery cover of the wall map at level 1 (alpha 45), flown in choice order."""
    env = wall_with_gap(name="wall")
    ag = art_gallery(coverage(env, 1, 45.0), np.ones(env.shape, bool), seed=0)
    assert len(ag.uncovered) == 0
    table = PointTable.build(env, ag.viewpoints)
    tour = tour_from_sequence(table, table.rows(ag.viewpoints), zone="west", levels=(1,))
    return env, table, tour


def test_validate_accepts_a_correct_tour(wall_tour):
    env, table, tour = wall_tour
    validate(env, tour, env.free_ground, alpha_deg=45.0)
    validate(env, tour, np.ones(env.shape, bool), alpha_deg=45.0)
    seq = table.rows(tour.points)[::-1]
    validate(env, tour_from_sequence(table, seq, perception=3.0), env.free_ground, alpha_deg=45.0)


def test_validate_rejects_a_dropped_covering_point(wall_tour):
    env, table, tour = wall_tour
    # The last greedy choice has a positive gain: without it some cells are unseen.
    rest = tour.points[:-1]
    short = tour_from_sequence(table, table.rows(rest), zone="west", levels=(1,))
    seen = seen_by(env, rest, 45.0, env.free_ground)
    missing = np.argwhere(env.free_ground & ~seen)
    assert len(missing) > 0
    i, j = missing[0]
    with pytest.raises(TourValidationError) as e:
        validate(env, short, env.free_ground, alpha_deg=45.0)
    msg = str(e.value)
    assert msg.startswith(f"tour west: ground cell ({i}, {j}) is not covered by any of its ")
    assert f"its {len(rest)} covering points" in msg
    assert f"{len(missing)} required cells uncovered" in msg


# ----------------------------------------------------------------------------- polyline


A, B = (1, 1, 2), (1, 1, 6)  # either side of the wall


@pytest.fixture(scope="module")
def ab_tour():
    env = wall_with_gap(name="wall")
    table = PointTable.build(env, [A, B])
    tour = tour_from_sequence(table, [1, 2], zone="ab", levels=(1,))
    return env, table, tour


def polyline_length(env, poly):
    xyz = np.stack([poly[:, 2] + 0.5, poly[:, 1] + 0.5, env.z[poly[:, 0]]], axis=1)
    return float(np.linalg.norm(np.diff(xyz, axis=0), axis=1).sum())


def ab_cells(env):
    return seen_by(env, [A, B], 45.0, env.free_ground)


def test_ab_tour_is_valid_and_detours(ab_tour):
    env, _, tour = ab_tour
    validate(env, tour, ab_cells(env), alpha_deg=45.0)
    a, b = (int(np.nonzero((tour.polyline == p).all(axis=1))[0][0]) for p in (A, B))
    assert b - a > 1  # Theta* goes round the wall through the gap: via vertices between
    assert (tour.kinds[a + 1 : b] == KIND_VIA).all()


def test_validate_rejects_a_segment_through_a_wall(ab_tour):
    env, _, tour = ab_tour
    a, b = (int(np.nonzero((tour.polyline == p).all(axis=1))[0][0]) for p in (A, B))
    poly = np.concatenate([tour.polyline[: a + 1], tour.polyline[b:]])
    kinds = np.concatenate([tour.kinds[: a + 1], tour.kinds[b:]])
    bad = corrupt(tour, polyline=poly, kinds=kinds, length=polyline_length(env, poly))
    with pytest.raises(TourValidationError) as e:
        validate(env, bad, ab_cells(env), alpha_deg=45.0)
    assert str(e.value) == f"tour ab: segment {a} from (1, 1, 2) to (1, 1, 6) crosses an obstacle"


def test_validate_rejects_a_wrong_start_or_end(ab_tour):
    env, _, tour = ab_tour
    ground = ab_cells(env)
    poly = tour.polyline.copy()
    poly[0] = (0, 1, 0)
    with pytest.raises(TourValidationError, match=r"starts at \(0, 1, 0\), not at the depot"):
        validate(env, corrupt(tour, polyline=poly), ground, alpha_deg=45.0)
    short = corrupt(tour, polyline=tour.polyline[:-1], kinds=tour.kinds[:-1])
    end = tuple(int(v) for v in tour.polyline[-2])
    with pytest.raises(TourValidationError, match=rf"ends at \({', '.join(map(str, end))}\)"):
        validate(env, short, ground, alpha_deg=45.0)
    kinds = tour.kinds.copy()
    kinds[0] = KIND_VIA
    with pytest.raises(TourValidationError, match="vertex 0 is the depot but is marked kind 2"):
        validate(env, corrupt(tour, kinds=kinds), ground, alpha_deg=45.0)
    kinds = tour.kinds.copy()
    kinds[2] = KIND_DEPOT
    with pytest.raises(TourValidationError, match="vertex 2 is marked depot"):
        validate(env, corrupt(tour, kinds=kinds), ground, alpha_deg=45.0)


def test_validate_rejects_a_wrong_length(ab_tour):
    env, _, tour = ab_tour
    ground = ab_cells(env)
    true = polyline_length(env, tour.polyline)
    validate(env, corrupt(tour, length=true * (1 + 1e-9)), ground, alpha_deg=45.0)
    with pytest.raises(TourValidationError, match=r"^tour ab: length .* differs from"):
        validate(env, corrupt(tour, length=true + 0.5), ground, alpha_deg=45.0)
    with pytest.raises(TourValidationError, match="length nan"):
        validate(env, corrupt(tour, length=float("nan")), ground, alpha_deg=45.0)


def test_validate_rejects_points_out_of_order(ab_tour):
    env, _, tour = ab_tour
    ground = ab_cells(env)
    with pytest.raises(TourValidationError) as e:
        validate(env, corrupt(tour, points=tour.points[::-1].copy()), ground, alpha_deg=45.0)
    assert "covering point 0 (1, 1, 6) is not the next cover vertex" in str(e.value)
    extra = np.concatenate([tour.points, [[1, 6, 8]]])
    with pytest.raises(TourValidationError, match="has 2 cover stops but the tour lists 3"):
        validate(env, corrupt(tour, points=extra), ground, alpha_deg=45.0)


def test_validate_rejects_bad_covering_points(ab_tour):
    env, _, tour = ab_tour
    ground = ab_cells(env)
    for point, why in [
        ((1, 0, 4), r"covering point 1 \(1, 0, 4\) is inside an obstacle"),
        ((0, 1, 6), r"covering point 1 \(0, 1, 6\) is not at a flight level 1\.\.2"),
        ((1, 7, 6), r"covering point 1 \(1, 7, 6\) is outside the 7x9 map"),
        ((2, 1, 6), r"covering point 1 \(2, 1, 6\) is not at one of the tour's levels \(1,\)"),
    ]:
        pts = tour.points.copy()
        pts[1] = point
        with pytest.raises(TourValidationError, match=why):
            validate(env, corrupt(tour, points=pts), ground, alpha_deg=45.0)


def test_validate_rejects_bad_polyline_vertices(ab_tour):
    env, _, tour = ab_tour
    ground = ab_cells(env)
    poly = tour.polyline.copy()
    poly[1] = (1, 0, 4)
    with pytest.raises(TourValidationError, match=r"vertex 1 \(1, 0, 4\) is inside an obstacle"):
        validate(env, corrupt(tour, polyline=poly), ground, alpha_deg=45.0)
    poly[1] = (3, 0, 0)
    with pytest.raises(TourValidationError, match=r"vertex 1 \(3, 0, 0\) is outside the 3x7x9"):
        validate(env, corrupt(tour, polyline=poly), ground, alpha_deg=45.0)
    # A via vertex repeated: a zero-length segment that is no repeated stop.
    v = int(np.nonzero(tour.kinds == KIND_VIA)[0][0])
    poly = np.insert(tour.polyline, v, tour.polyline[v], axis=0)
    kinds = np.insert(tour.kinds, v, KIND_VIA)
    with pytest.raises(TourValidationError, match=f"segment {v} repeats vertex"):
        validate(env, corrupt(tour, polyline=poly, kinds=kinds), ground, alpha_deg=45.0)
    with pytest.raises(TourValidationError, match="kinds: shape"):
        validate(env, corrupt(tour, kinds=tour.kinds[1:]), ground, alpha_deg=45.0)


def test_validate_accepts_repeated_stops(ab_tour):
    env, table, _ = ab_tour
    ground = ab_cells(env)
    # tour_from_sequence flies a stop listed twice in a row once (one cover vertex).
    twice = tour_from_sequence(table, [1, 1, 2], perception=1.0)
    assert twice.n_points == 3 and int((twice.kinds == KIND_COVER).sum()) == 2
    validate(env, twice, ground, alpha_deg=45.0)
    # ...and a polyline that lists it twice (a zero-length cover-cover segment) is fine too.
    a = int(np.nonzero(twice.kinds == KIND_COVER)[0][0])
    poly = np.insert(twice.polyline, a, twice.polyline[a], axis=0)
    kinds = np.insert(twice.kinds, a, KIND_COVER)
    validate(env, corrupt(twice, polyline=poly, kinds=kinds), ground, alpha_deg=45.0)
    assert twice.cost == pytest.approx(polyline_length(env, twice.polyline) + 3.0)


def test_empty_tour_is_valid_only_with_nothing_to_cover():
    env = pillar_env()
    empty = tour_from_sequence(PointTable.build(env, []), [])
    assert empty.polyline.tolist() == [[0, 0, 0]]
    validate(env, empty, np.zeros(env.shape, bool), alpha_deg=45.0)
    with pytest.raises(TourValidationError, match=r"ground cell \(0, 0\) .* any of its 0"):
        validate(env, empty, env.free_ground, alpha_deg=45.0)


def test_validate_rejects_bad_arguments(ab_tour):
    env, _, tour = ab_tour
    with pytest.raises(ValueError, match="ground_cells: shape"):
        validate(env, tour, np.ones((3, 3), bool), alpha_deg=45.0)
    with pytest.raises(ValueError, match="alpha_deg"):
        validate(env, tour, env.free_ground, alpha_deg=90.0)


def test_validate_a_builtin_map_tour_and_agree_with_sensing():
    from dicpp.world import load_builtin

    env = load_builtin("A")
    ag = art_gallery(coverage(env, 1, 85.0), np.ones(env.shape, bool), seed=0)
    pts, zs, radii = kernel_args(env, ag.viewpoints, 85.0)
    grid = voxel_grid(env)
    seen = tk.covered_mask(grid.colmask, grid.zlo, grid.zhi, pts, zs, radii, env.free_ground.copy())
    np.testing.assert_array_equal(seen, ag.covered)  # two ray casters, one answer
    table = PointTable.build(env, ag.viewpoints)
    tour = tour_from_sequence(table, table.rows(ag.viewpoints), zone="map", levels=(1,))
    validate(env, tour, env.free_ground, alpha_deg=85.0)
    with pytest.raises(TourValidationError, match="is not covered"):
        validate(env, tour, env.free_ground, alpha_deg=80.0)
