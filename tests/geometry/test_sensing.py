"""Sensing: hand-checked geometry, the kernel and its twin on the same cases, properties.

The coverage kernel (`dicpp.geometry._sensing_kernels`) and its plain-Python twin
(`dicpp.geometry._sensing_reference`, selected by ``coverage(..., kernel="python")``)
run the hand-checked cases below; on random grids they must agree exactly.
"""

import inspect
import logging

import numpy as np
import pytest

from dicpp.errors import UncoverableCellError, UnreachableCellError
from dicpp.geometry import _sensing_kernels, _sensing_reference, sensing
from dicpp.geometry.grid import column_masks
from dicpp.geometry.sensing import (
    coverage,
    ground_radius,
    unseen_ground_cells,
    validate_visibility,
)
from dicpp.world import Division, Environment, validate_map
from tests.maps import open_field, split_at_column

KERNELS = ["numba", "python"]


def _seen(env, level, alpha, vp, kernel="numba"):
    """Set of ground cells seen from viewpoint cell vp = (i, j) at `level`."""
    cov = coverage(env, level, alpha, kernel=kernel)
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


def test_twins_share_names_and_signatures():
    for name in _sensing_reference.__all__:
        kernel = getattr(_sensing_kernels, name)
        ref = getattr(_sensing_reference, name)
        assert list(inspect.signature(kernel).parameters) == list(inspect.signature(ref).parameters)


@pytest.mark.parametrize("twin", [_sensing_kernels, _sensing_reference], ids=["kernel", "ref"])
def test_coverage_csr_of_a_hand_made_case(twin):
    # 3x4 map, a full-height pillar at (1, 2) (x in [2, 3], y in [1, 2]); viewpoints at
    # z = 1 with r = 2 (squared distance <= 4). From (1, 0): (1, 0), (0, 0), (2, 0),
    # (1, 1), (0, 1), (2, 1), all rays at x <= 1.5; (1, 2) is the pillar (no ground,
    # gidx -1); (0, 2) and (2, 2) at squared distance 5 are out of range. From (0, 3):
    # (0, 3), (1, 3), (2, 3) along x = 3.5 and (0, 2), (0, 1) along y = 0.5 miss the
    # pillar. From (1, 3): the ray to (1, 1) runs through the pillar and those to (0, 2)
    # and (2, 2) pass its corners (3, 1) and (3, 2): only its own column is seen.
    occ = np.zeros((2, 3, 4), bool)
    occ[:, 1, 2] = True
    env = Environment(occ, [0, 2], cell_m=2.0)
    gidx = np.full(env.shape, -1, np.int64)
    ground = np.argwhere(env.free_ground)
    gidx[ground[:, 0], ground[:, 1]] = np.arange(len(ground))
    vp = np.array([[1, 0], [0, 3], [1, 3]], np.int64)
    cm = column_masks(env.occ)
    indptr, indices = twin.coverage_csr(cm, env.zlo, env.zhi, vp, 1.0, 2.0, gidx)
    rows = [{tuple(ground[g]) for g in indices[indptr[v] : indptr[v + 1]]} for v in range(len(vp))]
    assert rows[0] == {(1, 1), (0, 0), (1, 0), (2, 0), (0, 1), (2, 1)}
    assert rows[1] == {(0, 3), (1, 3), (2, 3), (0, 2), (0, 1)}
    assert rows[2] == {(0, 3), (1, 3), (2, 3)}
    assert all((np.diff(indices[indptr[v] : indptr[v + 1]]) > 0).all() for v in range(len(vp)))


@pytest.mark.parametrize("kernel", KERNELS)
def test_open_field_sees_exactly_the_disc_including_its_boundary(kernel):
    env = open_field(2, 11, 11, cell_m=2.0)  # z1 = 1 cell
    # r = sqrt(5): the 8 lattice points at squared distance 5 lie on the boundary.
    on = _seen(env, 1, np.degrees(np.arctan(np.sqrt(5.0))), (5, 5), kernel)
    assert on == _disc((5, 5), 5, env.shape)
    assert len(on) == 21  # 1 + 4 + 4 + 4 + 8, counted by hand
    inside = _seen(env, 1, np.degrees(np.arctan(np.sqrt(5.0) - 1e-6)), (5, 5), kernel)
    assert len(inside) == 13


@pytest.mark.parametrize("kernel", KERNELS)
def test_disc_is_clipped_at_the_map_border(kernel):
    env = open_field(2, 6, 6, cell_m=2.0)
    assert _seen(env, 1, 45.0, (0, 0), kernel) == {(0, 0), (0, 1), (1, 0)}


def test_radius_grows_with_level_and_alpha():
    env = open_field(4, 30, 30, cell_m=2.0)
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


@pytest.mark.parametrize("kernel", KERNELS)
def test_full_height_wall_shadow_with_the_corner_rule(kernel):
    occ = np.zeros((2, 11, 8), bool)
    occ[:, 4:7, 3] = True  # wall: x in [3, 4], y in [4, 7], all levels
    env = Environment(occ, [0, 2], cell_m=2.0)
    seen = _seen(env, 1, 85.0, (5, 1), kernel)  # viewpoint at x = 1.5, y = 5.5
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
def test_kernel_matches_its_twin_on_random_grids(seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 5))
    occ = rng.random((k, int(rng.integers(3, 8)), int(rng.integers(3, 8)))) < 0.25
    occ[0, 0, 0] = False
    steps = rng.integers(1, 4, k - 1)  # non-uniform level spacing
    env = Environment(occ, np.concatenate([[0], np.cumsum(steps)]), cell_m=1.0)
    for level in range(1, k):
        for alpha in (40.0, 70.0):
            fast = coverage(env, level, alpha).matrix
            slow = coverage(env, level, alpha, kernel="python").matrix
            np.testing.assert_array_equal(fast.indptr, slow.indptr)
            np.testing.assert_array_equal(fast.indices, slow.indices)


def _walled_map():
    """A 14 x 16 map over three levels with a wall, a low block and a roof."""
    occ = np.zeros((3, 14, 16), bool)
    occ[:, 3:11, 7] = True  # full-height wall
    occ[1, 9:12, 2:5] = True  # low block
    occ[2, 1:3, 11:14] = True  # a roof over free ground
    return Environment(occ, [0, 2, 5], cell_m=1.0)


def test_a_level_cast_in_chunks_logs_progress_and_keeps_the_matrix(monkeypatch, caplog):
    env = _walled_map()
    level, alpha = 2, 60.0
    # the definition, in one call of the plain-Python twin
    ref = coverage(env, level, alpha, kernel="python").matrix
    n = int((~env.occ[level]).sum())
    disc = (2 * int(np.floor(ground_radius(env, level, alpha) + 1e-9)) + 1) ** 2
    monkeypatch.setattr(sensing, "_RAYS_PER_CHUNK", 37 * disc)  # 37 viewpoints a chunk
    monkeypatch.setattr(sensing, "_PROGRESS_EVERY", 0.0)  # a line after every chunk
    with caplog.at_level(logging.INFO, logger="dicpp.geometry.sensing"):
        got = coverage(env, level, alpha).matrix
    np.testing.assert_array_equal(got.indptr, ref.indptr)
    np.testing.assert_array_equal(got.indices, ref.indices)
    assert (got.indptr.dtype, got.indices.dtype) == (ref.indptr.dtype, ref.indices.dtype)
    chunks = -(-n // 37)
    assert chunks >= 4
    lines = [r.getMessage() for r in caplog.records if r.name == "dicpp.geometry.sensing"]
    assert len(lines) == chunks
    assert lines[0].startswith(f"coverage sets of level 2 at 60 deg: 37/{n} viewpoints (")
    assert lines[-1].startswith(f"coverage sets of level 2 at 60 deg: {n}/{n} viewpoints (100 %)")


def test_a_short_level_logs_nothing(caplog):
    with caplog.at_level(logging.INFO, logger="dicpp.geometry.sensing"):
        coverage(_walled_map(), 1, 60.0)
    assert not [r for r in caplog.records if r.name == "dicpp.geometry.sensing"]


def test_a_level_without_viewpoints_has_an_empty_matrix():
    occ = np.zeros((2, 3, 3), bool)
    occ[1] = True  # level 1 is solid, the ground stays free
    cov = coverage(Environment(occ, [0, 2]), 1, 60.0)
    assert cov.matrix.shape == (0, 9) and cov.matrix.nnz == 0


def test_bad_alpha_and_level_are_rejected():
    env = open_field(2, 3, 3)
    with pytest.raises(ValueError, match="alpha_deg"):
        coverage(env, 1, 90.0)
    with pytest.raises(ValueError, match="level"):
        coverage(env, 0, 60.0)
    with pytest.raises(ValueError, match="kernel"):
        coverage(env, 1, 60.0, kernel="fortran")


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


# -- visibility of a map at one field of view -------------------------------------------


def _block_env(division=None) -> Environment:
    """3x5 map, z = 0, 1, 2; a block at level 1 (z in [0.5, 1.5]) over ground cell (1, 3).

    A ray to (1, 3) from level k, d cells away along a row or column, enters the
    cell's column at z = z_k * 0.5 / d: from level 1, d = 1 touches the block's bottom
    and d = 2 passes under it; from level 2, d <= 2 touches and d = 3 passes. Diagonal
    neighbours pass its corner at z >= 0.5. At alpha = 50 deg (r = 1.19 and 2.38
    cells) no viewpoint sees it; at 70 deg (r = 2.75 and 5.49) (1, 1) at level 1 and
    (1, 0) at level 2 do, both in columns 0-2.
    """
    occ = np.zeros((3, 3, 5), bool)
    occ[1, 1, 3] = True
    return Environment(occ, [0, 2, 4], cell_m=2.0, division=division)


def _split_at_column_3() -> Division:
    return split_at_column((3, 5), 3, names=("left", "right"))


def test_unseen_ground_cells_at_one_alpha():
    env = _block_env()
    assert unseen_ground_cells(env, 50.0).tolist() == [[1, 3]]
    assert unseen_ground_cells(env, 70.0).shape == (0, 2)
    # Only the left zone sees the cell, and it belongs to the right zone.
    divided = _block_env(_split_at_column_3())
    assert unseen_ground_cells(divided, 70.0).tolist() == [[1, 3]]
    with pytest.raises(ValueError, match="alpha_deg"):
        unseen_ground_cells(env, 0.0)


def test_validate_visibility_replaces_the_any_fov_check():
    env = _block_env()
    with pytest.raises(UncoverableCellError, match="lies under an obstacle at level 1"):
        validate_map(env)
    assert validate_visibility(env, 70.0) is env
    with pytest.raises(UncoverableCellError) as e:
        validate_visibility(_block_env(_split_at_column_3()), 70.0, source="m.yaml")
    assert str(e.value) == (
        "m.yaml: free ground cell (1, 3) cannot be seen from any viewpoint of its zone "
        "with alpha = 70 deg (1 such cells)"
    )


def test_validate_visibility_runs_the_world_checks_first():
    occ = np.zeros((2, 3, 3), bool)
    occ[:, 1, :] = True  # a full-height wall: the far row cannot be reached
    env = Environment(occ, [0, 2])
    with pytest.raises(UnreachableCellError, match="^6 free voxels"):
        validate_visibility(env, 60.0)
    out = validate_visibility(env, 60.0, unreachable="obstacle")
    assert out.occ.all(axis=0)[1:].all() and not out.occ[:, 0].any()


# -- the rays as per-offset test lists against the walk and the definition ----------------


def _csr(twin, env, level, radius, vp=None, gidx=None):
    """``twin.coverage_csr`` of ``level`` with the given radius (cells), all viewpoints."""
    cm = column_masks(env.occ)
    if vp is None:
        vp = np.argwhere(~env.occ[level]).astype(np.int64)
    if gidx is None:
        ground = np.argwhere(env.free_ground)
        gidx = np.full(env.shape, -1, np.int64)
        gidx[ground[:, 0], ground[:, 1]] = np.arange(len(ground))
    zlo = np.ascontiguousarray(env.zlo, np.float64)
    zhi = np.ascontiguousarray(env.zhi, np.float64)
    return twin(cm, zlo, zhi, vp, float(env.z[level]), radius, gidx)


def _assert_same_csr(got, want):
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])
    assert (got[0].dtype, got[1].dtype) == (want[0].dtype, want[1].dtype)


def test_a_test_list_is_the_walk_of_its_ray():
    # Each offset's list, evaluated on random column masks, answers what the walk
    # (`segment_free_from_end`) and the exact rational reference answer for that ray.
    from dicpp.geometry._segment_kernels import segment_free_from_end
    from dicpp.geometry._segment_reference import segment_free

    rng = np.random.default_rng(11)
    zlo = np.array([0.0, 0.5, 1.25, 3.0, 3.5])  # uneven slabs
    zhi = np.array([0.5, 1.25, 3.0, 3.5, 6.0])
    rows, cols = 13, 13
    offsets = _sensing_kernels.disc_offsets(6.0)
    for zv in (1.0, 2.125, 3.0, 5.5):
        first, cell, mask = _sensing_kernels._ray_tests(zlo, zhi, offsets, zv, cols)
        for _ in range(8):
            cm = rng.integers(0, 32, size=(rows, cols), dtype=np.uint64)
            cm[rng.random((rows, cols)) < 0.6] = 0
            flat = cm.reshape(-1)
            for o, (di, dj) in enumerate(offsets.tolist()):
                i, j = 6 - di, 6 - dj  # the ray ends at the ground cell (6, 6)
                g = 6 * cols + 6
                listed = not any(flat[g + cell[s]] & mask[s] for s in range(first[o], first[o + 1]))
                walked = segment_free_from_end(cm, zlo, zhi, i, j, zv, 6, 6, 0.0)
                assert listed == walked, (zv, di, dj)
                if o % 7 == 0:  # the rational reference is slow: a sample of the rays
                    assert listed == segment_free(cm, zlo, zhi, i, j, zv, 6, 6, 0.0)


def _adversarial_maps():
    """Maps whose rays graze voxel edges and corners, with thin walls and stacked roofs."""
    maps = {}
    occ = np.zeros((4, 17, 19), bool)
    occ[:, 8, 3:16] = True  # a one-cell wall across, all levels
    occ[:, 8, 9] = False  # with a one-cell gap: rays pass exactly through its corners
    occ[0, 2:6, 2:6] = True  # a low block
    occ[2, 11:15, 4:9] = True  # a roof at level 2 over free ground
    occ[3, 12:16, 10:15] = True  # a roof at level 3
    occ[1, 1, 15] = occ[1, 3, 17] = True  # corner-to-corner pillars at level 1
    occ[:, 16, 0] = True  # a full column in a corner of the map
    maps["walls"] = Environment(occ, [0, 1, 3, 4], cell_m=1.0)
    ii, jj = np.indices((15, 15))
    # diagonal chains of one-level pillars that touch corner to corner, shifted per level
    occ = np.stack([(ii + jj + k) % 4 == 0 for k in range(5)]) & (ii % 3 != 1)
    occ[:, 0, 0] = False  # the depot
    maps["pillars"] = Environment(occ, [0, 1, 2.5, 3, 7], cell_m=1.0)  # uneven heights
    occ = np.zeros((3, 9, 30), bool)
    occ[1, :, 10] = True  # a thin floating beam: z in its slab only
    occ[2, 4, 20:25] = True
    maps["strip"] = Environment(occ, [0, 2, 3], cell_m=1.0)  # a long thin map
    return maps


@pytest.mark.parametrize("name", ["walls", "pillars", "strip"])
def test_test_lists_give_the_definitions_csr_on_adversarial_maps(name):
    # Radii through lattice points (squared distances 1, 2, 5, 25, 50, 68) and between.
    # The exact rational reference is slow: it checks the small discs from every
    # viewpoint and a larger one from a sample; the compiled walk (itself checked
    # against the reference above) checks every disc from every viewpoint.
    env = _adversarial_maps()[name]
    for level in range(1, env.n_levels):
        vp = np.argwhere(~env.occ[level]).astype(np.int64)
        for radius in (1.0, np.sqrt(2.0), np.sqrt(5.0), 3.7, 5.0, np.sqrt(50.0), np.sqrt(68.0)):
            got = _csr(_sensing_kernels.coverage_csr, env, level, radius)
            _assert_same_csr(got, _csr(_sensing_kernels._coverage_csr_exact, env, level, radius))
            if radius < 3.0:
                _assert_same_csr(got, _csr(_sensing_reference.coverage_csr, env, level, radius))
        sample = vp[::13]
        _assert_same_csr(
            _csr(_sensing_kernels.coverage_csr, env, level, 5.0, sample),
            _csr(_sensing_reference.coverage_csr, env, level, 5.0, sample),
        )


@pytest.mark.parametrize("seed", range(8))
def test_test_lists_match_the_walk_on_random_maps_with_any_viewpoint_order(seed):
    # Random occupancy and levels, viewpoints in a random order (borders included, each
    # row its own), ground numbered in a random order: the CSR of the lists, the walk
    # and the definition are the same arrays.
    rng = np.random.default_rng(100 + seed)
    k = int(rng.integers(2, 6))
    shape = (k, int(rng.integers(4, 11)), int(rng.integers(4, 11)))
    occ = rng.random(shape) < rng.uniform(0.1, 0.4)
    occ[0, 0, 0] = False
    heights = np.concatenate([[0], np.cumsum(rng.uniform(0.3, 2.5, k - 1))])
    env = Environment(occ, heights, cell_m=1.0)
    ground = np.argwhere(env.free_ground)
    gidx = np.full(env.shape, -1, np.int64)
    gidx[ground[:, 0], ground[:, 1]] = rng.permutation(len(ground))
    for level in range(1, k):
        vp = np.argwhere(~env.occ[level]).astype(np.int64)
        vp = vp[rng.permutation(len(vp))]
        radius = float(rng.uniform(0.5, 5.0))
        want = _csr(_sensing_reference.coverage_csr, env, level, radius, vp, gidx)
        _assert_same_csr(_csr(_sensing_kernels.coverage_csr, env, level, radius, vp, gidx), want)
        _assert_same_csr(
            _csr(_sensing_kernels._coverage_csr_exact, env, level, radius, vp, gidx), want
        )


def test_the_walk_fallbacks_give_the_same_csr(monkeypatch):
    env = _adversarial_maps()["walls"]
    want = _csr(_sensing_kernels._coverage_csr_exact, env, 3, 6.5)
    _assert_same_csr(_csr(_sensing_kernels.coverage_csr, env, 3, 6.5), want)
    monkeypatch.setattr(_sensing_kernels, "_MAX_TESTS", 0)  # lists too large: walk
    _assert_same_csr(_csr(_sensing_kernels.coverage_csr, env, 3, 6.5), want)
    few = np.array([[0, 0], [16, 18], [7, 9]], np.int64)  # too few viewpoints: walk
    _assert_same_csr(
        _csr(_sensing_kernels.coverage_csr, env, 3, 6.5, few),
        _csr(_sensing_reference.coverage_csr, env, 3, 6.5, few),
    )


def _thesis_csr_pair(name, alpha, every):
    from dicpp.world import load_builtin

    env = load_builtin(name)
    for level in range(1, env.n_levels):
        radius = ground_radius(env, level, alpha)
        vp = np.argwhere(~env.occ[level]).astype(np.int64)[::every]
        got = _csr(_sensing_kernels.coverage_csr, env, level, radius, vp)
        want = _csr(_sensing_kernels._coverage_csr_exact, env, level, radius, vp)
        _assert_same_csr(got, want)
        assert len(got[1]) > 0


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_test_lists_match_the_walk_on_a_sample_of_the_thesis_viewpoints(name):
    _thesis_csr_pair(name, 85.0, 97)


@pytest.mark.slow
# every viewpoint at 60 deg, and at 85 deg on B (the old walk takes 6-14 s a map there;
# the other maps' 85 deg viewpoints are sampled by the test above)
@pytest.mark.parametrize("name, alpha", [("A", 60.0), ("B", 60.0), ("C", 60.0), ("B", 85.0)])
def test_test_lists_match_the_walk_on_the_thesis_maps(name, alpha):
    _thesis_csr_pair(name, alpha, 1)
