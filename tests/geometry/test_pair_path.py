"""`pair_path` is the pair of the two-point `distance_matrix`, bit for bit, on one thread."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dicpp.geometry import _theta_kernels as tk
from dicpp.geometry.grid import column_masks
from dicpp.geometry.thetastar import distance_matrix, pair_path, theta_star
from dicpp.world import Environment


def _city(seed: int) -> Environment:
    """A small random map of towers (a level is occupied only above an occupied one)."""
    rng = np.random.default_rng(seed)
    nk, nr, nc = rng.integers(2, 6), rng.integers(3, 24), rng.integers(3, 24)
    occ = rng.random((nk, nr, nc)) < rng.uniform(0.05, 0.45)
    for k in range(1, nk):
        occ[k] |= occ[k - 1] & (rng.random((nr, nc)) < 0.8)
    occ[:, 0, 0] = False
    heights = np.concatenate([[0.0], np.cumsum(rng.uniform(1, 6, nk - 1))])
    return Environment(occ, heights, cell_m=float(rng.uniform(0.5, 3)), depot=(0, 0))


def _same(env: Environment, a, b) -> tuple[bool, bool]:
    """(pair_path equals the table in every bit, the pair needed a search)."""
    dm = distance_matrix(env, np.array([a, b]))
    length, path = pair_path(env, a, b)
    ref = float(dm.D[0, 1])
    if not np.isfinite(ref):
        return (not np.isfinite(length)) and path is None, True
    same = np.float64(length).tobytes() == np.float64(ref).tobytes()
    return same and path is not None and np.array_equal(path, dm.path(0, 1)), not dm.sight[0, 1]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), picks=st.lists(st.integers(0, 10**6), min_size=2,
                                                       max_size=8))  # fmt: skip
def test_pair_path_is_the_two_point_table(seed, picks):
    env = _city(seed)
    free = np.argwhere(~env.occ)
    for a_n, b_n in zip(picks[::2], picks[1::2], strict=False):
        a, b = (tuple(int(c) for c in free[n % len(free)]) for n in (a_n, b_n))
        assert _same(env, a, b)[0], (seed, a, b)


def test_many_seeds_cover_both_kept_directions_and_ties():
    """The property over fixed seeds, counting what it exercised so that it cannot pass idly."""
    searched = from_b = ties = 0
    for seed in range(60):
        env = _city(seed)
        free = np.argwhere(~env.occ)
        rng = np.random.default_rng(seed + 1000)
        for _ in range(5):
            a, b = (tuple(int(c) for c in free[n]) for n in rng.integers(len(free), size=2))
            same, search = _same(env, a, b)
            assert same, (seed, a, b)
            if search:
                dm = distance_matrix(env, np.array([a, b]))
                searched += 1
                from_b += not dm.kept[0, 1]
                ties += theta_star(env, a).g[b] == theta_star(env, b).g[a]
    assert searched > 50 and from_b > 10 and ties > 5


def test_a_wall_pair_and_its_reverse():
    """Hand-checked: round a pillar, the path bends at its corner both ways."""
    occ = np.zeros((2, 5, 5), bool)
    occ[:, 2, 2] = True
    env = Environment(occ, [0, 2], cell_m=2.0)
    length, path = pair_path(env, (1, 2, 0), (1, 2, 4))
    assert math.isclose(length, 2 * math.sqrt(5)) and path.tolist() == [[1, 2, 0], [1, 1, 2],
                                                                           [1, 2, 4]]  # fmt: skip
    back_length, back = pair_path(env, (1, 2, 4), (1, 2, 0))
    assert back_length == length and back[[0, -1]].tolist() == [[1, 2, 4], [1, 2, 0]]
    assert pair_path(env, (1, 0, 0), (1, 0, 0))[1].tolist() == [[1, 0, 0]]


def test_an_unreachable_pair_has_no_path():
    occ = np.zeros((2, 5, 5), bool)
    occ[:, 1:4, 1:4] = True
    occ[1, 2, 2] = False  # a sealed room
    env = Environment(occ, [0, 2], cell_m=2.0)
    length, path = pair_path(env, (1, 0, 0), (1, 2, 2))
    assert length == np.inf and path is None


def test_serial_move_masks_equal_the_parallel_ones():
    for seed in range(8):
        env = _city(seed)
        args = (column_masks(env.occ), env.zlo, env.zhi, ~env.occ, env.z, tk.OFFSETS)
        assert np.array_equal(tk.move_masks_serial(*args), tk.move_masks(*args))
