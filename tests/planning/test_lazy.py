"""Lazy cross-zone distances, Merge 2 of many cycles, the neighbour-list descent (issue 24)."""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.errors import UnreachableCellError
from dicpp.geometry.thetastar import path_length
from dicpp.planning.lazy import LazyDistances, lazy_tour, merge_cycles, reoptimise_order
from dicpp.planning.merge import _insertion
from dicpp.planning.tour import PointTable, tour_from_sequence, validate
from dicpp.world import Environment


def _walled(levels: int = 3, rows: int = 12, cols: int = 14) -> Environment:
    """A full-height wall across row 5 with a gap at the last two columns, a low block."""
    occ = np.zeros((levels, rows, cols), bool)
    occ[:, 5, : cols - 2] = True
    occ[: levels - 1, 8:10, 3:5] = True  # flown over at the top level only
    return Environment(occ, [0, 2, 4, 6][:levels], cell_m=2.0)


def _free_points(env: Environment, n: int, rng) -> np.ndarray:
    cand = np.argwhere(~env.occ)
    cand = cand[cand[:, 0] >= 1]
    return cand[rng.choice(len(cand), n, replace=False)].astype(np.int64)


def _depot(env: Environment) -> tuple[int, int, int]:
    return (0, int(env.depot[0]), int(env.depot[1]))


def _euclid(env: Environment, p, q) -> float:
    z = env.z
    return float(np.sqrt((p[2] - q[2]) ** 2 + (p[1] - q[1]) ** 2 + (z[p[0]] - z[q[0]]) ** 2))


# -- LazyDistances -------------------------------------------------------------------------


def test_distances_equal_the_whole_map_table_when_the_crop_is_the_map():
    env = _walled()
    pts = _free_points(env, 9, np.random.default_rng(0))
    table = PointTable.build(env, pts)  # row 0 is the depot
    dist = LazyDistances(env, margin=64)
    allp = table.dm.points
    for a in range(len(allp)):
        for b in range(len(allp)):
            pa, pb = tuple(allp[a]), tuple(allp[b])
            assert dist.distance(pa, pb) == table.D[a, b]
            path = dist.path(pa, pb)
            assert tuple(path[0]) == pa and tuple(path[-1]) == pb
            assert path_length(env, path) == pytest.approx(table.D[a, b], rel=1e-12, abs=1e-12)
            assert dist.lower_bound(pa, pb) <= dist.distance(pa, pb) + 1e-12
    n = len(allp)
    assert len(dist) == n * (n - 1) // 2  # one entry per unordered pair, no more
    assert dist.n_searches + dist.n_sight == len(dist)  # each pair once, cached both ways
    assert dist.n_searches > 0 and dist.n_sight > 0  # both ways of answering were tested


def test_small_crops_give_flyable_paths_never_shorter_than_the_table():
    env = _walled()
    rng = np.random.default_rng(1)
    pts = _free_points(env, 10, rng)
    table = PointTable.build(env, pts)
    dist = LazyDistances(env, margin=1)
    allp = [tuple(p) for p in table.dm.points]
    for a in range(len(allp)):
        for b in range(a + 1, len(allp)):
            assert dist.distance(allp[a], allp[b]) >= table.D[a, b] - 1e-9
    # the polyline of every leg is checked free by the validator's own segment kernel
    tour = lazy_tour(env, table.dm.points[1:], dist, zone="small")
    validate(env, tour, np.zeros(env.shape, bool), alpha_deg=60.0)


def test_a_pair_across_the_wall_grows_its_crop_until_it_connects():
    env = _walled()
    dist = LazyDistances(env, margin=1)
    a, b = (1, 4, 0), (1, 6, 0)  # the gap is 12 columns away: a margin 1 crop has none
    table = PointTable.build(env, [a, b])
    assert dist.distance(a, b) == pytest.approx(table.D[1, 2], rel=1e-9)
    assert dist.n_searches >= 4  # margins 1, 2, 4, 8 at least before the gap is in sight
    assert dist.distance(a, b) > 2 * 12  # to the gap and back


def test_an_enclosed_voxel_is_unreachable():
    occ = np.zeros((2, 5, 5), bool)
    occ[:, 1:4, 1:4] = True
    occ[1, 2, 2] = False  # a free voxel sealed inside a block
    env = Environment(occ, [0, 2], cell_m=2.0)
    dist = LazyDistances(env, margin=1)
    assert dist.distance((1, 0, 0), (1, 2, 2)) == np.inf
    with pytest.raises(UnreachableCellError):
        dist.path((1, 2, 2), (1, 0, 0))


def test_known_legs_are_used_both_ways_without_a_search():
    env = _walled()
    dist = LazyDistances(env)
    path = np.array([[1, 4, 0], [1, 4, 13], [1, 6, 0]])  # any registered leg is believed
    dist.add_known((1, 4, 0), (1, 6, 0), 99.0, path)
    assert dist.distance((1, 6, 0), (1, 4, 0)) == 99.0
    assert dist.path((1, 6, 0), (1, 4, 0)).tolist() == path[::-1].tolist()
    assert dist.n_searches == 0


# -- merge_cycles --------------------------------------------------------------------------


def _instance(seed: int, env: Environment):
    """2 to 5 cycles of 1 to 8 random free voxels (random cyclic orders)."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 9, size=int(rng.integers(2, 6)))
    pts = _free_points(env, int(sizes.sum()), rng)
    return np.split(pts, np.cumsum(sizes)[:-1])


# On these seeds the swapped roles win some merge (checked below), so both roles are tested.
SWAP_SEEDS = (3, 6, 10, 13)


def _dense_merge(env, cycles, D, index, both_roles):
    """merge2's _insertion on a dense matrix, from the depot alone, nearest cycle first."""
    depot = _depot(env)
    near = [min(_euclid(env, depot, p) for p in c) for c in cycles]
    seq = np.zeros(0, np.int64)
    for n in sorted(range(len(cycles)), key=lambda n: near[n]):
        b = np.array([index[tuple(int(v) for v in p)] for p in cycles[n]], np.int64)
        new, cost = _insertion(D, seq, b)
        if both_roles:
            new2, cost2 = _insertion(D, b, seq)
            if cost2 < cost:
                new = new2
        seq = new
    return seq


@pytest.mark.parametrize("seed", (0, 1, 2) + SWAP_SEEDS)
@pytest.mark.parametrize("both_roles", [True, False])
def test_merge_equals_the_dense_merge_on_the_whole_map_table(seed, both_roles):
    env = _walled()
    cycles = _instance(seed, env)
    table = PointTable.build(env, np.concatenate(cycles))
    dist = LazyDistances(env, margin=64)
    order = merge_cycles(cycles, _depot(env), dist, both_roles=both_roles)
    want = _dense_merge(env, cycles, table.D, table.index, both_roles)
    assert order.tolist() == table.dm.points[want].tolist()


def test_the_swapped_roles_win_on_the_swap_seeds():
    env = _walled()
    for seed in SWAP_SEEDS:
        cycles = _instance(seed, env)
        table = PointTable.build(env, np.concatenate(cycles))
        both = _dense_merge(env, cycles, table.D, table.index, True)
        one = _dense_merge(env, cycles, table.D, table.index, False)
        assert both.tolist() != one.tolist()


@pytest.mark.parametrize(
    "seed", [3, 5, 6] + [pytest.param(s, marks=pytest.mark.slow) for s in (4, 10, 13)]
)
def test_merge_equals_the_dense_merge_on_the_same_lazy_distances(seed):
    env = _walled()
    cycles = _instance(seed, env)
    dist = LazyDistances(env, margin=2)
    order = merge_cycles(cycles, _depot(env), dist)
    pts = np.concatenate([[_depot(env)], *cycles])
    keys = [tuple(int(v) for v in p) for p in pts]
    D = np.array([[dist.distance(a, b) for b in keys] for a in keys])
    want = _dense_merge(env, cycles, D, {k: n for n, k in enumerate(keys)}, True)
    assert order.tolist() == pts[want].tolist()
    assert sorted(map(tuple, order.tolist())) == sorted(keys[1:])


def test_pruning_measures_far_fewer_pairs_than_the_dense_merge():
    occ = np.zeros((3, 40, 60), bool)
    occ[:, 16:20, 5:55] = True  # a full-height block between the two rows of zones
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    rng = np.random.default_rng(3)
    cycles = []
    for z in range(6):  # six blobs of 20 points, each cycle ordered by angle
        centre = np.array([8 + 24 * (z // 3), 8 + 20 * (z % 3)])
        cells = centre + rng.integers(-6, 7, size=(60, 2))
        cells = np.unique(cells, axis=0)[:20]
        ang = np.arctan2(cells[:, 0] - centre[0], cells[:, 1] - centre[1])
        cells = cells[np.argsort(ang)]
        cycles.append(np.column_stack([np.ones(len(cells), int), cells]))
    dist = LazyDistances(env)
    for c in cycles:  # intra-zone legs come from the zones' own tables
        for p, q in zip(c, np.roll(c, -1, axis=0), strict=True):
            dist.add_known(tuple(p), tuple(q), _euclid(env, p, q), np.array([p, q]))
    known = len(dist)
    order = merge_cycles(cycles, _depot(env), dist)
    assert sorted(map(tuple, order.tolist())) == sorted(map(tuple, np.concatenate(cycles)))
    sizes = [len(c) for c in cycles]
    # the dense merge reads every pair (running tour + depot) x (next cycle)
    dense = sum((1 + sum(sizes[:n])) * sizes[n] for n in range(len(sizes)))
    measured = len(dist) - known  # pairs whose distance was asked (searched or in sight)
    assert measured < dense / 4
    assert dist.n_searches <= measured


# -- reoptimise_order and lazy_tour --------------------------------------------------------


def _closed(dist, depot, order) -> float:
    stops = [depot, *map(tuple, order.tolist()), depot]
    return sum(dist.distance(a, b) for a, b in zip(stops[:-1], stops[1:], strict=True))


@pytest.mark.parametrize("seed", range(4))
def test_reoptimise_never_lengthens_and_keeps_the_points(seed):
    env = _walled()
    rng = np.random.default_rng(seed + 20)
    order = _free_points(env, 14, rng)
    dist = LazyDistances(env, margin=3)
    out = reoptimise_order(order, _depot(env), dist, neighbours=5)
    assert sorted(map(tuple, out.tolist())) == sorted(map(tuple, order.tolist()))
    assert _closed(dist, _depot(env), out) <= _closed(dist, _depot(env), order)


def test_reoptimise_removes_a_crossing():
    env = Environment(np.zeros((2, 6, 6), bool), [0, 2], cell_m=2.0)
    dist = LazyDistances(env)
    # depot (0, 0); the square (0,5) (5,5) (5,0) flown as a bow tie: (5,5) then (0,5)
    crossed = np.array([[1, 0, 1], [1, 5, 5], [1, 0, 5], [1, 5, 0]])
    out = reoptimise_order(crossed, (0, 0, 0), dist)
    assert _closed(dist, (0, 0, 0), out) < _closed(dist, (0, 0, 0), crossed)
    cyc = [tuple(p[1:]) for p in out.tolist()]
    assert cyc in ([(0, 1), (0, 5), (5, 5), (5, 0)], [(5, 0), (5, 5), (0, 5), (0, 1)])


def test_lazy_tour_is_the_table_tour_and_validates_with_coverage():
    env = Environment(np.zeros((2, 6, 6), bool), [0, 4], cell_m=2.0)  # z = 2: r = 3.46
    order = np.array([[1, 1, 1], [1, 1, 4], [1, 4, 4], [1, 4, 1]])
    dist = LazyDistances(env, margin=2)
    tour = lazy_tour(env, order, dist, zone="map", levels=(1,), perception=0.5,
                     tsp_solver="x")  # fmt: skip
    validate(env, tour, np.ones(env.shape, bool), alpha_deg=60.0)
    table = PointTable.build(env, order)
    ref = tour_from_sequence(table, table.rows(order), perception=0.5)
    assert tour.polyline.tolist() == ref.polyline.tolist()
    assert tour.kinds.tolist() == ref.kinds.tolist()
    assert tour.cost == ref.cost and tour.tsp_solver == "x"


def test_lazy_tour_validates_round_a_wall():
    env = _walled()
    order = np.array([[1, 2, 0], [2, 9, 0], [1, 11, 13], [1, 0, 13]])
    tour = lazy_tour(env, order, LazyDistances(env, margin=1), zone="w")
    validate(env, tour, np.zeros(env.shape, bool), alpha_deg=60.0)
    assert (tour.kinds == 2).any()  # it bends round the wall


def test_a_crop_without_free_ground_searches_the_whole_map():
    occ = np.zeros((3, 14, 14), bool)
    occ[0, 4:, 4:] = True  # no free ground cell near the pair: no depot for a crop
    occ[:2, 10, 11] = True  # a pillar between them, flown over
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    a, b = (1, 10, 10), (1, 10, 12)
    dist = LazyDistances(env, margin=1)
    table = PointTable.build(env, [a, b])
    assert dist.distance(a, b) == table.D[1, 2] > 2.0  # not the straight segment
    assert dist.n_searches == 1 and dist.n_sight == 0


@pytest.mark.parametrize("seed", range(6))
def test_min_change_bound_equals_the_dense_pass_on_long_polygons(seed):
    """The KD-tree pass finds the dense minimum bit for bit (a cycle external, a tour polygon)."""
    from dicpp.planning._lazy_search import _DENSE_PAIRS, _dense_min_change_bound, min_change_bound

    rng = np.random.default_rng(seed)
    n_ext, n_poly = 40 + 20 * seed, 3000
    assert (n_ext + 1) * n_poly > _DENSE_PAIRS  # the pruned branch runs
    xyz = np.column_stack([rng.uniform(0, 500, (1 + n_ext + n_poly, 2)),
                           rng.choice([0.0, 2.0, 5.0], 1 + n_ext + n_poly)])  # fmt: skip
    a = np.arange(1, 1 + n_ext)
    b = np.arange(1 + n_ext, 1 + n_ext + n_poly)
    if seed % 2:  # a cluster: the cycle is local, as a zone's
        xyz[a, :2] = rng.uniform(200, 240, (n_ext, 2))
    e = np.concatenate([[0], a, [0]])
    # edge lengths at least Euclidean (as Theta* lengths are), some much longer
    ext = np.linalg.norm(xyz[e[1:]] - xyz[e[:-1]], axis=1) * rng.uniform(1, 1.3, len(e) - 1)
    poly = np.linalg.norm(xyz[b] - xyz[np.roll(b, 1)], axis=1) * rng.uniform(1, 3, n_poly)
    poly += rng.uniform(0.0, 400.0, n_poly)  # detours: the best candidate may be far off
    low = min_change_bound(a, ext, b, poly, xyz)
    dense = _dense_min_change_bound(a, ext, b, poly, xyz)
    assert low == dense
