"""``python -m dicpp.world import ...``: the map folder written, its origin printed, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from dicpp.cli.world import main
from dicpp.world import load


def test_import_ros_writes_a_map_folder(tmp_path, capsys):
    Image.fromarray(np.array([[254, 254, 0], [254, 254, 254]], np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 2.0\norigin: [0, 0, 0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    out = tmp_path / "maps" / "lab"
    args = ["import", "ros", str(tmp_path / "m.yaml"), str(tmp_path / "m.yaml"),
            "--heights", "0,2", "--depot", "1,0", "--out", str(out)]
    assert main(args) == 0
    env = load(out)
    assert env.name == "lab" and env.depot == (1, 0) and env.cell_m == 2.0
    assert env.occ.astype(int).tolist() == [[[0, 0, 1], [0, 0, 0]]] * 2
    printed = capsys.readouterr().out
    assert f"{out}: 2x3 cells of 2 m, 2 levels, depot (1, 0)" in printed
    assert "origin: local frame, corner (0.000, 4.000), yaw 0 deg" in printed


def test_import_footprints_with_a_split(tmp_path, capsys):
    pytest.importorskip("rasterio", reason="rasterio (the geo extra) is not installed")
    sq = [[[4, 4], [8, 4], [8, 8], [4, 8], [4, 4]]]
    shed = [[[16, 4], [20, 4], [20, 8], [16, 8], [16, 4]]]
    fc = {"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "EPSG:3857"}},
          "features": [
              {"type": "Feature", "properties": {"height": 7},
               "geometry": {"type": "Polygon", "coordinates": sq}},
              {"type": "Feature", "properties": {"height": 5, "min_height": 3.5},
               "geometry": {"type": "Polygon", "coordinates": shed}}]}
    (tmp_path / "b.geojson").write_text(json.dumps(fc))
    out = tmp_path / "town"
    assert main(["import", "footprints", str(tmp_path / "b.geojson"), "--extent", "0", "0",
                 "24", "12", "--split", "auto", "--out", str(out)]) == 0
    env = load(out)
    assert [(z.name, z.type) for z in env.division] == [("west", 1), ("east", 2)]
    assert "zones: west (type 1), east (type 2)" in capsys.readouterr().out


def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 1\n")
    out = tmp_path / "never"
    assert main(["import", "ros", str(tmp_path / "m.yaml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "origin: missing" in err
    assert not out.exists()
    assert main(["import", "ros", str(tmp_path / "m.yaml"), "--split", "diag",
                 "--out", str(out)]) == 2
    assert "--split: expected col=N, row=N or auto" in capsys.readouterr().err


def test_help_lists_the_options(capsys):
    with pytest.raises(SystemExit):
        main(["import", "geotiff", "--help"])
    text = capsys.readouterr().out
    for opt in ("--roof-bottom", "--ground", "--heights", "--depot", "--split", "--unreachable",
                "--out", "--name"):
        assert opt in text
