"""Height-pair pruning: the exhaustive grid's best, found with fewer TSPs, by sound bounds."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from dicpp.errors import PlanInputError
from dicpp.planning.configuration import plan_configuration, whole_map_row
from dicpp.planning.context import PlanningContext
from dicpp.planning.options import ALL_MERGES, Method, PlanOptions
from dicpp.planning.pruning import (
    PairStatus,
    prune_configuration,
    prune_whole_map,
    quick_bounds,
    union_bound,
)
from dicpp.planning.zones import covering_sets
from dicpp.tsp import brute_force_tsp
from dicpp.world import Division, Environment, Zone
from tests.maps import hand_env, shed_env, split_at_column


def blocks_env() -> Environment:
    """10 x 12 cells, 4 levels, two zones; a pillar in the west, a roof in the east."""
    occ = np.zeros((4, 10, 12), bool)
    occ[0:2, 3:5, 2:4] = True
    occ[2:, 5:8, 8:11] = True
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="blocks",
                       division=split_at_column((10, 12), 6))  # fmt: skip


CASES = [(hand_env, 85.0), (shed_env, 60.0), (blocks_env, 70.0)]


def _check_against_grid(res, full_costs, full_tours, levels):
    """Pruned equals exhaustive: best (key and value), planned tours, sound pruning."""
    finite = np.isfinite(full_costs)
    idx = np.unravel_index(int(np.nanargmin(full_costs)), full_costs.shape)
    best_key = tuple(levels[i] for i in idx)
    assert res.best == (best_key, float(full_costs[idx]))
    for key, o in res.pairs.items():
        cell = tuple(levels.index(v) for v in key)
        if not finite[cell]:
            assert o.status is PairStatus.infeasible and o.tour is None
            continue
        cost = float(full_costs[cell])
        assert o.bound <= cost  # a lower bound of the cell's own tour
        if o.status is PairStatus.pruned:
            assert o.tour is None and o.bound >= o.compared >= res.best[1]
            assert cost >= res.best[1]  # so skipping it could not lose the optimum
        else:
            assert o.status is PairStatus.planned
            full = full_tours[key]
            assert o.tour.cost == full.cost
            np.testing.assert_array_equal(o.tour.points, full.points)
            np.testing.assert_array_equal(o.tour.polyline, full.polyline)


@pytest.mark.parametrize("method", ALL_MERGES)
@pytest.mark.parametrize(("make", "alpha"), CASES)
def test_pruned_equals_exhaustive_for_every_merge(make, alpha, method):
    env = make()
    full = plan_configuration(env, alpha, method)
    res = prune_configuration(env, alpha, method)
    _check_against_grid(res, full.costs, full.tours, list(full.single_levels))
    assert sum(res.counts().values()) == full.costs.size


@pytest.mark.parametrize(("make", "alpha"), CASES)
def test_pruned_whole_map_equals_exhaustive(make, alpha):
    env = make()
    row = whole_map_row(env, alpha)
    res = prune_whole_map(env, alpha)
    lv = [h for h, _k in row.pairs]
    tours = {(h,): p.tour for h, p in row.plans.items() if p.feasible}
    _check_against_grid(res, row.costs, tours, lv)


def test_perception_cost_enters_the_bound():
    env, opts = blocks_env(), PlanOptions(perception=5.0)
    full = plan_configuration(env, 70.0, "tsp_union", options=opts)
    res = prune_configuration(env, 70.0, "tsp_union", options=opts)
    _check_against_grid(res, full.costs, full.tours, list(full.single_levels))


def test_bound_below_the_brute_force_optimum_of_a_tiny_union():
    # 4 x 12 field with a pillar, cut in two; at 55 deg from level 2 (radius 2.9 cells)
    # each zone needs a few points, so the union is small enough for a brute-force TSP
    occ = np.zeros((3, 4, 12), bool)
    occ[:, 1:3, 5] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0, division=split_at_column((4, 12), 6))
    ctx, _zones, _lv, sets = covering_sets(env, 55.0, levels=[2])
    rows = np.concatenate([[0], *(ctx.table.rows(cs.points) for cs in sets)])
    assert 4 <= len(rows) <= 9
    D = ctx.table.D[np.ix_(rows, rows)]
    _order, opt = brute_force_tsp(D)
    for P in (0.0, 2.5):
        extra = P * (len(rows) - 1)
        quick, _ = union_bound(ctx.table, sets, P)
        aimed, _ = union_bound(ctx.table, sets, P, target=opt + extra)
        assert quick <= opt + extra and aimed <= opt + extra
    # every tour over the union is no shorter than the bound, e.g. a random order
    rng = np.random.default_rng(0)
    for _ in range(20):
        seq = np.concatenate([[0], rng.permutation(np.arange(1, len(rows)))])
        assert union_bound(ctx.table, sets, 0.0)[0] <= D[seq, np.roll(seq, -1)].sum()


def test_levels_whose_pairs_are_all_pruned_are_never_solved():
    env = blocks_env()
    ctx = PlanningContext(env, 70.0)
    res = prune_configuration(env, 70.0, "tsp_union", ctx=ctx)
    used = {(p.zone, p.levels) for o in res.pairs.values() for p in o.plans}
    solved = {(p.zone, p.levels) for p in ctx.plans.values()}
    assert solved == used  # no zone plan beyond those of planned (or infeasible) cells
    assert res.n_solved == len(ctx.plans) < 2 * len(res.levels)
    assert res.counts()["pruned"] > 0
    # the same context then serves the exhaustive grid, which solves the rest
    full = plan_configuration(env, 70.0, "tsp_union", ctx=ctx)
    assert len(ctx.plans) == 2 * len(res.levels) and full.best == res.best


def test_order_is_increasing_quick_bound_and_subset_of_keys():
    env = blocks_env()
    keys = [(3, 1), (1, 1), (2, 3)]
    res = prune_configuration(env, 70.0, "merge2", keys=keys)
    assert list(res.pairs) == sorted(keys) and set(res.order) == set(keys)
    full = plan_configuration(env, 70.0, "merge2")
    cells = {k: full.tours[k].cost for k in keys}
    best = min(cells, key=lambda k: (cells[k], sorted(keys).index(k)))
    assert res.best == (best, cells[best])


def test_infeasible_cells_are_infeasible_not_pruned():
    # a roof over the west half at level 2 hides its ground from level 2: planned with
    # SingleHeight (declared type 1), level 2 is infeasible there, as in the exhaustive grid
    occ = np.zeros((3, 4, 8), bool)
    occ[2, :, :4] = True
    west = np.zeros((4, 8), bool)
    west[:, :4] = True
    div = Division((Zone("west", 1, west), Zone("east", 2, ~west)))
    env = Environment(occ, [0, 2, 4], cell_m=2.0, division=div)
    full = plan_configuration(env, 30.0, "merge1")
    res = prune_configuration(env, 30.0, "merge1")
    assert not np.isfinite(full.costs).all() and np.isfinite(full.costs).any()
    _check_against_grid(res, full.costs, full.tours, list(full.single_levels))
    assert res.counts()["infeasible"] == int((~np.isfinite(full.costs)).sum())


def test_bad_keys_and_undivided_maps_are_refused():
    env = blocks_env()
    with pytest.raises(PlanInputError, match="keys"):
        prune_configuration(env, 70.0, "merge2", keys=[(1, 9)])
    with pytest.raises(PlanInputError, match="keys"):
        prune_configuration(env, 70.0, "merge2", keys=[(1, 1), (1, 1)])
    with pytest.raises(PlanInputError):
        prune_configuration(env, 70.0, "whole_map")
    undivided = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
    with pytest.raises(ValueError, match="division"):
        prune_configuration(undivided, 70.0, "merge2")


def test_same_inputs_same_search():
    env = blocks_env()
    a = prune_configuration(env, 70.0, Method.merge2)
    b = prune_configuration(env, 70.0, Method.merge2)
    assert a.order == b.order and a.best == b.best
    for k in itertools.chain(a.pairs):
        assert a.pairs[k].status is b.pairs[k].status and a.pairs[k].bound == b.pairs[k].bound


def _outcomes(res) -> list[tuple]:
    """What a pruned search decided, cell by cell (no seconds)."""
    return [(k, o.status, o.bound, o.bound_iterations, o.compared, o.n_points, o.cost)
            for k, o in res.pairs.items()]  # fmt: skip


@pytest.mark.parametrize(("make", "alpha"), CASES)
def test_precomputed_quick_bounds_change_no_search_of_any_merge(make, alpha):
    """One `quick_bounds` context serving every merge in turn gives each merge the search
    of a fresh context, digit for digit (nan == nan: a nan compared of a planned cell)."""
    env = make()
    ctx = quick_bounds(env, alpha)
    _, _, _, sets = covering_sets(env, alpha)
    n_bounded = len(ctx.bounds)
    for method in ALL_MERGES:
        fresh = prune_configuration(env, alpha, method)
        shared = prune_configuration(env, alpha, method, ctx=ctx)
        assert shared.best == fresh.best and shared.order == fresh.order
        a, b = _outcomes(shared), _outcomes(fresh)
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            np.testing.assert_equal(x, y)
    # every cell bounded by the search had its quick bound in the context already
    assert n_bounded == len(fresh.order) + sum(
        o.status is PairStatus.planned and not np.isfinite(o.bound) for o in fresh.pairs.values())
    assert len(sets) and ctx.n_builds == 1  # one table for the quick bounds and every merge
