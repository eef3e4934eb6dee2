"""Tests of dicpp.campaign.export: a job's best tour as missions, any stored row later."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dicpp.campaign.config import EnvConfig, FovConfig, GeoConfig, JobConfig, MergeConfig
from dicpp.campaign.export import export_job
from dicpp.campaign.job import run_job
from dicpp.cli.export import main
from dicpp.errors import ConfigError
from dicpp.io.results import read_rows
from dicpp.planning.options import Method
from dicpp.world import Division, Environment, Zone, save
from dicpp.world.georef import GeoOrigin


def tiny_map(folder, geo):
    occ = np.zeros((3, 4, 8), bool)
    occ[2, 1:3, 5:7] = True
    west = np.zeros((4, 8), bool)
    west[:, :4] = True
    div = Division((Zone("west", 1, west), Zone("east", 2, ~west)))
    save(Environment(occ, [0, 2, 4], cell_m=2.0, name="tiny", division=div, geo=geo), folder)


def job(tmp_path, export, geo=None):
    geo = geo if geo is not None else GeoConfig()
    return JobConfig(env=EnvConfig(name="tiny", path=str(tmp_path / "tiny"), geo=geo),
                     fov=FovConfig(alpha_deg=70.0), merge=MergeConfig(Method.merge2),
                     export=export)  # fmt: skip


def test_run_job_exports_the_best_tour(tmp_path):
    tiny_map(tmp_path / "tiny", GeoOrigin(45.5, 9.25, 120.0))
    out = run_job(job(tmp_path, ["plan", "wpl", "kml", "geojson"]), tmp_path / "job",
                  cache_dir=tmp_path / "cache")  # fmt: skip
    names = sorted(p.name for p in (tmp_path / "job").glob("mission*"))
    assert names == ["mission.geojson", "mission.kml", "mission.plan", "mission.waypoints"]
    plan = json.loads((tmp_path / "job" / "mission.plan").read_text())
    best_key, _ = out.best
    assert plan["dicpp"]["row_key"] == best_key
    row = out.rows[out.rows["row_key"] == best_key].iloc[0]
    assert plan["dicpp"]["flight_s"] == pytest.approx(row["flight_s"], abs=1e-3)
    rows = read_rows(tmp_path / "job" / "rows.parquet")
    assert (rows["flight_s"] > 0).all() and (rows["flight_s"].notna()).all()
    # later, from the stored files alone: another row, another folder, one format
    assert main([str(tmp_path / "job"), "--formats", "kml", "--row", "Single h2 x h1",
                 "--out", str(tmp_path / "later")]) == 0  # fmt: skip
    (kml,) = (tmp_path / "later").iterdir()
    assert kml.name == "mission-tiny_70_merge2_2_1_0.kml"


def test_another_export_of_a_finished_job_plans_nothing(tmp_path, monkeypatch):
    # the formats are no part of the configuration hash: the job is skipped and its
    # stored best tour written in the new formats (it used to be planned again)
    import dicpp.campaign.repeats as repeats_module  # where a job plans (plan_once)

    tiny_map(tmp_path / "tiny", GeoOrigin(45.5, 9.25, 120.0))
    first = run_job(job(tmp_path, ["plan"]), tmp_path / "job", cache_dir=tmp_path / "cache")
    done = (tmp_path / "job" / "done.json").read_text()

    def no_planning(*args, **kwargs):
        raise AssertionError("a finished job was planned again for another export")

    monkeypatch.setattr(repeats_module, "plan_job", no_planning)
    again = run_job(job(tmp_path, ["kml", "geojson"]), tmp_path / "job",
                    cache_dir=tmp_path / "cache")  # fmt: skip
    assert str(again.status) == "skipped" and again.cold_stages == ()
    assert (tmp_path / "job" / "done.json").read_text() == done
    names = sorted(p.name for p in (tmp_path / "job").glob("mission*"))
    assert names == ["mission.geojson", "mission.kml", "mission.plan"]
    # the same tour as the planned run wrote: the best row, its flight time
    fc = json.loads((tmp_path / "job" / "mission.geojson").read_text())
    plan = json.loads((tmp_path / "job" / "mission.plan").read_text())
    props = fc["features"][0]["properties"]
    assert props["row_key"] == plan["dicpp"]["row_key"] == first.best[0]
    assert props["flight_s"] == plan["dicpp"]["flight_s"]
    items = plan["mission"]["items"]
    shots = [items[n - 1]["params"][4:6] for n, it in enumerate(items) if it["command"] == 2000]
    covers = [f["geometry"]["coordinates"][1::-1] for f in fc["features"]
              if f["properties"]["kind"] == "cover"]  # fmt: skip
    assert len(covers) == len(shots) > 0
    np.testing.assert_allclose(covers, shots, atol=1e-12)


def test_a_map_without_origin_is_refused_before_anything_is_planned(tmp_path, capsys):
    tiny_map(tmp_path / "tiny", None)
    with pytest.raises(ConfigError, match=r"export: map 'tiny' has no geodetic origin: add `geo:"):
        run_job(job(tmp_path, ["plan"]), tmp_path / "job", cache_dir=tmp_path / "cache")
    assert not (tmp_path / "job").exists() or not any((tmp_path / "job").iterdir())
    # the overrides give it one
    run_job(job(tmp_path, ["geojson"], GeoConfig(lat=10.0, lon=20.0)), tmp_path / "job",
            cache_dir=tmp_path / "cache")  # fmt: skip
    fc = json.loads((tmp_path / "job" / "mission.geojson").read_text())
    assert fc["features"][0]["properties"]["origin"]["lat"] == 10.0
    # a stored job of a map without origin: one error line naming how to add one
    run_job(job(tmp_path, []), tmp_path / "job2", cache_dir=tmp_path / "cache")
    assert main([str(tmp_path / "job2"), "--formats", "plan"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "no geodetic origin: add `geo:" in err
    assert not list((tmp_path / "job2").glob("mission*"))
    assert main([str(tmp_path / "job2"), "--formats", "plan", "--lat", "1", "--lon", "2"]) == 0


def test_bad_requests(tmp_path):
    tiny_map(tmp_path / "tiny", GeoOrigin(45.5, 9.25))
    run_job(job(tmp_path, []), tmp_path / "job", cache_dir=tmp_path / "cache")
    with pytest.raises(ConfigError, match="export: unknown format 'gpx'"):
        export_job(tmp_path / "job", "gpx")
    with pytest.raises(ConfigError, match="--row: 'Single h9 x h1' is not an ok row"):
        export_job(tmp_path / "job", "plan", row="Single h9 x h1")
    assert export_job(tmp_path / "job", "").paths == {}
    with pytest.raises(ConfigError, match="export: unknown format"):
        job(tmp_path, ["plan", "shp"]).check()


@pytest.mark.slow
def test_builtin_map_exports_out_of_the_box(tmp_path):
    # B at 85 deg, Merge 2, one height pair: the built-in origin needs no override
    from dicpp.campaign.config import HeightsConfig

    cfg = JobConfig(env=EnvConfig(name="B"), fov=FovConfig(alpha_deg=85.0),
                    merge=MergeConfig(Method.merge2), heights=HeightsConfig(single=4, two=5),
                    export=["plan", "wpl", "kml", "geojson"])  # fmt: skip
    out = run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    plan = json.loads((tmp_path / "job" / "mission.plan").read_text())
    assert plan["dicpp"]["row_key"] == out.best[0] and plan["dicpp"]["takeoff_free"]
    lat, lon, alt = plan["mission"]["plannedHomePosition"]
    assert abs(lat - 45.499) < 0.001 and abs(lon - 9.2435) < 0.001
    mavwp = pytest.importorskip("pymavlink.mavwp")
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(tmp_path / "job" / "mission.waypoints")) == len(
        plan["mission"]["items"]) + 1  # fmt: skip
