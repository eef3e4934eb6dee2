"""A downsampled map keeps its size in metres: its cell is the source cell times the factor.

The defect these tests catch: downsampling kept ``cell_m``, so a 120 x 120 map of 1 m
cells, downsampled by default to 12 x 12, loaded as a 12 m wide map, and every length
in metres (heights in cell units, footprint radii, costs, exported coordinates) was off
by the factor.

The property, checked independently of the loader's code: an already-coarse map,
blown up by repeating each cell into an f x f block of cells f times smaller, loads
back (downsampled by f) as the coarse map itself, with the same cell, so any length in
metres computed on it is the same.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dicpp.geometry.thetastar import theta_star
from dicpp.world import Environment, load, save, save_npz


def _blown_up(occ: np.ndarray, f: int) -> np.ndarray:
    return np.repeat(np.repeat(occ, f, axis=1), f, axis=2)


def _coarse_map() -> Environment:
    """12 x 12 cells of 10 m, two levels, a solid block in the middle (hand-drawn)."""
    occ = np.zeros((2, 12, 12), bool)
    occ[:, 4:8, 4:8] = True
    return Environment(occ, [0.0, 10.0], cell_m=10.0, depot=(0, 0), name="coarse")


def test_default_downsampling_of_a_large_map_scales_the_cell(tmp_path):
    # the case: 120 x 120 cells of 1 m, no downsample key, loaded with defaults
    coarse = _coarse_map()
    fine = Environment(_blown_up(coarse.occ, 10), coarse.heights_m, cell_m=1.0, name="fine")
    save(fine, tmp_path / "fine")
    # a user's map.yaml: no downsample key (save writes `downsample: false` for a map this
    # large, so that it reloads as saved)
    yaml_path = tmp_path / "fine" / "map.yaml"
    lines = yaml_path.read_text().splitlines()
    yaml_path.write_text("\n".join(x for x in lines if not x.startswith("downsample")) + "\n")
    env = load(tmp_path / "fine")
    assert env.shape == (12, 12)
    assert env.cell_m == pytest.approx(10.0)
    # the map is as wide in metres as its images: 120 cells of 1 m
    assert env.shape[1] * env.cell_m == pytest.approx(120.0)
    np.testing.assert_array_equal(env.occ, coarse.occ)


def test_a_path_is_as_long_in_metres_after_downsampling(tmp_path):
    # Theta* around the block, on the coarse map and on its blown-up twin downsampled back
    coarse = _coarse_map()
    fine = Environment(_blown_up(coarse.occ, 5), coarse.heights_m, cell_m=2.0, name="fine")
    save(fine, tmp_path / "fine")
    env = load(tmp_path / "fine", downsample=True, factor=5)
    src, dst = (1, 6, 0), (1, 6, 11)  # level 1, either side of the block
    metres = [float(theta_star(e, src).g[dst]) * e.cell_m for e in (coarse, env)]
    assert metres[1] == pytest.approx(metres[0], rel=1e-12)
    # by hand, in cell units: the block spans y in [4, 8], so the short way from
    # (0.5, 6.5) to (11.5, 6.5) passes its corners (4, 8) and (8, 8); no path beats that
    # taut string, and the detour through the cell centres (3.5, 8.5) and (8.5, 8.5) is
    # free; in metres, cells of 10 m
    taut = (2 * math.hypot(3.5, 1.5) + 4) * 10.0
    detour = (2 * math.hypot(3.0, 2.0) + 5) * 10.0
    assert taut <= metres[0] <= detour + 1e-9


@settings(max_examples=25, deadline=None)
@given(
    f=st.integers(2, 4),
    rows=st.integers(2, 6),
    cols=st.integers(2, 6),
    cell=st.sampled_from([0.5, 1.0, 2.0, 3.0]),
    seed=st.integers(0, 2**16),
    npz=st.booleans(),
)
def test_blown_up_coarse_map_loads_back_as_itself(tmp_path_factory, f, rows, cols, cell, seed,
                                                  npz):
    rng = np.random.default_rng(seed)
    occ = rng.random((2, rows, cols)) < 0.3
    occ[1] |= occ[0]  # obstacles stand on the ground
    occ[:, 0, 0] = False  # the depot
    coarse = Environment(occ, [0.0, 2.0], cell_m=cell, depot=(0, 0), name="m")
    fine = Environment(_blown_up(occ, f), [0.0, 2.0], cell_m=cell / f, depot=(0, 0), name="m")
    where = tmp_path_factory.mktemp("m")
    path = where / "m.npz" if npz else where / "m"
    (save_npz if npz else save)(fine, path)
    env = load(path, downsample=True, factor=f, validate=False)
    np.testing.assert_array_equal(env.occ, coarse.occ)
    assert env.cell_m == pytest.approx(cell, rel=1e-12)
    assert env.heights_m == pytest.approx(coarse.heights_m)
    # lengths in cell units scale with 1/cell: a level's height in metres is kept
    assert env.shape[0] * env.cell_m == pytest.approx(fine.shape[0] * fine.cell_m)
