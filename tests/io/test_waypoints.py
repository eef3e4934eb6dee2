"""Tests of dicpp.io.waypoints: rows, metres, exact round trips, plain parsing, atomicity."""

from __future__ import annotations

import csv
import json
import os

import numpy as np
import pytest

import dicpp.io.waypoints as wp_module
from dicpp.errors import TourValidationError, WaypointFileError
from dicpp.io import (
    COLUMNS,
    FRAME,
    read_waypoints_csv,
    read_waypoints_json,
    waypoint_rows,
    write_waypoints_csv,
    write_waypoints_json,
)
from dicpp.planning.tour import PointTable, tour_from_sequence
from tests.maps import open_field, walls_env


@pytest.fixture(scope="module")
def case():
    """A wall with a gap, uneven level heights and cell_m = 1.7, so no value is trivial."""
    env = walls_env()
    pts = [[1, 1, 2], [2, 1, 6], [1, 3, 7]]
    table = PointTable.build(env, pts)
    tour = tour_from_sequence(
        table, table.rows(pts), perception=0.75, zone="west", levels=(1, 2),
        tsp_solver="gurobi", tsp_gap=0.0, tsp_optimal=True,
    )  # fmt: skip
    return env, tour


def test_rows_follow_the_polyline(case):
    env, tour = case
    rows = waypoint_rows(env, tour)
    assert [r["index"] for r in rows] == list(range(len(tour.polyline)))
    assert [list(r) for r in rows] == [list(COLUMNS)] * len(rows)
    names = {0: "depot", 1: "cover", 2: "via"}
    assert [r["kind"] for r in rows] == [names[int(k)] for k in tour.kinds]
    assert rows[0]["kind"] == rows[-1]["kind"] == "depot"
    assert (rows[0]["level"], rows[0]["row"], rows[0]["col"]) == (0, 0, 1)
    assert (rows[-1]["level"], rows[-1]["row"], rows[-1]["col"]) == (0, 0, 1)
    assert "via" in [r["kind"] for r in rows]  # the wall forces a detour
    cover = [r for r in rows if r["kind"] == "cover"]
    assert [[r["level"], r["row"], r["col"]] for r in cover] == tour.points.tolist()
    assert [r["cover"] for r in cover] == [1, 2, 3]
    assert all(r["cover"] is None for r in rows if r["kind"] != "cover")


def test_cells_and_metres(case):
    env, tour = case
    rows = waypoint_rows(env, tour)
    heights = [0.0, 2.5, 4.1]
    for r, (k, i, j), xyz in zip(rows, tour.polyline.tolist(), tour.xyz(env), strict=True):
        assert (r["level"], r["row"], r["col"]) == (k, i, j)
        assert (r["x"], r["y"]) == (j + 0.5, i + 0.5)
        assert r["z"] == heights[k] / 1.7
        assert [r["x"], r["y"], r["z"]] == xyz.tolist()
        assert (r["x_m"], r["y_m"]) == ((j + 0.5) * 1.7, (i + 0.5) * 1.7)
        assert r["z_m"] == heights[k]
        assert r["z_m"] == pytest.approx(r["z"] * 1.7, rel=1e-15)
    # The flight length in metres is the tour length (cells) times cell_m.
    xyz_m = np.array([[r["x_m"], r["y_m"], r["z_m"]] for r in rows])
    length_m = np.linalg.norm(np.diff(xyz_m, axis=0), axis=1).sum()
    assert length_m == pytest.approx(tour.length * 1.7, rel=1e-12)


def test_csv_round_trip_is_exact_and_plain(case, tmp_path):
    env, tour = case
    path = tmp_path / "out" / "tour.csv"
    write_waypoints_csv(env, tour, path)
    assert read_waypoints_csv(path) == waypoint_rows(env, tour)
    with open(path, newline="", encoding="utf-8") as fh:
        plain = list(csv.DictReader(fh))
    rows = waypoint_rows(env, tour)
    assert list(plain[0]) == list(COLUMNS)
    assert len(plain) == len(rows)
    for p, r in zip(plain, rows, strict=True):
        assert float(p["x_m"]) == r["x_m"] and float(p["z"]) == r["z"]  # full precision
        assert p["cover"] == ("" if r["cover"] is None else str(r["cover"]))
    assert os.listdir(path.parent) == ["tour.csv"]


def test_json_round_trip_is_exact_and_plain(case, tmp_path):
    env, tour = case
    path = tmp_path / "tour.json"
    write_waypoints_json(env, tour, path)
    meta, rows = read_waypoints_json(path)
    assert rows == waypoint_rows(env, tour)
    with open(path, encoding="utf-8") as fh:
        doc = json.load(fh)
    assert doc["format"] == "dicpp.waypoints" and doc["version"] == 1
    assert doc["waypoints"] == rows
    assert doc["metadata"] == meta
    assert meta["environment"] == "walls" and meta["cell_m"] == 1.7
    assert meta["frame"] == FRAME
    assert meta["zone"] == "west" and meta["levels"] == [1, 2]
    assert meta["cost"] == tour.cost == tour.length + 0.75 * 3
    assert meta["length"] == tour.length and meta["length_m"] == tour.length * 1.7
    assert meta["n_points"] == 3 and meta["n_waypoints"] == len(rows)
    assert meta["tsp_solver"] == "gurobi" and meta["tsp_gap"] == 0.0 and meta["tsp_optimal"]
    assert meta["heights_m"] == [0.0, 2.5, 4.1] and meta["depot"] == [0, 1]
    assert os.listdir(tmp_path) == ["tour.json"]


def test_non_finite_metadata_is_written_as_null(case, tmp_path):
    env, tour = case
    import dataclasses

    write_waypoints_json(env, dataclasses.replace(tour, tsp_gap=float("inf")), tmp_path / "t.json")
    text = (tmp_path / "t.json").read_text()
    assert "Infinity" not in text
    assert json.loads(text)["metadata"]["tsp_gap"] is None


@pytest.mark.parametrize("writer", [write_waypoints_csv, write_waypoints_json])
def test_failed_write_keeps_the_earlier_file(case, tmp_path, monkeypatch, writer):
    env, tour = case
    path = tmp_path / "tour.out"
    writer(env, tour, path)
    before = path.read_bytes()

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(wp_module.os, "replace", broken_replace)
    other = tour_from_sequence(PointTable.build(env, [[1, 6, 8]]), [1])
    with pytest.raises(OSError, match="disk full"):
        writer(env, other, path)
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["tour.out"]  # the temp file was removed


def test_readers_reject_foreign_files(case, tmp_path):
    env, tour = case
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(WaypointFileError, match=r"bad\.csv: header"):
        read_waypoints_csv(bad)
    write_waypoints_csv(env, tour, tmp_path / "t.csv")
    text = (tmp_path / "t.csv").read_text().splitlines()
    text[2] = text[2].replace("cover", "hover").replace("via", "hover")
    (tmp_path / "t.csv").write_text("\n".join(text) + "\n")
    with pytest.raises(WaypointFileError, match="waypoint 1: unknown kind 'hover'"):
        read_waypoints_csv(tmp_path / "t.csv")
    (tmp_path / "x.json").write_text('{"format": "other"}')
    with pytest.raises(WaypointFileError, match="format is not 'dicpp.waypoints'"):
        read_waypoints_json(tmp_path / "x.json")
    (tmp_path / "y.json").write_text("{not json")
    with pytest.raises(WaypointFileError, match="not JSON"):
        read_waypoints_json(tmp_path / "y.json")
    with pytest.raises(WaypointFileError, match="cannot read"):
        read_waypoints_csv(tmp_path / "missing.csv")


def test_tour_from_another_environment_is_rejected(case):
    env, tour = case
    small = open_field(2, 3, 3)
    with pytest.raises(TourValidationError, match="is outside the 2x3x3 grid"):
        waypoint_rows(small, tour)


PNG_BYTES = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01"


@pytest.mark.parametrize("reader", [read_waypoints_csv, read_waypoints_json])
def test_binary_file_is_a_waypoint_file_error(tmp_path, reader):
    p = tmp_path / "picture.png"
    p.write_bytes(PNG_BYTES)
    with pytest.raises(WaypointFileError, match=r"picture\.png: not UTF-8") as info:
        reader(p)
    assert "\n" not in str(info.value)


def test_undecodable_row_after_a_good_header_is_a_waypoint_file_error(tmp_path):
    p = tmp_path / "late.csv"
    p.write_bytes((",".join(COLUMNS) + "\n").encode() + b"\xff\xfe,1,2\n")
    with pytest.raises(WaypointFileError, match=r"late\.csv: not UTF-8"):
        read_waypoints_csv(p)


def test_csv_parser_error_is_a_waypoint_file_error(tmp_path):
    # A field over csv's field size limit makes the csv module itself raise csv.Error.
    p = tmp_path / "huge.csv"
    p.write_text(",".join(COLUMNS) + "\n" + "0," + "x" * (csv.field_size_limit() + 1) + "\n")
    with pytest.raises(WaypointFileError, match=r"huge\.csv: not a waypoint CSV"):
        read_waypoints_csv(p)
