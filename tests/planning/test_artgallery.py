"""Tests of dicpp.planning.artgallery: greedy set cover and the Art Gallery wrapper.

Expected answers come from a plainly written brute-force greedy (every gain recomputed
from scratch at every step), exhaustive search over subsets for the optimum, and
hand-made tiny coverage sets.
"""

from __future__ import annotations

import inspect
import itertools
import math
from dataclasses import dataclass

import numpy as np
import pytest
import scipy.sparse as sp

from dicpp.errors import CoverInputError
from dicpp.planning import _artgallery_kernels, _artgallery_reference
from dicpp.planning.artgallery import art_gallery, greedy_set_cover

TWINS = [_artgallery_kernels, _artgallery_reference]

# ----------------------------------------------------------------------------- helpers


def brute_greedy(dense, targets, candidates, seed):
    """Greedy with the documented tie rule, recomputing every gain at every step.

    Also returns the gain updates the kernel counts: a target covered by a choice
    lowers the gain of every row that sees it, one update each.
    """
    n, m = dense.shape
    priority = np.random.default_rng(seed).permutation(n)
    uncovered = {e for e in range(m) if targets[e]}
    chosen, gains, updates = [], [], 0
    while True:
        best, best_gain = None, 0
        for v in range(n):
            if not candidates[v]:
                continue
            g = sum(1 for e in range(m) if dense[v, e] and e in uncovered)
            if g > best_gain or (g == best_gain and g > 0 and priority[v] < priority[best]):
                best, best_gain = v, g
        if best is None:
            break
        chosen.append(best)
        gains.append(best_gain)
        newly = {e for e in range(m) if dense[best, e]} & uncovered
        updates += sum(int(dense[:, e].sum()) for e in newly)
        uncovered -= newly
    return chosen, gains, sorted(uncovered), updates


def exact_optimum(dense, targets, candidates):
    """Smallest number of candidate sets covering every coverable target (exhaustive)."""
    rows = [v for v in range(dense.shape[0]) if candidates[v]]
    need = targets & dense[rows].any(axis=0) if rows else np.zeros_like(targets)
    if not need.any():
        return 0
    for size in range(1, len(rows) + 1):
        for combo in itertools.combinations(rows, size):
            if dense[list(combo)].any(axis=0)[need].all():
                return size
    raise AssertionError("unreachable: all candidates together cover every coverable target")


def random_instance(rng, n, m, density, masked):
    dense = rng.random((n, m)) < density
    tgt = rng.random(m) < 0.7 if masked else np.ones(m, bool)
    cand = rng.random(n) < 0.7 if masked else np.ones(n, bool)
    return dense, tgt, cand


def harmonic(d):
    return sum(1.0 / k for k in range(1, d + 1))


# ----------------------------------------------------------------------------- greedy


@pytest.mark.parametrize("case", range(60))
def test_greedy_equals_brute_force_greedy(case):
    rng = np.random.default_rng(1000 + case)
    n, m = int(rng.integers(1, 16)), int(rng.integers(1, 21))
    dense, tgt, cand = random_instance(rng, n, m, rng.uniform(0.05, 0.6), masked=case % 2 == 1)
    seed = int(rng.integers(0, 2**31))
    res = greedy_set_cover(sp.csr_matrix(dense), tgt, cand, seed=seed)
    chosen, gains, unc, _ = brute_greedy(dense, tgt, cand, seed)
    assert res.chosen.tolist() == chosen
    assert res.gains.tolist() == gains
    assert res.uncovered.tolist() == unc


@pytest.mark.parametrize("case", range(20))
def test_every_choice_covers_something_new_and_all_coverable_is_covered(case):
    rng = np.random.default_rng(2000 + case)
    dense, tgt, cand = random_instance(rng, 30, 40, 0.1, masked=True)
    res = greedy_set_cover(dense, tgt, cand, seed=case)
    seen = np.zeros(40, bool)
    for v, g in zip(res.chosen, res.gains, strict=True):
        new = dense[v] & tgt & ~seen
        assert new.sum() == g >= 1
        seen |= dense[v]
    coverable = tgt & dense[cand].any(axis=0)
    np.testing.assert_array_equal(res.covered, coverable)
    np.testing.assert_array_equal(res.uncovered, np.flatnonzero(tgt & ~coverable))
    assert cand[res.chosen].all()
    assert len(set(res.chosen.tolist())) == len(res)


@pytest.mark.parametrize("case", range(25))
def test_size_within_harmonic_bound_of_exact_optimum(case):
    rng = np.random.default_rng(3000 + case)
    n, m = int(rng.integers(2, 13)), int(rng.integers(3, 16))
    dense, tgt, cand = random_instance(rng, n, m, rng.uniform(0.15, 0.5), masked=case % 3 == 0)
    res = greedy_set_cover(dense, tgt, cand, seed=case)
    opt = exact_optimum(dense, tgt, cand)
    d = int((dense[cand] & tgt).sum(axis=1).max()) if cand.any() else 0
    assert opt <= len(res) <= harmonic(d) * opt + 1e-9
    assert harmonic(d) <= 1 + math.log(max(d, 1)) + 1e-12


def test_classic_instance_where_greedy_is_not_optimal():
    # Two rows of 7 elements: T and B are an optimal cover of size 2, but the
    # greedy is lured by the blocks of 8, 4 and 2 columns (gains 8 > 7, 4 > 3, 2 > 1).
    top, bottom = set(range(7)), set(range(7, 14))
    c1 = {0, 1, 2, 3, 7, 8, 9, 10}
    c2 = {4, 5, 11, 12}
    c3 = {6, 13}
    sets = [top, bottom, c1, c2, c3]
    dense = np.array([[e in s for e in range(14)] for s in sets])
    res = greedy_set_cover(dense)
    assert res.chosen.tolist() == [2, 3, 4]
    assert res.gains.tolist() == [8, 4, 2]
    assert exact_optimum(dense, np.ones(14, bool), np.ones(5, bool)) == 2


def test_twins_share_names_and_signatures():
    for name in _artgallery_reference.__all__:
        kernel = getattr(_artgallery_kernels, name).py_func
        ref = getattr(_artgallery_reference, name)
        assert list(inspect.signature(kernel).parameters) == list(inspect.signature(ref).parameters)


@pytest.mark.parametrize("twin", TWINS, ids=["kernel", "reference"])
@pytest.mark.parametrize("case", range(20))
def test_twins_equal_brute_force_greedy(twin, case):
    rng = np.random.default_rng(4000 + case)
    n, m = int(rng.integers(1, 16)), int(rng.integers(1, 21))
    dense, tgt, cand = random_instance(rng, n, m, rng.uniform(0.05, 0.6), masked=case % 2 == 1)
    seed = int(rng.integers(0, 2**31))
    csr = sp.csr_matrix(dense)
    pri = np.random.default_rng(seed).permutation(n).astype(np.int64)
    chosen, gains, unc, updates = twin.greedy(csr.indptr, csr.indices, m, tgt, cand, pri)
    want_chosen, want_gains, want_unc, want_updates = brute_greedy(dense, tgt, cand, seed)
    assert chosen.tolist() == want_chosen
    assert gains.tolist() == want_gains
    assert np.flatnonzero(unc).tolist() == want_unc
    assert updates == want_updates


def test_kernel_agrees_with_its_twin_on_larger_instances():
    rng = np.random.default_rng(7)
    for case in range(8):
        n, m = int(rng.integers(50, 300)), int(rng.integers(50, 250))
        dense, tgt, cand = random_instance(rng, n, m, rng.uniform(0.005, 0.2), masked=case % 2)
        csr = sp.csr_matrix(dense)
        pri = np.random.default_rng(case).permutation(n).astype(np.int64)
        a = _artgallery_kernels.greedy(csr.indptr, csr.indices, m, tgt, cand, pri)
        b = _artgallery_reference.greedy(csr.indptr, csr.indices, m, tgt, cand, pri)
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)


def test_same_seed_same_answer_and_input_forms_agree():
    rng = np.random.default_rng(11)
    dense = rng.random((40, 60)) < 0.08
    a = greedy_set_cover(dense, seed=5)
    b = greedy_set_cover(sp.csr_matrix(dense), seed=5)
    c = greedy_set_cover(sp.csc_matrix(dense.astype(np.int8)), seed=5)
    d = greedy_set_cover(sp.csr_array(dense), seed=5)
    for r in (b, c, d):
        np.testing.assert_array_equal(a.chosen, r.chosen)
        np.testing.assert_array_equal(a.gains, r.gains)
        np.testing.assert_array_equal(a.covered, r.covered)


def test_different_seeds_break_ties_differently():
    # Eight identical sets: the greedy takes the one of smallest priority, then stops.
    dense = np.ones((8, 5), bool)
    firsts = set()
    for seed in range(12):
        res = greedy_set_cover(dense, seed=seed)
        expected = int(np.argmin(np.random.default_rng(seed).permutation(8)))
        assert res.chosen.tolist() == [expected]
        firsts.add(expected)
    assert len(firsts) > 1


def test_masks_are_respected():
    dense = np.array(
        [
            [1, 1, 1, 1, 0],  # the best set, but excluded
            [1, 1, 0, 0, 0],
            [0, 0, 1, 1, 0],
            [0, 0, 0, 0, 1],
        ],
        bool,
    )
    cand = np.array([False, True, True, True])
    tgt = np.array([True, True, True, True, False])  # element 4 is not a target
    res = greedy_set_cover(dense, tgt, cand, seed=0)
    assert sorted(res.chosen.tolist()) == [1, 2]
    assert res.covered.tolist() == [True, True, True, True, False]
    assert res.uncovered.tolist() == []
    only_zero = greedy_set_cover(dense, tgt, np.array([True, False, False, False]))
    assert only_zero.chosen.tolist() == [0]
    none_allowed = greedy_set_cover(dense, tgt, np.zeros(4, bool))
    assert len(none_allowed) == 0
    assert none_allowed.uncovered.tolist() == [0, 1, 2, 3]


def test_empty_targets_and_empty_matrices():
    dense = np.ones((3, 4), bool)
    res = greedy_set_cover(dense, targets=np.zeros(4, bool))
    assert len(res) == 0 and res.gains.size == 0 and res.uncovered.size == 0
    assert not res.covered.any()
    no_rows = greedy_set_cover(np.zeros((0, 3), bool))
    assert len(no_rows) == 0 and no_rows.uncovered.tolist() == [0, 1, 2]
    no_cols = greedy_set_cover(np.zeros((3, 0), bool))
    assert len(no_cols) == 0 and no_cols.covered.shape == (0,)


def test_stored_false_and_duplicate_entries_do_not_count():
    # Row 0 stores a False at column 1 and column 0 twice; row 1 truly covers 0 and 1.
    data = np.array([True, True, False, True, True])
    indices = np.array([0, 0, 1, 0, 1])
    indptr = np.array([0, 3, 5])
    m = sp.csr_matrix((data, indices, indptr), shape=(2, 2))
    before = m.data.copy()
    res = greedy_set_cover(m, seed=0)
    assert res.chosen.tolist() == [1] and res.gains.tolist() == [2]
    np.testing.assert_array_equal(m.data, before)  # the caller's matrix is untouched


def test_bad_inputs_raise_cover_input_error():
    dense = np.ones((3, 4), bool)
    with pytest.raises(CoverInputError, match="targets: must have shape"):
        greedy_set_cover(dense, targets=np.ones(3, bool))
    with pytest.raises(CoverInputError, match="candidates: must be a boolean mask"):
        greedy_set_cover(dense, candidates=np.ones(3, int))
    with pytest.raises(CoverInputError, match="matrix: must be 2-D"):
        greedy_set_cover(np.ones((2, 2, 2), bool))


# ----------------------------------------------------------------------------- art gallery


@dataclass(frozen=True)
class FakeCoverage:
    level: int
    alpha_deg: float
    radius: float
    viewpoints: np.ndarray
    ground: np.ndarray
    matrix: sp.csr_matrix


def tiny_coverage():
    """A 3 x 3 map with a pillar at ground cell (1, 1); hand-written visibility at level 2.

    ground index:  (0,0)=0 (0,1)=1 (0,2)=2 (1,0)=3 (1,2)=4 (2,0)=5 (2,1)=6 (2,2)=7
    viewpoints:    (0,0)=0 (0,2)=1 (1,0)=2 (2,2)=3 (2,0)=4
    """
    ground = np.array([[0, 0], [0, 1], [0, 2], [1, 0], [1, 2], [2, 0], [2, 1], [2, 2]])
    views = np.array([[0, 0], [0, 2], [1, 0], [2, 2], [2, 0]])
    sees = [{0, 3, 2}, {1, 2, 4}, {0, 3, 5}, {4, 6, 7}, {5, 6, 7}]
    dense = np.array([[g in s for g in range(8)] for s in sees])
    return FakeCoverage(2, 60.0, 1.5, views, ground, sp.csr_matrix(dense))


LEFT = np.array([[1, 1, 0], [1, 1, 0], [1, 1, 0]], bool)
RIGHT = ~LEFT


@pytest.mark.parametrize("seed", range(4))
def test_art_gallery_left_zone_by_hand(seed):
    # Zone targets: (0,0) (0,1) (1,0) (2,0) (2,1); candidates: views 0, 2, 4.
    # In-zone gains 2, 3, 2 -> view 2 (1,0); then view 4 (2,0) adds (2,1); nothing in
    # the zone sees (0,1). Counting cells beyond the zone would make it a 3-way tie.
    r = art_gallery(tiny_coverage(), LEFT, seed=seed)
    assert r.level == 2
    assert r.viewpoints.tolist() == [[2, 1, 0], [2, 2, 0]]
    assert r.indices.tolist() == [2, 4]
    assert r.gains.tolist() == [3, 1]
    assert r.uncovered.tolist() == [[0, 1]]
    expected = np.zeros((3, 3), bool)
    expected[[0, 1, 2, 2], [0, 0, 0, 1]] = True  # (2,2) is seen by view 4 but not a target
    np.testing.assert_array_equal(r.covered, expected)


@pytest.mark.parametrize("seed", range(6))
def test_art_gallery_right_zone_tie_follows_priorities(seed):
    # Targets (0,2) (1,2) (2,2); views 1 and 3 each see two of them: a tie.
    r = art_gallery(tiny_coverage(), RIGHT, seed=seed)
    pri = np.random.default_rng(seed).permutation(5)
    first = 1 if pri[1] < pri[3] else 3
    assert r.indices.tolist() == [first, 4 - first]
    assert r.gains.tolist() == [2, 1]
    assert r.uncovered.shape == (0, 2)
    np.testing.assert_array_equal(r.covered, RIGHT)


def test_art_gallery_with_leftover_targets():
    # As TwoHeights calls it at K: only (0,1) and (2,1) are left; (1,1) is a pillar and
    # (0,2) lies outside the zone, so both are ignored.
    left_over = np.zeros((3, 3), bool)
    left_over[[0, 2, 1, 0], [1, 1, 1, 2]] = True
    r = art_gallery(tiny_coverage(), LEFT, targets=left_over, seed=0)
    assert r.viewpoints.tolist() == [[2, 2, 0]]
    assert r.uncovered.tolist() == [[0, 1]]
    expected = np.zeros((3, 3), bool)
    expected[2, 1] = True
    np.testing.assert_array_equal(r.covered, expected)


def test_art_gallery_empty_targets():
    r = art_gallery(tiny_coverage(), LEFT, targets=np.zeros((3, 3), bool))
    assert r.viewpoints.shape == (0, 3) and r.indices.size == 0
    assert r.uncovered.shape == (0, 2)
    assert not r.covered.any()


def test_art_gallery_bad_inputs():
    cov = tiny_coverage()
    with pytest.raises(CoverInputError, match="zone_mask"):
        art_gallery(cov, LEFT.astype(int))
    with pytest.raises(CoverInputError, match="targets"):
        art_gallery(cov, LEFT, targets=np.ones((2, 3), bool))
    with pytest.raises(CoverInputError, match="cov.ground"):
        art_gallery(cov, LEFT[:2])
    bad = FakeCoverage(2, 60.0, 1.5, cov.viewpoints[:4], cov.ground, cov.matrix)
    with pytest.raises(CoverInputError, match="cov.matrix"):
        art_gallery(bad, LEFT)


def test_art_gallery_on_real_coverage_sets_if_sensing_is_present():
    sensing = pytest.importorskip("dicpp.geometry.sensing")
    from dicpp.world import Environment

    occ = np.zeros((3, 8, 9), bool)
    occ[0:2, 3:5, 2:6] = True  # a low building
    occ[2, 1:3, 1:3] = True  # a roof over free ground (a shed)
    env = Environment(occ, [0, 2, 4], cell_m=2.0)
    zone = np.zeros((8, 9), bool)
    zone[:, :5] = True
    ground_in_zone = ~occ[0] & zone
    for level in (1, 2):
        cov = sensing.coverage(env, level, 45.0)
        r = art_gallery(cov, zone, seed=3)
        dense = cov.matrix.toarray()
        cand = zone[cov.viewpoints[:, 0], cov.viewpoints[:, 1]]
        seen = np.zeros((8, 9), bool)
        g = cov.ground[dense[cand].any(axis=0)]
        seen[g[:, 0], g[:, 1]] = True
        np.testing.assert_array_equal(r.covered, seen & ground_in_zone)
        left = np.zeros((8, 9), bool)
        left[r.uncovered[:, 0], r.uncovered[:, 1]] = True
        np.testing.assert_array_equal(left, ground_in_zone & ~seen)
        assert zone[r.viewpoints[:, 1], r.viewpoints[:, 2]].all()
        assert not occ[level, r.viewpoints[:, 1], r.viewpoints[:, 2]].any()
        assert (r.viewpoints[:, 0] == level).all()
