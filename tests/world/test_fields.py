"""The fields of map.yaml as load checks them: YAML, types, zones (dicpp.world._fields)."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from dicpp.errors import (
    LevelShapeError,
    MapFormatError,
    ZoneCoverageError,
    ZoneOverlapError,
    ZoneTypeError,
)
from dicpp.world import load, read_label_image
from tests.world.world_cases import free, one_line, rect, shed_occ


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


# ----------------------------------------------------------------------------- zones (rectangles)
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
