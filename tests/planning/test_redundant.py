"""Redundant covering points across zone borders (`dicpp.planning.scalable.redundant`)."""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.geometry.grid import voxel_grid
from dicpp.planning import _tour_kernels, _tour_reference
from dicpp.planning.scalable.redundant import redundant_points
from dicpp.world import Environment


def _case(seed: int):
    rng = np.random.default_rng(seed)
    occ = np.zeros((3, 9, 11), bool)
    occ[1:, rng.integers(0, 9, 4), rng.integers(0, 11, 4)] = True  # posts and roofs
    occ[0, rng.integers(0, 9, 3), rng.integers(0, 11, 3)] = True
    env = Environment(occ, [0, 2, 5], cell_m=2.0)
    free = np.argwhere(~occ[1:]) + [1, 0, 0]
    pts = free[rng.choice(len(free), 12, replace=False)]
    return env, pts


def _seen_by(env, pts, alpha):
    grid = voxel_grid(env)
    zs = np.ascontiguousarray(env.z[pts[:, 0]], dtype=np.float64)
    radii = zs * np.tan(np.radians(alpha))
    return _tour_kernels.covered_mask(grid.colmask, grid.zlo, grid.zhi,
                                      np.ascontiguousarray(pts[:, 1:]), zs, radii,
                                      np.ascontiguousarray(env.free_ground))  # fmt: skip


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("alpha", [60.0, 80.0])
def test_the_kernel_and_its_twin_drop_the_same_points(seed, alpha):
    env, pts = _case(seed)
    assert np.array_equal(redundant_points(env, pts, alpha),
                          redundant_points(env, pts, alpha, kernel="python"))  # fmt: skip


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("alpha", [60.0, 80.0])
def test_the_kept_points_see_what_all_saw_and_none_of_them_is_redundant(seed, alpha):
    env, pts = _case(seed)
    drop = redundant_points(env, pts, alpha)
    kept = pts[~drop]
    assert np.array_equal(_seen_by(env, kept, alpha), _seen_by(env, pts, alpha))
    # every kept point is needed: without it some cell goes unseen (an independent recount)
    full = _seen_by(env, kept, alpha)
    for n in range(len(kept)):
        others = np.delete(kept, n, axis=0)
        assert (full & ~_seen_by(env, others, alpha)).any(), (seed, n)


def test_counts_by_hand():
    # one row of 7 open cells, two points at z = 2 cells, 60 deg: radius 3.46 cells
    env = Environment(np.zeros((2, 1, 7), bool), [0, 4], cell_m=2.0)
    grid = voxel_grid(env)
    pts = np.array([[0, 1], [0, 5]])
    zs, radii = np.array([2.0, 2.0]), np.full(2, 2.0 * np.tan(np.radians(60.0)))
    req = np.ascontiguousarray(env.free_ground)
    for twin in (_tour_kernels, _tour_reference):
        counts, per_point = twin.seen_counts(grid.colmask, grid.zlo, grid.zhi, pts, zs, radii, req)
        assert counts.tolist() == [[1, 1, 2, 2, 2, 1, 1]] and per_point.tolist() == [5, 5]
