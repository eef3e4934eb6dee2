"""Sensing: hand-checked geometry, kernel vs exact reference, properties."""

import numpy as np
import pytest

from dicpp.geometry import _segment_kernels as _kernels
from dicpp.geometry._segment_reference import segment_free_ref
from dicpp.geometry.sensing import coverage, ground_radius
from dicpp.world import Environment


def _seen(env, level, alpha, vp):
    """Set of ground cells seen from viewpoint cell vp = (i, j) at `level`."""
    cov = coverage(env, level, alpha)
    v = cov.viewpoint_index(env.shape)[vp]
    assert v >= 0, "viewpoint must be a free voxel"
    cols = cov.matrix[v].indices
    return {tuple(int(x) for x in cov.ground[g]) for g in cols}


def _disc(center, r2, shape):
    ci, cj = center
    return {
        (i, j)
        for i in range(shape[0])
        for j in range(shape[1])
        if (i - ci) ** 2 + (j - cj) ** 2 <= r2
    }


def test_open_field_sees_exactly_the_disc_including_its_boundary():
    env = Environment(np.zeros((2, 11, 11), bool), [0, 2], cell_m=2.0)  # z1 = 1 cell
    # r = sqrt(5): the 8 lattice points at squared distance 5 lie on the boundary.
    on = _seen(env, 1, np.degrees(np.arctan(np.sqrt(5.0))), (5, 5))
    assert on == _disc((5, 5), 5, env.shape)
    assert len(on) == 21  # 1 + 4 + 4 + 4 + 8, counted by hand
    inside = _seen(env, 1, np.degrees(np.arctan(np.sqrt(5.0) - 1e-6)), (5, 5))
    assert len(inside) == 13


def test_disc_is_clipped_at_the_map_border():
    env = Environment(np.zeros((2, 6, 6), bool), [0, 2], cell_m=2.0)
    assert _seen(env, 1, 45.0, (0, 0)) == {(0, 0), (0, 1), (1, 0)}


def test_radius_grows_with_level_and_alpha():
    env = Environment(np.zeros((4, 30, 30), bool), [0, 2, 4, 6], cell_m=2.0)
    assert ground_radius(env, 3, 60.0) == pytest.approx(3 * np.tan(np.radians(60.0)))
    sizes = [[len(_seen(env, k, a, (15, 15))) for a in (30.0, 45.0, 60.0)] for k in (1, 2, 3)]
    sizes = np.array(sizes)
    assert (np.diff(sizes, axis=0) > 0).all()  # higher level sees more
    assert (np.diff(sizes, axis=1) > 0).all()  # wider cone sees more


def test_roof_blocks_the_view_from_above_but_not_from_level_1_under_it():
    occ = np.zeros((4, 9, 9), bool)
    occ[2, 2:7, 2:7] = True  # a roof at level 2 (z in [1.5, 2.5]) over free ground
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    under = {(i, j) for i in range(2, 7) for j in range(2, 7)}
    # From level 3 straight above the roof: every ray to a cell under it crosses
    # the roof's slab inside the (convex) footprint.
    assert not (_seen(env, 3, 80.0, (4, 4)) & under)
    # From level 1 under the roof, nothing is above the ray: the whole disc is seen.
    assert _seen(env, 1, 80.0, (4, 4)) == _disc((4, 4), ground_radius(env, 1, 80.0) ** 2, (9, 9))


def test_full_height_wall_shadow_with_the_corner_rule():
    occ = np.zeros((2, 11, 8), bool)
    occ[:, 4:7, 3] = True  # wall: x in [3, 4], y in [4, 7], all levels
    env = Environment(occ, [0, 2], cell_m=2.0)
    seen = _seen(env, 1, 85.0, (5, 1))  # viewpoint at x = 1.5, y = 5.5
    assert (5, 6) not in seen  # straight behind the wall
    # Ray to (2, 4), i.e. (4.5, 2.5): slope -1, crosses x = 3 at y = 4 -- exactly the
    # wall's corner, which the conservative rule counts as touching.
    assert (2, 4) not in seen and (8, 4) not in seen
    # Ray to (1, 4): slope -4/3, at x = 3 y = 3.5 < 4, it passes below the corner.
    assert (1, 4) in seen and (9, 4) in seen
    assert (5, 2) in seen and (5, 0) in seen


def test_low_wall_shadow_length_from_a_high_viewpoint():
    occ = np.zeros((4, 11, 10), bool)
    occ[0, :, 3] = True  # a wall one level high: slab z in [0, 0.5]
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    seen = _seen(env, 3, 85.0, (5, 1))  # z = 3, x = 1.5
    # Along row 5, z at the wall's far face x = 4 is 3 * (1 - 2.5 / (j - 1)):
    # j = 4 gives exactly 0.5 (touching the wall top, blocked), j = 5 gives 1.125.
    assert (5, 4) not in seen
    assert all((5, j) in seen for j in range(5, 10))


def test_type1_coverage_only_grows_with_height():
    rng = np.random.default_rng(3)
    heights = rng.integers(0, 4, size=(10, 10))  # column tops: prefix occupancy
    occ = np.stack([heights > k for k in range(4)])
    occ[:, 0, 0] = False
    env = Environment(occ, [0, 2, 4, 6], cell_m=2.0)
    covs = {k: coverage(env, k, 60.0) for k in (1, 2, 3)}
    for k in (1, 2):
        lo, hi = covs[k], covs[k + 1]
        vhi = hi.viewpoint_index(env.shape)
        for v, (i, j) in enumerate(lo.viewpoints):
            up = vhi[i, j]
            assert up >= 0  # prefix columns: free at k means free above
            assert set(lo.matrix[v].indices) <= set(hi.matrix[up].indices)


@pytest.mark.parametrize("seed", range(6))
def test_kernel_matches_exact_reference_on_random_grids(seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 5))
    occ = rng.random((k, int(rng.integers(3, 8)), int(rng.integers(3, 8)))) < 0.25
    occ[0, 0, 0] = False
    steps = rng.integers(1, 4, k - 1)  # non-uniform level spacing
    env = Environment(occ, np.concatenate([[0], np.cumsum(steps)]), cell_m=1.0)
    colmask = _kernels.column_masks(env.occ)
    r, c = env.shape
    for _ in range(150):
        i0, i1 = rng.integers(0, r, 2)
        j0, j1 = rng.integers(0, c, 2)
        z0, z1 = env.z[rng.integers(0, k, 2)]
        got = _kernels.segment_free(colmask, env.zlo, env.zhi, i0, j0, z0, i1, j1, z1)
        assert got == segment_free_ref(env.occ, env.zlo, env.zhi, i0, j0, z0, i1, j1, z1)
    for level in range(1, k):
        for alpha in (40.0, 70.0):
            fast = coverage(env, level, alpha).matrix.toarray()
            slow = coverage(env, level, alpha, kernel="python").matrix.toarray()
            np.testing.assert_array_equal(fast, slow)


def test_diagonal_between_two_obstacles_is_blocked():
    occ = np.zeros((2, 2, 2), bool)
    occ[:, 0, 1] = occ[:, 1, 0] = True  # the segment (0,0)->(1,1) only grazes both
    env = Environment(occ, [0, 2])
    colmask = _kernels.column_masks(env.occ)
    assert not _kernels.segment_free(colmask, env.zlo, env.zhi, 0, 0, 1.0, 1, 1, 1.0)


def test_bad_alpha_and_level_are_rejected():
    env = Environment(np.zeros((2, 3, 3), bool), [0, 2])
    with pytest.raises(ValueError, match="alpha_deg"):
        coverage(env, 1, 90.0)
    with pytest.raises(ValueError, match="level"):
        coverage(env, 0, 60.0)


def test_matrix_layout_matches_viewpoint_and_ground_orders():
    occ = np.zeros((3, 4, 5), bool)
    occ[:2, 1, 1] = True
    occ[2, 2, 3] = True
    env = Environment(occ, [0, 2, 4])
    cov = coverage(env, 2, 60.0)
    np.testing.assert_array_equal(cov.viewpoints, np.argwhere(~occ[2]))
    np.testing.assert_array_equal(cov.ground, np.argwhere(~occ[0]))
    assert cov.matrix.shape == (len(cov.viewpoints), len(cov.ground))
    assert cov.matrix.has_sorted_indices
