"""The generated map families: the city of roofed blocks and tiled map A."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from dicpp.errors import InputError
from dicpp.world import load_builtin, roofed_ground_cells, validate_map
from dicpp.world.environment import overhang_columns
from dicpp.world.generate import city, scaled_map


@pytest.mark.parametrize("rows, cols, seed", [(60, 70, 0), (97, 131, 5), (150, 150, 11)])
def test_city_passes_the_loaders_checks(rows, cols, seed):
    env = city(rows, cols, seed=seed)
    assert validate_map(env) is env  # reachable, seen at any FOV, zone types as declared
    assert env.shape == (rows, cols) and env.heights_m.tolist() == [0, 2, 4, 6, 8, 10]
    assert env.cell_m == 2.0 and env.depot == (0, 0)
    # the two zones tile the map
    masks = np.stack([z.mask for z in env.division])
    assert (masks.sum(axis=0) == 1).all()


def test_city_is_a_pure_function_of_its_seed():
    a, b = city(90, 80, seed=4), city(90, 80, seed=4)
    assert a.occ.tobytes() == b.occ.tobytes()
    assert city(90, 80, seed=5).occ.tobytes() != a.occ.tobytes()


def test_city_sheds_are_roofs_over_free_ground_open_at_the_sides():
    env = city(80, 80, seed=2, shares=(0, 0, 1))
    occ = env.occ
    roofed = ~occ[0] & occ[2:].any(axis=0)  # free ground under a roof
    assert roofed.sum() > 100
    # type 2 by the grid's own test, and the ground under every roof is free up to level 1
    assert overhang_columns(occ)[roofed].all()
    assert not occ[1][roofed].any() and not roofed_ground_cells(env).size
    assert {z.type for z in env.division} == {2}
    # open sides: every roofed ground cell lies in a component of free level-1 voxels
    # that reaches a street (a cell with nothing above it), found here by flood fill
    lab, _ = ndimage.label(~occ[1])
    open_sky = ~occ.any(axis=0)
    reaching = np.unique(lab[open_sky & (lab > 0)])
    assert np.isin(lab[roofed], reaching).all()


def test_city_blocks_of_one_kind():
    field = city(60, 60, seed=0, shares=(1, 0, 0))
    # open field: a few one-cell trees and nothing roofed, both zones type 1
    assert not overhang_columns(field.occ).any()
    assert 0 < field.occ[0].sum() < 0.05 * field.occ[0].size
    assert {z.type for z in field.division} == {1}
    built = city(60, 60, seed=0, shares=(0, 1, 0))
    assert not overhang_columns(built.occ).any()
    # every building occupies level 1 where it stands and leaves the top level free
    assert np.array_equal(built.occ[0], built.occ[1]) and not built.occ[-1].any()
    assert built.occ[0].mean() > 0.3


def test_city_streets_run_round_every_block():
    env = city(70, 70, seed=3, block=12, street=4)
    period = 16
    street = (np.arange(70) % period) < 4
    assert not env.occ[:, street, :].any() and not env.occ[:, :, street].any()
    assert not env.occ[:, -1, :].any() and not env.occ[:, :, -1].any()


def test_city_refuses_what_cannot_make_a_map():
    with pytest.raises(InputError, match="levels"):
        city(40, 40, levels=3)
    with pytest.raises(InputError, match="shares"):
        city(40, 40, shares=(0, 0, 0))
    with pytest.raises(InputError, match="no room"):
        city(5, 40)


def test_scaled_map_tiles_the_zones_of_a():
    a = load_builtin("A")
    env = scaled_map(140)
    assert env.shape == (140, 140) and validate_map(env) is env
    # west half: A's west zone (cols 0..34) repeated; east half: its east zone
    assert np.array_equal(env.occ[:, :60, :35], a.occ[:, :, :35])
    assert np.array_equal(env.occ[:, 60:120, 35:70], a.occ[:, :, :35])
    assert np.array_equal(env.occ[:, :60, 70:105], a.occ[:, :, 35:])
