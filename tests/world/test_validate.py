"""Geometric checks of dicpp.world.validate (`validate_map`) on hand-built environments."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from dicpp.errors import UncoverableCellError, UnreachableCellError, ZoneTypeError
from dicpp.world import (
    Division,
    Environment,
    Zone,
    environment_equal,
    roofed_ground_cells,
    unreachable_voxels,
    validate_map,
)
from tests.maps import open_field, split_at_column


def halves(shape, t_left, t_right, split):
    return split_at_column(shape, split, types=(t_left, t_right), names=("left", "right"))


def bfs_unreachable(occ, depot):
    """Reference: breadth-first search over face neighbours from the depot's ground voxel."""
    k_n, r_n, c_n = occ.shape
    seen = np.zeros(occ.shape, bool)
    start = (0, *depot)
    seen[start] = True
    todo = deque([start])
    while todo:
        k, i, j = todo.popleft()
        for dk, di, dj in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
            n = (k + dk, i + di, j + dj)
            if 0 <= n[0] < k_n and 0 <= n[1] < r_n and 0 <= n[2] < c_n:
                if not occ[n] and not seen[n]:
                    seen[n] = True
                    todo.append(n)
    return ~occ & ~seen


# ----------------------------------------------------------------------------- reachability
def test_unreachable_matches_bfs_on_random_grids():
    rng = np.random.default_rng(5)
    n_with_lost = 0
    for _ in range(60):
        shape = tuple(int(x) for x in rng.integers(2, 6, size=3))
        occ = rng.random(shape) < 0.45
        depot = (int(rng.integers(shape[1])), int(rng.integers(shape[2])))
        occ[0][depot] = False
        env = Environment(occ, np.arange(shape[0]) * 2.0, depot=depot)
        got = unreachable_voxels(env)
        assert np.array_equal(got, bfs_unreachable(occ, depot))
        n_with_lost += bool(got.any())
    assert n_with_lost > 10  # the sample exercises the interesting case


def test_corner_contact_does_not_connect():
    # Two free ground cells touching only at a corner, everything else solid.
    occ = np.ones((2, 2, 2), bool)
    occ[0, 0, 0] = occ[0, 1, 1] = False
    env = Environment(occ, [0, 2])
    assert np.argwhere(unreachable_voxels(env)).tolist() == [[0, 1, 1]]


def closed_yard(open_top: bool):
    occ = np.zeros((4, 7, 7), bool)
    walls = slice(0, 3) if open_top else slice(0, 4)
    occ[walls, 1:6, 1:6] = True
    occ[walls, 2:5, 2:5] = False  # a 3x3 yard inside a ring 1 cell thick
    return occ


def test_closed_yard_error_names_cell_and_count():
    env = Environment(closed_yard(open_top=False), [0, 2, 4, 6], depot=(6, 6))
    with pytest.raises(UnreachableCellError) as e:
        validate_map(env, source="maps/x/map.yaml")
    msg = str(e.value)
    assert msg.startswith("maps/x/map.yaml: 36 free voxels cannot be reached from the depot (6, 6)")
    assert "e.g. level 0 row 2 col 2" in msg and "\n" not in msg


def test_closed_yard_as_obstacles():
    occ = closed_yard(open_top=False)
    env = Environment(occ, [0, 2, 4, 6])
    out = validate_map(env, unreachable="obstacle")
    expected = occ.copy()
    expected[:, 2:5, 2:5] = True
    assert np.array_equal(out.occ, expected)
    assert np.array_equal(env.occ, occ)  # the input is not changed
    assert environment_equal(out, env.replace(occ=expected))


def test_yard_open_to_sky_is_reachable():
    env = Environment(closed_yard(open_top=True), [0, 2, 4, 6])
    assert not unreachable_voxels(env).any()
    assert validate_map(env) is env


def test_room_under_roof_unreachable():
    occ = np.zeros((3, 5, 5), bool)
    occ[:2, 1:4, 1:4] = True
    occ[:2, 2, 2] = False  # a room one cell wide, two levels tall ...
    occ[2, 1:4, 1:4] = True  # ... closed by a roof
    env = Environment(occ, [0, 2, 4])
    assert np.argwhere(unreachable_voxels(env)).tolist() == [[0, 2, 2], [1, 2, 2]]
    with pytest.raises(UnreachableCellError, match="^2 free voxels"):
        validate_map(env)


def test_filled_room_can_contradict_zone_type():
    # The only overhang of the type-2 zone is a closed room; filling it removes it.
    occ = np.zeros((3, 5, 6), bool)
    occ[:, 1:4, 3:6] = True
    occ[:2, 2, 4] = False
    div = halves((5, 6), 1, 2, 3)
    env = Environment(occ, [0, 2, 4], division=div)
    with pytest.raises(UnreachableCellError):
        validate_map(env)
    with pytest.raises(ZoneTypeError) as e:
        validate_map(env, unreachable="obstacle", source="m.yaml")
    assert str(e.value).startswith("m.yaml: zones: zone 'right' is declared type 2 (sheds)")


def test_bad_unreachable_argument():
    env = open_field(2, 2, 2)
    with pytest.raises(ValueError, match="unreachable"):
        validate_map(env, unreachable="drop")


# ----------------------------------------------------------------------------- zone types
def sheds():
    """5x6, 3 levels: a tower in the left half, a roof at level 2 in the right half."""
    occ = np.zeros((3, 5, 6), bool)
    occ[:, 1, 1] = True  # tower, full height: a prefix column
    occ[:1, 3, 0:2] = True  # low wall
    occ[2, 1:4, 4:6] = True  # roof
    occ[:, 2, 5] = True  # its support
    return occ


def test_correct_types_pass():
    env = Environment(sheds(), [0, 2, 4], division=halves((5, 6), 1, 2, 3))
    assert validate_map(env) is env


def test_type_1_contradicted():
    env = Environment(sheds(), [0, 2, 4], division=halves((5, 6), 1, 1, 3))
    with pytest.raises(ZoneTypeError) as e:
        validate_map(env)
    msg = str(e.value)
    # overhang columns of the roof: rows 1..3, cols 4..5, minus the support (2, 5)
    assert msg.startswith("zones: zone 'right' is declared type 1 (open field) but column (1, 4)")
    assert "obstacle at level 2 over a free level 1 (5 such columns)" in msg


def test_type_1_contradicted_names_lowest_overhang():
    occ = np.zeros((4, 2, 2), bool)
    occ[3, 0, 1] = True
    occ[1, 0, 1] = True  # levels 1 and 3 blocked over free 0 and 2: report level 1
    env = Environment(occ, [0, 2, 4, 6], division=Division((Zone("z", 1, np.ones((2, 2))),)))
    with pytest.raises(ZoneTypeError, match=r"column \(0, 1\) has an obstacle at level 1 over"):
        validate_map(env)


def test_type_2_without_roof():
    env = Environment(sheds(), [0, 2, 4], division=halves((5, 6), 2, 2, 3))
    with pytest.raises(ZoneTypeError) as e:
        validate_map(env)
    assert str(e.value).startswith("zones: zone 'left' is declared type 2 (sheds) but no column")


def test_undivided_map_needs_no_types():
    env = Environment(sheds(), [0, 2, 4])
    assert validate_map(env) is env
    assert env.whole_zone().type == 2


# ----------------------------------------------------------------------------- visibility
def test_ground_under_level_1_obstacle_is_uncoverable():
    occ = np.zeros((3, 4, 5), bool)
    occ[1, 1, 2] = occ[1, 3, 4] = True  # floating blocks at level 1 over free ground
    occ[2, 0, 0] = True  # a roof at level 2 does not hide the ground from level 1
    env = Environment(occ, [0, 2, 4])
    assert roofed_ground_cells(env).tolist() == [[1, 2], [3, 4]]
    with pytest.raises(UncoverableCellError) as e:
        validate_map(env, source="f.yaml")
    msg = str(e.value)
    assert msg.startswith("f.yaml: free ground cell (1, 2) lies under an obstacle at level 1")
    assert "(2 such cells)" in msg and "\n" not in msg


def test_visibility_can_be_left_to_the_caller():
    # dicpp.geometry.sensing.validate_visibility checks it at one alpha instead.
    occ = np.zeros((3, 4, 5), bool)
    occ[1, 1, 2] = True
    env = Environment(occ, [0, 2, 4])
    with pytest.raises(UncoverableCellError):
        validate_map(env)
    assert validate_map(env, any_fov=False) is env


def test_buildings_hide_nothing():
    occ = np.zeros((3, 4, 5), bool)
    occ[:2, 1:3, 1:3] = True  # obstacles on the ground are not cells to cover
    env = Environment(occ, [0, 2, 4])
    assert roofed_ground_cells(env).shape == (0, 2)
