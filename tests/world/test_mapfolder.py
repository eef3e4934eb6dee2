"""Map folders, .npz files, block downsampling and save/load round trips (dicpp.world.mapfolder)."""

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
    ZoneCoverageError,
    ZoneOverlapError,
    ZoneTypeError,
)
from dicpp.world import (
    Division,
    Environment,
    Zone,
    downsample,
    downsample_labels,
    environment_equal,
    load,
    read_label_image,
    read_level_image,
    save,
    save_npz,
)


def one_line(err: pytest.ExceptionInfo) -> str:
    msg = str(err.value)
    assert "\n" not in msg, msg
    return msg


def opened(path) -> Image.Image:
    """The image at ``path``, read fully and closed."""
    with Image.open(path) as im:
        im.load()
        return im.copy()


def mode_of(path) -> str:
    with Image.open(path) as im:
        return im.mode


def free(k=3, r=4, c=5):
    return np.zeros((k, r, c), bool)


# ----------------------------------------------------------------------------- images
LEVEL = np.array([[0, 60, 127, 128, 200, 255]], np.uint8)
EXPECTED = [[True, True, True, False, False, False]]


def test_grey_threshold_at_128(tmp_path):
    Image.fromarray(LEVEL).save(tmp_path / "g.png")
    assert mode_of(tmp_path / "g.png") == "L"
    assert read_level_image(tmp_path / "g.png").tolist() == EXPECTED


@pytest.mark.parametrize("mode", ["RGB", "RGBA", "LA"])
def test_colour_and_alpha_images_use_luminance(tmp_path, mode):
    grey = np.repeat(LEVEL[..., None], 3, axis=2)
    if mode == "LA":
        arr = np.stack([LEVEL, np.zeros_like(LEVEL)], axis=2)  # fully transparent: alpha ignored
    elif mode == "RGBA":
        arr = np.concatenate([grey, np.zeros_like(LEVEL)[..., None]], axis=2)
    else:
        arr = grey
    Image.fromarray(arr, mode=mode).save(tmp_path / "c.png")
    assert mode_of(tmp_path / "c.png") == mode
    assert read_level_image(tmp_path / "c.png").tolist() == EXPECTED


def test_rgb_luma_not_channel_mean(tmp_path):
    # Pure green (0, 255, 0) has luma 150 -> free; pure blue (0, 0, 255) has 29 -> obstacle;
    # red (255, 0, 0) 76 -> obstacle; a channel mean would call all three obstacles (85).
    arr = np.array([[[0, 255, 0], [0, 0, 255], [255, 0, 0]]], np.uint8)
    Image.fromarray(arr, mode="RGB").save(tmp_path / "c.png")
    assert read_level_image(tmp_path / "c.png").tolist() == [[False, True, True]]


def test_palette_image_uses_palette_colour_not_index(tmp_path):
    # index 0 is white and index 1 is black: obstacles follow the colour.
    im = Image.new("P", (4, 1))
    im.putpalette([255, 255, 255, 0, 0, 0, 127, 127, 127, 128, 128, 128])
    im.putdata([0, 1, 2, 3])
    im.save(tmp_path / "p.png")
    assert mode_of(tmp_path / "p.png") == "P"
    assert read_level_image(tmp_path / "p.png").tolist() == [[False, True, True, False]]


def test_one_bit_image(tmp_path):
    Image.fromarray(np.array([[True, False]])).convert("1").save(tmp_path / "b.png")
    assert mode_of(tmp_path / "b.png") == "1"
    assert read_level_image(tmp_path / "b.png").tolist() == [[False, True]]


def test_sixteen_bit_image_refused(tmp_path):
    Image.fromarray(np.array([[0, 40000]], np.uint16)).save(tmp_path / "h0.png")
    assert mode_of(tmp_path / "h0.png").startswith("I")
    with pytest.raises(MapFormatError) as e:
        read_level_image(tmp_path / "h0.png")
    assert one_line(e).startswith(str(tmp_path / "h0.png"))
    assert "unsupported image mode" in str(e.value)


def test_not_an_image(tmp_path):
    (tmp_path / "h0.png").write_text("hello")
    with pytest.raises(MapFormatError) as e:
        read_level_image(tmp_path / "h0.png")
    assert one_line(e).startswith(f"{tmp_path / 'h0.png'}: cannot read the level image")


def test_folder_with_rgb_and_palette_levels(make_map):
    occ = free(2, 3, 3)
    occ[:, 1, 1] = True
    rgb = np.full((3, 3, 3), 255, np.uint8)
    rgb[1, 1] = (127, 127, 127)
    pal = Image.new("P", (3, 3))
    pal.putpalette([200, 200, 200, 10, 10, 10])
    pal.putdata([0, 0, 0, 0, 1, 0, 0, 0, 0])
    folder = make_map(occ, images={"h0.png": rgb, "h1.png": pal})
    env = load(folder)
    assert np.array_equal(env.occ, occ)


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


# ----------------------------------------------------------------------------- yaml errors
def test_malformed_yaml(make_map):
    folder = make_map(free())
    (folder / "map.yaml").write_text("heights_m: [0, 2, 4\ncell_m: 2\n")
    with pytest.raises(MapFormatError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'map.yaml'}: invalid YAML at line")


def test_yaml_not_a_mapping(make_map):
    folder = make_map(free())
    (folder / "map.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e).startswith(f"{folder / 'map.yaml'}: expected a mapping")


def test_missing_map_yaml(make_map):
    folder = make_map(free())
    (folder / "map.yaml").unlink()
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'map.yaml'}: map.yaml not found (a map folder needs one)"


@pytest.mark.parametrize("field", ["heights_m", "cell_m", "depot"])
def test_missing_field(make_map, field):
    folder = make_map(free(), **{field: None})
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'map.yaml'}: missing field {field!r}"


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [
        ("cell_m", "two", "cell_m: expected a number of metres, got 'two'"),
        ("cell_m", True, "cell_m: expected a number of metres, got True"),
        ("cell_m", -1, "cell_m: must be a positive number of metres, got -1"),
        ("heights_m", "0, 2, 4", "heights_m: expected a list of heights in metres"),
        ("heights_m", [0, "two", 4], "heights_m[1]: expected a number, got 'two'"),
        ("depot", [0.5, 0], "depot: expected [row, col] as two integers, got [0.5, 0]"),
        ("depot", [0, 0, 0], "depot: expected [row, col] as two integers, got [0, 0, 0]"),
        ("depot", "corner", "depot: expected [row, col] as two integers, got 'corner'"),
        ("unreachable", "ignore", "unreachable: must be error or obstacle, got 'ignore'"),
        ("downsample", {"rule": "mean"}, "downsample.rule: must be majority or any, got 'mean'"),
        ("downsample", {"factor": 0}, "downsample.factor: expected an integer >= 1, got 0"),
        ("downsample", {"size": 3}, "downsample: unknown field 'size'"),
        ("heigths_m", [0, 2, 4], "unknown field 'heigths_m'"),
        ("zones", 7, "zones: expected a list of rectangles or a label image file name, got 7"),
    ],
)
def test_wrong_type(make_map, field, value, needle):
    folder = make_map(free(), **{field: value})
    with pytest.raises(MapFormatError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'map.yaml'}: ")
    assert needle in msg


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


# ----------------------------------------------------------------------------- zones (rectangles)
def rect(name, t, rows, cols):
    return {"name": name, "type": t, "rows": rows, "cols": cols}


def shed_occ():
    """4x6 map; a roof at level 2 over free ground in the right half, on one support."""
    occ = free(3, 4, 6)
    occ[2, 1:3, 4:6] = True
    occ[:, 1, 5] = True  # support
    return occ


def test_rect_zones_loaded(make_map):
    zones = [rect("left", 1, [0, 4], [0, 3]), rect("right", 2, [0, 4], [3, 6])]
    env = load(make_map(shed_occ(), zones=zones))
    assert [(z.name, z.type) for z in env.division] == [("left", 1), ("right", 2)]
    left = np.zeros((4, 6), bool)
    left[:, :3] = True
    assert np.array_equal(env.division.zone("left").mask, left)
    assert np.array_equal(env.division.zone("right").mask, ~left)


def test_zones_overlapping(make_map):
    zones = [rect("left", 1, [0, 4], [0, 4]), rect("right", 2, [0, 4], [3, 6])]
    folder = make_map(shed_occ(), zones=zones)
    with pytest.raises(ZoneOverlapError) as e:
        load(folder)
    assert one_line(e) == (
        f"{folder / 'map.yaml'}: zones: 'left' and 'right' overlap at cell (0, 3) (4 shared cells)"
    )


def test_zones_not_covering(make_map):
    zones = [rect("left", 1, [0, 4], [0, 3]), rect("right", 2, [0, 3], [3, 6])]
    folder = make_map(shed_occ(), zones=zones)
    with pytest.raises(ZoneCoverageError) as e:
        load(folder)
    assert one_line(e) == (
        f"{folder / 'map.yaml'}: zones: cell (3, 3) belongs to no zone (3 cells uncovered); "
        "the zones must cover the whole map"
    )


@pytest.mark.parametrize(
    ("zone", "needle"),
    [
        (rect("a", 3, [0, 4], [0, 6]), "zones[0].type: zone type must be 1 or 2, got 3"),
        (rect("a", 1, [0, 5], [0, 6]), "zones[0].rows: [0, 5] is not a non-empty half-open"),
        (rect("a", 1, [0, 4], [3, 3]), "zones[0].cols: [3, 3] is not a non-empty half-open"),
        (rect("a", 1, [0, 4], 6), "zones[0].cols: expected [start, stop] as two integers"),
        ({"name": "a", "type": 1, "rows": [0, 4]}, "zones[0]: missing field 'cols'"),
        ({**rect("a", 1, [0, 4], [0, 6]), "kind": 1}, "zones[0]: unknown field 'kind'"),
    ],
)
def test_bad_rectangle(make_map, zone, needle):
    folder = make_map(free(3, 4, 6), zones=[zone])
    with pytest.raises(MapFormatError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'map.yaml'}: ") and needle in msg


def test_types_only_with_label_image(make_map):
    zones = [rect("a", 1, [0, 4], [0, 6])]
    folder = make_map(free(3, 4, 6), zones=zones, types={0: 1})
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'map.yaml'}: types: only allowed with a zones label image"


def test_not_a_map(tmp_path):
    with pytest.raises(MapFormatError) as e:
        load(tmp_path / "nowhere")
    assert one_line(e).startswith(f"{tmp_path / 'nowhere'}: not a map folder")


def test_duplicate_zone_names(make_map):
    zones = [rect("a", 1, [0, 4], [0, 3]), rect("a", 1, [0, 4], [3, 6])]
    folder = make_map(free(3, 4, 6), zones=zones)
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'map.yaml'}: zones: duplicate zone name 'a'"


def test_declared_type_1_contradicted_by_roof(make_map):
    zones = [rect("left", 1, [0, 4], [0, 3]), rect("right", 1, [0, 4], [3, 6])]
    folder = make_map(shed_occ(), zones=zones)
    with pytest.raises(ZoneTypeError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'map.yaml'}: zones: zone 'right' is declared type 1")
    # first roof column in row-major order: (1, 4), roof at level 2 over free level 1
    assert "column (1, 4) has an obstacle at level 2 over a free level 1" in msg
    assert "(3 such columns)" in msg


def test_declared_type_2_without_roof(make_map):
    zones = [rect("left", 2, [0, 4], [0, 3]), rect("right", 2, [0, 4], [3, 6])]
    folder = make_map(shed_occ(), zones=zones)
    with pytest.raises(ZoneTypeError) as e:
        load(folder)
    msg = one_line(e)
    assert msg.startswith(f"{folder / 'map.yaml'}: zones: zone 'left' is declared type 2")
    assert "declare it type 1" in msg


# ----------------------------------------------------------------------------- zones (label image)
def test_label_image_zones_grey(make_map):
    lab = np.full((4, 6), 7, np.uint8)
    lab[:, 3:] = 3
    lab[0, 3] = 7  # not a rectangle
    folder = make_map(
        shed_occ(),
        zones="zones.png",
        types={3: 2, 7: 1},
        names={7: "field"},
        images={"zones.png": lab},
    )
    env = load(folder)
    # zones ordered by label value; a missing name defaults to zone<label>
    assert [(z.name, z.type) for z in env.division] == [("zone3", 2), ("field", 1)]
    assert np.array_equal(env.division.zone("field").mask, lab == 7)


def test_label_image_palette_uses_index(make_map):
    im = Image.new("P", (6, 4))
    im.putpalette([255, 0, 0, 0, 0, 255])  # index 0 red, index 1 blue
    im.putdata([0, 0, 0, 1, 1, 1] * 4)
    folder = make_map(shed_occ(), zones="zones.png", types={0: 1, 1: 2}, images={"zones.png": im})
    env = load(folder)
    assert [z.name for z in env.division] == ["zone0", "zone1"]
    assert env.division.zone("zone1").mask[:, 3:].all()
    assert not env.division.zone("zone1").mask[:, :3].any()
    assert read_label_image(folder / "zones.png").max() == 1


def test_label_missing_from_types(make_map):
    lab = np.zeros((4, 6), np.uint8)
    lab[2:, 3:] = 9
    folder = make_map(free(3, 4, 6), zones="zones.png", types={0: 1}, images={"zones.png": lab})
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e) == (
        f"{folder / 'map.yaml'}: types: label 9 of zones.png (e.g. at pixel (2, 3)) has no "
        "zone type; add it to types"
    )


def test_label_in_types_absent_from_image(make_map):
    lab = np.zeros((4, 6), np.uint8)
    folder = make_map(
        free(3, 4, 6), zones="zones.png", types={0: 1, 5: 2}, images={"zones.png": lab}
    )
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'map.yaml'}: types: label 5 does not occur in zones.png"


def test_label_image_wrong_shape_and_missing(make_map):
    folder = make_map(
        free(3, 4, 6),
        zones="zones.png",
        types={0: 1},
        images={"zones.png": np.zeros((5, 6), np.uint8)},
    )
    with pytest.raises(LevelShapeError) as e:
        load(folder)
    assert one_line(e).startswith(f"{folder / 'zones.png'}: label image is 6x5 pixels")
    folder = make_map(free(3, 4, 6), zones="zz.png", types={0: 1})
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'zz.png'}: zone label image not found"


def test_label_image_needs_types(make_map):
    folder = make_map(
        free(3, 4, 6), zones="zones.png", images={"zones.png": np.zeros((4, 6), np.uint8)}
    )
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e) == f"{folder / 'map.yaml'}: missing field 'types'"


def test_label_image_rgb_refused(make_map):
    folder = make_map(
        free(3, 4, 6),
        zones="zones.png",
        types={0: 1},
        images={"zones.png": np.zeros((4, 6, 3), np.uint8)},
    )
    with pytest.raises(MapFormatError) as e:
        load(folder)
    assert one_line(e).startswith(f"{folder / 'zones.png'}: unsupported image mode 'RGB'")


# ----------------------------------------------------------------------------- reachability
def walled_yard(levels_walled):
    """6x6 map, 3 levels; a 4x4 ring of wall around a 2x2 yard, on the given levels."""
    occ = free(3, 6, 6)
    for k in levels_walled:
        occ[k, 1:5, 1:5] = True
        occ[k, 2:4, 2:4] = False  # a 2x2 yard inside the ring
    return occ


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


# ----------------------------------------------------------------------------- downsampling
def ref_downsample(occ, f, rule):
    r, c = occ.shape[-2:]
    out = np.zeros(occ.shape[:-2] + (-(-r // f), -(-c // f)), bool)
    for idx in np.ndindex(out.shape):
        *k, bi, bj = idx
        block = occ[tuple(k) + (slice(bi * f, bi * f + f), slice(bj * f, bj * f + f))]
        n_obst = int(block.sum())
        out[idx] = n_obst > 0 if rule == "any" else n_obst > block.size - n_obst
    return out


def test_thin_wall_erased_by_majority_kept_by_any():
    a = np.zeros((10, 20), bool)
    a[:, 4] = True  # a 1-cell wall across the first block
    a[3, 10:20] = True  # and a horizontal one across the second
    assert downsample(a, 10, "majority").tolist() == [[False, False]]
    assert downsample(a, 10, "any").tolist() == [[True, True]]


def test_majority_tie_is_free_and_more_is_obstacle():
    a = np.zeros((2, 2), bool)
    a[0] = True  # 2 of 4
    assert not downsample(a, 2, "majority")[0, 0]
    a[1, 0] = True  # 3 of 4
    assert downsample(a, 2, "majority")[0, 0]


def test_ragged_edges_vote_over_their_cells():
    a = np.zeros((12, 13), bool)
    # bottom-right block is 2x3 = 6 cells: 4 obstacles -> majority obstacle
    a[10:12, 10:12] = True
    # bottom-left block is 2x10 = 20 cells: 11 obstacles -> obstacle (would be free over 100)
    a[10, 0:10] = True
    a[11, 0] = True
    # top-right block is 10x3 = 30 cells: 15 obstacles -> tie -> free
    a[0:5, 10:13] = True
    m = downsample(a, 10, "majority")
    assert m.shape == (2, 2)
    assert m.tolist() == [[False, False], [True, True]]
    assert downsample(a, 10, "any").tolist() == [[False, True], [True, True]]


@pytest.mark.parametrize("rule", ["majority", "any"])
@pytest.mark.parametrize("shape", [(7, 9), (3, 10, 10), (2, 23, 31), (1, 1)])
def test_downsample_matches_brute_force(rule, shape):
    rng = np.random.default_rng(sum(shape))
    for f in (1, 2, 3, 10):
        occ = rng.random(shape) < rng.uniform(0.1, 0.9)
        assert np.array_equal(downsample(occ, f, rule), ref_downsample(occ, f, rule))


def test_downsample_labels_mode_ties_to_smallest():
    lab = np.array([[5, 5, 2, 2, 9], [2, 5, 2, 9, 9], [1, 1, 3, 3, 3]])
    # blocks 2x2: {5,5,2,5}->5, {2,2,2,9}->2, {9,9}->9, {1,1}->1, {3,3}->3, {3}->3
    assert downsample_labels(lab, 2).tolist() == [[5, 2, 9], [1, 3, 3]]
    tie = np.array([[4, 1], [1, 4]])
    assert downsample_labels(tie, 2).tolist() == [[1]]


def test_downsample_labels_brute_force():
    rng = np.random.default_rng(3)
    lab = rng.integers(0, 4, size=(13, 17))
    f = 4
    out = downsample_labels(lab, f)
    for bi in range(out.shape[0]):
        for bj in range(out.shape[1]):
            block = lab[bi * f : bi * f + f, bj * f : bj * f + f].ravel()
            counts = np.bincount(block, minlength=4)
            assert out[bi, bj] == int(np.argmax(counts))


def test_downsample_bad_arguments():
    with pytest.raises(ValueError, match="factor"):
        downsample(np.zeros((2, 2), bool), 0)
    with pytest.raises(ValueError, match="rule"):
        downsample(np.zeros((2, 2), bool), 2, "mean")


def big_occ(r=25, c=32):
    """Two levels; a 1-cell wall (x) and a 6x6 building: the wall survives only `any`."""
    occ = np.zeros((3, r, c), bool)
    occ[:, 0:8, 14] = True  # thin wall inside block column 1 (factor 10)
    occ[:2, 10:16, 20:26] = True  # 36 of block (1, 2)'s 100 cells
    occ[:2, 20:25, 20:30] = True  # 50 of the ragged block (2, 2)'s 50 cells
    return occ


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


def test_load_bad_arguments(make_map):
    folder = make_map(free())
    with pytest.raises(ValueError, match="downsample"):
        load(folder, downsample="yes")
    with pytest.raises(ValueError, match="unreachable"):
        load(folder, unreachable="skip")


# ----------------------------------------------------------------------------- round trips
def divided(occ, masks_types, name="rt", **kw):
    zones = tuple(Zone(n, t, m) for n, (t, m) in masks_types.items())
    return Environment(
        occ,
        kw.pop("heights_m", [2 * k for k in range(occ.shape[0])]),
        name=name,
        division=Division(zones),
        **kw,
    )


def round_trip_cases():
    rng = np.random.default_rng(11)
    cases = []
    # 1) single cell, two levels, undivided
    cases.append(Environment(np.zeros((2, 1, 1), bool), [0, 3], name="dot"))
    # 2) random open-field buildings, odd heights and cell size, undivided
    h = rng.integers(0, 4, size=(7, 9))
    occ = np.arange(4)[:, None, None] < h[None]
    occ[:, 0, 0] = False
    cases.append(
        Environment(occ, [0, 1.5, 3.25, 7.0], cell_m=0.75, depot=(0, 0), name="city-1 (v2)")
    )
    # 3) rectangles
    occ = shed_occ()
    left = np.zeros((4, 6), bool)
    left[:, :3] = True
    cases.append(divided(occ, {"left": (1, left), "right": (2, ~left)}, depot=(3, 0)))
    # 4) non-rectangular division (an L-shape and its complement) with numeric-looking names
    ell = np.zeros((4, 6), bool)
    ell[:, :2] = True
    ell[3, :] = True
    cases.append(divided(occ, {"1": (1, ell), "yes": (2, ~ell)}, name="007"))
    # 5) three zones, one not rectangular, tall and thin
    occ = np.zeros((6, 15, 3), bool)
    occ[1:4, 5, 1] = True  # overhang in the middle zone
    m0 = np.zeros((15, 3), bool)
    m0[:5] = True
    m1 = np.zeros((15, 3), bool)
    m1[5:10] = True
    m1[10, 0] = True
    cases.append(divided(occ, {"a": (1, m0), "b": (2, m1), "c": (1, ~(m0 | m1))}, depot=(14, 2)))
    # 6) more than 100 cells a side: must not be downsampled on reload
    occ = np.zeros((2, 3, 130), bool)
    occ[:, 1, 7] = True
    cases.append(Environment(occ, [0, 2], name="wide"))
    return cases


@pytest.mark.parametrize("case", range(6))
def test_folder_round_trip(tmp_path, case):
    env = round_trip_cases()[case]
    save(env, tmp_path / "m")
    back = load(tmp_path / "m", validate=False)
    assert environment_equal(back, env)
    assert sorted(os.listdir(tmp_path)) == ["m"]  # no temporary folders left


@pytest.mark.parametrize("case", range(6))
def test_npz_round_trip(tmp_path, case):
    env = round_trip_cases()[case]
    save_npz(env, tmp_path / "m.npz")
    assert environment_equal(load(tmp_path / "m.npz", validate=False), env)
    assert sorted(os.listdir(tmp_path)) == ["m.npz"]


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


def ell_mask():
    ell = np.zeros((4, 6), bool)
    ell[:, :2] = True
    ell[3, :] = True
    return ell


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


def test_environment_equal_detects_each_field():
    env = round_trip_cases()[3]
    occ = env.occ.copy()
    occ[1, 0, 5] = True
    other = env.division.zones
    swapped = Division((other[1], other[0]))
    retyped = Division((Zone(other[0].name, 2, other[0].mask), other[1]))
    variants = [
        env.replace(occ=occ),
        env.replace(heights_m=[0, 2, 5]),
        env.replace(cell_m=1.0),
        env.replace(depot=(0, 1)),
        env.replace(name="x"),
        env.replace(division=None),
        env.replace(division=swapped),
        env.replace(division=retyped),
    ]
    assert environment_equal(env, env.replace())
    for v in variants:
        assert not environment_equal(env, v)
        assert not environment_equal(v, env)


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
