"""Tests of dicpp.campaign.store's loaders over job folders of Parquet files."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dicpp.campaign import store as results
from dicpp.errors import ResultsFileError
from dicpp.io import (
    ROW_COLUMNS,
    WAYPOINT_COLUMNS,
    tour_from_waypoints,
    tour_waypoints_frame,
    write_rows,
    write_waypoints,
)

# -- results.load -----------------------------------------------------------------------


def test_load_gathers_all_jobs_and_skips_temp_files(tmp_path, walls_tours, make_row):
    env, tours = walls_tours
    runs = tmp_path / "runs" / "camp"
    write_rows([make_row("A|60|merge1|1|2|0", job="j1"), make_row("A|60|merge1|2|1|0", job="j1")],
               runs / "j1" / "rows.parquet")  # fmt: skip
    write_rows(
        [make_row("B|85|whole_map|-1|1|0", ok=False, job="j2")], runs / "j2" / "rows.parquet"
    )
    # What a killed writer leaves behind, and a copy inside Hydra's hidden folder.
    (runs / "j2" / ".rows.parquet.x81k.tmp").write_bytes(b"half a file")
    (runs / "j3").mkdir()
    (runs / "j3" / ".rows.parquet.q2.tmp").write_bytes(b"")
    write_rows([make_row("C|60|merge1|1|2|0")], runs / "j1" / ".hydra" / "rows.parquet")

    df = results.load(tmp_path)
    assert df["row_key"].tolist() == [
        "A|60|merge1|1|2|0",
        "A|60|merge1|2|1|0",
        "B|85|whole_map|-1|1|0",
    ]
    assert df["job"].tolist() == ["j1", "j1", "j2"]
    assert tuple(df.columns) == ROW_COLUMNS
    assert df["seed"].dtype == np.int64 and df["feasible"].dtype == bool
    assert math.isnan(df["cost"].iloc[2])

    (key_a, tour_a), (key_b, tour_b) = tours.items()
    write_waypoints([tour_waypoints_frame(env, tour_a, key_a)], runs / "j1" / "waypoints.parquet")
    write_waypoints([tour_waypoints_frame(env, tour_b, key_b)], runs / "j2" / "waypoints.parquet")
    wp = results.load_waypoints(tmp_path)
    assert wp["row_key"].unique().tolist() == [key_a, key_b]
    for key, tour in tours.items():
        poly, kinds = tour_from_waypoints(wp, key)
        np.testing.assert_array_equal(poly, tour.polyline)
        np.testing.assert_array_equal(kinds, tour.kinds)


def test_load_done_only_reads_finished_jobs(tmp_path, walls_tours, make_row):
    env, tours = walls_tours
    tour = next(iter(tours.values()))
    runs = tmp_path / "runs" / "camp"
    status = {"done": '{"status": "done", "config_hash": "x"}', "running": '{"status": "running"}',
              "broken": '{"status": "do', "missing": None}  # fmt: skip
    for n, (job, text) in enumerate(status.items()):
        key = f"A|60|merge1|1|{n + 1}|0"
        write_rows([make_row(key, job=job)], runs / job / results.ROWS_FILE)
        wp_file = runs / job / results.WAYPOINTS_FILE
        write_waypoints([tour_waypoints_frame(env, tour, key)], wp_file)
        if text is not None:
            (runs / job / results.DONE_FILE).write_text(text)
    assert results.load(tmp_path)["job"].tolist() == ["broken", "done", "missing", "running"]
    done = results.load(tmp_path, done_only=True)
    assert done["job"].tolist() == ["done"] and tuple(done.columns) == ROW_COLUMNS
    wp = results.load_waypoints(tmp_path, done_only=True)
    assert wp["row_key"].unique().tolist() == ["A|60|merge1|1|1|0"]
    assert len(results.load_waypoints(tmp_path)["row_key"].unique()) == 4
    # a done.json that is valid JSON but not an object is not done either
    (runs / "done" / results.DONE_FILE).write_text("[1, 2]")
    assert len(results.load(tmp_path, done_only=True)) == 0
    assert len(results.load_waypoints(tmp_path, done_only=True)) == 0


def test_load_of_an_empty_folder_has_the_schema(tmp_path):
    df = results.load(tmp_path)
    assert len(df) == 0 and tuple(df.columns) == ROW_COLUMNS
    assert df["cost"].dtype == np.float64 and df["n_points"].dtype == np.int64
    wp = results.load_waypoints(tmp_path)
    assert len(wp) == 0 and tuple(wp.columns) == WAYPOINT_COLUMNS
    with pytest.raises(ResultsFileError, match=r"nope: results folder does not exist"):
        results.load(tmp_path / "nope")
