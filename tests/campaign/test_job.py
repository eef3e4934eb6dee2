"""Campaign jobs end to end on a small custom map: rows, files, cache, resume, sweeps."""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dicpp.campaign.job as campaign
import dicpp.campaign.planned as planned
import dicpp.campaign.provenance as provenance
from dicpp.campaign.cache import StageCache
from dicpp.campaign.config import (
    EnvConfig,
    FovConfig,
    HeightsConfig,
    JobConfig,
    MergeConfig,
    TspConfig,
    config_hash,
)
from dicpp.campaign.job import load_env, run_job
from dicpp.campaign.rows import CLOCK_NOTE, grid_table
from dicpp.campaign.store import load
from dicpp.errors import ConfigError, TourValidationError
from dicpp.io.mcap_log import read_config, read_logs, read_tours
from dicpp.io.results import ROW_COLUMNS, read_rows, read_waypoints, tour_from_waypoints
from dicpp.planning.options import Method, PlanOptions
from dicpp.planning.tour import validate
from dicpp.world import Environment, save
from tests.maps import split_at_column

ROOT = Path(__file__).resolve().parents[2]


def small_env() -> Environment:
    """12 x 16 cells, 4 levels; west type 1 (two blocks), east type 2 (a roof on a pillar)."""
    occ = np.zeros((4, 12, 16), bool)
    occ[0:2, 3:6, 3:5] = True
    occ[0:3, 8:10, 1:3] = True
    occ[2:, 4:8, 10:14] = True
    occ[0:2, 4, 10] = True
    div = split_at_column((12, 16), 8)
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="small", division=div)


@pytest.fixture(scope="module")
def map_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("maps") / "small"
    save(small_env(), d)
    return d


def cfg_for(map_dir: Path, method: str, **heights) -> JobConfig:
    return JobConfig(
        env=EnvConfig(name="small", path=str(map_dir)),
        fov=FovConfig(alpha_deg=85.0),
        merge=MergeConfig(method=Method(method)),
        heights=HeightsConfig(**heights),
    )


def test_job_rows_files_and_round_trip(map_dir, tmp_path):
    env = small_env()
    out = run_job(cfg_for(map_dir, "merge2"), tmp_path / "job", cache_dir=tmp_path / "cache")
    rows = out.rows
    assert out.status == "done" and list(rows.columns) == list(ROW_COLUMNS)
    # levels 1..3: 3 SingleHeight rows x 3 TwoHeights columns
    assert sorted(zip(rows.single_level, rows.two_level, strict=True)) == [
        (s, t) for s in (1, 2, 3) for t in (1, 2, 3)
    ]
    assert set(rows.status) == {"ok"} and rows.row_key.is_unique
    assert set(rows.cold_stages) == {"sensing,art_gallery,theta_star,tsp,merge"}
    wp = read_waypoints(out.paths["waypoints"])
    mc = read_tours(out.paths["mcap"])
    assert set(mc) == set(rows.row_key) == set(out.tours) == set(wp.row_key)
    for r in rows.itertuples():
        tour = out.tours[r.row_key]
        validate(env, tour, np.ones(env.shape, bool), alpha_deg=85.0)  # independently
        assert r.cost == tour.cost and r.cost_m == 2.0 * tour.cost and r.length == tour.length
        assert r.n_points == tour.n_points == r.n_points_zone1 + r.n_points_zone2
        poly, kinds = tour_from_waypoints(wp, r.row_key)
        assert np.array_equal(poly, tour.polyline) and np.array_equal(kinds, tour.kinds)
        assert np.array_equal(mc[r.row_key].voxels, tour.polyline)
        stages = [r.sec_sensing, r.sec_art_gallery, r.sec_theta_star, r.sec_tsp, r.sec_merge]
        assert r.sec_total == pytest.approx(sum(stages))
    best = rows.loc[rows.cost.idxmin()]
    assert out.best == (best.row_key, best.cost)
    assert f"{best.cost:.2f}*" in out.table
    assert "method: merge2" in read_config(out.paths["mcap"])
    done = json.loads(out.paths["done"].read_text())
    assert done["status"] == "done" and done["config_hash"] == rows.config_hash.iloc[0]


def test_resume_force_and_shared_cache(map_dir, tmp_path):
    cache = tmp_path / "cache"
    cfg = cfg_for(map_dir, "merge1")
    first = run_job(cfg, tmp_path / "m1", cache_dir=cache)
    done1 = first.paths["done"].read_text()
    again = run_job(cfg, tmp_path / "m1", cache_dir=cache)
    assert again.status == "skipped" and again.cold_stages == ()
    assert first.paths["done"].read_text() == done1  # nothing rewritten
    assert again.rows.equals(first.rows)
    forced = run_job(cfg, tmp_path / "m1", cache_dir=cache, force=True)
    assert forced.status == "done" and forced.cold_stages == ("merge",)
    assert set(read_rows(forced.paths["rows"]).cold_stages) == {"merge"}
    # same costs and the same recorded (cold) stage seconds, from the cache
    assert np.array_equal(forced.rows.cost, first.rows.cost)
    assert np.array_equal(forced.rows.sec_theta_star, first.rows.sec_theta_star)
    # another method of the same (env, fov) shares the zone tours ...
    tsp_union = run_job(cfg_for(map_dir, "tsp_union"), tmp_path / "tu", cache_dir=cache)
    assert tsp_union.cold_stages == ("merge",)
    # ... and the baseline shares the coverage sets
    whole = run_job(cfg_for(map_dir, "whole_map"), tmp_path / "wm", cache_dir=cache)
    assert whole.cold_stages == ("art_gallery", "theta_star", "tsp")
    w = whole.rows
    assert list(w.single_level) == [-1, -1, -1] and list(w.two_level) == [1, 2, 3]
    assert set(w.n_points_zone1) == {-1} and set(w.status) == {"ok"}
    # a different seed is a different configuration: computed again
    cfg.seed = 1
    assert run_job(cfg, tmp_path / "m1", cache_dir=cache).status == "done"


def test_jobs_differing_only_in_the_tsp_share_the_table_stage(map_dir, tmp_path):
    """No TSP runs in the table stage: another TSP method reuses its covering sets and
    Theta* table, and its TSPs run again."""
    cache = tmp_path / "cache"
    cfg = cfg_for(map_dir, "whole_map")
    first = run_job(cfg, tmp_path / "a", cache_dir=cache)
    assert first.cold_stages == ("sensing", "art_gallery", "theta_star", "tsp")
    cfg.tsp = TspConfig(method="heuristic")
    other = run_job(cfg, tmp_path / "b", cache_dir=cache)
    assert other.status == "done" and other.cold_stages == ("tsp",)
    assert np.array_equal(other.rows.n_points, first.rows.n_points)
    assert np.array_equal(other.rows.sec_theta_star, first.rows.sec_theta_star)
    assert set(other.rows.tsp_solver) != {"gurobi"}  # its own TSPs, not the first job's


def test_single_pair_matches_the_grid(map_dir, tmp_path):
    cache = tmp_path / "cache"
    grid = run_job(cfg_for(map_dir, "merge2"), tmp_path / "grid", cache_dir=cache).rows
    one = run_job(cfg_for(map_dir, "merge2", single=3, two=2), tmp_path / "one", cache_dir=cache)
    assert one.job == "small-fov85-merge2-s3-t2"
    assert len(one.rows) == 1
    r = one.rows.iloc[0]
    assert (r.single_level, r.two_level) == (3, 2)
    # the full zone stage is cached, so the pair is read from it: only the merge ran
    assert one.cold_stages == ("merge",)
    cell = grid[(grid.single_level == 3) & (grid.two_level == 2)].iloc[0]
    assert r.cost == cell.cost and r.row_key == cell.row_key


def test_failed_validation_is_an_error_row(map_dir, tmp_path, monkeypatch):
    real = planned.validate
    bad = {"n": 0}

    def flaky(env, tour, ground, *, alpha_deg):
        bad["n"] += 1
        if bad["n"] == 2:
            raise TourValidationError("tour x: segment 3 crosses an obstacle")
        return real(env, tour, ground, alpha_deg=alpha_deg)

    monkeypatch.setattr(planned, "validate", flaky)
    out = run_job(cfg_for(map_dir, "merge1"), tmp_path / "job", cache_dir=tmp_path / "cache")
    err = out.rows[out.rows.status == "error"]
    assert len(err) == 1 and "segment 3 crosses" in err.message.iloc[0]
    assert np.isnan(err.cost.iloc[0])
    key = err.row_key.iloc[0]
    assert key not in out.tours and key not in set(read_waypoints(out.paths["waypoints"]).row_key)
    assert key not in read_tours(out.paths["mcap"])
    assert "ERR" in out.table


def test_bad_jobs_raise_before_writing(map_dir, tmp_path):
    with pytest.raises(ConfigError, match="heights.single"):
        run_job(cfg_for(map_dir, "merge2", single=4), tmp_path / "j", cache_dir=tmp_path / "c")
    undivided = small_env().replace(division=None)
    save(undivided, tmp_path / "plain")
    cfg = cfg_for(tmp_path / "plain", "merge1")
    with pytest.raises(ConfigError, match="whole_map"):
        run_job(cfg, tmp_path / "j", cache_dir=tmp_path / "c")
    assert not (tmp_path / "j").exists()


def test_jobs_differing_in_seed_get_their_own_folders(map_dir, tmp_path, caplog):
    cache, runs = tmp_path / "cache", tmp_path / "runs"
    cfg0 = cfg_for(map_dir, "merge2", single=3, two=2)
    cfg1 = cfg_for(map_dir, "merge2", single=3, two=2)
    cfg1.seed = 1
    assert (cfg0.job_name, cfg1.job_name) == ("small-fov85-merge2-s3-t2",
                                              "small-fov85-merge2-s3-t2-seed1")  # fmt: skip
    assert run_job(cfg0, runs / cfg0.job_name, cache_dir=cache).status == "done"
    assert run_job(cfg1, runs / cfg1.job_name, cache_dir=cache).status == "done"
    for cfg in (cfg0, cfg1):  # neither overwrote the other
        rows = read_rows(runs / cfg.job_name / "rows.parquet")
        assert list(rows.seed) == [cfg.seed] and list(rows.job) == [cfg.job_name]
        assert run_job(cfg, runs / cfg.job_name, cache_dir=cache).status == "skipped"
    assert {r.job for r in load(runs, done_only=True).itertuples()} == {
        cfg0.job_name, cfg1.job_name
    }
    # a folder holding another configuration's results is replaced whole, and says so
    with caplog.at_level(logging.INFO, logger="dicpp"):
        out = run_job(cfg1, runs / cfg0.job_name, cache_dir=cache)
    said = [r.getMessage() for r in caplog.records]
    assert out.status == "done" and any("replacing the results of" in s for s in said)
    assert set(read_rows(out.paths["rows"]).config_hash) == {config_hash(cfg1)}
    assert json.loads(out.paths["done"].read_text())["config_hash"] == config_hash(cfg1)


def test_disabling_gurobi_changes_cache_key_and_resume_record(map_dir, tmp_path, monkeypatch):
    monkeypatch.delenv("DICPP_DISABLE_GUROBI", raising=False)
    env = small_env()
    stages = StageCache(tmp_path / "cache")
    args = (env, 85.0, None)

    def opts(m: str) -> PlanOptions:
        return PlanOptions(K=1, perception=0.0, tsp_method=m, tsp_time_limit=None, seed=0)

    methods = ("local", "certified", "gurobi", "heuristic")
    keys = {m: stages._plan_key(*args, opts(m)) for m in methods}
    record = campaign._done_record(cfg_for(map_dir, "merge1"), "h", "e")
    cfg = cfg_for(map_dir, "merge1", single=2, two=2)
    assert run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache").status == "done"
    monkeypatch.setenv("DICPP_DISABLE_GUROBI", "1")
    for m in ("local", "certified", "gurobi"):
        assert stages._plan_key(*args, opts(m)) != keys[m]
    assert stages._plan_key(*args, opts("heuristic")) == keys["heuristic"]  # never uses it
    assert campaign._done_record(cfg_for(map_dir, "merge1"), "h", "e") != record
    again = run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    assert again.status == "done" and "tsp" in again.cold_stages  # not served the old tours


def test_resume_ignores_git_rev_but_not_source_hash(map_dir, tmp_path, monkeypatch):
    cfg = cfg_for(map_dir, "merge1", single=1, two=1)
    job, cache = tmp_path / "job", tmp_path / "cache"
    first = run_job(cfg, job, cache_dir=cache)
    rev = json.loads(first.paths["done"].read_text())["git_rev"]
    assert set(first.rows.git_rev) == {rev}  # still recorded as provenance
    monkeypatch.setattr(provenance, "_git_rev", lambda: "0123456789ab")  # e.g. a README commit
    assert run_job(cfg, job, cache_dir=cache).status == "skipped"
    real = campaign.code_version()
    monkeypatch.setattr(campaign, "code_version", lambda: {**real, "source_hash": "0" * 16})
    redone = run_job(cfg, job, cache_dir=cache)
    assert redone.status == "done"
    assert json.loads(redone.paths["done"].read_text())["git_rev"] == "0123456789ab"


def test_progress_is_logged_into_the_mcap_and_never_printed(map_dir, tmp_path, capsys):
    """With the logging left unconfigured nothing reaches the console, yet log.mcap has it all."""
    top = logging.getLogger("dicpp")
    before = (top.level, top.propagate, list(top.handlers))
    out = run_job(cfg_for(map_dir, "merge2"), tmp_path / "job", cache_dir=tmp_path / "cache")
    assert capsys.readouterr() == ("", "")
    assert (top.level, top.propagate, list(top.handlers)) == before
    lines = [text for level, text in read_logs(out.paths["mcap"]) if level == "INFO"]
    assert lines[0] == f"planning small at 85 deg, merge2, cache {tmp_path / 'cache'}"
    zone_lines = [ln for ln in lines if " levels (" in ln]
    assert len(zone_lines) == 6  # 3 SingleHeight plans of the west, 3 TwoHeights of the east
    assert all(ln.startswith("small 85 deg ") and "points" in ln for ln in zone_lines)
    best = out.rows.loc[out.rows.cost.idxmin()]
    where = f"(({best.single_level}, {best.two_level}), {float(best.cost)!r})"
    assert [ln for ln in lines if "merged tours" in ln] == [
        f"small 85 deg merge2: 9 merged tours, best {where}"
    ]


def test_load_env_rejects_an_unknown_builtin():
    with pytest.raises(ConfigError, match="env.name"):
        load_env(JobConfig(env=EnvConfig(name="Q")))


def test_grid_table_marks_the_minimum():
    import pandas as pd

    df = pd.DataFrame({"single_level": [-1, -1], "two_level": [1, 3], "cost": [5.0, 4.0],
                       "status": ["ok", "ok"]})
    lines = grid_table(df).splitlines()
    assert lines[0].split() == ["h1", "h1,3"]
    assert lines[1].split() == ["whole", "map", "5.00", "4.00*"]
    # the pair (h, K) reads hK when h == K, else h{min},{max}
    df = pd.DataFrame({"single_level": [-1] * 3, "two_level": [1, 2, 3],
                       "cost": [5.0, 4.0, 6.0], "status": ["ok"] * 3})
    assert grid_table(df, K=2).splitlines()[0].split() == ["h1,2", "h2", "h2,3"]


def test_labels_follow_the_fixed_level_K(map_dir, tmp_path):
    """A K = 2 job: its grid's columns and its summary name the pairs (h, 2) as h1,2, h2, h2,3."""
    out = run_job(cfg_for(map_dir, "merge2", K=2), tmp_path / "job", cache_dir=tmp_path / "c")
    assert out.job == "small-fov85-merge2-K2" and out.K == 2
    lines = out.table.splitlines()
    assert lines[1].split() == ["h1,2", "h2", "h2,3"]
    assert [ln.split()[:2] for ln in lines[2:]] == [["Single", f"h{s}"] for s in (1, 2, 3)]
    best = out.rows[out.rows.row_key == out.best[0]].iloc[0]
    pair = {1: "h1,2", 2: "h2", 3: "h2,3"}[int(best.two_level)]
    assert f"best {best.cost:.2f} at Single h{int(best.single_level)} x {pair};" in out.summary()


def _sweep(map_dir: Path, sweep_dir: Path, cache: Path, *extra: str) -> subprocess.CompletedProcess:
    cmd = [
        sys.executable, "run.py", "-m", "env=custom", f"env.path={map_dir}", "fov=85",
        "merge=1,2", f"hydra.sweep.dir={sweep_dir}", "hydra.launcher.n_jobs=2", *extra,
    ]
    env = {**os.environ, "DICPP_CACHE": str(cache)}
    res = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    return res


@pytest.mark.slow
def test_multirun_sweep_round_trip_and_resume(map_dir, tmp_path):
    sweep, cache = tmp_path / "sweep", tmp_path / "cache"
    res = _sweep(map_dir, sweep, cache)
    assert "Joblib.Parallel(n_jobs=2," in res.stdout + res.stderr
    jobs = {"small-fov85-merge1", "small-fov85-merge2"}
    summary = [ln for ln in res.stdout.splitlines() if ln.startswith("small-fov85-merge")]
    assert {ln.split(":")[0] for ln in summary} == jobs and len(summary) == 2
    for j in jobs:
        assert (sweep / j / ".hydra" / "config.yaml").is_file()
        assert (sweep / j / ".hydra" / "overrides.yaml").is_file()
    rows = load(sweep)
    assert len(rows) == 18 and set(rows.job) == jobs and set(rows.status) == {"ok"}
    env = small_env()
    for j in jobs:
        wp = read_waypoints(sweep / j / "waypoints.parquet")
        mc = read_tours(sweep / j / "log.mcap")
        sub = rows[rows.job == j]
        assert set(mc) == set(sub.row_key) == set(wp.row_key)
        for r in sub.itertuples():
            poly, kinds = tour_from_waypoints(wp, r.row_key)
            assert np.array_equal(mc[r.row_key].voxels, poly)
            assert mc[r.row_key].kinds.tolist() == [
                {0: "depot", 1: "cover", 2: "via"}[int(k)] for k in kinds
            ]
            length = np.sqrt((np.diff(env.z[poly[:, 0]]) ** 2)
                             + (np.diff(poly[:, 1]) ** 2) + (np.diff(poly[:, 2]) ** 2)).sum()
            assert length == pytest.approx(r.length, rel=1e-12)
    done = {j: (sweep / j / "done.json").read_text() for j in jobs}

    # The same sweep again computes nothing: both jobs report up to date, files untouched.
    res2 = _sweep(map_dir, sweep, cache)
    assert res2.stdout.count("skipped (up to date)") == 2
    assert {j: (sweep / j / "done.json").read_text() for j in jobs} == done

    # force=true recomputes the jobs; the zone tours come from the stage cache.
    _sweep(map_dir, sweep, cache, "force=true")
    again = load(sweep)
    assert set(again.cold_stages) == {"merge"}
    assert np.array_equal(again.sort_values("row_key").cost, rows.sort_values("row_key").cost)
    assert {j: json.loads((sweep / j / "done.json").read_text())["cold_stages"]
            for j in jobs} == {j: ["merge"] for j in jobs}


def test_rows_say_when_a_tsp_clock_decided_the_tour(map_dir, tmp_path):
    """The default reads no clock; a safety-net limit that fires is named in the rows."""
    # a narrow cone at level 1 needs many covering points, so every TSP reaches a clock check
    base = dataclasses.replace(cfg_for(map_dir, "tsp_union", single=1, two=1),
                               fov=FovConfig(alpha_deg=30.0))  # fmt: skip
    plain = run_job(base, tmp_path / "a", cache_dir=tmp_path / "cache")
    assert set(plain.rows.message) == {""} and min(plain.rows.n_points) > 20
    clocked = dataclasses.replace(base, tsp=TspConfig(time_limit=1e-9))
    out = run_job(clocked, tmp_path / "b", cache_dir=tmp_path / "cache")
    assert set(out.rows.status) == {"ok"} and set(out.rows.message) == {CLOCK_NOTE}
