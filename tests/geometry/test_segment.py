"""The free-segment test: the compiled kernel and its exact twin on the same cases.

Expected answers are worked out by hand from the closed-box rule (design note
section 1); on random grids the two twins, which share no logic (a grid walk in
integers against exact rational box intersection), must agree on every segment.
Both walks of the kernel, from the start (`segment_free`) and from the far end
(`segment_free_from_end`), answer every case, and on random segments they agree with
each other bit for bit, also where a crossing lies on a slab's tolerance.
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


class _Walk:
    """One twin's test under one of its two names (a walk from either end)."""

    def __init__(self, module, name):
        self.segment_free = getattr(module, name)


@pytest.fixture(
    params=[(m, name) for m in TWINS for name in ("segment_free", "segment_free_from_end")],
    ids=["kernel", "kernel-from-end", "reference", "reference-from-end"],
)
def twin(request):
    return _Walk(*request.param)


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


@pytest.mark.parametrize("seed", range(4))
def test_walks_from_both_ends_agree(seed):
    # Arbitrary heights, and heights that put a crossing exactly on a slab bound or on
    # its tolerance: where a last bit could decide, both walks must still agree.
    rng = np.random.default_rng(100 + seed)
    k = int(rng.integers(2, 6))
    occ = rng.random((k, int(rng.integers(4, 30)), int(rng.integers(4, 30)))) < 0.2
    occ[0, 0, 0] = False  # the depot
    env = Environment(occ, np.concatenate([[0], np.cumsum(rng.integers(1, 4, k - 1))]))
    cm = column_masks(env.occ)
    r, c = env.shape
    bounds = np.concatenate([env.zlo, env.zhi])
    kernel = _segment_kernels
    answers = set()
    for _ in range(3000):
        i0, i1 = rng.integers(0, r, 2)
        j0, j1 = rng.integers(0, c, 2)
        z0 = float(rng.uniform(0, env.zhi[-1]))
        # z1 such that the line is at a slab bound (+-Z_EPS) at its first crossing
        ax = max(abs(int(j1) - int(j0)), abs(int(i1) - int(i0)), 1)
        target = float(rng.choice(bounds)) + float(rng.choice([0.0, kernel.Z_EPS, -kernel.Z_EPS]))
        z1 = z0 + (target - z0) * 2 * ax if rng.random() < 0.5 else float(rng.uniform(0, 9))
        args = (cm, env.zlo, env.zhi, i0, j0, z0, i1, j1, z1)
        got = kernel.segment_free(*args)
        assert kernel.segment_free_from_end(*args) == got
        answers.add(bool(got))
    assert answers == {True, False}
