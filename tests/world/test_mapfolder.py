"""Map folders: load (levels, depot, downsampling) and save (dicpp.world.mapfolder)."""

from __future__ import annotations

import os

import numpy as np
import pytest
import yaml
from PIL import Image

from dicpp.errors import (
    DepotError,
    HeightsError,
    LevelShapeError,
    MapFormatError,
    UncoverableCellError,
    UnreachableCellError,
)
from dicpp.world import downsample, environment_equal, load, save
from tests.world.world_cases import (
    big_occ,
    ell_mask,
    free,
    one_line,
    opened,
    rect,
    round_trip_cases,
    walled_yard,
)


# ----------------------------------------------------------------------------- basic load
def test_load_folder_fields(make_map):
    occ = free(3, 4, 6)
    occ[:2, 2, 3] = True  # a low building, open field
    folder = make_map(occ, heights_m=[0, 2.5, 5], cell_m=2.5, depot=[3, 5], folder="village")
    env = load(folder)
    assert np.array_equal(env.occ, occ)
    assert env.heights_m.tolist() == [0.0, 2.5, 5.0]
    assert env.cell_m == 2.5 and env.z.tolist() == [0.0, 1.0, 2.0]
    assert env.depot == (3, 5)
    assert env.name == "village"  # default: folder name
    assert env.division is None
    assert environment_equal(load(folder / "map.yaml"), env)


def test_row_zero_is_top_row_of_image(make_map):
    top_right = np.full((3, 4), 255, np.uint8)
    top_right[0, 3] = 0  # numpy row 0 is the first (top) row Pillow writes
    folder = make_map(free(2, 3, 4), images={"h0.png": top_right, "h1.png": top_right})
    assert opened(folder / "h0.png").getpixel((3, 0)) == 0  # (x, y) from the top-left
    env = load(folder)
    assert env.occ[:, 0, 3].all() and env.occ.sum() == 2


def test_name_from_yaml(make_map):
    assert load(make_map(free(), name="Campus")).name == "Campus"


# ----------------------------------------------------------------------------- levels and heights
def test_mismatched_level_shape(make_map):
    occ = free(4, 4, 5)
    folder = make_map(occ, images={"h3.png": np.full((4, 6), 255, np.uint8)})
    with pytest.raises(LevelShapeError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'h3.png'}: ")
    assert "6x4 pixels" in msg and "h0.png is 5x4" in msg


def test_missing_level_image(make_map):
    folder = make_map(free(4), images={"h2.png": None})
    with pytest.raises(MapFormatError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'h2.png'}: missing level image")
    assert "4 levels" in msg


def test_more_images_than_heights(make_map):
    folder = make_map(free(4), heights_m=[0, 2, 4])
    with pytest.raises(MapFormatError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'h3.png'}: extra level image")
    assert "3 levels" in msg


def test_fewer_images_than_heights(make_map):
    folder = make_map(free(3), heights_m=[0, 2, 4, 6, 8])
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e).startswith(f"{folder / 'h3.png'}: missing level image")


def test_heights_not_strictly_increasing(make_map):
    folder = make_map(free(4), heights_m=[0, 2, 2, 6])
    with pytest.raises(HeightsError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'map.yaml'}: heights_m: not strictly increasing at index 2")
    assert "(2 m then 2 m)" in msg


def test_heights_decreasing(make_map):
    folder = make_map(free(3), heights_m=[0, 4, 3])
    with pytest.raises(HeightsError) as e:
        load(folder)
    assert "index 2 (4 m then 3 m)" in one_line(e)


def test_heights_not_starting_at_zero(make_map):
    folder = make_map(free(3), heights_m=[1, 2, 4])
    with pytest.raises(HeightsError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'map.yaml'}: heights_m: must start at 0 (the ground), got 1"


def test_single_level_refused(make_map):
    folder = make_map(free(1), heights_m=[0])
    with pytest.raises(HeightsError) as e:
        load(folder)
    assert one_line(e).startswith(f"{folder / 'map.yaml'}: heights_m: need the ground and")


# ----------------------------------------------------------------------------- depot
@pytest.mark.parametrize("depot", [[4, 0], [0, 5], [-1, 2]])
def test_depot_outside(make_map, depot):
    folder = make_map(free(3, 4, 5), depot=depot)
    with pytest.raises(DepotError) as e:
        load(folder)
    assert one_line(e) == (
        f"{folder / 'map.yaml'}: depot: ({depot[0]}, {depot[1]}) is outside the 4x5 map"
    )


def test_depot_on_obstacle(make_map):
    occ = free(3, 4, 5)
    occ[:, 2, 3] = True
    folder = make_map(occ, depot=[2, 3])
    with pytest.raises(DepotError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'map.yaml'}: depot: (2, 3) is on an obstacle at the ground"


# ----------------------------------------------------------------------------- reachability
def test_closed_yard_unreachable(make_map):
    folder = make_map(walled_yard([0, 1, 2]))
    with pytest.raises(UnreachableCellError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'map.yaml'}: 12 free voxels cannot be reached")
    assert "level 0 row 2 col 2" in msg
    assert "unreachable: obstacle" in msg


def test_closed_yard_as_obstacle_option(make_map):
    occ = walled_yard([0, 1, 2])
    expected = occ.copy()
    expected[:, 2:4, 2:4] = True
    env = load(make_map(occ, unreachable="obstacle"))
    assert np.array_equal(env.occ, expected)
    env2 = load(make_map(occ), unreachable="obstacle")
    assert np.array_equal(env2.occ, expected)
    with pytest.raises(UnreachableCellError):  # the argument overrides the file
        load(make_map(occ, unreachable="obstacle"), unreachable="error")


def test_yard_open_to_sky_is_reachable(make_map):
    occ = walled_yard([0, 1])
    env = load(make_map(occ))
    assert np.array_equal(env.occ, occ)


def test_no_validation_skips_geometry_checks(make_map):
    occ = walled_yard([0, 1, 2])
    env = load(make_map(occ), validate=False)
    assert np.array_equal(env.occ, occ)


def test_free_ground_under_level_one_obstacle(make_map):
    occ = free(3, 4, 5)
    occ[1, 2, 3] = True  # floats at level 1 over free ground: no viewpoint straight above
    folder = make_map(occ)
    with pytest.raises(UncoverableCellError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'map.yaml'}: free ground cell (2, 3) ")
    assert "(1 such cells)" in msg


# ----------------------------------------------------------------------------- downsampling on load
def test_load_downsamples_auto_above_max_size(make_map):
    occ = big_occ()
    folder = make_map(occ, depot=[24, 9])
    env = load(folder, max_size=20)
    assert env.shape == (3, 4)
    assert np.array_equal(env.occ, downsample(occ, 10, "majority"))
    assert env.depot == (2, 0)
    assert not env.occ[:, 0, 1].any()  # the thin wall is gone
    assert env.occ[:2, 2, 2].all() and not env.occ[:, 1, 2].any()
    env_any = load(folder, max_size=20, rule="any")
    assert np.array_equal(env_any.occ, downsample(occ, 10, "any"))
    assert env_any.occ[:, 0, 1].all()
    # at or under the threshold nothing changes
    assert load(folder, max_size=32).shape == (25, 32)
    assert load(folder).shape == (25, 32)  # default threshold 100


def test_load_downsample_settings_from_yaml_and_overrides(make_map):
    occ = big_occ()
    folder = make_map(occ, depot=[13, 31], downsample={"rule": "any", "factor": 5, "max_size": 30})
    env = load(folder)
    assert np.array_equal(env.occ, downsample(occ, 5, "any"))
    assert env.depot == (2, 6)
    assert load(folder, downsample=False).shape == (25, 32)
    assert load(folder, factor=10).shape == (3, 4)
    assert np.array_equal(load(folder, rule="majority").occ, downsample(occ, 5, "majority"))
    never = make_map(occ, downsample=False)
    assert load(never, max_size=3).shape == (25, 32)
    assert load(never, downsample=True).shape == (3, 4)


def test_default_threshold_is_100(make_map):
    assert load(make_map(np.zeros((2, 100, 40), bool))).shape == (100, 40)
    env = load(make_map(np.zeros((2, 101, 40), bool), depot=[100, 39]))
    assert env.shape == (11, 4) and env.depot == (10, 3)


def test_downsampled_depot_on_obstacle(make_map):
    occ = np.zeros((2, 20, 20), bool)
    occ[:, 0:10, 0:10] = True
    occ[:, 0, 0] = False  # the depot cell itself is free, its block is not
    folder = make_map(occ)
    with pytest.raises(DepotError) as e:
        load(folder, max_size=10)
    assert one_line(e) == (
        f"{folder / 'map.yaml'}: depot: (0, 0) falls in block (0, 0) of the map downsampled "
        "by 10 (majority rule), which is an obstacle; move the depot or change `downsample`"
    )


def test_downsampled_depot_outside_names_file_coordinates(make_map):
    folder = make_map(np.zeros((2, 20, 20), bool), depot=[20, 3])
    with pytest.raises(DepotError) as e:
        load(folder, max_size=10)
    assert one_line(e) == f"{folder / 'map.yaml'}: depot: (20, 3) is outside the 20x20 map"


def test_downsample_zones(make_map):
    occ = np.zeros((3, 20, 30), bool)
    occ[2, 0:10, 20:30] = True  # a roof filling block (0, 2) at level 2 ...
    occ[:, 2, 22] = True  # ... on one support, which the majority vote drops
    zones = [rect("west", 1, [0, 20], [0, 14]), rect("east", 2, [0, 20], [14, 30])]
    env = load(make_map(occ, zones=zones), max_size=10)
    assert env.shape == (2, 3)
    # column block 1 holds 4 west and 6 east columns -> east
    assert env.division.zone("west").mask.tolist() == [[True, False, False]] * 2
    assert env.occ[2, 0, 2] and env.occ.sum() == 1


def test_downsampling_can_empty_a_zone(make_map):
    occ = np.zeros((2, 20, 20), bool)
    zones = [rect("thin", 1, [0, 20], [0, 2]), rect("rest", 1, [0, 20], [2, 20])]
    folder = make_map(occ, zones=zones)
    with pytest.raises(MapFormatError) as e:
        load(folder, max_size=10)
    assert one_line(e) == (
        f"{folder / 'map.yaml'}: zones: zone 'thin' has no cells after downsampling"
    )


def test_depot_on_an_obstacle_only_after_downsampling_names_file_coordinates(make_map):
    occ = np.zeros((2, 30, 30), bool)
    occ[:, :10, :10] = True
    occ[:, 5, 5] = False  # the depot's own cell is free, its 10x10 block is not
    folder = make_map(occ, depot=[5, 5])
    with pytest.raises(DepotError) as err:
        load(folder, max_size=20)
    msg = str(err.value)
    assert msg.startswith(f"{folder / 'map.yaml'}: depot: (5, 5) falls in block (0, 0)")
    assert "downsampled by 10 (majority rule)" in msg


def test_load_bad_arguments(make_map):
    folder = make_map(free())
    with pytest.raises(ValueError, match="downsample"):
        load(folder, downsample="yes")
    with pytest.raises(ValueError, match="unreachable"):
        load(folder, unreachable="skip")


# ----------------------------------------------------------------------------- saving
@pytest.mark.parametrize("case", range(6))
def test_folder_round_trip(tmp_path, case):
    env = round_trip_cases()[case]
    save(env, tmp_path / "m")
    back = load(tmp_path / "m", validate=False)
    assert environment_equal(back, env)
    assert sorted(os.listdir(tmp_path)) == ["m"]  # no temporary folders left


def test_saved_files_format(tmp_path):
    env = round_trip_cases()[2]
    save(env, tmp_path / "m")
    h2 = opened(tmp_path / "m" / "h2.png")
    assert h2.mode == "L"
    arr = np.asarray(h2)
    assert set(np.unique(arr).tolist()) == {0, 255}
    assert np.array_equal(arr == 0, env.occ[2])
    meta = yaml.safe_load((tmp_path / "m" / "map.yaml").read_text())
    assert meta["zones"] == [rect("left", 1, [0, 4], [0, 3]), rect("right", 2, [0, 4], [3, 6])]
    assert meta["depot"] == [3, 0] and meta["heights_m"] == [0, 2, 4] and meta["cell_m"] == 2
    env4 = round_trip_cases()[3]
    save(env4, tmp_path / "n")
    meta = yaml.safe_load((tmp_path / "n" / "map.yaml").read_text())
    assert meta["zones"] == "zones.png"
    assert meta["types"] == {0: 1, 1: 2} and meta["names"] == {0: "1", 1: "yes"}
    assert np.array_equal(np.asarray(opened(tmp_path / "n" / "zones.png")), ~ell_mask())


def test_save_replaces_existing_map(tmp_path):
    big, small = round_trip_cases()[4], round_trip_cases()[2]
    save(big, tmp_path / "m")
    assert {"h5.png", "zones.png"} <= set(os.listdir(tmp_path / "m"))
    save(small, tmp_path / "m")  # h3..h5 and zones.png of the old map must not linger
    assert sorted(os.listdir(tmp_path / "m")) == ["h0.png", "h1.png", "h2.png", "map.yaml"]
    assert environment_equal(load(tmp_path / "m"), small)
    assert sorted(os.listdir(tmp_path)) == ["m"]


def test_failed_save_leaves_old_map(tmp_path, monkeypatch):
    old, new = round_trip_cases()[2], round_trip_cases()[4]
    save(old, tmp_path / "m")
    calls = []
    real = Image.Image.save

    def failing(self, fp, *a, **k):
        calls.append(fp)
        if len(calls) == 3:
            raise OSError("disk full")
        return real(self, fp, *a, **k)

    monkeypatch.setattr(Image.Image, "save", failing)
    with pytest.raises(OSError, match="disk full"):
        save(new, tmp_path / "m")
    monkeypatch.undo()
    assert environment_equal(load(tmp_path / "m"), old)
    assert sorted(os.listdir(tmp_path)) == ["m"]
    with monkeypatch.context() as mp:
        mp.setattr(Image.Image, "save", failing)
        calls.clear()
        with pytest.raises(OSError):
            save(new, tmp_path / "fresh")
    assert sorted(os.listdir(tmp_path)) == ["m"]  # no half-written map


def test_failed_swap_restores_old_map(tmp_path, monkeypatch):
    old, new = round_trip_cases()[2], round_trip_cases()[4]
    save(old, tmp_path / "m")
    real = os.replace

    def failing(src, dst):
        if str(src).endswith(".tmp") and str(dst) == str(tmp_path / "m"):
            raise OSError("rename failed")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", failing)
    with pytest.raises(OSError, match="rename failed"):
        save(new, tmp_path / "m")
    monkeypatch.undo()
    assert environment_equal(load(tmp_path / "m"), old)
    assert sorted(os.listdir(tmp_path)) == ["m"]


def test_save_refuses_folder_with_other_files(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "notes.txt").write_text("keep me")
    with pytest.raises(MapFormatError) as e:
        save(round_trip_cases()[0], tmp_path / "m")
    assert one_line(e).startswith(f"{tmp_path / 'm'}: holds 'notes.txt'")
    assert (tmp_path / "m" / "notes.txt").read_text() == "keep me"
    (tmp_path / "f").write_text("x")
    with pytest.raises(MapFormatError, match="not a folder"):
        save(round_trip_cases()[0], tmp_path / "f")
