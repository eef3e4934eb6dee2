"""The scalable regime: bounded zones that tile the map, exact height pruning, merged tours."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dicpp.geometry.sensing import coverage
from dicpp.geometry.thetastar import distance_matrix
from dicpp.planning.context import PlanningContext
from dicpp.planning.scalable import divide_bounded, plan_scalable, plan_zone, zone_task
from dicpp.planning.scalable.cleanup import cover_cells
from dicpp.planning.scalable.divide import zone_box
from dicpp.planning.scalable.zone import covering_points, euclid_matrix
from dicpp.planning.tour import validate
from dicpp.world import Division, Environment, Zone
from dicpp.world.builtin import load_builtin
from dicpp.world.environment import overhang_columns
from dicpp.world.validate import check_zone_types


def _crop(name: str, rows: slice, cols: slice) -> Environment:
    """A window of a builtin map (undivided), its depot the first free ground cell."""
    env = load_builtin(name)
    occ = env.occ[:, rows, cols]
    depot = tuple(int(v) for v in np.argwhere(~occ[0])[0])
    return Environment(occ, env.heights_m, cell_m=env.cell_m, depot=depot, name=f"{name}crop")


def _roofed_toy() -> Environment:
    """A 24x24 x 4-level map with an open block and a roofed shed straddling the centre."""
    occ = np.zeros((4, 24, 24), bool)
    occ[:3, 3:6, 3:8] = True  # a block
    occ[2:, 9:15, 9:15] = True  # a roof over free ground, across the quadtree's cut
    occ[:, 18:20, 2:4] = True  # a column
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0, depot=(0, 0), name="toy")


# -- divide ---------------------------------------------------------------------------


@pytest.mark.parametrize("limit", [1, 30, 100, 144, 10_000])
def test_divide_tiles_the_map_with_bounded_boxes(limit):
    env = _roofed_toy()
    d = divide_bounded(env, limit)
    count = sum(z.mask.astype(int) for z in d)
    assert (count == 1).all()  # every cell (so every free ground cell) exactly once
    over = overhang_columns(env.occ)
    for z in d:
        cells = z.mask & env.free_ground
        assert cells.any()
        r0, r1, c0, c1 = zone_box(cells)
        assert (r1 - r0) * (c1 - c0) <= limit
        assert z.type == (2 if (over & z.mask).any() else 1)
    # the loader's checks accept it
    check_zone_types(env.replace(division=d))


def test_divide_gives_obstacle_only_pieces_to_a_neighbour():
    occ = np.zeros((2, 8, 8), bool)
    occ[0, :4, :4] = True  # the north-west quadrant has no ground to cover
    env = Environment(occ, [0, 2], depot=(7, 7))
    d = divide_bounded(env, 16)
    assert len(d) == 3 and (sum(z.mask.astype(int) for z in d) == 1).all()


def test_divide_keeps_a_small_enough_division():
    env = load_builtin("A")
    d = divide_bounded(env, env.shape[0] * env.shape[1])
    assert [(z.name, z.type) for z in d] == [(z.name, z.type) for z in env.division]
    for mine, theirs in zip(d, env.division, strict=True):
        assert (mine.mask == theirs.mask).all()


def test_divide_splits_each_zone_of_a_division():
    env = load_builtin("A")
    d = divide_bounded(env, 600)
    names = {z.name.split(".")[0] for z in d}
    assert names == {z.name for z in env.division}
    for z in d:  # a piece lies inside the zone it came from
        parent = env.division.zone(z.name.split(".")[0])
        assert not (z.mask & env.free_ground & ~parent.mask).any()
    Environment(env.occ, env.heights_m, cell_m=env.cell_m, depot=env.depot, division=d)


# -- one zone --------------------------------------------------------------------------


def test_euclid_never_exceeds_theta_star():
    env = _crop("A", slice(0, 20), slice(38, 58))
    task = zone_task(env, env.whole_zone(), 60.0)
    pts, _, _ = covering_points(task, PlanningContext(task.env, 60.0), 2)
    D = distance_matrix(task.env, pts).D
    assert (euclid_matrix(task.env, pts) <= D + 1e-9).all()


@pytest.mark.parametrize("window", [(slice(0, 20), slice(38, 58)), (slice(20, 40), slice(0, 22))])
def test_height_pruning_is_exact(window):
    env = _crop("A", *window)
    zone = Zone("z", 2 if overhang_columns(env.occ).any() else 1, np.ones(env.shape, bool))
    pruned = plan_zone(zone_task(env, zone, 60.0))
    brute = plan_zone(zone_task(env, zone, 60.0, prune=False))
    costs = {p.level: p.cost for p in brute.per_level}
    assert all(c is not None for c in costs.values())
    best = min(costs, key=lambda h: (costs[h], h))
    assert pruned.level == best and pruned.cost == pytest.approx(costs[best])
    for p in brute.per_level:  # every bound is below its level's cycle
        assert p.bound <= p.cost + 1e-9
    for p in pruned.per_level:
        if p.cost is None:
            assert p.bound >= pruned.cost - 1e-9


def test_zone_cycle_legs_lie_on_the_map():
    env = load_builtin("A")
    zone = next(iter(divide_bounded(env, 600)))
    r = plan_zone(zone_task(env, zone, 60.0, levels=(2, 3)))
    assert len(r.uncovered) == 0
    for leg, a in zip(r.legs, r.points, strict=True):
        assert (leg[0] == a).all()
        assert not env.occ[leg[:, 0], leg[:, 1], leg[:, 2]].any()
    assert r.cost == pytest.approx(float(r.leg_lengths.sum()))


def test_cover_cells_sees_a_roofed_cell():
    env = _roofed_toy()
    cells = np.array([[12, 12], [9, 9]])
    pts, left = cover_cells(env, cells, 60.0)
    assert len(left) == 0
    seen = set()
    for k in sorted({int(p[0]) for p in pts}):
        cov = coverage(env, k, 60.0)
        vidx = cov.viewpoint_index(env.shape)
        for p in pts[pts[:, 0] == k]:
            row = cov.matrix[vidx[p[1], p[2]]].indices
            seen |= {tuple(cov.ground[g]) for g in row}
    assert {(12, 12), (9, 9)} <= seen


# -- the whole pipeline ---------------------------------------------------------------


def _same_tour(a, b) -> None:
    assert (a.tour.points == b.tour.points).all()
    assert (a.tour.polyline == b.tour.polyline).all()
    assert a.cost == b.cost


@pytest.fixture(scope="module")
def small():
    env = _crop("A", slice(0, 30), slice(20, 60))
    return env, plan_scalable(env, 60.0, zone_cells=320, n_jobs=1)


def test_plan_scalable_validates_on_the_whole_map(small):
    env, r = small
    assert len(r.zones) >= 4
    validate(env, r.tour, env.free_ground, alpha_deg=60.0)
    assert r.work["zones"] == len(r.zone_plans) == len(r.zones)
    assert r.peak_table_points == max(p.theta_star_points for p in r.zone_plans)
    assert r.work["covering_points"] == r.tour.n_points


def test_plan_scalable_drops_only_redundant_points(small):
    env, r = small
    kept = plan_scalable(env, 60.0, zone_cells=320, drop_redundant=False)
    validate(env, kept.tour, env.free_ground, alpha_deg=60.0)
    assert r.work["dropped_points"] > kept.work["dropped_points"]
    assert r.tour.n_points < kept.tour.n_points


def test_plan_scalable_does_not_depend_on_n_jobs(small):
    env, r1 = small
    _same_tour(r1, plan_scalable(env, 60.0, zone_cells=320, n_jobs=2))


def test_plan_scalable_on_a_dask_cluster(small):
    distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed")
    from joblib import parallel_config

    env, r1 = small
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:  # fmt: skip
        with distributed.Client(cluster), parallel_config(backend="dask"):
            r2 = plan_scalable(env, 60.0, zone_cells=320, n_jobs=2)
    _same_tour(r1, r2)


def test_plan_scalable_covers_cells_its_crops_miss(monkeypatch):
    # With a margin >= 1 a crop holds every viewpoint these maps need (the level-1
    # neighbours of a roofed cell), so the clean-up is forced: each zone reports its
    # roofed cells as uncovered, and the tour must still cover them, with extra points.
    import dicpp.planning.scalable.plan as plan_mod

    env = _roofed_toy()
    roofed = env.free_ground & overhang_columns(env.occ)

    def forgetful(task):
        r = plan_zone(task)
        r0, c0 = task.offset
        rows, cols = task.env.shape
        mine = np.argwhere(task.targets & roofed[r0 : r0 + rows, c0 : c0 + cols]) + [r0, c0]
        return dataclasses.replace(r, uncovered=mine)

    monkeypatch.setattr(plan_mod, "plan_zone", forgetful)
    base = plan_scalable(env, 60.0, zone_cells=36)
    assert base.work["extra_points"] > 0
    planned = sum(p.n_points for p in base.zone_plans) - base.work["dropped_points"]
    assert base.tour.n_points == base.work["extra_points"] + planned
    validate(env, base.tour, env.free_ground, alpha_deg=60.0)


def test_insert_points_is_cheapest_insertion():
    from dicpp.planning.scalable.cleanup import insert_points

    class Manhattan:
        def distance(self, a, b):
            return float(np.abs(np.subtract(a, b)[1:]).sum())

        lower_bound = distance

    order = np.array([[1, 0, 5], [1, 5, 5], [1, 5, 0]])
    new = np.array([[1, 3, 5], [1, 6, 1]])
    got = insert_points(order, new, (0, 0, 0), Manhattan())
    # brute force over every insertion position, one point after the other
    seq = [tuple(p) for p in order]
    for q in map(tuple, new):
        tours = [seq[:i] + [q] + seq[i:] for i in range(len(seq) + 1)]

        def length(t):
            stops = [(0, 0, 0), *t, (0, 0, 0)]
            return sum(Manhattan().distance(a, b) for a, b in zip(stops, stops[1:], strict=False))

        seq = min(tours, key=length)
    assert [tuple(p) for p in got] == seq


@pytest.mark.slow
@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_plan_scalable_on_the_thesis_maps(name):
    env = load_builtin(name)
    r = plan_scalable(env, 60.0)
    validate(env, r.tour, env.free_ground, alpha_deg=60.0)
    assert isinstance(env.division, Division)


def test_a_pocket_the_crop_cuts_off_is_no_candidate_and_its_cells_go_to_the_clean_up():
    # a courtyard walled on three sides inside the crop and open to the east beyond it:
    # inside the crop it is a separate free component, so no covering point may stand
    # there (its pair with the others would need a larger crop); the whole-map tour
    # still sees its cells
    from dicpp.planning.scalable.zone import connected_voxels

    occ = np.zeros((3, 10, 14), bool)
    occ[:, 2:8, 2] = True  # west wall
    occ[:, 2, 2:9] = True  # north wall
    occ[:, 7, 2:9] = True  # south wall
    occ[:, 3:7, 8] = True  # east wall, but for the gap beyond the zone's crop
    occ[:, 4, 8] = False
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    reach = connected_voxels(env)
    assert reach[:, 4, 5].all() and reach[:, 0, 0].all()  # open to the east here
    crop = connected_voxels(Environment(occ[:, :, :8], [0, 2, 4], cell_m=2.0))
    assert not crop[:, 4, 5].any() and crop[:, 0, 0].all()  # cut off inside the crop
    res = plan_scalable(env, 60.0, zone_cells=40)
    validate(env, res.tour, env.free_ground, alpha_deg=60.0)


def test_a_voxel_two_crops_chose_keeps_what_both_copies_saw():
    # the defect: a voxel chosen by zones X and Y is kept once (X's copy), but X's crop
    # does not hold cell c, which only that voxel sees; the redundancy pass then dropped
    # X's copy (every cell *X's* copy sees, another point sees too) and c went unseen
    # (a 600 x 600 city at 60 deg failed its whole-map validation this way)
    from types import SimpleNamespace

    from dicpp.planning.scalable.plan import _kept

    v, w = [5, 1, 1], [5, 1, 3]
    a, c = [1, 2], [3, 4]  # a: seen by v and w; c: by v alone, outside X's crop
    x = SimpleNamespace(points=np.array([v]), seen=(np.array([a]),))
    y = SimpleNamespace(points=np.array([v, w]), seen=(np.array([c]), np.array([a])))
    keep = _kept([x, y], (6, 6), drop_redundant=True)
    kept = [tuple(p) for r, k in zip([x, y], keep, strict=True) for p in r.points[k]]
    assert kept == [tuple(v)]  # v answers for a and c; w, seeing only a, is redundant
    assert _kept([x, y], (6, 6), drop_redundant=False)[1].tolist() == [False, True]
