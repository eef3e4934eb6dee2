"""Tests of the result files: Parquet rows and waypoints, results.load, MCAP logs, atomicity."""

from __future__ import annotations

import base64
import json
import math
import os

import numpy as np
import pandas as pd
import pytest
from mcap.reader import make_reader

import dicpp._atomic as atomic_module
from dicpp._atomic import atomic_file
from dicpp.campaign import store as results
from dicpp.io import (
    ROW_COLUMNS,
    ROW_SCHEMA,
    WAYPOINT_COLUMNS,
    McapLog,
    McapLogError,
    ResultsFileError,
    read_config,
    read_grids,
    read_logs,
    read_rows,
    read_timings,
    read_tours,
    read_waypoints,
    tour_from_waypoints,
    tour_waypoints_frame,
    waypoint_rows,
    write_rows,
    write_waypoints,
)
from dicpp.io.mcap_log import SCHEMAS, tour_topic
from dicpp.planning.tour import KIND_COVER, KIND_VIA, PointTable, tour_from_sequence
from dicpp.world import Environment

KIND_NAMES = {0: "depot", 1: "cover", 2: "via"}


@pytest.fixture(scope="module")
def case():
    """A wall with a gap (so tours have via points), three levels, cell_m = 1.7, two tours."""
    occ = np.zeros((3, 7, 9), bool)
    occ[:, :5, 4] = True
    occ[1, 6, 0] = True  # an obstacle on one level only, so the levels' grids differ
    env = Environment(occ, [0, 2.5, 4.1], cell_m=1.7, depot=(0, 1), name="walls")
    pts_a = [[1, 1, 2], [2, 1, 6], [1, 3, 7]]
    pts_b = [[2, 5, 8], [1, 0, 0]]
    table = PointTable.build(env, pts_a + pts_b)
    tour_a = tour_from_sequence(
        table, table.rows(pts_a), perception=0.75, zone="west", levels=(1, 2)
    )
    tour_b = tour_from_sequence(table, table.rows(pts_b), zone="east", levels=(1, 2))
    assert (tour_a.kinds == KIND_VIA).any()  # the wall forces a detour
    return env, {"walls|60|merge1|1|2|0": tour_a, "walls|60|merge2|2|1|0": tour_b}


def make_row(key: str, *, ok: bool = True, job: str = "j") -> dict:
    env, alpha, method, single, two, seed = key.split("|")
    cost = 123.25 if ok else float("nan")
    return {
        "row_key": key,
        "campaign": "c",
        "job": job,
        "env": env,
        "alpha_deg": float(alpha),
        "method": method,
        "single_level": int(single),
        "two_level": int(two),
        "cost": cost,
        "cost_m": cost * 2.0,
        "length": 100.5 if ok else float("nan"),
        "feasible": ok,
        "n_points": 31,
        "n_points_zone1": 12,
        "n_points_zone2": 19,
        "sec_sensing": 0.5,
        "sec_art_gallery": 1.25,
        "sec_theta_star": 0.125,
        "sec_tsp": 3.0,
        "sec_merge": 0.0625,
        "sec_total": 4.9375,
        "cold_stages": "sensing,tsp",
        "tsp_solver": "highs",
        "tsp_gap": 0.0,
        "tsp_optimal": True,
        "seed": int(seed),
        "config_hash": "abc123",
        "dicpp_version": "0.1.0",
        "git_rev": "7f7bcbf",
        "machine_cores": 2,
        "machine_cpu": "x86_64",
        "status": "ok" if ok else "infeasible",
        "message": "" if ok else "zone 2 cannot be covered at level 1",
    }


# -- Parquet rows -----------------------------------------------------------------------


def test_rows_round_trip_keeps_schema_and_nan(tmp_path):
    rows = [make_row("A|60|merge1|1|2|0"), make_row("A|60|merge1|2|1|0", ok=False)]
    path = tmp_path / "rows.parquet"
    write_rows(rows, path)
    df = read_rows(path)
    assert tuple(df.columns) == ROW_COLUMNS
    for col, dt in ROW_SCHEMA.items():
        if dt == "str":
            assert pd.api.types.is_string_dtype(df[col].dtype), col
            assert df[col].dtype != object, col
        else:
            assert df[col].dtype == np.dtype(dt), col
    assert df.to_dict("records")[0] == rows[0]
    bad = df.iloc[1]
    assert math.isnan(bad["cost"]) and math.isnan(bad["cost_m"]) and math.isnan(bad["length"])
    assert bad["status"] == "infeasible" and not bad["feasible"]
    assert bad["message"] == rows[1]["message"]
    write_rows(df, tmp_path / "again.parquet")  # a DataFrame is checked and written the same
    pd.testing.assert_frame_equal(read_rows(tmp_path / "again.parquet"), df)


def test_integral_floats_are_accepted_for_int_columns(tmp_path):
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
def test_bad_rows_are_rejected_and_nothing_is_written(tmp_path, change, match):
    rows = [make_row("A|60|merge1|1|2|0"), make_row("A|60|merge1|2|1|0")]
    change(rows[1])
    with pytest.raises(ResultsFileError, match=match):
        write_rows(rows, tmp_path / "rows.parquet")
    assert os.listdir(tmp_path) == []


def test_failed_write_keeps_the_earlier_rows(tmp_path, monkeypatch):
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


# -- results.load -----------------------------------------------------------------------


def test_load_gathers_all_jobs_and_skips_temp_files(tmp_path, case):
    env, tours = case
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
        poly, kinds = results.tour_from_waypoints(wp, key)
        np.testing.assert_array_equal(poly, tour.polyline)
        np.testing.assert_array_equal(kinds, tour.kinds)


def test_load_done_only_reads_finished_jobs(tmp_path, case):
    env, tours = case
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


# -- waypoint tables --------------------------------------------------------------------


def test_waypoint_frame_is_the_waypoint_rows(case):
    env, tours = case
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


def test_waypoints_round_trip_exactly(tmp_path, case):
    env, tours = case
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


# -- MCAP -------------------------------------------------------------------------------


def expected_enu(env, tour) -> np.ndarray:
    """Metric ENU about the bottom-left corner, computed from the voxels alone."""
    k, i, j = tour.polyline.T
    top = env.shape[0] * env.cell_m
    return np.stack([(j + 0.5) * env.cell_m, top - (i + 0.5) * env.cell_m, env.heights_m[k]], 1)


CONFIG = "env:\n  name: walls\nfov:\n  alpha_deg: 60.0\nseed: 0\n"


@pytest.fixture(scope="module")
def mcap_file(case, tmp_path_factory):
    env, tours = case
    path = tmp_path_factory.mktemp("mcap") / "log.mcap"
    clock = iter(range(1_000, 10**6, 1_000))
    with McapLog(path, clock=lambda: next(clock)) as log:
        log.add_environment(env)
        for n, (key, tour) in enumerate(tours.items()):
            log.add_tour(env, tour, key, color_by="level" if n == 0 else "kind")
        log.log("INFO", "tour west: 3 points")
        log.log("warning", "gurobi licence too small, using highs")
        log.log(4, "zone east infeasible")
        log.timings({"sensing": 0.5, "tsp": 2}, key="walls|60|merge1|1|2|0")
        log.timings({"total": 3.25})
        log.attach_config(CONFIG)
    return path


def raw_messages(path):
    with open(path, "rb") as fh:
        return [(s, c, json.loads(m.data)) for s, c, m in make_reader(fh).iter_messages()]


def test_mcap_tours_round_trip_exactly(mcap_file, case):
    env, tours = case
    back = read_tours(mcap_file)
    assert list(back) == list(tours)
    for key, tour in tours.items():
        t = back[key]
        assert t.voxels.dtype == np.int64
        np.testing.assert_array_equal(t.voxels, tour.polyline)
        assert t.kinds.tolist() == [KIND_NAMES[int(v)] for v in tour.kinds]
        np.testing.assert_array_equal(t.levels, tour.polyline[:, 0])
        np.testing.assert_array_equal(t.xyz_m, expected_enu(env, tour))  # exact floats
        xyz, kinds = back[key][:2]  # unpacks as (polyline_xyz_m, kinds)
        assert xyz.shape == (len(tour.polyline), 3) and len(kinds) == len(xyz)
        assert t.metadata["zone"] == tour.zone
        assert float(t.metadata["cost"]) == tour.cost
        assert json.loads(t.metadata["levels"]) == list(tour.levels)


def test_mcap_channels_schemas_and_encodings(mcap_file, case):
    env, tours = case
    with open(mcap_file, "rb") as fh:
        summary = make_reader(fh).get_summary()
    channels = {c.topic: c for c in summary.channels.values()}
    want = {f"/map/level_{k}": "foxglove.Grid" for k in range(env.n_levels)}
    want.update({tour_topic(k): "foxglove.SceneUpdate" for k in tours})
    want.update({"/log": "foxglove.Log", "/timings": "dicpp.Timings"})
    assert {t: summary.schemas[c.schema_id].name for t, c in channels.items()} == want
    assert {c.message_encoding for c in channels.values()} == {"json"}
    assert {s.encoding for s in summary.schemas.values()} == {"jsonschema"}
    for s in summary.schemas.values():
        assert json.loads(s.data)["title"] == s.name
    counts = summary.statistics.channel_message_counts
    assert counts[channels["/log"].id] == 3 and counts[channels["/timings"].id] == 2
    assert tour_topic("walls|60|merge1|1|2|0") == "/tours/walls_60_merge1_1_2_0"


def conforms(msg, schema, where="msg"):
    """Every field of ``msg`` is declared by the JSON schema, with the declared type."""
    if "oneOf" in schema:
        assert msg in [o["const"] for o in schema["oneOf"]], where
        return
    kind = schema["type"]
    if kind == "object":
        assert isinstance(msg, dict), where
        props = schema.get("properties")
        for k, v in msg.items():
            if props is None:
                conforms(v, schema["additionalProperties"], f"{where}.{k}")
            else:
                assert k in props, f"{where}: field {k!r} is not in the schema"
                conforms(v, props[k], f"{where}.{k}")
    elif kind == "array":
        assert isinstance(msg, list), where
        for n, v in enumerate(msg):
            conforms(v, schema["items"], f"{where}[{n}]")
    elif kind == "number":
        assert isinstance(msg, int | float) and not isinstance(msg, bool), where
    elif kind == "integer":
        assert isinstance(msg, int) and not isinstance(msg, bool), where
        assert schema.get("minimum", -math.inf) <= msg <= schema.get("maximum", math.inf), where
    elif kind == "string":
        assert isinstance(msg, str), where
    elif kind == "boolean":
        assert isinstance(msg, bool), where
    else:
        raise AssertionError(f"{where}: unknown type {kind}")


def test_messages_conform_to_the_foxglove_schemas(mcap_file):
    msgs = raw_messages(mcap_file)
    assert len(msgs) == 3 + 2 + 3 + 2
    for schema, channel, msg in msgs:
        conforms(msg, json.loads(schema.data), channel.topic)
    # the field names of Foxglove's published schemas (docs.foxglove.dev message-schemas)
    grid = SCHEMAS["foxglove.Grid"]["properties"]
    assert set(grid) == {"timestamp", "frame_id", "pose", "column_count", "cell_size",
                         "row_stride", "cell_stride", "fields", "data"}  # fmt: skip
    entity = SCHEMAS["foxglove.SceneUpdate"]["properties"]["entities"]["items"]["properties"]
    assert set(entity) == {"timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata",
                           "arrows", "cubes", "spheres", "cylinders", "lines", "triangles",
                           "texts", "models"}  # fmt: skip
    assert set(SCHEMAS["foxglove.Log"]["properties"]) == {
        "timestamp", "level", "message", "name", "file", "line"
    }  # fmt: skip


def test_grid_messages_hold_the_levels(mcap_file, case):
    env, _ = case
    rows, cols = env.shape
    grids = {c.topic: m for s, c, m in raw_messages(mcap_file) if s.name == "foxglove.Grid"}
    assert len(grids) == env.n_levels
    for k in range(env.n_levels):
        g = grids[f"/map/level_{k}"]
        data = base64.b64decode(g["data"])
        assert g["column_count"] == cols and g["row_stride"] == cols and g["cell_stride"] == 1
        assert len(data) // g["row_stride"] == rows and len(data) == rows * cols
        assert g["cell_size"] == {"x": env.cell_m, "y": env.cell_m}
        assert g["pose"]["position"] == {"x": 0.0, "y": 0.0, "z": env.heights_m[k]}
        assert g["fields"] == [{"name": "occupancy", "offset": 0, "type": 1}]  # UINT8
        cells = np.frombuffer(data, np.uint8).reshape(rows, cols)
        # Grid rows run north (+y) from the bottom-left corner: the map's last row first.
        np.testing.assert_array_equal(cells, np.where(env.occ[k], 100, 0)[::-1])
    back = read_grids(mcap_file)
    assert sorted(back) == list(range(env.n_levels))
    for k, occ in back.items():
        np.testing.assert_array_equal(occ, env.occ[k])


def test_scene_update_draws_line_strip_and_spheres(mcap_file, case):
    env, tours = case
    scenes = {c.topic: m for s, c, m in raw_messages(mcap_file) if s.name == "foxglove.SceneUpdate"}
    for n, (key, tour) in enumerate(tours.items()):
        (entity,) = scenes[tour_topic(key)]["entities"]
        assert entity["id"] == key and entity["frame_id"] == "map"
        (line,) = entity["lines"]
        assert line["type"] == 0  # LINE_STRIP
        pts = np.array([[p["x"], p["y"], p["z"]] for p in line["points"]])
        np.testing.assert_array_equal(pts, expected_enu(env, tour))
        colours = [tuple(c.values()) for c in line["colors"]]
        assert len(colours) == len(pts)
        groups = tour.polyline[:, 0] if n == 0 else tour.kinds  # by level, then by kind
        by_group = {}
        for g, c in zip(groups.tolist(), colours, strict=True):
            assert by_group.setdefault(g, c) == c  # one colour per level (kind)
        assert len(set(by_group.values())) == len(by_group)  # distinct between them
        cover = tour.kinds == KIND_COVER
        spheres = np.array([[s["pose"]["position"][a] for a in "xyz"] for s in entity["spheres"]])
        np.testing.assert_array_equal(spheres, expected_enu(env, tour)[cover])
        keys = [kv["key"] for kv in entity["metadata"]]
        assert len(keys) == len(set(keys))  # Foxglove: keys must be unique


def test_logs_timings_and_config(mcap_file):
    assert read_logs(mcap_file) == [
        ("INFO", "tour west: 3 points"),
        ("WARNING", "gurobi licence too small, using highs"),
        ("ERROR", "zone east infeasible"),
    ]
    logs = [m for s, c, m in raw_messages(mcap_file) if c.topic == "/log"]
    assert [m["level"] for m in logs] == [2, 3, 4] and {m["name"] for m in logs} == {"dicpp"}
    assert read_timings(mcap_file) == [
        ("walls|60|merge1|1|2|0", {"sensing": 0.5, "tsp": 2.0}),
        ("", {"total": 3.25}),
    ]
    assert read_config(mcap_file) == CONFIG
    with open(mcap_file, "rb") as fh:
        (att,) = list(make_reader(fh).iter_attachments())
    assert (att.name, att.media_type) == ("config.yaml", "application/yaml")


def test_crash_inside_the_log_leaves_no_file(tmp_path, case):
    env, tours = case
    path = tmp_path / "log.mcap"
    with pytest.raises(RuntimeError, match="solver died"):
        with McapLog(path) as log:
            log.add_environment(env)
            log.log("INFO", "started")
            raise RuntimeError("solver died")
    assert os.listdir(tmp_path) == []
    # an earlier log at the path survives a crashed rewrite
    with McapLog(path) as log:
        log.log("INFO", "first run")
    before = path.read_bytes()
    with pytest.raises(KeyboardInterrupt):
        with McapLog(path) as log:
            log.log("INFO", "second run")
            raise KeyboardInterrupt
    assert path.read_bytes() == before and os.listdir(tmp_path) == ["log.mcap"]
    assert read_logs(path) == [("INFO", "first run")]


def test_bad_calls_are_rejected(tmp_path, case):
    env, tours = case
    key, tour = next(iter(tours.items()))
    with pytest.raises(McapLogError, match="inside a 'with' block"):
        McapLog(tmp_path / "a.mcap").log("INFO", "x")
    with McapLog(tmp_path / "a.mcap") as log:
        log.add_tour(env, tour, key)
        with pytest.raises(McapLogError, match="already added"):
            log.add_tour(env, tour, key)
        with pytest.raises(McapLogError, match="log level"):
            log.log("LOUD", "x")
        with pytest.raises(McapLogError, match="'tsp' is not finite"):
            log.timings({"tsp": float("nan")})
        with pytest.raises(McapLogError, match="color_by"):
            log.add_tour(env, tour, "other", color_by="zone")
        log.attach_config("a: 1\n")
        with pytest.raises(McapLogError, match="already attached"):
            log.attach_config("a: 2\n")
        # two keys that sanitise to the same topic still get their own
        log.add_tour(env, tour, "k|1")
        log.add_tour(env, tour, "k_1")
    back = read_tours(tmp_path / "a.mcap")
    assert sorted(back) == sorted([key, "k|1", "k_1"])
    with pytest.raises(McapLogError, match="no config.yaml attachment"):
        with McapLog(tmp_path / "b.mcap"):
            pass
        read_config(tmp_path / "b.mcap")
    (tmp_path / "c.mcap").write_bytes(b"garbage")
    with pytest.raises(McapLogError, match=r"c\.mcap: not a readable MCAP log"):
        read_tours(tmp_path / "c.mcap")


def test_atomic_file_keeps_the_earlier_file_on_error(tmp_path):
    path = tmp_path / "f.txt"
    path.write_text("old")
    with pytest.raises(ValueError, match="boom"):
        with atomic_file(path, "w") as fh:
            fh.write("new, half written")
            raise ValueError("boom")
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["f.txt"]
