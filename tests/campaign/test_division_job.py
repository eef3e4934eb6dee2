"""Campaign jobs whose division is searched for (``env.division=auto``, ``zones: auto``)."""

from __future__ import annotations

import dataclasses
import itertools
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

import dicpp.campaign.planned as planned
from dicpp.campaign.config import EnvConfig, FovConfig, JobConfig, MergeConfig, config_hash
from dicpp.campaign.job import load_env, run_job
from dicpp.campaign.rows import grid_table
from dicpp.errors import ConfigError
from dicpp.io.results import (
    ROW_COLUMNS,
    WORK_COLUMNS,
    read_rows,
    read_waypoints,
    tour_from_waypoints,
)
from dicpp.planning.division import search_division
from dicpp.planning.options import Method
from dicpp.planning.tour import validate
from dicpp.world import load, save
from dicpp.world.division_candidates import check_candidate
from tests.campaign.test_job import small_env

ALPHA = 85.0
# small enough for the tests: at most three zones, two full plans
SEARCH = {"n_full": 2, "max_zones": 3, "beam": 2, "stride": 4}


@pytest.fixture(autouse=True)
def _small_search(monkeypatch):
    monkeypatch.setattr(planned, "AUTO_SEARCH", dict(SEARCH))


@pytest.fixture(scope="module")
def map_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("maps") / "small"
    save(small_env(), d)
    return d


def auto_cfg(map_dir: Path, method: str = "merge2", division: str = "auto") -> JobConfig:
    return JobConfig(
        env=EnvConfig(name="small", path=str(map_dir), division=division),
        fov=FovConfig(alpha_deg=ALPHA),
        merge=MergeConfig(method=Method(method)),
    )


def stored_tours_validate(out, env) -> int:
    """Every ok row's tour, read back from waypoints.parquet, passes `validate` on ``env``."""
    wp = read_waypoints(out.paths["waypoints"])
    ok = out.rows[out.rows.status == "ok"]
    for key in ok.row_key:
        tour = out.tours[key]
        validate(env, tour, np.ones(env.shape, bool), alpha_deg=ALPHA)
        poly, kinds = tour_from_waypoints(wp, key)
        assert np.array_equal(poly, tour.polyline)
    return len(ok)


@pytest.mark.parametrize("method", ["merge2", "tsp_union"])
def test_auto_job_stores_the_searched_best(map_dir, tmp_path, method):
    cfg = auto_cfg(map_dir, method)
    out = run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    assert out.job == f"small-fov85-{method}-auto" and list(out.rows.columns) == list(ROW_COLUMNS)
    # the search run on its own, without the stage cache, finds the same division and cost
    found = search_division(load_env(cfg), ALPHA, method, options=cfg.plan_options(), **SEARCH)
    assert out.best is not None and out.best[1] == pytest.approx(found.cost, abs=1e-9)
    rows = out.rows
    name = found.best.scored.candidate.name
    assert set(rows.division) == {name} and set(rows.n_zones) == {len(found.division)}
    assert rows.row_key.is_unique and all(k.split("|")[6] == "auto" for k in rows.row_key)
    # the stored division is the one found, and every stored tour validates on it
    stored = load(out.out_dir / planned.DIVISION_FILES["map"])
    assert [z.name for z in stored.division] == [z.name for z in found.division]
    for a, b in zip(stored.division, found.division, strict=True):
        assert a.type == b.type and np.array_equal(a.mask, b.mask)
    assert stored_tours_validate(out, stored) == int((rows.status == "ok").sum()) > 0
    record = json.loads((out.out_dir / planned.DIVISION_FILES["record"]).read_text())
    assert record["division"] == name and record["cost"] == pytest.approx(found.cost)
    table = (out.out_dir / planned.DIVISION_FILES["table"]).read_text()
    assert name in table and "whole map" in table
    # the best row's zone levels are the best cell's, in the division's zone order
    best = rows[rows.row_key == out.best[0]].iloc[0]
    at = dict(zip(found.best.axes, found.best.key, strict=True))
    assert best.zone_levels == ",".join(str(at[z.name]) for z in found.division)


def test_a_seed_repeats_the_division_and_the_rows(map_dir, tmp_path):
    cfg = auto_cfg(map_dir)
    a = run_job(cfg, tmp_path / "a", cache_dir=tmp_path / "ca")
    b = run_job(cfg, tmp_path / "b", cache_dir=tmp_path / "cb")
    cols = ["row_key", "zone_levels", "division", "cost", "n_points", "status"]
    assert a.rows[cols].equals(b.rows[cols])
    ma, mb = (load(o.out_dir / planned.DIVISION_FILES["map"]) for o in (a, b))
    assert np.array_equal(ma.division.labels(), mb.division.labels())
    assert run_job(cfg, tmp_path / "a", cache_dir=tmp_path / "ca").status == "skipped"


def _three_zone_search(monkeypatch):
    """`search_division` made to return its best planned three-zone candidate."""
    real = planned.search_division

    def three(env, alpha, merge, **kw):
        found = real(env, alpha, merge, **{**kw, "n_full": 6})
        p = min((p for p in found.planned if p.scored.candidate.k == 3 and p.key is not None),
                key=lambda p: p.cost)  # fmt: skip
        env3 = check_candidate(env, p.scored.candidate.division)
        return dataclasses.replace(found, best=p, env=env3)

    monkeypatch.setattr(planned, "search_division", three)


def test_three_zone_rows_have_each_zones_level(map_dir, tmp_path, monkeypatch):
    _three_zone_search(monkeypatch)
    out = run_job(auto_cfg(map_dir), tmp_path / "job", cache_dir=tmp_path / "cache")
    env = load(out.out_dir / planned.DIVISION_FILES["map"])
    rows, zones = out.rows, list(env.division)
    assert len(zones) == 3 and set(rows.n_zones) == {3}
    levels = range(1, env.n_levels)
    # every combination of one level per zone, once
    got = sorted(tuple(int(v) for v in z.split(",")) for z in rows.zone_levels)
    assert got == list(itertools.product(levels, repeat=3))
    assert stored_tours_validate(out, env) > 0
    # each tour's covering points sit at its zone's level: h for a type-1 zone, h or K
    # (= 1) for a type-2 zone; the zone of a point is the zone of its column
    for key, tour in out.tours.items():
        row = rows[rows.row_key == key].iloc[0]
        want = dict(zip(zones, map(int, row.zone_levels.split(",")), strict=True))
        cover = tour.points  # the covering points, in visiting order
        for lv, i, j in np.asarray(cover).reshape(-1, 3):
            z = next(z for z in zones if z.mask[i, j])
            assert lv in ({want[z]} if z.type == 1 else {want[z], 1}), (key, z.name, lv)
        assert key.endswith("|auto|" + row.zone_levels)
    # single_level / two_level: the first axis (type-1 zones first) and the next type-2
    types = [z.type for z in zones]
    first = zones[types.index(1)] if 1 in types else zones[0]
    for r in rows.itertuples():
        assert r.single_level == int(r.zone_levels.split(",")[zones.index(first)])
    table = grid_table(rows)
    assert table.splitlines()[0].startswith("division ") and "*" in table
    assert table == out.table.split("\n", 1)[1]


def test_zones_auto_map_runs_auto(tmp_path):
    d = tmp_path / "small"
    save(small_env(), d)
    data = yaml.safe_load((d / "map.yaml").read_text())
    data["zones"] = "auto"
    (d / "map.yaml").write_text(yaml.safe_dump(data))
    cfg = auto_cfg(d, division="manual")
    assert cfg.job_name == "small-fov85-merge2"  # the field says manual, the map says auto
    out = run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    assert set(out.rows.division) != {"manual"} and out.rows.n_zones.min() >= 2
    assert (out.out_dir / planned.DIVISION_FILES["record"]).exists()


@pytest.mark.parametrize(
    ("division", "method", "words"),
    [("sideways", "merge2", "env.division: must be one of manual, auto, got 'sideways'"),
     ("auto", "whole_map", "env.division: auto divides the map for a merge"),
     ("auto", "merge1", "env.division: auto plans every height combination")],
)  # fmt: skip
def test_bad_division_refused_and_nothing_written(map_dir, tmp_path, division, method, words):
    cfg = auto_cfg(map_dir, method, division)
    if method == "merge1":
        cfg.heights.two = 2
    with pytest.raises(ConfigError) as e:
        run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    assert str(e.value).startswith(words) and "\n" not in str(e.value)
    assert not (tmp_path / "job").exists() and not (tmp_path / "cache").exists()


def test_manual_rows_name_their_division(map_dir, tmp_path):
    out = run_job(auto_cfg(map_dir, division="manual"), tmp_path / "j", cache_dir=tmp_path / "c")
    rows = read_rows(out.paths["rows"])
    env = small_env()  # west type 1 gets the single level, east type 2 the pair's h
    assert [z.type for z in env.division] == [1, 2]
    assert set(rows.division) == {"manual"} and set(rows.n_zones) == {2}
    assert list(rows.zone_levels) == [f"{s},{t}" for s, t in zip(rows.single_level,
                                                                  rows.two_level, strict=True)]
    assert config_hash(auto_cfg(map_dir, division="manual")) != config_hash(auto_cfg(map_dir))
    whole = run_job(auto_cfg(map_dir, "whole_map", "manual"), tmp_path / "w",
                    cache_dir=tmp_path / "c")  # fmt: skip
    assert set(whole.rows.n_zones) == {1} and set(whole.rows.division) == {"none"}
    assert list(whole.rows.zone_levels) == [str(t) for t in whole.rows.two_level]


def test_beyond_division_campaign_sweep():
    pytest.importorskip("hydra")
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from tests.campaign import test_conf_compose as cc

    GlobalHydra.instance().clear()
    names = set()
    with initialize_config_dir(config_dir=str(cc.CONF), version_base="1.3"):
        keys, jobs = cc.sweep_jobs("beyond_division")
        assert set(keys) == {"merge", "env", "fov", "env.division"} and len(jobs) == 12
        for overrides in jobs:
            j = cc.job(["campaign=beyond_division", *overrides])
            assert (j.campaign.name, j.env.division) == ("beyond", "auto")
            hc = cc.with_hydra(["campaign=beyond_division", *overrides]).hydra
            assert hc.sweep.subdir == j.job_name
            names.add(j.job_name)
    GlobalHydra.instance().clear()
    assert names == {f"{e}-fov{a}-{m}-auto" for e in "ABC" for a in (60, 85)
                     for m in ("merge2", "tsp_union")}  # fmt: skip


def _results(out) -> tuple:
    """A job's planning results: its rows but the times and provenance, its division files
    but the seconds."""
    rows = out.rows
    keep = [c for c in rows.columns
            if not c.startswith("sec_") and c not in ("cold_stages", "git_rev")]  # fmt: skip
    record = json.loads((out.out_dir / planned.DIVISION_FILES["record"]).read_text())
    record.pop("seconds")
    table = (out.out_dir / planned.DIVISION_FILES["table"]).read_text()
    labels = load(out.out_dir / planned.DIVISION_FILES["map"]).division.labels()
    return rows[keep].reset_index(drop=True), record, table, labels


@pytest.mark.parametrize("exhaustive_cells", [None, 0])
def test_a_search_after_another_merges_reuses_its_stages_and_finds_the_same(
    map_dir, tmp_path, monkeypatch, exhaustive_cells
):
    """The TSP over the union after Merge 2 on one stage cache: the scores and each planned
    candidate's table, zone tours or quick bounds come from Merge 2's entries (nothing of
    the Art Gallery or Theta* runs again), and the rows and division files are those of
    the job run alone on an empty cache. ``exhaustive_cells=0`` sends every candidate to
    the pruned search (its bound stage), None keeps the exhaustive one of k <= 3 zones."""
    import dicpp.planning.division as division

    if exhaustive_cells is not None:
        monkeypatch.setattr(division, "EXHAUSTIVE_CELLS", exhaustive_cells)
    run_job(auto_cfg(map_dir, "merge2"), tmp_path / "m2", cache_dir=tmp_path / "shared")
    after = run_job(auto_cfg(map_dir, "tsp_union"), tmp_path / "tu", cache_dir=tmp_path / "shared")
    alone = run_job(auto_cfg(map_dir, "tsp_union"), tmp_path / "a", cache_dir=tmp_path / "own")
    assert not {"art_gallery", "theta_star"} & set(after.cold_stages)
    assert {"art_gallery", "theta_star"} <= set(alone.cold_stages)
    a, b = _results(after), _results(alone)
    assert a[0].equals(b[0]) and len(a[0]) > 0
    assert a[1] == b[1] and a[2] == b[2] and np.array_equal(a[3], b[3])
    pruned = {p["search"] for p in a[1]["planned"]}
    assert pruned == ({"pruned"} if exhaustive_cells == 0 else {"exhaustive"})
    # the work counts too: restored from Merge 2's entries as computed alone
    assert after.stage_work == alone.stage_work and after.stage_work["theta_star"]["expansions"]
    wa, wb = (o.rows.sort_values("row_key")[["row_key", *WORK_COLUMNS]].reset_index(drop=True)
              for o in (after, alone))  # fmt: skip
    assert wa.equals(wb) and wa[list(WORK_COLUMNS)].notna().all().all()
