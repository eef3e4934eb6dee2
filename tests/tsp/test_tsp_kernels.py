"""Compiled TSP kernels against their plain-Python twins and against brute force."""

import itertools

import numpy as np
import pytest

from dicpp.tsp import (
    _kernels,
    _reference,
    _search_kernels,
    _search_reference,
    brute_force_tsp,
    held_karp_bound,
    tour_cost,
)
from dicpp.tsp.heuristic import _nearest_neighbour, neighbour_lists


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


@pytest.mark.parametrize("seed", range(3))
def test_one_tree_breaks_ties_as_its_reference(seed):
    # Integer distances make many keys equal: the kernel's one scan per step must pick
    # the same node as the reference's separate scan, so the trees (their degrees) agree.
    D = np.rint(_euclid(60, seed, scale=12.0))
    pi = np.rint(np.random.default_rng(200 + seed).normal(0, 2, size=60))
    v, deg = _kernels.one_tree(D, pi)
    rv, rdeg = _reference.one_tree(D, pi)
    assert v == rv
    assert np.array_equal(deg, rdeg)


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


# -- The deterministic ILS: kernel against its twin, move for move ------------------------


def test_splitmix_matches_the_published_stream_and_the_twin():
    """splitmix64 from state 0: the first outputs of Vigna's reference implementation."""
    state = np.array([0], dtype=np.uint64)
    ref = [0]
    expected = [0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F]
    for want in expected:
        assert int(_search_kernels.next_random(state)) == want
        assert _search_reference.next_random(ref) == want
    assert int(state[0]) == ref[0]


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("use_3opt", [False, True])
def test_polish_matches_reference(seed, use_3opt):
    """Candidate lists and the dirty-node queue make the search incomplete (an improving
    move may be left), so the twin, not brute force, is the yardstick here."""
    n = 25
    D = _euclid(n, seed)
    neigh = neighbour_lists(D, n - 1)  # full lists: no move is out of reach
    start = np.random.default_rng(seed).permutation(n).astype(np.int64)
    t_fast, t_ref = start.copy(), start.copy()
    c_fast = _search_kernels.polish(D, neigh, t_fast, 1e-12, use_3opt)
    c_ref = _search_reference.polish(D, neigh, t_ref, 1e-12, use_3opt)
    assert np.array_equal(t_fast, t_ref)
    assert c_fast == pytest.approx(c_ref, rel=1e-12)
    assert c_fast == pytest.approx(tour_cost(D, t_fast), rel=1e-9)
    assert np.array_equal(np.sort(t_fast), np.arange(n))
    assert tour_cost(D, t_fast) < tour_cost(D, start)


def _ils_inputs(n, seed, k=8):
    D = _euclid(n, seed)
    neigh = neighbour_lists(D, k)
    tour = _nearest_neighbour(D)
    cost = _search_kernels.polish(D, neigh, tour, 1e-12, True)
    return D, neigh, tour, np.array([cost, cost])


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("kick", [(5, 0, 0), (10, 6, 1), (50, 30, 1)])
def test_ils_matches_reference_move_for_move(seed, kick):
    D, neigh, tour, costs = _ils_inputs(20 + 5 * seed, seed)
    kick = np.array(kick, dtype=np.int64)
    runs = []
    for mod in (_search_kernels, _search_reference):
        t, b, c = tour.copy(), tour.copy(), costs.copy()
        state = np.array([seed], dtype=np.uint64)
        done = mod.ils(D, neigh, t, b, c, state, 0, 150, 150, kick, 2.0, -np.inf, 1e-12)
        runs.append((t, b, c, int(state[0]), done))
    (t1, b1, c1, s1, d1), (t2, b2, c2, s2, d2) = runs
    assert d1 == d2 == 150
    assert s1 == s2  # the same random draws were made
    assert np.array_equal(t1, t2) and np.array_equal(b1, b2)
    assert c1 == pytest.approx(c2, rel=1e-12)
    assert c1[1] == pytest.approx(tour_cost(D, b1), rel=1e-9)
    assert c1[1] <= costs[1] + 1e-9  # never worse than where it started


def test_ils_in_chunks_is_one_run():
    """The clock is read between calls; consecutive calls must continue one run exactly."""
    D, neigh, tour, costs = _ils_inputs(60, 7, k=10)
    kick = np.array([20, 10, 1], dtype=np.int64)
    whole = (tour.copy(), tour.copy(), costs.copy(), np.array([3], dtype=np.uint64))
    _search_kernels.ils(D, neigh, *whole[:3], whole[3], 0, 900, 900, kick, 3.0, -np.inf, 1e-12)
    parts = (tour.copy(), tour.copy(), costs.copy(), np.array([3], dtype=np.uint64))
    done = 0
    for stop in (100, 101, 500, 900):
        done = _search_kernels.ils(D, neigh, *parts[:3], parts[3], done, stop, 900, kick, 3.0,
                            -np.inf, 1e-12)
    assert done == 900
    for a, b in zip(whole, parts, strict=True):
        assert np.array_equal(a, b)


def test_ils_stops_at_the_target():
    D, neigh, tour, costs = _ils_inputs(30, 2)
    kick = np.array([10, 0, 1], dtype=np.int64)
    state = np.array([0], dtype=np.uint64)
    b = tour.copy()
    done = _search_kernels.ils(D, neigh, tour.copy(), b, costs, state, 0, 1000, 1000, kick, 1.0,
                        np.inf, 1e-12)
    assert done == 0  # already below an infinite target
    assert np.array_equal(b, tour)
