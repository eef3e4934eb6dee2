"""Built-in environments A, B, C, the building descriptions they come from, and `show`."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from dicpp.cli.world import main
from dicpp.errors import MapFormatError, UnreachableCellError, ZoneTypeError
from dicpp.world import mapfolder, validate_map
from dicpp.world.buildings import (
    Box,
    Shed,
    build_environment,
    description_voxels,
    parse_description,
    structure_voxels,
    zone_masks,
)
from dicpp.world.builtin import (
    BUILTIN_NAMES,
    build_builtin,
    check_builtin,
    load_builtin,
    write_builtin,
)
from dicpp.world.compare import environment_equal
from dicpp.world.environment import overhang_columns
from dicpp.world.figure import figure_pixels

THESIS_SIZE = {"A": (60, 70), "B": (80, 70), "C": (63, 71)}  # thesis Table 5.1


# --------------------------------------------------------------------------- shipped maps
@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_builtin_has_thesis_geometry(name):
    env = load_builtin(name)
    assert validate_map(env) is env
    assert env.name == name
    assert env.shape == THESIS_SIZE[name]
    assert env.heights_m.tolist() == [0, 2, 4, 6, 8, 10]
    assert env.cell_m == 2.0
    assert env.depot == (0, 0) and not env.occ[0, 0, 0]
    assert np.array_equal(env.occ[1], env.occ[0])  # thesis 5.2: grid at h1 = grid at h0
    assert sorted(z.type for z in env.zones()) == [1, 2]


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_builtin_obstacles_vary_with_height(name):
    occ = load_builtin(name).occ
    assert (occ[0] & ~occ[5]).any()
    assert occ[5].sum() < occ[1].sum()
    # Low and tall buildings: something ends between every pair of levels above h1.
    for k in range(2, 6):
        assert (occ[k - 1] & ~occ[k] & ~overhang_columns(occ)).any(), f"nothing ends at h{k}"
    assert occ[5].any(), "no building reaches 10 m"
    # Roofs at more than one level: the lowest roof level of the overhang columns varies.
    over = overhang_columns(occ)
    first_roof = np.argmax(occ[1:] & ~occ[:-1], axis=0)[over] + 1
    assert len(set(first_roof.tolist())) >= 2


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_builtin_density_and_streets(name):
    env = load_builtin(name)
    ground = env.occ[0]
    assert 0.25 <= ground.mean() <= 0.35
    # Streets at least 2 cells wide: no free cell with obstacles on both sides.
    p = np.pad(ground, 1, constant_values=False)
    narrow = ~ground & ((p[1:-1, :-2] & p[1:-1, 2:]) | (p[:-2, 1:-1] & p[2:, 1:-1]))
    assert not narrow.any(), np.argwhere(narrow)[:5].tolist()


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_builtin_zone_types_match_geometry(name):
    env = load_builtin(name)
    over = overhang_columns(env.occ)
    for z in env.zones():
        assert over[z.mask].any() == (z.type == 2)
    # Type-2 ground under a roof whose lowest level is 2 is seen only from level 1;
    # such cells exist, and level 1 is free over every free ground cell.
    roof2 = env.free_ground & ~env.occ[1] & env.occ[2]
    assert roof2.any()
    assert not (env.free_ground & env.occ[1]).any()


def test_a_split_vertically_in_the_middle():
    env = load_builtin("A")
    west, east = env.zones()
    cols = np.arange(70)[None, :].repeat(60, axis=0)
    assert (west.type, east.type) == (1, 2)
    assert np.array_equal(west.mask, cols < 35) and np.array_equal(east.mask, cols >= 35)


def test_b_split_horizontally_in_the_middle():
    env = load_builtin("B")
    rows = np.arange(80)[:, None].repeat(70, axis=1)
    by_type = {z.type: z.mask for z in env.zones()}
    assert np.array_equal(by_type[2], rows < 40) and np.array_equal(by_type[1], rows >= 40)


def test_c_both_zones_touch_the_depot():
    env = load_builtin("C")
    di, dj = env.depot
    around = [(di + a, dj + b) for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)]
    around = [(i, j) for i, j in around if 0 <= i < 63 and 0 <= j < 71]
    for z in env.zones():
        assert any(z.mask[i, j] for i, j in around), z.name
    # Neither zone is clearly nearer: mean distances of the zones' cells to the depot agree.
    ii, jj = np.indices(env.shape)
    d = np.hypot(ii - di, jj - dj)
    means = [d[z.mask].mean() for z in env.zones()]
    assert abs(means[0] - means[1]) < 0.1 * max(means)


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_shipped_folder_reproduces_from_description(name, tmp_path):
    assert check_builtin(name) == []
    out = write_builtin(name, tmp_path / name)
    assert environment_equal(mapfolder.load(out), load_builtin(name))
    assert environment_equal(build_builtin(name), load_builtin(name))


def test_check_detects_a_stale_folder(tmp_path, monkeypatch):
    import shutil

    from dicpp.world import builtin

    shutil.copytree(builtin.data_dir(), tmp_path / "data")
    monkeypatch.setattr(builtin, "data_dir", lambda: tmp_path / "data")
    desc = tmp_path / "data" / "A.yaml"
    text = desc.read_text()
    taller = text.replace("name: house-02, rows: [3, 8], cols: [11, 16], height_m: 3.5",
                          "name: house-02, rows: [3, 8], cols: [11, 16], height_m: 4.5")
    assert taller != text
    desc.write_text(taller)
    diffs = check_builtin("A")
    assert len(diffs) == 1 and "level 2: 25 cells differ, e.g. row 3 col 11" in diffs[0]
    (tmp_path / "data" / "A" / "zones.png").write_bytes(b"")
    assert "files ['h0.png'" in check_builtin("A")[0]
    write_builtin("A")
    assert check_builtin("A") == []


def test_unknown_builtin_name():
    with pytest.raises(MapFormatError, match="unknown built-in map 'D'"):
        load_builtin("D")


# --------------------------------------------------------------------------- descriptions
H4 = [0, 2, 4, 6]


def _desc(structures, zones=None, size=(4, 5), heights=H4, **extra):
    data = {
        "name": "tiny",
        "size": list(size),
        "heights_m": heights,
        "zones": zones or [{"name": "all", "type": 2, "rest": True}],
        "structures": structures,
        **extra,
    }
    return parse_description(data, "tiny.yaml")


@pytest.mark.parametrize(
    "height, levels",
    [
        (3, [1, 1, 0, 0]),
        (4, [1, 1, 0, 0]),
        (4.01, [1, 1, 1, 0]),
        (6.5, [1, 1, 1, 1]),
        (1, [1, 0, 0, 0]),
    ],
)
def test_box_fills_the_levels_whose_plane_cuts_it(height, levels):
    v = structure_voxels(Box("b", (1, 3), (2, 4), height), H4, (4, 5))
    expected = np.zeros((4, 4, 5), bool)
    expected[np.array(levels, bool), 1:3, 2:4] = True
    assert np.array_equal(v, expected)


def test_shed_roof_supports_and_walls_by_hand():
    # Roof over rows 0..2, cols 0..3 from 3 m to 5 m: only the 4 m plane cuts it.
    s = Shed("s", (0, 3), (0, 4), 3.0, 5.0, supports=((2, 3),), walls=("w",))
    v = structure_voxels(s, H4, (4, 5)).astype(int)
    solid = [[1, 0, 0, 0, 0], [1, 0, 0, 0, 0], [1, 0, 0, 1, 0], [0, 0, 0, 0, 0]]
    roof = [[1, 1, 1, 1, 0], [1, 1, 1, 1, 0], [1, 1, 1, 1, 0], [0, 0, 0, 0, 0]]
    assert v[0].tolist() == solid and v[1].tolist() == solid
    assert v[2].tolist() == roof
    assert not v[3].any()  # 6 m is above the roof and above the supports


def test_shed_roof_plane_rule_and_corners():
    s = Shed("s", (1, 4), (1, 5), 4.0, 6.0, supports=((1, 1), (1, 4), (3, 1), (3, 4)))
    v = structure_voxels(s, H4, (4, 5))
    assert v[:, 2, 2].tolist() == [False, False, True, False]  # 4 <= h < 6: only 4 m
    assert v[:, 1, 1].tolist() == [True, True, True, False]
    desc = _desc([{"kind": "shed", "name": "s", "rows": [1, 4], "cols": [1, 5],
                   "roof_from_m": 4, "roof_to_m": 6, "supports": "corners"}])
    assert np.array_equal(description_voxels(desc), v)


def test_walls_on_named_sides():
    s = Shed("s", (0, 4), (0, 5), 3.0, 4.5, walls=("n", "e"))
    g = structure_voxels(s, H4, (4, 5))[0].astype(int).tolist()
    assert g == [[1, 1, 1, 1, 1], [0, 0, 0, 0, 1], [0, 0, 0, 0, 1], [0, 0, 0, 0, 1]]
    s = Shed("s", (0, 4), (0, 5), 3.0, 4.5, walls=("s", "w"))
    g = structure_voxels(s, H4, (4, 5))[1].astype(int).tolist()
    assert g == [[1, 0, 0, 0, 0], [1, 0, 0, 0, 0], [1, 0, 0, 0, 0], [1, 1, 1, 1, 1]]


def test_structures_are_unioned_and_the_map_validates():
    desc = _desc([
        {"kind": "box", "name": "house", "rows": [0, 2], "cols": [3, 5], "height_m": 5},
        {"kind": "shed", "name": "roof", "rows": [2, 4], "cols": [0, 3],
         "roof_from_m": 3, "roof_to_m": 4.5, "supports": [[3, 0]]},
    ])
    env = build_environment(desc)
    assert env.occ[:, 0, 4].tolist() == [True, True, True, False]
    assert env.occ[:, 2, 1].tolist() == [False, False, True, False]
    assert env.occ[:, 3, 0].tolist() == [True, True, True, False]
    assert int(env.occ.sum()) == 4 * 3 + 6 + 2


def test_ring_courtyard_open_to_the_sky_or_closed():
    ring = {"kind": "ring", "name": "r", "rows": [0, 5], "cols": [0, 5], "width": 1}
    zones = [{"name": "all", "type": 1, "rest": True}]
    low = build_environment(_desc([{**ring, "height_m": 5}], zones, (6, 6), depot=[5, 5]))
    assert low.occ[:3, 1:4, 1:4].sum() == 0 and low.occ[:3, 0, :5].all()
    with pytest.raises(UnreachableCellError, match="tiny.yaml: 36 free voxels"):  # 3x3 x 4
        build_environment(_desc([{**ring, "height_m": 7}], zones, (6, 6), depot=[5, 5]))


def test_room_closed_under_a_roof_is_rejected():
    shed = {"kind": "shed", "name": "room", "rows": [0, 4], "cols": [0, 4],
            "roof_from_m": 3, "roof_to_m": 5, "walls": ["n", "s", "e", "w"]}
    with pytest.raises(UnreachableCellError, match="8 free voxels"):  # 2x2 cells x 2 levels
        build_environment(_desc([shed], size=(5, 5), depot=[4, 4]))


def test_polygon_zone_and_rest_by_hand():
    tri = {"name": "tri", "type": 1, "polygon": [[0, 0], [0, 4], [4, 4]]}
    desc = _desc([], zones=[tri, {"name": "rest", "type": 1, "rest": True}], size=(4, 4))
    a, b = zone_masks(desc)
    # Centres on the diagonal fall in the triangle: the crossing test is exact there.
    assert np.array_equal(a, np.triu(np.ones((4, 4), bool)))
    assert np.array_equal(b, ~a)


def test_shed_in_a_type_1_zone_is_rejected():
    zones = [{"name": "w", "type": 1, "rows": [0, 4], "cols": [0, 2]},
             {"name": "e", "type": 2, "rows": [0, 4], "cols": [2, 5]}]
    shed = {"kind": "shed", "name": "barn", "rows": [1, 3], "cols": [1, 4],
            "roof_from_m": 3, "roof_to_m": 5}
    msg = r"structures\[0\]: shed 'barn' reaches into type-1 zone 'w' at cell \(1, 1\)"
    with pytest.raises(ZoneTypeError, match=msg):
        build_environment(_desc([shed], zones=zones))


@pytest.mark.parametrize(
    "structure, message",
    [
        ({"kind": "box", "name": "low", "rows": [0, 1], "cols": [0, 1], "height_m": 1.5},
         r"structures\[0\]: box 'low': h1_equals_h0 is set but it ends at 1\.5 m"),
        ({"kind": "shed", "name": "s", "rows": [0, 2], "cols": [0, 2],
          "roof_from_m": 2, "roof_to_m": 3},
         "shed 's': h1_equals_h0 is set but its roof starts at 2 m"),
    ],
)
def test_h1_equals_h0_is_enforced(structure, message):
    with pytest.raises(MapFormatError, match=message):
        description_voxels(_desc([structure], h1_equals_h0=True))


@pytest.mark.parametrize(
    "structure, message",
    [
        ({"kind": "tower", "name": "t", "rows": [0, 1], "cols": [0, 1]}, r"\(t\)\.kind: must be"),
        ({"kind": "box", "name": "b", "rows": [0, 9], "cols": [0, 1], "height_m": 3},
         r"\(b\)\.rows: \[0, 9\] is not a non-empty half-open range inside 0\.\.4"),
        ({"kind": "box", "name": "b", "rows": [0, 1], "cols": [0, 1]}, "missing field 'height_m'"),
        ({"kind": "box", "name": "b", "rows": [0, 1], "cols": [0, 1], "height_m": 3, "hat": 1},
         "unknown field 'hat'"),
        ({"kind": "shed", "name": "s", "rows": [0, 2], "cols": [0, 2], "roof_from_m": 3,
          "roof_to_m": 3.5}, "roof from 3 m to 3.5 m cuts no level"),
        ({"kind": "shed", "name": "s", "rows": [0, 2], "cols": [0, 2], "roof_from_m": 3,
          "roof_to_m": 5, "walls": ["up"]}, r"\(s\)\.walls: expected sides among n, s, e, w"),
        ({"kind": "shed", "name": "s", "rows": [0, 2], "cols": [0, 2], "roof_from_m": 3,
          "roof_to_m": 5, "supports": [[3, 3]]}, r"supports\[0\]: \(3, 3\) is outside the roof"),
    ],
)
def test_bad_structures_name_the_field(structure, message):
    with pytest.raises(MapFormatError, match=r"^tiny\.yaml: structures\[0\].*" + message):
        description_voxels(_desc([structure]))


# --------------------------------------------------------------------------- show / build CLI
def test_show_cli_writes_png_of_expected_size(tmp_path):
    out = tmp_path / "a.png"
    r = subprocess.run(
        [sys.executable, "-m", "dicpp.world", "show", "A", "--out", str(out), "--dpi", "20"],
        capture_output=True, text=True, timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(out)
    with Image.open(out) as im:
        assert im.format == "PNG" and im.size == figure_pixels(20)
        grey = np.asarray(im.convert("L"))
    assert grey.min() < 50 and grey.max() > 200  # black obstacles on white


def test_show_folder_default_out_and_pdf(tmp_path, monkeypatch, capsys):
    folder = write_builtin("C", tmp_path / "campus")
    monkeypatch.chdir(tmp_path)
    assert main(["show", str(folder), "--dpi", "10"]) == 0
    assert capsys.readouterr().out.strip() == "C.png" and (tmp_path / "C.png").stat().st_size
    assert main(["show", "B", "--out", "b.pdf", "--dpi", "10"]) == 0
    assert (tmp_path / "b.pdf").read_bytes()[:4] == b"%PDF"


@pytest.mark.parametrize(
    "args, message",
    [
        (["show", "Z"], "Z: not a built-in map (A, B, C, F00..F29) nor an existing map folder"),
        (["show", "A", "--out", "a.jpg"], "--out a.jpg: unsupported format"),
        (["show", "."], "map.yaml not found"),
        (["build", "--check", "Q"], "build: unknown built-in map 'Q'"),
    ],
)
def test_cli_errors_are_one_line_exit_2(args, message, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not list(tmp_path.iterdir())


def test_build_check_cli_reports_up_to_date(capsys):
    assert main(["build", "--check"]) == 0
    assert capsys.readouterr().out.splitlines() == [f"{n}: up to date" for n in BUILTIN_NAMES]


def test_empty_zone_error_names_the_description():
    # The rest zone gets no cell because the first zone already takes the whole map.
    zones = [
        {"name": "all", "type": 1, "rows": [0, 4], "cols": [0, 5]},
        {"name": "rest", "type": 2, "rest": True},
    ]
    with pytest.raises(MapFormatError, match=r"^tiny\.yaml: zone 'rest': the zone is empty"):
        build_environment(_desc([], zones=zones))
