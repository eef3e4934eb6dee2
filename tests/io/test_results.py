"""Tests of dicpp.io.results: Parquet result rows and waypoint tables, kept whole on failure."""

from __future__ import annotations

import math
import os

import numpy as np
import pandas as pd
import pytest

import dicpp._atomic as atomic_module
from dicpp.errors import ResultsFileError
from dicpp.io import (
    ROW_COLUMNS,
    ROW_SCHEMA,
    WAYPOINT_COLUMNS,
    WORK_COLUMNS,
    read_rows,
    read_waypoints,
    tour_from_waypoints,
    tour_waypoints_frame,
    waypoint_rows,
    write_rows,
    write_waypoints,
)

KIND_NAMES = {0: "depot", 1: "cover", 2: "via"}


# -- Parquet rows -----------------------------------------------------------------------


def test_rows_round_trip_keeps_schema_and_nan(tmp_path, make_row):
    rows = [make_row("A|60|merge1|1|2|0"), make_row("A|60|merge1|2|1|0", ok=False)]
    path = tmp_path / "rows.parquet"
    write_rows(rows, path)
    df = read_rows(path)
    assert tuple(df.columns) == ROW_COLUMNS
    for col, dt in ROW_SCHEMA.items():
        if dt == "str":
            assert pd.api.types.is_string_dtype(df[col].dtype), col
            assert df[col].dtype != object, col
        elif dt == "Int64":
            assert df[col].dtype == pd.Int64Dtype(), col
        else:
            assert df[col].dtype == np.dtype(dt), col
    assert df.to_dict("records")[0] == rows[0]
    bad = df.iloc[1]
    assert math.isnan(bad["cost"]) and math.isnan(bad["cost_m"]) and math.isnan(bad["length"])
    assert bad["status"] == "infeasible" and not bad["feasible"]
    assert bad["message"] == rows[1]["message"]
    write_rows(df, tmp_path / "again.parquet")  # a DataFrame is checked and written the same
    pd.testing.assert_frame_equal(read_rows(tmp_path / "again.parquet"), df)


def test_rows_written_before_the_work_columns_read_with_na(tmp_path, make_row):
    # the schema's work columns sit after the seconds, each a nullable integer
    cols = list(ROW_COLUMNS)
    assert cols[cols.index("sec_total") + 1 : cols.index("sec_total") + 1 + len(WORK_COLUMNS)] \
        == list(WORK_COLUMNS)  # fmt: skip
    assert WORK_COLUMNS == (
        "work_sensing_rays", "work_art_gallery_gain_updates", "work_art_gallery_nodes",
        "work_theta_star_expansions", "work_theta_star_los_tests", "work_tsp_moves",
        "work_tsp_lp_iterations", "work_tsp_mip_nodes", "work_merge_evaluations",
    )  # fmt: skip
    rows = [make_row("A|60|merge1|1|2|0"), make_row("A|60|merge1|2|1|0", ok=False)]
    rows[1]["work_tsp_moves"] = None  # a count not known
    write_rows(rows, tmp_path / "new.parquet")
    assert read_rows(tmp_path / "new.parquet")["work_tsp_moves"].isna().tolist() == [False, True]
    # an old file: written by pyarrow without the work columns
    old = pd.DataFrame(rows).drop(columns=list(WORK_COLUMNS))
    old.to_parquet(tmp_path / "old.parquet", index=False)
    df = read_rows(tmp_path / "old.parquet")
    assert tuple(df.columns) == ROW_COLUMNS
    assert all(df[c].isna().all() and df[c].dtype == pd.Int64Dtype() for c in WORK_COLUMNS)
    assert df["cost"].iloc[0] == rows[0]["cost"]
    # any other mismatch is still an error: one work column missing, or another column
    old.join(pd.DataFrame(rows)[["work_tsp_moves"]]).to_parquet(tmp_path / "part.parquet")
    with pytest.raises(ResultsFileError, match="not a result rows table"):
        read_rows(tmp_path / "part.parquet")
    old.drop(columns=["sec_tsp"]).to_parquet(tmp_path / "less.parquet", index=False)
    with pytest.raises(ResultsFileError, match="missing column 'sec_tsp'"):
        read_rows(tmp_path / "less.parquet")


def test_integral_floats_are_accepted_for_int_columns(tmp_path, make_row):
    row = make_row("A|60|merge1|1|2|0")
    row["seed"] = 3.0
    write_rows([row], tmp_path / "r.parquet")
    assert read_rows(tmp_path / "r.parquet")["seed"].tolist() == [3]


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda r: r.pop("sec_tsp"), r"result row 1: missing column 'sec_tsp'"),
        (lambda r: r.update(colour="red"), r"result row 1: unknown column 'colour'"),
        (lambda r: r.update(seed="0"), r"result row 1: column 'seed' expects int64, got '0'"),
        (lambda r: r.update(seed=0.5), r"column 'seed' expects int64"),
        (lambda r: r.update(cost=None), r"column 'cost' expects float64, got None"),
        (lambda r: r.update(feasible=1), r"column 'feasible' expects bool"),
        (lambda r: r.update(env=5), r"column 'env' expects str"),
        (lambda r: r.update(status="done"), r"result row 1: status 'done' is not one of"),
        (lambda r: r.update(method="merge3"), r"result row 1: method 'merge3'"),
        (lambda r: r.update(row_key="A|60|merge1|1|2|0"), r"result row 1: duplicate row_key"),
    ],
)
def test_bad_rows_are_rejected_and_nothing_is_written(tmp_path, make_row, change, match):
    rows = [make_row("A|60|merge1|1|2|0"), make_row("A|60|merge1|2|1|0")]
    change(rows[1])
    with pytest.raises(ResultsFileError, match=match):
        write_rows(rows, tmp_path / "rows.parquet")
    assert os.listdir(tmp_path) == []


def test_failed_write_keeps_the_earlier_rows(tmp_path, monkeypatch, make_row):
    path = tmp_path / "rows.parquet"
    write_rows([make_row("A|60|merge1|1|2|0")], path)
    before = path.read_bytes()
    with pytest.raises(ResultsFileError):
        write_rows([{"row_key": "x"}], path)

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(atomic_module.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        write_rows([make_row("B|85|merge2|1|2|0")], path)
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["rows.parquet"]


def test_read_rows_rejects_a_foreign_table(tmp_path):
    pd.DataFrame({"a": [1]}).to_parquet(tmp_path / "x.parquet")
    with pytest.raises(ResultsFileError, match=r"x\.parquet: not a result rows table"):
        read_rows(tmp_path / "x.parquet")
    (tmp_path / "junk.parquet").write_bytes(b"not parquet")
    with pytest.raises(ResultsFileError, match=r"junk\.parquet: cannot read"):
        read_rows(tmp_path / "junk.parquet")


# -- waypoint tables --------------------------------------------------------------------


def test_waypoint_frame_is_the_waypoint_rows(walls_tours):
    env, tours = walls_tours
    key, tour = next(iter(tours.items()))
    frame = tour_waypoints_frame(env, tour, key)
    rows = waypoint_rows(env, tour)
    assert tuple(frame.columns) == WAYPOINT_COLUMNS
    assert len(frame) == len(tour.polyline) == len(rows)
    got = frame.to_dict("records")
    for g, r in zip(got, rows, strict=True):
        assert g == {
            "row_key": key,
            "seq": r["index"],
            "kind": r["kind"],
            "level": r["level"],
            **{c: r[c] for c in ("x", "y", "z", "x_m", "y_m", "z_m")},
        }
    # independent of waypoint_rows: cell centres, level heights
    k, i, j = tour.polyline.T
    np.testing.assert_array_equal(frame["x"], j + 0.5)
    np.testing.assert_array_equal(frame["y"], i + 0.5)
    np.testing.assert_array_equal(frame["z_m"], env.heights_m[k])
    assert frame["kind"].tolist() == [KIND_NAMES[int(v)] for v in tour.kinds]
    assert frame["seq"].dtype == np.int64 and frame["x"].dtype == np.float64


def test_waypoints_round_trip_exactly(tmp_path, walls_tours):
    env, tours = walls_tours
    frames = [tour_waypoints_frame(env, t, k) for k, t in tours.items()]
    path = tmp_path / "waypoints.parquet"
    write_waypoints(frames, path)
    back = read_waypoints(path)
    pd.testing.assert_frame_equal(back, pd.concat(frames, ignore_index=True))
    for key, tour in tours.items():
        poly, kinds = tour_from_waypoints(back, key)
        assert poly.dtype == np.int64 and kinds.dtype == np.uint8
        np.testing.assert_array_equal(poly, tour.polyline)
        np.testing.assert_array_equal(kinds, tour.kinds)
    with pytest.raises(KeyError, match="no waypoints for row_key 'missing'"):
        tour_from_waypoints(back, "missing")
    with pytest.raises(ResultsFileError, match="repeats seq"):
        write_waypoints([frames[0], frames[0]], tmp_path / "dup.parquet")
    assert not (tmp_path / "dup.parquet").exists()


def test_schema_columns_and_vocabulary_errors(tmp_path, make_row):
    # the timing columns: one per planning stage in pipeline order, then the total
    assert [c for c in ROW_COLUMNS if c.startswith("sec_")] == [
        "sec_sensing", "sec_art_gallery", "sec_theta_star", "sec_tsp", "sec_merge", "sec_total"
    ]  # fmt: skip
    assert all(type(c) is str for c in ROW_COLUMNS)  # plain names, not enum members
    row = make_row("A|60|merge1|1|2|0")
    statuses = r"\['ok', 'infeasible', 'error', 'pruned'\]$"
    with pytest.raises(ResultsFileError, match=r"is not one of " + statuses):
        write_rows([{**row, "status": "done"}], tmp_path / "rows.parquet")
    listed = (r"\['merge1', 'merge2', 'tsp_union', 'whole_map', 'merge1_opt', 'merge2_opt', "
              r"'lawnmower', 'survey_hybrid'\]$")
    with pytest.raises(ResultsFileError, match=r"method 'merge3' is not one of " + listed):
        write_rows([{**row, "method": "merge3"}], tmp_path / "rows.parquet")
