"""dicpp.geometry.grid: the packed column masks every kernel (and both twins) reads.

The segment and sensing reference twins read ``colmask`` too, so a packing mistake
would hide from the twin tests; here it is checked against ``occ`` bit by bit.
"""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.errors import MapError
from dicpp.geometry.grid import MAX_LEVELS, column_masks, voxel_grid
from dicpp.world import Environment


def _decoded(colmask: np.ndarray, n_levels: int) -> np.ndarray:
    """(K, R, C) occupancy read back one bit at a time with Python integers."""
    nr, nc = colmask.shape
    occ = np.zeros((n_levels, nr, nc), bool)
    for i in range(nr):
        for j in range(nc):
            word = int(colmask[i, j])
            for k in range(n_levels):
                occ[k, i, j] = (word >> k) & 1 == 1
            assert word >> n_levels == 0, "a bit above the top level is set"
    return occ


@pytest.mark.parametrize("n_levels", [1, 2, 6, 33, MAX_LEVELS])
def test_column_masks_hold_occ_bit_by_bit(n_levels):
    rng = np.random.default_rng(n_levels)
    for density in (0.0, 0.3, 0.9, 1.0):
        occ = rng.random((n_levels, 7, 5)) < density
        masks = column_masks(occ)
        assert masks.dtype == np.uint64 and masks.shape == (7, 5)
        assert (_decoded(masks, n_levels) == occ).all()


def test_top_bit_and_the_level_limit():
    occ = np.zeros((MAX_LEVELS, 1, 2), bool)
    occ[MAX_LEVELS - 1, 0, 1] = True
    assert [int(v) for v in column_masks(occ)[0]] == [0, 2**63]
    with pytest.raises(MapError, match="at most 64 levels"):
        column_masks(np.zeros((MAX_LEVELS + 1, 1, 1), bool))


def test_the_shared_grid_packs_the_environment():
    rng = np.random.default_rng(5)
    occ = rng.random((4, 6, 6)) < 0.4
    occ[0, 0, 0] = False  # the depot
    env = Environment(occ, [0, 2, 4, 6])
    grid = voxel_grid(env)
    assert (_decoded(grid.colmask, 4) == env.occ).all()
    assert (grid.free == ~env.occ).all()
