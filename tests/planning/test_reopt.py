"""Re-optimised merges: dicpp.planning.reopt and the merge1_opt / merge2_opt dispatch."""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.errors import MergeInputError
from dicpp.planning.configuration import plan_configuration
from dicpp.planning.context import PlanningContext
from dicpp.planning.merge import merge1, merge2, merge_zones
from dicpp.planning.options import PlanOptions
from dicpp.planning.reopt import reoptimise
from dicpp.planning.tour import KIND_DEPOT, PointTable, tour_from_sequence, validate
from dicpp.world import Environment
from tests.maps import HAND_SHED_SHAPE, hand_env
from tests.tsp.test_local_search import all_two_opt_optima, best_two_opt_gain


@pytest.fixture(scope="module")
def walled():
    """16 x 16, 3 levels, a wall across row 8 up to level 1 and a pillar to the top.

    Pool: 10 free voxels north of the wall and 10 south, levels 1-2, so Theta* paths
    between the halves bend round the wall or climb over it.
    """
    occ = np.zeros((3, 16, 16), bool)
    occ[:2, 8, 2:16] = True
    occ[:, 3:5, 7] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    rng = np.random.default_rng(11)
    pool = []
    for rows in (range(0, 8), range(9, 16)):
        cand = [(k, i, j) for k in (1, 2) for i in rows for j in range(16) if not occ[k, i, j]]
        pick = rng.choice(len(cand), 10, replace=False)
        pool += [cand[n] for n in pick]
    pool = np.array(pool, dtype=np.int64)
    return env, PointTable.build(env, pool)


def _random_pair(table, n, m, seed):
    """Two disjoint tours in random (unoptimised) orders, as bad as merged tours get."""
    rows = np.random.default_rng(seed).permutation(np.arange(1, len(table)))
    a = tour_from_sequence(table, rows[:n], zone="a", levels=(1, 2), seconds={"tsp": 1.0},
                           tsp_solver="ils", tsp_gap=0.25)  # fmt: skip
    b = tour_from_sequence(table, rows[n : n + m], zone="b", levels=(1, 2), tsp_solver="ils")
    return a, b


def _cycle_nodes(table, tour) -> list[int]:
    return [0, *table.rows(tour.points).tolist()]


def _sorted_points(tour) -> list[tuple[int, ...]]:
    return sorted(map(tuple, tour.points.tolist()))


CASES = [(10, 10, 0), (7, 12, 1), (3, 9, 2), (1, 6, 3), (10, 2, 4)]


@pytest.mark.parametrize("n,m,seed", CASES)
@pytest.mark.parametrize("merge", [merge1, merge2])
@pytest.mark.parametrize("or3opt", [True, False])
def test_reoptimised_merge_is_valid_same_points_and_two_opt_optimal(
    walled, merge, n, m, seed, or3opt
):
    env, table = walled
    merged = merge(*_random_pair(table, n, m, seed), table)
    out = reoptimise(merged, table, or3opt=or3opt)
    validate(env, out, np.zeros(env.shape, bool), alpha_deg=60.0)  # depot, order, segments
    assert _sorted_points(out) == _sorted_points(merged)
    depot = [0, *env.depot]
    assert out.polyline[0].tolist() == depot and out.polyline[-1].tolist() == depot
    assert out.kinds[0] == out.kinds[-1] == KIND_DEPOT
    assert out.length <= merged.length
    assert out.length == pytest.approx(table.cycle_length(table.rows(out.points)), abs=1e-9)
    assert best_two_opt_gain(table.D, _cycle_nodes(table, out)) <= 1e-9
    # everything but the order is the merged tour's; the search is merge time
    for f in ("zone", "levels", "perception", "tsp_solver", "tsp_gap", "tsp_optimal"):
        assert getattr(out, f) == getattr(merged, f)
    assert out.seconds["merge"] >= merged.seconds["merge"]
    assert {k: v for k, v in out.seconds.items() if k != "merge"} == {
        k: v for k, v in merged.seconds.items() if k != "merge"
    }


def test_random_orders_get_shorter(walled):
    # the property tests above would also pass if nothing moved: here something must
    _, table = walled
    for n, m, seed in CASES[:3]:
        merged = merge1(*_random_pair(table, n, m, seed), table)
        assert best_two_opt_gain(table.D, _cycle_nodes(table, merged)) > 1.0
        assert reoptimise(merged, table).length < merged.length - 1.0


def test_tiny_tour_lands_on_a_brute_force_two_opt_optimum(walled):
    _, table = walled
    for seed in range(4):
        merged = merge2(*_random_pair(table, 3, 3, 20 + seed), table)
        nodes = np.array(_cycle_nodes(table, merged))
        sub = table.D[np.ix_(nodes, nodes)]
        optima = {tuple(nodes[list(o)].tolist()) for o in all_two_opt_optima(sub)}
        out = _cycle_nodes(table, reoptimise(merged, table))
        spellings = {tuple(out), (0, *out[1:][::-1])}  # either direction, same cycle
        assert spellings & optima


def test_an_optimal_tour_is_kept(walled):
    _, table = walled
    merged = merge2(*_random_pair(table, 6, 6, 7), table)
    once = reoptimise(merged, table)
    twice = reoptimise(once, table)
    assert twice.points.tolist() == once.points.tolist() and twice.length == once.length
    assert twice.polyline is once.polyline  # nothing rebuilt, only the seconds grew


def test_missing_point_is_refused(walled):
    env, table = walled
    missing = next((1, i, j) for i in range(16) for j in range(16) if (1, i, j) not in table.index)
    other = PointTable.build(env, [table.dm.points[1], missing])
    with pytest.raises(MergeInputError, match=rf"tour \(zone 'x'\): voxel \({missing[0]}, "):
        reoptimise(tour_from_sequence(other, [1, 2], zone="x"), table)


# -- through the merges and the configuration -----------------------------------------------


def test_merge_zones_opt_for_three_zones(walled):
    env, table = walled
    rows = np.random.default_rng(5).permutation(np.arange(1, len(table)))
    tours = [tour_from_sequence(table, g, zone=z) for g, z in zip(np.array_split(rows, 3), "xyz",
                                                                  strict=True)]  # fmt: skip
    for base in ("merge1", "merge2"):
        plain = merge_zones(tours, table, base)
        opt = merge_zones(tours, table, f"{base}_opt")
        assert opt.zone == plain.zone and _sorted_points(opt) == _sorted_points(plain)
        assert opt.points.tolist() == reoptimise(plain, table).points.tolist()
        assert opt.length <= plain.length
        assert best_two_opt_gain(table.D, _cycle_nodes(table, opt)) <= 1e-9
        validate(env, opt, np.zeros(env.shape, bool), alpha_deg=60.0)
    kept = merge_zones(tours, table, "merge2_opt", both_roles=False)
    assert kept.points.tolist() == reoptimise(
        merge_zones(tours, table, "merge2", both_roles=False), table
    ).points.tolist()
    with pytest.raises(MergeInputError, match="merge1_opt: unexpected keyword"):
        merge_zones(tours, table, "merge1_opt", both_roles=False)
    assert merge_zones(tours[:1], table, "merge2_opt") is tours[0]


@pytest.fixture(scope="module")
def hand_grids():
    env = hand_env()
    ctx = PlanningContext(env, 85.0)
    methods = ("merge1", "merge2", "tsp_union", "merge1_opt", "merge2_opt")
    return env, {m: plan_configuration(env, 85.0, m, ctx=ctx) for m in methods}


def test_configuration_opt_cells(hand_grids):
    env, res = hand_grids
    union = res["tsp_union"]
    for base in ("merge1", "merge2"):
        plain, opt = res[base], res[f"{base}_opt"]
        assert opt.merge == f"{base}_opt" and set(opt.tours) == set(plain.tours)
        assert (opt.costs <= plain.costs + 1e-12).all()
        for key, t in opt.tours.items():
            validate(env, t, np.ones(HAND_SHED_SHAPE, bool), alpha_deg=85.0)
            assert _sorted_points(t) == _sorted_points(plain.tours[key])
            u = union.tours[key]
            if u.tsp_optimal:  # a local optimum is never below the proven optimum
                assert t.cost >= u.cost - 1e-9
        assert opt.best[1] <= plain.best[1]
        assert opt.seconds["merge"] > 0.0


def test_same_seed_same_tours():
    env = hand_env()
    runs = [
        plan_configuration(env, 85.0, "merge2_opt", options=PlanOptions(seed=3),
                           ctx=PlanningContext(env, 85.0))  # fmt: skip
        for _ in range(2)
    ]
    a, b = runs
    assert np.array_equal(a.costs, b.costs, equal_nan=True)
    for key in a.tours:
        assert a.tours[key].points.tolist() == b.tours[key].points.tolist()


def test_every_cell_pair_shares_the_zone_tours(hand_grids):
    # the _opt grid re-orders merged tours only: its zone plans are the base grid's objects
    _, res = hand_grids
    for zone, plans in res["merge2_opt"].zone_plans.items():
        for lv, p in plans.items():
            assert p is res["merge2"].zone_plans[zone][lv]
    assert res["merge2_opt"].zones == res["merge2"].zones
