"""Merge 1, Merge 2, the TSP over the union and pairwise zone merging (dicpp.planning.merge)."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from dicpp.errors import DicppError, MergeInputError
from dicpp.geometry._segment_reference import segment_free
from dicpp.geometry.grid import column_masks
from dicpp.planning.merge import merge1, merge2, merge_zones, tsp_union
from dicpp.planning.options import PlanOptions
from dicpp.planning.tour import KIND_COVER, KIND_DEPOT, KIND_VIA, PointTable, tour_from_sequence
from dicpp.world import Environment
from tests.maps import open_field

# -- fixtures ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def walled():
    """3 levels (z = 0, 1, 2), 12x12, a wall across row 6 up to level 1, a pillar to the top.

    Pool of covering points: 7 free voxels north of the wall, 7 south, levels 1-2.
    """
    occ = np.zeros((3, 12, 12), bool)
    occ[:2, 6, 1:12] = True  # wall: fly round its west end or over it at level 2
    occ[:, 2:4, 5] = True  # pillar through every level
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    rng = np.random.default_rng(7)
    pool = []
    for rows in (range(0, 6), range(7, 12)):
        cand = [(k, i, j) for k in (1, 2) for i in rows for j in range(12) if not occ[k, i, j]]
        cand = [c for c in cand if c[1:] != (0, 0)]
        pick = rng.choice(len(cand), 7, replace=False)
        pool += [cand[n] for n in pick]
    pool = np.array(pool, dtype=np.int64)
    return env, PointTable.build(env, pool), pool


def _cycle(D, seq) -> float:
    s = [0, *[int(v) for v in seq], 0]
    return float(sum(D[s[n], s[n + 1]] for n in range(len(s) - 1)))


def _random_pair(table, pool, n, m, seed, **kw):
    """Two disjoint tours of n and m pool points, in a random (not optimised) order."""
    rng = np.random.default_rng(seed)
    idx = rng.permutation(len(pool))
    rows = table.rows(pool)
    a = tour_from_sequence(table, rows[idx[:n]], zone="a", levels=(1,), **kw)
    b = tour_from_sequence(table, rows[idx[n : n + m]], zone="b", levels=(2,), **kw)
    return a, b


def _seq(table, tour) -> list[int]:
    return table.rows(tour.points).tolist()


def _polyline_length(env, tour) -> float:
    p = tour.xyz(env)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


# -- Merge 1 ----------------------------------------------------------------------------


def test_merge1_hand_checked_free_space():
    # On an empty grid Theta* distances are Euclidean between voxel centres, so the
    # answer is computed here from coordinates alone. For these tours the thesis's test
    # (compare removed edges only) would keep A first; the full cost puts B first.
    env = open_field(2, 12, 12, cell_m=2.0)
    A = [(1, 10, 2), (1, 6, 9)]
    B = [(1, 4, 2), (1, 5, 0)]
    table = PointTable.build(env, A + B)
    ta = tour_from_sequence(table, table.rows(A), zone="A")
    tb = tour_from_sequence(table, table.rows(B), zone="B")

    def xyz(p):
        return np.array([p[2] + 0.5, p[1] + 0.5, float(p[0])])

    def d(p, q):
        return float(np.linalg.norm(xyz(p) - xyz(q)))

    dep = (0, 0, 0)
    c1 = d(dep, A[0]) + d(A[0], A[1]) + d(A[1], dep)
    c2 = d(dep, B[0]) + d(B[0], B[1]) + d(B[1], dep)
    a_first = c1 + c2 - (d(A[1], dep) + d(dep, B[0])) + d(A[1], B[0])
    b_first = c1 + c2 - (d(B[1], dep) + d(dep, A[0])) + d(B[1], A[0])
    assert d(A[1], dep) + d(dep, B[0]) >= d(dep, A[0]) + d(B[1], dep)  # thesis: no swap
    assert b_first < a_first - 1.0

    m = merge1(ta, tb, table)
    assert m.cost == pytest.approx(b_first, abs=1e-9)
    assert [tuple(p) for p in m.points] == B + A
    assert m.length == pytest.approx(_polyline_length(env, m), abs=1e-9)
    assert m.zone == "A+B"
    assert merge1(tb, ta, table).cost == pytest.approx(b_first, abs=1e-9)


@pytest.mark.parametrize("n,m,seed", [(3, 4, 0), (5, 2, 1), (1, 1, 2), (6, 6, 3), (4, 3, 4)])
def test_merge1_cost_is_polyline_length_and_keeps_orders(walled, n, m, seed):
    env, table, pool = walled
    D = table.D
    a, b = _random_pair(table, pool, n, m, seed)
    out = merge1(a, b, table)
    sa, sb, s = _seq(table, a), _seq(table, b), _seq(table, out)
    assert s in (sa + sb, sb + sa)  # neither tour reversed nor reordered
    first, second = (sa, sb) if s == sa + sb else (sb, sa)
    expect = (
        _cycle(D, sa) + _cycle(D, sb) - D[first[-1], 0] - D[0, second[0]] + D[first[-1], second[0]]
    )
    other = sb + sa if s == sa + sb else sa + sb
    assert out.cost == pytest.approx(expect, abs=1e-9)
    assert out.cost <= _cycle(D, other) + 1e-12
    assert out.cost == pytest.approx(_polyline_length(env, out), abs=1e-9)


def test_merge1_with_empty_tours(walled):
    _, table, pool = walled
    a, empty = _random_pair(table, pool, 4, 0, 5)
    assert _seq(table, merge1(a, empty, table)) == _seq(table, a)
    assert _seq(table, merge1(empty, a, table)) == _seq(table, a)
    both = merge1(empty, empty, table)
    assert both.n_points == 0 and both.length == 0.0
    assert both.kinds.tolist() == [KIND_DEPOT]  # depot -> depot: one vertex, no flight


# -- Merge 2 ----------------------------------------------------------------------------


def _brute_merge2(D, a: list[int], b: list[int]) -> float:
    """Every insertion position of every rotation and reflection of the internal cycle."""
    if not b:
        return _cycle(D, a)
    best = np.inf
    for pos in range(len(a) + 1):
        for r in range(len(b)):
            rot = b[r:] + b[:r]
            for path in (rot, rot[::-1]):
                best = min(best, _cycle(D, a[:pos] + path + a[pos:]))
    return best


CASES = [(0, 3, 0), (3, 0, 1), (0, 0, 2), (1, 4, 3), (4, 1, 4), (1, 1, 5), (2, 2, 6),
         (4, 3, 7), (5, 5, 8), (3, 6, 9), (6, 2, 10)]  # fmt: skip


@pytest.mark.parametrize("n,m,seed", CASES)
def test_merge2_equals_brute_force(walled, n, m, seed):
    env, table, pool = walled
    D = table.D
    a, b = _random_pair(table, pool, n, m, seed)
    sa, sb = _seq(table, a), _seq(table, b)
    one, rev = _brute_merge2(D, sa, sb), _brute_merge2(D, sb, sa)

    single = merge2(a, b, table, both_roles=False)
    assert single.cost == pytest.approx(one, abs=1e-9)
    assert _cycle(D, _seq(table, single)) == pytest.approx(one, abs=1e-9)

    both = merge2(a, b, table)
    assert both.cost == pytest.approx(min(one, rev), abs=1e-9)
    assert _cycle(D, _seq(table, both)) == pytest.approx(min(one, rev), abs=1e-9)
    assert both.cost <= single.cost + 1e-12
    assert both.cost <= merge2(b, a, table, both_roles=False).cost + 1e-12
    assert both.cost == pytest.approx(_polyline_length(env, both), abs=1e-9)


def test_merge2_one_point_internal_is_inserted_at_the_best_edge(walled):
    _, table, pool = walled
    D = table.D
    a, b = _random_pair(table, pool, 5, 1, 11)
    sa, (x,) = _seq(table, a), _seq(table, b)
    best = min(_cycle(D, sa[:p] + [x] + sa[p:]) for p in range(len(sa) + 1))
    out = merge2(a, b, table, both_roles=False)
    assert out.cost == pytest.approx(best, abs=1e-9)
    s = _seq(table, out)
    assert [v for v in s if v != x] == sa  # the external order is kept


def test_merge2_ties_go_to_the_first_candidate():
    # Symmetric layout: the external tour is the single point (1,0,4) on a 1-row map;
    # the internal point (1,0,2) lies on the way out and on the way back, so splicing
    # it into (d, c1) or (c1, d) costs the same: the depot edge (d, c1) comes first.
    env = open_field(2, 1, 6, cell_m=2.0)
    table = PointTable.build(env, [[1, 0, 4], [1, 0, 2]])
    ext = tour_from_sequence(table, [1])
    inner = tour_from_sequence(table, [2])
    out = merge2(ext, inner, table, both_roles=False)
    assert _seq(table, out) == [2, 1]
    # with both roles the costs tie again and the given roles win
    assert _seq(table, merge2(ext, inner, table)) == [2, 1]


# -- all merges: flyable, complete ------------------------------------------------------


def _check_flyable(env, table, tour, parts):
    want = Counter(tuple(int(v) for v in p) for t in parts for p in t.points)
    got = Counter(tuple(int(v) for v in p) for p in tour.points)
    assert got == want and max(got.values(), default=1) == 1
    depot = [0, *env.depot]
    assert tour.polyline[0].tolist() == depot and tour.polyline[-1].tolist() == depot
    assert tour.kinds[0] == KIND_DEPOT and tour.kinds[-1] == KIND_DEPOT
    assert (tour.polyline[tour.kinds == KIND_COVER] == tour.points).all()
    z, cols = env.z, column_masks(env.occ)
    for p, q in zip(tour.polyline[:-1], tour.polyline[1:], strict=True):
        assert segment_free(cols, env.zlo, env.zhi, p[1], p[2], z[p[0]], q[1], q[2], z[q[0]])
    assert tour.length == pytest.approx(_polyline_length(env, tour), abs=1e-9)


def test_merged_tours_cover_both_and_fly_free(walled):
    env, table, pool = walled
    # the check can fail: straight through the wall is not free
    assert not segment_free(column_masks(env.occ), env.zlo, env.zhi, 2, 9, 1.0, 10, 9, 1.0)
    rows = table.rows(pool)
    north = tour_from_sequence(table, rows[:7], zone="n", levels=(1, 2))
    south = tour_from_sequence(table, rows[7:], zone="s", levels=(1, 2))
    vias = 0
    merged = (
        merge1(north, south, table),
        merge2(north, south, table),
        merge2(south, north, table, both_roles=False),
        tsp_union(north, south, table),
    )
    for out in merged:
        _check_flyable(env, table, out, (north, south))
        vias += int((out.kinds == KIND_VIA).sum())
    assert vias > 0  # the wall and pillar did bend some paths


@pytest.mark.parametrize("seed", range(6))
def test_tsp_union_exact_is_never_worse_than_the_merges(walled, seed):
    env, table, pool = walled
    rng = np.random.default_rng(100 + seed)
    n, m = (int(v) for v in rng.integers(1, 7, size=2))
    a, b = _random_pair(table, pool, n, m, seed)
    u = tsp_union(a, b, table, options=PlanOptions(tsp_method="highs"))
    assert u.tsp_optimal and u.tsp_gap == 0.0  # proven optimal (by HiGHS or the bound)
    _check_flyable(env, table, u, (a, b))
    for other in (merge1(a, b, table), merge2(a, b, table), merge2(a, b, table, both_roles=False)):
        assert set(map(tuple, other.points)) == set(map(tuple, u.points))
        assert u.cost <= other.cost + 1e-9


def test_tsp_union_empty_and_single(walled):
    _, table, pool = walled
    a, empty = _random_pair(table, pool, 1, 0, 12)
    u = tsp_union(a, empty, table)
    assert _seq(table, u) == _seq(table, a)
    assert tsp_union(empty, empty, table).n_points == 0


# -- bookkeeping ------------------------------------------------------------------------


def test_merged_tour_bookkeeping(walled):
    _, table, pool = walled
    rows = table.rows(pool)
    a = tour_from_sequence(table, rows[:3], zone="west", levels=(3,), perception=2.0,
                           seconds={"tsp": 1.0, "theta_star": 2.0}, tsp_solver="gurobi",
                           tsp_gap=0.0, tsp_optimal=True)  # fmt: skip
    b = tour_from_sequence(table, rows[3:7], zone="east", levels=(1, 4), perception=2.0,
                           seconds={"tsp": 0.5, "art_gallery": 0.25}, tsp_solver="fast_tsp",
                           tsp_gap=0.05, tsp_optimal=False)  # fmt: skip
    for out in (merge1(a, b, table), merge2(a, b, table)):
        assert out.zone == "west+east" and out.levels == (1, 3, 4)
        assert out.tsp_solver == "gurobi+fast_tsp"
        assert out.tsp_gap == 0.05 and out.tsp_optimal is False
        assert out.perception == 2.0 and out.cost == pytest.approx(out.length + 2.0 * 7)
        assert set(out.seconds) == {"tsp", "theta_star", "art_gallery", "merge"}
        assert out.seconds["tsp"] == 1.5 and out.seconds["theta_star"] == 2.0
        assert out.seconds["art_gallery"] == 0.25 and out.seconds["merge"] >= 0.0
    u = tsp_union(a, b, table)
    assert u.zone == "west+east" and u.tsp_optimal and u.tsp_gap == 0.0
    assert u.seconds["tsp"] > 1.5 and u.seconds["merge"] >= 0.0


def test_bad_inputs_raise(walled):
    _, table, pool = walled
    rows = table.rows(pool)
    a = tour_from_sequence(table, rows[:3], zone="a")
    overlap = tour_from_sequence(table, rows[2:5], zone="b")
    env2 = open_field(2, 3, 3, cell_m=2.0)
    other = PointTable.build(env2, [[1, 2, 2]])
    stranger = tour_from_sequence(other, [1], zone="x")
    heavy = tour_from_sequence(table, rows[5:7], zone="h", perception=1.0)
    for f in (merge1, merge2, tsp_union):
        with pytest.raises(MergeInputError, match="appears more than once"):
            f(a, overlap, table)
        with pytest.raises(MergeInputError, match="not in the distance table"):
            f(a, stranger, table)
        with pytest.raises(MergeInputError, match="perception"):
            f(a, heavy, table)
    unknown = ("^method: expected one of merge1, merge2, tsp_union, merge1_opt, merge2_opt, "
               "got 'merge3'$")
    with pytest.raises(MergeInputError, match=unknown):
        merge_zones([a], table, "merge3")
    with pytest.raises(MergeInputError, match="unexpected keyword"):
        merge_zones([a], table, "merge1", both_roles=False)
    with pytest.raises(MergeInputError, match="empty list"):
        merge_zones([], table, "merge2")
    assert issubclass(MergeInputError, DicppError)


# -- more than two zones ----------------------------------------------------------------


def test_merge_zones_pairwise_nearest_first(walled):
    env, table, pool = walled
    D = table.D
    rows = table.rows(pool)
    rng = np.random.default_rng(3)
    groups = np.array_split(rng.permutation(rows), 3)
    tours = [tour_from_sequence(table, g, zone=z) for g, z in zip(groups, "xyz", strict=True)]
    near = sorted(range(3), key=lambda n: min(D[0, r] for r in groups[n]))
    o = [tours[n] for n in near]

    m1 = merge_zones(tours, table, "merge1")
    assert _seq(table, m1) == _seq(table, merge1(merge1(o[0], o[1], table), o[2], table))
    assert m1.zone == "+".join(t.zone for t in o)

    m2 = merge_zones(tours, table, "merge2", both_roles=False)
    ref = merge2(merge2(o[0], o[1], table, both_roles=False), o[2], table, both_roles=False)
    assert _seq(table, m2) == _seq(table, ref)

    u = merge_zones(tours, table, "tsp_union", options=PlanOptions(tsp_method="highs"))
    assert u.tsp_optimal and u.zone == m1.zone
    for out in (m1, m2, u):
        _check_flyable(env, table, out, tours)
    assert u.cost <= min(m1.cost, m2.cost) + 1e-9

    assert merge_zones(tours[:1], table, "merge2") is tours[0]


def test_same_inputs_same_tours(walled):
    _, table, pool = walled
    a, b = _random_pair(table, pool, 5, 4, 21)
    for f in (merge1, merge2, tsp_union):
        x, y = f(a, b, table), f(a, b, table)
        assert (x.polyline == y.polyline).all() and x.cost == y.cost


def test_merge_evaluations_by_hand():
    # Merge 1 weighs its 2 orders; Merge 2 every (external edge, polygon edge, strategy):
    # tours of 2 and 3 points, both roles: (2 + 1) x 3 x 2 + (3 + 1) x 2 x 2 = 34
    env = Environment(np.zeros((2, 3, 7), bool), [0, 2], cell_m=2.0)
    pts = [[1, 0, 6], [1, 2, 6], [1, 0, 2], [1, 2, 2], [1, 1, 4]]
    table = PointTable.build(env, pts)
    a = tour_from_sequence(table, table.rows(pts[:2]), work={"tsp_moves": 5})
    b = tour_from_sequence(table, table.rows(pts[2:]), work={"tsp_moves": 7})
    assert merge1(a, b, table).work == {"tsp_moves": 12, "merge_evaluations": 2}
    assert merge2(a, b, table).work["merge_evaluations"] == 34
    assert merge2(a, b, table, both_roles=False).work["merge_evaluations"] == 18
    assert tsp_union(a, b, table).work["merge_evaluations"] == 0
