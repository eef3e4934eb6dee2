"""The free-segment test: the compiled kernel and its exact twin on the same cases.

Expected answers are worked out by hand from the closed-box rule (design note
section 1); on random grids the two twins, which share no logic (a grid walk in
integers against exact rational box intersection), must agree on every segment.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from dicpp.geometry import _segment_kernels, _segment_reference
from dicpp.geometry.grid import column_masks
from dicpp.world import Environment
from tests.maps import open_field

TWINS = [_segment_kernels, _segment_reference]


@pytest.fixture(params=TWINS, ids=["kernel", "reference"])
def twin(request):
    return request.param


def free(twin, env, i0, j0, k0, i1, j1, k1) -> bool:
    """The segment between the centres of voxels (k0, i0, j0) and (k1, i1, j1)."""
    cm = column_masks(env.occ)
    return bool(twin.segment_free(cm, env.zlo, env.zhi, i0, j0, env.z[k0], i1, j1, env.z[k1]))


def test_twins_share_names_and_signatures():
    for name in _segment_reference.__all__:
        kernel = getattr(_segment_kernels, name)
        ref = getattr(_segment_reference, name)
        assert list(inspect.signature(kernel.py_func).parameters) == list(
            inspect.signature(ref).parameters
        )


def test_diagonal_between_two_obstacles_is_blocked(twin):
    occ = np.zeros((2, 2, 2), bool)
    occ[:, 0, 1] = occ[:, 1, 0] = True  # the segment (0,0)->(1,1) only grazes both
    env = Environment(occ, [0, 2])
    assert not free(twin, env, 0, 0, 1, 1, 1, 1)
    occ[:, 1, 0] = False  # one obstacle left: its corner is still touched
    assert not free(twin, Environment(occ, [0, 2]), 0, 0, 1, 1, 1, 1)
    assert free(twin, open_field(2, 2, 2), 0, 0, 1, 1, 1, 1)


def test_pillar_blocks_through_and_not_beside(twin):
    occ = np.zeros((2, 3, 3), bool)
    occ[:, 1, 1] = True
    env = Environment(occ, [0, 2])
    assert not free(twin, env, 0, 0, 1, 2, 2, 1)  # through the pillar's centre
    assert free(twin, env, 0, 0, 1, 0, 2, 1)  # along the top row, x in [0.5, 2.5] at y = 0.5
    # (0.5, 0.5) -> (2.5, 1.5) crosses x = 1 at y = 0.75 and x = 2 at y = 1.25: the
    # second crossing lies on the pillar's right face x = 2 for y in [1, 2].
    assert not free(twin, env, 0, 0, 1, 1, 2, 1)


def test_low_wall_top_edge_touches_but_a_higher_line_clears_it(twin):
    # Wall at column 3 (x in [3, 4]) at levels 0-1 (top z = 1.5). From (x 0.5, z 1) to
    # (x 5.5, z 2) the line is at z = 1.5 at x = 3: exactly on the top edge, blocked;
    # to (x 4.5, z 2) it is at z = 1.625 there and 1.875 at x = 4: free.
    occ = np.zeros((4, 3, 7), bool)
    occ[:2, :, 3] = True
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    assert not free(twin, env, 1, 0, 1, 1, 5, 2)
    assert free(twin, env, 1, 0, 1, 1, 4, 2)


def test_roof_blocks_from_above_not_from_under(twin):
    occ = np.zeros((4, 5, 5), bool)
    occ[2, 1:4, 1:4] = True  # a roof at level 2, z in [1.5, 2.5]
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    assert free(twin, env, 2, 2, 1, 0, 0, 0)  # under the roof, down to the corner cell
    assert not free(twin, env, 2, 2, 3, 2, 2, 0)  # straight down through it
    assert free(twin, env, 0, 0, 3, 4, 4, 3)  # along the top level, over the roof


@pytest.mark.parametrize("seed", range(6))
def test_twins_agree_on_random_grids(seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 5))
    occ = rng.random((k, int(rng.integers(3, 8)), int(rng.integers(3, 8)))) < 0.25
    occ[0, 0, 0] = False
    steps = rng.integers(1, 4, k - 1)  # non-uniform level spacing
    env = Environment(occ, np.concatenate([[0], np.cumsum(steps)]), cell_m=1.0)
    cm = column_masks(env.occ)
    r, c = env.shape
    blocked = 0
    for _ in range(150):
        i0, i1 = rng.integers(0, r, 2)
        j0, j1 = rng.integers(0, c, 2)
        z0, z1 = env.z[rng.integers(0, k, 2)]
        args = (cm, env.zlo, env.zhi, i0, j0, z0, i1, j1, z1)
        got = _segment_kernels.segment_free(*args)
        assert got == _segment_reference.segment_free(*args)
        blocked += not got
    assert 0 < blocked < 150  # both answers occur
