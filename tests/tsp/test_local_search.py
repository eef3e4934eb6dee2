"""dicpp.tsp.local_search: the kick-free 2-opt / Or-opt descent from a given tour."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from dicpp.tsp import TspInputError, brute_force_tsp, local_search, tour_cost


def _euclid(n, seed, scale=50.0):
    P = np.random.default_rng(seed).random((n, 2)) * scale
    return np.linalg.norm(P[:, None] - P[None], axis=-1)


def best_two_opt_gain(D, order) -> float:
    """Largest shortening any 2-opt move brings, by trying every pair of tour edges.

    Written from the definition (reverse the stretch order[i+1..j], which replaces
    edges (o_i, o_i+1) and (o_j, o_j+1) by (o_i, o_j) and (o_i+1, o_j+1)) and measured
    by recomputing the whole tour, independently of the kernels' delta bookkeeping.
    """
    o = [int(v) for v in order]
    n, base, best = len(o), tour_cost(D, o), 0.0
    for i, j in itertools.combinations(range(n), 2):
        if j - i < 2 or (i == 0 and j == n - 1):
            continue  # adjacent edges: the same cycle
        cand = o[: i + 1] + o[i + 1 : j + 1][::-1] + o[j + 1 :]
        best = max(best, base - tour_cost(D, cand))
    return best


def all_two_opt_optima(D) -> set[tuple[int, ...]]:
    """Every tour (canonical spelling) of a tiny D that no 2-opt move shortens."""
    n = D.shape[0]
    out = set()
    for perm in itertools.permutations(range(1, n)):
        if perm[0] > perm[-1]:
            continue  # each cycle once, in the canonical orientation
        o = (0, *perm)
        if best_two_opt_gain(D, o) <= 1e-9:
            out.add(o)
    return out


@pytest.mark.parametrize("seed", range(6))
def test_result_is_two_opt_optimal_and_never_longer(seed):
    n = 9 + 3 * seed
    D = _euclid(n, seed)
    start = np.random.default_rng(50 + seed).permutation(n)
    assert best_two_opt_gain(D, start) > 0.1  # the check below has something to find
    r = local_search(D, start)
    assert sorted(r.order.tolist()) == list(range(n)) and r.order[0] == 0
    assert r.cost == pytest.approx(tour_cost(D, r.order), abs=1e-12)
    assert r.start_cost == pytest.approx(tour_cost(D, start), abs=1e-12)
    assert r.cost <= r.start_cost
    assert r.local_optimum and r.rounds >= 1
    assert best_two_opt_gain(D, r.order) <= 1e-9


@pytest.mark.parametrize("seed", range(4))
def test_tiny_instance_lands_on_a_brute_force_two_opt_optimum(seed):
    D = _euclid(6, 10 + seed)
    optima = all_two_opt_optima(D)
    _, opt = brute_force_tsp(D)
    for k in range(5):
        start = np.random.default_rng(100 * seed + k).permutation(6)
        r = local_search(D, start)
        assert tuple(r.order.tolist()) in optima
        assert r.cost >= opt - 1e-9  # a local optimum is never below the optimum


def test_deterministic_and_rotation_free():
    D = _euclid(30, 3)
    start = np.random.default_rng(4).permutation(30)
    a, b = local_search(D, start), local_search(D, start)
    assert np.array_equal(a.order, b.order) and a.cost == b.cost and a.rounds == b.rounds
    k = int(np.flatnonzero(start == 0)[0])
    rotated = np.roll(start, 7 - k)  # the same cycle, spelled from another node
    assert np.array_equal(local_search(D, rotated).order, a.order)


def test_a_local_optimum_is_returned_unchanged():
    D = _euclid(20, 8)
    first = local_search(D, np.arange(20))
    again = local_search(D, first.order)
    assert np.array_equal(again.order, first.order) and again.cost == first.cost
    assert again.rounds == 1 and again.local_optimum


def test_round_cap_is_a_count():
    D = _euclid(40, 9)
    start = np.random.default_rng(1).permutation(40)
    capped = local_search(D, start, max_rounds=1)
    assert capped.rounds == 1 and capped.cost <= capped.start_cost
    full = local_search(D, start)
    # the first round of the uncapped run is the capped run, so the full one is no longer
    assert full.cost <= capped.cost
    assert capped.local_optimum == (full.rounds == 1)


def test_or3opt_and_short_candidate_lists_still_never_lengthen():
    D = _euclid(35, 11)
    start = np.random.default_rng(2).permutation(35)
    for kw in ({"or3opt": True}, {"neighbours": 5}, {"neighbours": 5, "or3opt": True}):
        r = local_search(D, start, **kw)
        assert sorted(r.order.tolist()) == list(range(35)) and r.cost <= r.start_cost
    full = local_search(D, start, or3opt=True)
    assert best_two_opt_gain(D, full.order) <= 1e-9  # full lists: 2-opt optimal either way


def test_up_to_three_nodes_nothing_to_improve():
    D = _euclid(3, 0)
    r = local_search(D, [2, 0, 1])
    assert r.order.tolist()[0] == 0 and r.cost == pytest.approx(tour_cost(D, [0, 1, 2]))
    assert r.rounds == 0 and r.local_optimum


@pytest.mark.parametrize(
    ("start", "kw", "match"),
    [
        ([0, 1, 1, 2], {}, "start: must be a permutation"),
        ([0, 1, 2, 3], {"max_rounds": 0}, "max_rounds: expected an integer >= 1"),
        ([0, 1, 2, 3], {"max_rounds": 2.0}, "max_rounds: expected an integer >= 1"),
        ([0, 1, 2, 3], {"neighbours": 0}, "neighbours: expected an integer >= 1"),
    ],
)
def test_bad_arguments_are_refused(start, kw, match):
    with pytest.raises(TspInputError, match=match):
        local_search(_euclid(4, 0), start, **kw)
