"""Theta*'s work counts: the kernel's equal its plain-Python twin's, and a hand count."""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.geometry import _theta_kernels as tk
from dicpp.geometry import _theta_reference as twin
from dicpp.geometry.grid import column_masks, level_tables, voxel_grid
from dicpp.geometry.thetastar import distance_matrix
from dicpp.world import Environment
from tests.geometry.test_thetastar import random_env


def _args(env: Environment):
    cm = column_masks(env.occ)
    moves = twin.move_masks(cm, env.zlo, env.zhi, ~env.occ, env.z, tk.OFFSETS)
    return cm, level_tables(env.occ), env.zlo, env.zhi, moves, env.z, tk.OFFSETS


def test_empty_3x3_by_hand():
    # From the corner (0, 0) of an empty 3 x 3 level every cell is labelled with its
    # straight-line distance at once, so each of the 9 cells is expanded once. Tests:
    # expanding (0, 1) (parent the source) asks for (0, 2) and (1, 2), (1, 0) for (2, 0)
    # and (2, 1), (1, 1) for (2, 2); every other offer cannot improve its cell: 5 tests.
    free = np.ones((1, 3, 3), bool)
    cm = np.zeros((3, 3), np.uint64)
    moves = twin.move_masks(cm, [0.0], [0.5], free, [0.0], tk.OFFSETS)
    sat = level_tables(~free)
    _, _, work = tk.theta_star_counted(cm, sat, np.array([0.0]), np.array([0.5]), moves,
                                       np.array([0.0]), tk.OFFSETS, 0)  # fmt: skip
    _, _, ref = twin.theta_star_counted(cm, sat, [0.0], [0.5], moves, [0.0], tk.OFFSETS, 0)
    assert work.tolist() == [9, 5] == ref.tolist()


@pytest.mark.parametrize("seed", range(10))
def test_kernel_counts_equal_the_twin(seed):
    # dyadic altitudes (random_env): where the exact segment test and the kernel's agree
    env = random_env(seed, shape=(3, 5 + seed % 3, 6), fill=0.3)
    args = _args(env)
    free = np.flatnonzero(~env.occ.reshape(-1))
    for src in free[:: max(1, len(free) // 5)]:
        _, parent, work = tk.theta_star_counted(*args, int(src))
        _, parent_ref, ref = twin.theta_star_counted(*args, int(src))
        assert np.array_equal(parent, parent_ref)  # the same search, so comparable counts
        assert work.tolist() == ref.tolist()
        assert work[0] >= 1


def test_table_work_sums_the_rows_and_repeats():
    occ = np.zeros((3, 8, 8), bool)
    occ[:, 3:5, 2:6] = True
    env = Environment(occ, [0.0, 2.0, 4.0], cell_m=2.0)
    pts = [[0, 0, 0], [1, 7, 7], [2, 0, 7], [1, 4, 0]]
    a, b = distance_matrix(env, pts), distance_matrix(env, pts)
    assert a.work == b.work and a.work["expansions"] > 0
    # the table's rows are goal-directed searches: each row's count by the same kernel
    grid = voxel_grid(env)
    flat = np.ravel_multi_index(tuple(np.asarray(pts).T), grid.shape).astype(np.int64)
    need = ~a.sight
    _, _, rows = tk.theta_star_rows(grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.moves,
                                    grid.z, tk.OFFSETS, flat, flat, need)  # fmt: skip
    assert a.work == {"expansions": int(rows[:, 0].sum()), "los_tests": int(rows[:, 1].sum())}
