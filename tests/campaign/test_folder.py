"""Tests of dicpp.campaign.folder: one owner of the job folder, a job checked once.

The map is the 4 x 8 roofed map of the survey-grid tests (a roof on the top level, so a
survey grid adds a clear level), divided west/east so the merges plan it too, with a
geodetic origin so that jobs export. Counts are taken by wrapping the functions where
their callers look them up, around the public entry point `run_job`.
"""

from __future__ import annotations

import dataclasses
import json
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml

import dicpp.campaign.folder as folder_mod
import dicpp.campaign.job as job_mod
import dicpp.io._tables as tables
from dicpp.campaign.config import (
    EnvConfig,
    FlightConfig,
    FovConfig,
    GeoConfig,
    HeightsConfig,
    JobConfig,
    MergeConfig,
    config_dict,
    config_hash,
)
from dicpp.campaign.export import export_job
from dicpp.campaign.folder import JobFolder, planned_map, read_map, stored_config, stored_job
from dicpp.campaign.job import check_job, run_job
from dicpp.cli.export import main
from dicpp.errors import ConfigError, ResultsFileError
from dicpp.io.mcap_log import McapLog
from dicpp.planning.options import Method
from dicpp.world import Division, Environment, Zone, save
from dicpp.world.georef import GeoOrigin


@pytest.fixture(scope="module")
def roofed(tmp_path_factory):
    occ = np.zeros((3, 4, 8), bool)
    occ[2, 1:3, 5:7] = True
    west = np.zeros((4, 8), bool)
    west[:, :4] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0, name="roofed", geo=GeoOrigin(45.5, 9.25, 120.0),
                      division=Division((Zone("west", 1, west), Zone("east", 2, ~west))))
    d = tmp_path_factory.mktemp("maps") / "roofed"
    save(env, d)
    return d


def _cfg(roofed, method="merge2", **kw) -> JobConfig:
    kw.setdefault("env", EnvConfig(name="roofed", path=str(roofed)))
    return JobConfig(fov=FovConfig(70.0), merge=MergeConfig(Method(method)), **kw)


def _count(monkeypatch, owner, name: str, counts: dict, key: str) -> None:
    inner = getattr(owner, name)

    def counted(*a, **k):
        counts[key] = counts.get(key, 0) + 1
        return inner(*a, **k)

    monkeypatch.setattr(owner, name, counted)


def test_a_job_is_checked_once_and_reads_nothing_back(roofed, tmp_path, monkeypatch):
    """One `run_job` of a survey grid with an export: one check, one clear level, one origin,
    and the export from memory (no Parquet read in the process)."""
    counts: dict = {}
    _count(monkeypatch, JobConfig, "check", counts, "check")
    _count(monkeypatch, folder_mod, "survey_environment", counts, "survey")
    _count(monkeypatch, job_mod, "job_geo", counts, "geo")
    _count(monkeypatch, tables, "read_parquet", counts, "read_parquet")
    out = run_job(_cfg(roofed, "lawnmower", export=["plan"]), tmp_path / "job",
                  cache_dir=tmp_path / "cache")  # fmt: skip
    assert out.status == "done" and (tmp_path / "job" / "mission.plan").is_file()
    assert counts == {"check": 1, "survey": 1, "geo": 1}
    # the clear level was added: the rows fly level 3 of a map of levels 0..2
    assert out.rows["two_level"].max() == 3


def test_a_checked_job_is_not_checked_again(roofed, tmp_path, monkeypatch):
    job = check_job(_cfg(roofed), tmp_path / "job")
    counts: dict = {}
    _count(monkeypatch, JobConfig, "check", counts, "check")
    out = run_job(job, cache_dir=tmp_path / "cache")
    assert out.status == "done" and counts == {}
    with pytest.raises(ConfigError, match="out_dir: the job was checked for"):
        run_job(job, tmp_path / "elsewhere", cache_dir=tmp_path / "cache")
    with pytest.raises(ConfigError, match="out_dir: a job configuration needs"):
        run_job(_cfg(roofed))


def test_the_stored_configuration_is_the_one_the_job_ran(roofed, tmp_path):
    """Every field comes back (the old rebuild kept env, geo and flight only), so the
    hash of the stored configuration is the one done.json records."""
    cfg = _cfg(roofed, "merge1", heights=HeightsConfig(single=2, K=1), seed=3,
               perception=0.25, env=EnvConfig(name="roofed", path=str(roofed),
                                              geo=GeoConfig(lat=10.0, lon=20.0)),
               flight=FlightConfig(speed_m_s=4.0))  # fmt: skip
    run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    back = stored_config(tmp_path / "job")
    assert back == cfg and isinstance(back.merge.method, Method)
    done = JobFolder(tmp_path / "job").read_done()
    assert config_hash(back) == done["config_hash"] == config_hash(cfg)
    assert back.job_name == cfg.job_name == done["job"]


def _rewrite_config(job_dir, change, cfg: JobConfig | None = None) -> None:
    """Replace the job's MCAP log by one holding only the configuration, changed.

    ``config.yaml`` goes: the record is read from the MCAP log, as in a folder written
    before config.yaml existed (`test_config_yaml_is_read_first_and_refused_alike`
    checks config.yaml itself).
    """
    data = config_dict(cfg if cfg is not None else stored_config(job_dir))
    change(data)
    (job_dir / "config.yaml").unlink(missing_ok=True)
    (job_dir / "log.mcap").unlink()
    with McapLog(job_dir / "log.mcap") as log:
        log.attach_config(yaml.safe_dump(data, sort_keys=False))


def test_config_yaml_is_read_first_and_refused_alike(roofed, tmp_path):
    """config.yaml holds the text the MCAP log records; stored_config reads it first
    (a raw folder has no MCAP log) and refuses a bad one naming config.yaml."""
    from dicpp.io.mcap_log import read_config

    cfg = _cfg(roofed, "merge1", seed=4)
    run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    job = tmp_path / "job"
    assert (job / "config.yaml").read_text() == read_config(job / "log.mcap")
    (job / "log.mcap").unlink()
    assert stored_config(job) == cfg
    (job / "config.yaml").write_text("env: {path: /x}\n")
    with pytest.raises(ResultsFileError, match=r"config\.yaml: the recorded configuration "
                                               "names no map"):
        stored_config(job)
    (job / "config.yaml").unlink()
    with pytest.raises(ConfigError, match="no config.yaml and no log.mcap"):
        stored_config(job)


def test_a_record_without_its_map_is_refused_not_read_as_map_B(roofed, tmp_path, capsys):
    """The old rebuild (export's ``_stored_config``) took ``env.name`` "B" when the record
    had none, and exported against built-in map B whose origin it has."""
    run_job(_cfg(roofed), tmp_path / "job", cache_dir=tmp_path / "cache")
    _rewrite_config(tmp_path / "job", lambda d: (d["env"].pop("name"), d["env"].pop("path")))
    with pytest.raises(ResultsFileError, match=r"log\.mcap: the recorded configuration names no"):
        stored_config(tmp_path / "job")
    assert main([str(tmp_path / "job"), "--formats", "plan"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "names no map (env.name)" in err
    assert not list((tmp_path / "job").glob("mission*"))


def test_a_record_of_another_schema_is_refused(roofed, tmp_path):
    run_job(_cfg(roofed), tmp_path / "job", cache_dir=tmp_path / "cache")
    _rewrite_config(tmp_path / "job", lambda d: d["merge"].update(method="merge9"))
    with pytest.raises(ResultsFileError, match=r"configuration\.merge\.method: 'merge9' is not"):
        stored_config(tmp_path / "job")
    _rewrite_config(tmp_path / "job", lambda d: d.update(merge={"method": "merge2", "x": 1}),
                    _cfg(roofed))
    with pytest.raises(ResultsFileError, match=r"configuration\.merge: unknown field 'x'"):
        stored_config(tmp_path / "job")
    with pytest.raises(ConfigError, match="not a job folder"):
        stored_config(tmp_path)


def test_the_export_from_memory_equals_the_export_from_the_folder(roofed, tmp_path):
    for method in ("merge2", "lawnmower"):
        job_dir = tmp_path / method
        run_job(_cfg(roofed, method, export=["plan", "kml"]), job_dir,
                cache_dir=tmp_path / "cache")  # fmt: skip
        later = export_job(job_dir, "plan,kml", out_dir=tmp_path / f"{method}-later")
        for f in ("plan", "kml"):
            assert later.paths[f].read_bytes() == (job_dir / f"mission.{f}").read_bytes()


def test_a_changed_map_is_refused_for_a_stored_job(roofed, tmp_path):
    run_job(_cfg(roofed), tmp_path / "job", cache_dir=tmp_path / "cache")
    assert stored_job(tmp_path / "job").env.name == "roofed"
    other = tmp_path / "roofed2"
    shutil.copytree(roofed, other)
    cfg = dataclasses.replace(_cfg(roofed), env=EnvConfig(name="roofed", path=str(other)))
    assert stored_job(tmp_path / "job", cfg).done["status"] == "done"  # same content
    done = JobFolder(tmp_path / "job")
    record = done.read_done() | {"env_hash": "0" * 16}
    done.write_done(record)
    with pytest.raises(ConfigError, match="has changed since the job ran"):
        stored_job(tmp_path / "job")


def test_done_json_round_trip_and_damage(tmp_path):
    f = JobFolder(tmp_path)
    assert f.read_done() is None and not f.is_done()
    f.write_done({"status": "done", "config_hash": "x"})
    assert json.loads((tmp_path / "done.json").read_text()) == {"status": "done",
                                                                "config_hash": "x"}
    assert f.up_to_date({"config_hash": "x"}) is None  # no rows.parquet: not up to date
    pd.DataFrame().to_parquet(tmp_path / "rows.parquet")
    assert f.up_to_date({"config_hash": "x"})["status"] == "done"
    assert f.up_to_date({"config_hash": "y"}) is None
    assert f.up_to_date({"config_hash": "y", "git": 1}, ignore=("config_hash", "git"))
    (tmp_path / "done.json").write_text("[1, 2]")
    assert f.read_done() is None
    (tmp_path / "done.json").write_text("{not json")
    assert f.read_done() is None and not f.is_done()
    f.drop_done()
    assert not (tmp_path / "done.json").exists()


def test_planned_map_adds_the_clear_level_for_a_survey_grid_only(roofed):
    from dicpp.world import load

    env = load(roofed)
    assert planned_map(env, Method.merge2) is env
    survey = planned_map(env, "lawnmower")
    assert survey.n_levels == env.n_levels + 1 and not survey.occ[-1].any()
    assert planned_map(survey, Method.lawnmower) is survey  # already clear


def test_read_map_falls_back_to_the_builtin_of_the_rows_name(roofed, tmp_path):
    run_job(_cfg(roofed), tmp_path / "job", cache_dir=tmp_path / "cache")
    env, why = read_map(tmp_path / "job", "roofed")
    assert why == "" and env.shape == (4, 8)
    (tmp_path / "job" / "log.mcap").unlink()  # no record: the name decides
    (tmp_path / "job" / "config.yaml").unlink()
    assert read_map(tmp_path / "job", "roofed")[0] is None
    env, why = read_map(None, "A")
    assert why == "" and env.name == "A"


def _parses_done_json(path) -> bool:
    """Whether a module calls ``json.load(s)`` and names ``done.json`` (the constant or text)."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    docs = {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, ast.Module | ast.ClassDef | ast.FunctionDef) and n.body
            and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
    parses = names = False
    for n in ast.walk(tree):
        if isinstance(n, ast.Attribute) and n.attr in ("load", "loads") and isinstance(
                n.value, ast.Name) and n.value.id == "json":  # fmt: skip
            parses = True
        if (isinstance(n, ast.Name) and n.id == "DONE_FILE") or (
                isinstance(n, ast.Constant) and id(n) not in docs
                and isinstance(n.value, str) and "done.json" in n.value):  # fmt: skip
            names = True
    return parses and names


def test_only_the_folder_module_parses_done_json(tmp_path):
    from pathlib import Path

    package = Path(folder_mod.__file__).resolve().parents[1]
    found = sorted(str(p.relative_to(package)) for p in package.rglob("*.py")
                   if _parses_done_json(p))  # fmt: skip
    assert found == ["campaign/folder.py"]
    other = tmp_path / "m.py"  # the scan sees a parse elsewhere (as export.py had one)
    other.write_text('import json\nDONE = "done.json"\nd = json.loads(open(DONE).read())\n')
    assert _parses_done_json(other)
