"""Block downsampling of occupancy grids and label images (dicpp.world.downsampling)."""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.world import downsample, downsample_labels


def ref_downsample(occ, f, rule):
    r, c = occ.shape[-2:]
    out = np.zeros(occ.shape[:-2] + (-(-r // f), -(-c // f)), bool)
    for idx in np.ndindex(out.shape):
        *k, bi, bj = idx
        block = occ[tuple(k) + (slice(bi * f, bi * f + f), slice(bj * f, bj * f + f))]
        n_obst = int(block.sum())
        out[idx] = n_obst > 0 if rule == "any" else n_obst > block.size - n_obst
    return out


def test_thin_wall_erased_by_majority_kept_by_any():
    a = np.zeros((10, 20), bool)
    a[:, 4] = True  # a 1-cell wall across the first block
    a[3, 10:20] = True  # and a horizontal one across the second
    assert downsample(a, 10, "majority").tolist() == [[False, False]]
    assert downsample(a, 10, "any").tolist() == [[True, True]]


def test_majority_tie_is_free_and_more_is_obstacle():
    a = np.zeros((2, 2), bool)
    a[0] = True  # 2 of 4
    assert not downsample(a, 2, "majority")[0, 0]
    a[1, 0] = True  # 3 of 4
    assert downsample(a, 2, "majority")[0, 0]


def test_ragged_edges_vote_over_their_cells():
    a = np.zeros((12, 13), bool)
    # bottom-right block is 2x3 = 6 cells: 4 obstacles -> majority obstacle
    a[10:12, 10:12] = True
    # bottom-left block is 2x10 = 20 cells: 11 obstacles -> obstacle (would be free over 100)
    a[10, 0:10] = True
    a[11, 0] = True
    # top-right block is 10x3 = 30 cells: 15 obstacles -> tie -> free
    a[0:5, 10:13] = True
    m = downsample(a, 10, "majority")
    assert m.shape == (2, 2)
    assert m.tolist() == [[False, False], [True, True]]
    assert downsample(a, 10, "any").tolist() == [[False, True], [True, True]]


@pytest.mark.parametrize("rule", ["majority", "any"])
@pytest.mark.parametrize("shape", [(7, 9), (3, 10, 10), (2, 23, 31), (1, 1)])
def test_downsample_matches_brute_force(rule, shape):
    rng = np.random.default_rng(sum(shape))
    for f in (1, 2, 3, 10):
        occ = rng.random(shape) < rng.uniform(0.1, 0.9)
        assert np.array_equal(downsample(occ, f, rule), ref_downsample(occ, f, rule))


def test_downsample_labels_mode_ties_to_smallest():
    lab = np.array([[5, 5, 2, 2, 9], [2, 5, 2, 9, 9], [1, 1, 3, 3, 3]])
    # blocks 2x2: {5,5,2,5}->5, {2,2,2,9}->2, {9,9}->9, {1,1}->1, {3,3}->3, {3}->3
    assert downsample_labels(lab, 2).tolist() == [[5, 2, 9], [1, 3, 3]]
    tie = np.array([[4, 1], [1, 4]])
    assert downsample_labels(tie, 2).tolist() == [[1]]


def test_downsample_labels_brute_force():
    rng = np.random.default_rng(3)
    lab = rng.integers(0, 4, size=(13, 17))
    f = 4
    out = downsample_labels(lab, f)
    for bi in range(out.shape[0]):
        for bj in range(out.shape[1]):
            block = lab[bi * f : bi * f + f, bj * f : bj * f + f].ravel()
            counts = np.bincount(block, minlength=4)
            assert out[bi, bj] == int(np.argmax(counts))


def test_downsample_bad_arguments():
    with pytest.raises(ValueError, match="factor"):
        downsample(np.zeros((2, 2), bool), 0)
    with pytest.raises(ValueError, match="rule"):
        downsample(np.zeros((2, 2), bool), 2, "mean")
