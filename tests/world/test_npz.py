"""The .npz format: round trips, refused files, downsampling on request (dicpp.world.npz)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from dicpp.errors import DepotError, MapFormatError, UnreachableCellError
from dicpp.world import Environment, downsample, environment_equal, load, save_npz
from tests.world.world_cases import big_occ, one_line, round_trip_cases, walled_yard


# ----------------------------------------------------------------------------- round trips
@pytest.mark.parametrize("case", range(6))
def test_npz_round_trip(tmp_path, case):
    env = round_trip_cases()[case]
    save_npz(env, tmp_path / "m.npz")
    assert environment_equal(load(tmp_path / "m.npz", validate=False), env)
    assert sorted(os.listdir(tmp_path)) == ["m.npz"]


# ----------------------------------------------------------------------------- npz errors
def test_npz_missing_array_and_garbage(tmp_path):
    np.savez(tmp_path / "a.npz", occ=np.zeros((2, 2, 2), bool), heights_m=np.array([0.0, 2.0]))
    with pytest.raises(MapFormatError) as e:
        load(tmp_path / "a.npz")
    assert one_line(e) == f"{tmp_path / 'a.npz'}: missing array 'cell_m'"
    (tmp_path / "b.npz").write_text("not a zip")
    with pytest.raises(MapFormatError) as e:
        load(tmp_path / "b.npz")
    assert one_line(e).startswith(f"{tmp_path / 'b.npz'}: cannot read the npz file")
    with pytest.raises(MapFormatError) as e:
        load(tmp_path / "none.npz")
    assert one_line(e) == f"{tmp_path / 'none.npz'}: no such file"


def test_npz_errors_prefixed_and_validated(tmp_path):
    occ = walled_yard([0, 1, 2])
    env = Environment(occ, [0, 2, 4], name="yard")
    save_npz(env, tmp_path / "y.npz")
    with pytest.raises(UnreachableCellError) as e:
        load(tmp_path / "y.npz")
    assert one_line(e).startswith(f"{tmp_path / 'y.npz'}: 12 free voxels")
    filled = load(tmp_path / "y.npz", unreachable="obstacle")
    assert filled.occ[:, 2:4, 2:4].all()
    arrays = dict(np.load(tmp_path / "y.npz"))
    arrays["depot"] = np.array([9, 9])
    np.savez(tmp_path / "d.npz", **arrays)
    with pytest.raises(DepotError) as e:
        load(tmp_path / "d.npz")
    assert one_line(e) == f"{tmp_path / 'd.npz'}: depot: (9, 9) is outside the 6x6 map"


def test_npz_downsampled_only_when_asked(tmp_path):
    occ = big_occ()
    env = Environment(occ, [0, 2, 4], depot=(24, 9))
    save_npz(env, tmp_path / "b.npz")
    assert load(tmp_path / "b.npz", max_size=3).shape == (25, 32)
    small = load(tmp_path / "b.npz", downsample=True, rule="any")
    assert np.array_equal(small.occ, downsample(occ, 10, "any")) and small.depot == (2, 0)
