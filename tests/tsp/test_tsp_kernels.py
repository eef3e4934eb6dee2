"""Compiled TSP kernels against their plain-Python twins and against brute force."""

import itertools

import numpy as np
import pytest

from dicpp.tsp import _kernels, _reference, brute_force_tsp, held_karp_bound, tour_cost
from dicpp.tsp.heuristic import heuristic_tour


def _euclid(n, seed, scale=70.0):
    P = np.random.default_rng(seed).random((n, 2)) * scale
    return np.linalg.norm(P[:, None] - P[None], axis=-1)


@pytest.mark.parametrize("seed", range(4))
def test_one_tree_matches_reference_and_bounds_optimum(seed):
    D = _euclid(8, seed)
    pi = np.random.default_rng(100 + seed).normal(0, 5, size=8)
    v, deg = _kernels.one_tree(D, pi)
    rv, rdeg = _reference.one_tree(D, pi)
    assert v == pytest.approx(rv, rel=1e-12)
    assert np.array_equal(deg, rdeg)
    assert deg.sum() == 2 * 8  # a 1-tree on n nodes has n edges
    _, opt = brute_force_tsp(D)
    assert v <= opt + 1e-9  # any penalties give a lower bound


def _brute_min_cut(W):
    n = W.shape[0]
    best = np.inf
    for r in range(1, n):
        for S in itertools.combinations(range(n), r):
            m = np.zeros(n, bool)
            m[list(S)] = True
            best = min(best, W[m][:, ~m].sum())
    return best


@pytest.mark.parametrize("seed", range(4))
def test_stoer_wagner_matches_reference_and_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = 8
    W = rng.random((n, n)) * (rng.random((n, n)) < 0.5)
    W = np.triu(W, 1)
    W = W + W.T
    val, mask, masks, values, count = _kernels.stoer_wagner_cuts(W, 1.0)
    rval, rmask, rmasks, rvalues = _reference.stoer_wagner_cuts(W, 1.0)
    assert val == pytest.approx(rval, abs=1e-12)
    assert np.array_equal(mask, rmask)
    assert count == len(rmasks)
    for k in range(count):
        assert np.array_equal(masks[k], rmasks[k])
        # each reported phase cut is a real cut of W with the reported weight
        m = masks[k]
        assert W[m][:, ~m].sum() == pytest.approx(values[k], abs=1e-12)
        assert values[k] < 1.0
    assert val == pytest.approx(_brute_min_cut(W), abs=1e-12)
    assert W[mask][:, ~mask].sum() == pytest.approx(val, abs=1e-12)


def _two_opt_improvable(D, t, eps):
    n = len(t)
    for i in range(n):
        for j in range(i + 2, n):
            a, b, c, d = t[i], t[(i + 1) % n], t[j], t[(j + 1) % n]
            if len({a, b, c, d}) == 4 and D[a, c] + D[b, d] - D[a, b] - D[c, d] < -eps:
                return True
    return False


@pytest.mark.parametrize("seed", range(3))
def test_local_search_matches_reference_and_is_two_opt_optimal(seed):
    D = _euclid(25, seed)
    start = np.random.default_rng(seed).permutation(25).astype(np.int64)
    t_fast, t_ref = start.copy(), start.copy()
    mv = _kernels.local_search(D, t_fast, 1e-12)
    rmv = _reference.local_search(D, t_ref, 1e-12)
    assert mv == rmv > 0
    assert np.array_equal(t_fast, t_ref)
    assert np.array_equal(np.sort(t_fast), np.arange(25))
    assert tour_cost(D, t_fast) < tour_cost(D, start)
    assert not _two_opt_improvable(D, t_fast, 1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_held_karp_bound_below_brute_force(seed):
    n = 5 + seed % 5
    D = _euclid(n, seed)
    _, opt = brute_force_tsp(D)
    b = held_karp_bound(D)
    plain, _ = _kernels.one_tree(D, np.zeros(n))
    assert plain - 1e-9 <= b.value <= opt + 1e-9
    if b.tight:
        assert b.value == pytest.approx(opt, rel=1e-9)


def test_held_karp_is_exact_on_a_convex_polygon():
    ang = np.linspace(0, 2 * np.pi, 11)[:-1]
    P = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    D = np.linalg.norm(P[:, None] - P[None], axis=-1)
    perimeter = 10 * np.linalg.norm(P[0] - P[1])
    assert held_karp_bound(D).value == pytest.approx(perimeter, rel=1e-9)


@pytest.mark.parametrize("engine", ["fast_tsp", "local_search"])
def test_heuristic_engines_give_tours(engine):
    pytest.importorskip("fast_tsp") if engine == "fast_tsp" else None
    D = _euclid(9, 3)
    order, used = heuristic_tour(D, time_limit=0.1, seed=1, engine=engine)
    assert used == engine
    assert order[0] == 0 and np.array_equal(np.sort(order), np.arange(9))
    _, opt = brute_force_tsp(D)
    assert tour_cost(D, order) >= opt - 1e-9
    assert not _two_opt_improvable(D, list(order), 1e-9)  # always polished by 2-opt
    if engine == "fast_tsp":  # fast_tsp solves n <= 20 exactly
        assert tour_cost(D, order) == pytest.approx(opt, rel=1e-9)


def test_local_search_reaches_the_optimum_at_n4_from_every_start():
    """Four nodes have three tours and each is one 2-opt move from the other two."""
    for seed in range(20):
        D = _euclid(4, 500 + seed)
        _, opt = brute_force_tsp(D)
        for perm in itertools.permutations(range(4)):
            t_fast = np.array(perm, dtype=np.int64)
            t_ref = t_fast.copy()
            mv = _kernels.local_search(D, t_fast, 1e-12)
            assert mv == _reference.local_search(D, t_ref, 1e-12)
            assert np.array_equal(t_fast, t_ref)
            assert np.array_equal(np.sort(t_fast), np.arange(4))
            assert tour_cost(D, t_fast) == pytest.approx(opt, rel=1e-12)


def test_local_search_engine_is_optimal_at_n4():
    for seed in range(100):
        D = _euclid(4, seed)
        order, used = heuristic_tour(D, engine="local_search", time_limit=0.01, seed=seed)
        assert used == "local_search"
        assert tour_cost(D, order) == pytest.approx(brute_force_tsp(D)[1], rel=1e-12)
