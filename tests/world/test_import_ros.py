"""ROS map_server / Nav2 maps in (dicpp.world.importers.ros), on YAML + PGM written here.

map_server's reading: p = (255 - c) / 255 (c the pixel, 255 - c when negated), occupied
when p > occupied_thresh = 0.65, free when p < free_thresh = 0.196, unknown between.
So 254 is free (p = 0.004), 0 occupied (p = 1), 205 unknown (p = 0.196...), 100 unknown
(p = 0.608).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from dicpp.errors import InputError, LevelShapeError, MapFormatError
from dicpp.world.importers import ImportOptions, import_ros
from dicpp.world.importers.ros import read_ros_map

TWO = ImportOptions(heights_m=[0, 2])   # the ground and one flight level

F, X, U = 254, 0, 205   # free, occupied (X), unknown pixels


def _ros(tmp_path, name, pixels, **fields):
    img = np.asarray(pixels, np.uint8)
    Image.fromarray(img).save(tmp_path / f"{name}.pgm")
    meta = dict(image=f"{name}.pgm", resolution=1.0, origin="[1.0, 2.0, 0.0]", negate=0,
                occupied_thresh=0.65, free_thresh=0.196)
    meta.update(fields)
    text = "".join(f"{k}: {v}\n" for k, v in meta.items() if v is not None)
    (tmp_path / f"{name}.yaml").write_text(text)
    return tmp_path / f"{name}.yaml"


def test_pixels_read_as_map_server_reads_them(tmp_path):
    px = [[F, X, U, 100, 50]]
    assert read_ros_map(_ros(tmp_path, "a", px)).state.tolist() == [[0, 1, -1, -1, 1]]
    neg = read_ros_map(_ros(tmp_path, "b", px, negate=1)).state   # c -> 255 - c
    assert neg.tolist() == [[1, 0, 1, -1, -1]]   # 205 -> 50: p = 0.80; 50 -> 205
    raw = read_ros_map(_ros(tmp_path, "c", [[0, 100, 50, 255, 10]], mode="raw")).state
    assert raw.tolist() == [[0, 1, -1, -1, 0]]                    # percent; > 100 unknown


def test_colour_and_alpha(tmp_path):
    rgba = np.zeros((1, 2, 4), np.uint8)
    rgba[0, 0] = (254, 254, 254, 0)      # alpha is not colour: still free
    rgba[0, 1] = (0, 0, 30, 255)         # mean 10: occupied
    Image.fromarray(rgba, "RGBA").save(tmp_path / "c.png")
    path = _ros(tmp_path, "c", [[0, 0]], image="c.png")
    assert read_ros_map(path).state.tolist() == [[0, 1]]


def test_one_map_per_level(tmp_path):
    l0 = _ros(tmp_path, "l0", [[F, F, F, F], [F, X, U, F], [F, F, F, X]])
    l1 = _ros(tmp_path, "l1", [[F, F, F, F], [F, X, F, F], [F, F, F, U]])
    l2 = _ros(tmp_path, "l2", [[F, F, F, F], [F, F, F, F], [F, F, F, F]])
    opts = ImportOptions(heights_m=[0, 2, 4], unreachable="obstacle")
    imp = import_ros([l0, l1, l2], options=opts)
    env = imp.env
    assert env.cell_m == 1.0 and env.name == "l0"
    assert env.occ.astype(int).tolist() == [
        [[0, 0, 0, 0], [0, 1, 1, 0], [0, 0, 0, 1]],
        [[0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]],
        [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]],
    ]
    # unknown at the ground, (1, 2), is no target; the lower-left pixel sits at (1, 2)
    assert not env.free_ground[1, 2]
    assert (imp.origin.crs, imp.origin.x, imp.origin.y, imp.origin.yaw_deg) == (None, 1, 5, 0)


def test_yawed_origin_is_the_top_left_corner(tmp_path):
    p = _ros(tmp_path, "m", [[F, F], [F, F], [F, F]], origin=f"[1.0, 2.0, {math.pi / 2}]")
    o = import_ros([p, p], options=ImportOptions(heights_m=[0, 2])).origin
    # the column axis points along +y, rows (downward in the image) along +x
    assert o.x == pytest.approx(-2.0) and o.y == pytest.approx(2.0) and o.yaw_deg == 90
    assert o.cell_corner(3, 0, 1.0) == pytest.approx((1.0, 2.0))     # ROS's lower-left pixel


def test_footprint_with_a_height_image(tmp_path):
    p = _ros(tmp_path, "fp", [[F, X, X, U, F], [F, F, F, F, F]])
    heights = np.array([[200, 50, 0, 0, 0], [200, 200, 200, 200, 200]], np.uint8)
    Image.fromarray(heights).save(tmp_path / "h.png")
    four = ImportOptions(heights_m=[0, 2, 4, 6])
    env = import_ros(p, height_image=tmp_path / "h.png", options=four).env
    # slab lower bounds 0, 1, 3, 5 m: 5 m fills slabs 0..2; a 0 m obstacle the ground only
    assert env.occ[:, 0].astype(int).T.tolist() == [
        [0, 0, 0, 0], [1, 1, 1, 0], [1, 0, 0, 0], [1, 1, 1, 1], [0, 0, 0, 0]]
    assert not env.occ[:, 1].any()                     # free pixels: their heights do not count
    env = import_ros(p, height_image=tmp_path / "h.png", height_scale_m=0.2,
                     options=four).env
    assert env.occ[:, 0, 1].astype(int).tolist() == [1, 1, 1, 1]   # 10 m


def test_bad_ros_maps(tmp_path):
    good = _ros(tmp_path, "g", [[F, F]])
    with pytest.raises(MapFormatError, match="m1.yaml: free_thresh: missing"):
        read_ros_map(_ros(tmp_path, "m1", [[F]], free_thresh=None))
    with pytest.raises(MapFormatError, match="thresholds: need 0 <= free_thresh < occupied"):
        read_ros_map(_ros(tmp_path, "m2", [[F]], free_thresh=0.7))
    with pytest.raises(MapFormatError, match="mode: expected one of trinary"):
        read_ros_map(_ros(tmp_path, "m3", [[F]], mode="fancy"))
    with pytest.raises(MapFormatError, match=r"origin: expected \[x, y, yaw\]"):
        read_ros_map(_ros(tmp_path, "m4", [[F]], origin="[1, 2]"))
    with pytest.raises(MapFormatError, match="nothere.pgm: image not found"):
        read_ros_map(_ros(tmp_path, "m5", [[F]], image="nothere.pgm"))
    with pytest.raises(LevelShapeError, match="m6.yaml: image is 3x1 pixels"):
        import_ros([good, _ros(tmp_path, "m6", [[F, F, F]])], options=TWO)
    with pytest.raises(MapFormatError, match="resolution and origin differ"):
        import_ros([good, _ros(tmp_path, "m7", [[F, F]], resolution=0.5)], options=TWO)
    with pytest.raises(InputError, match="1 ROS map for 6 levels .* give its heights with "
                                         "height_image, or give one map per level"):
        import_ros(good)
    Image.fromarray(np.zeros((2, 3), np.uint8)).save(tmp_path / "h.png")
    with pytest.raises(LevelShapeError, match="h.png: image is 3x2 pixels"):
        import_ros(good, height_image=tmp_path / "h.png")
