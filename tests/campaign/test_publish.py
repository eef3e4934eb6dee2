"""Tests of dicpp.campaign.publish: the raw rows, and the report rebuilt from them alone.

A tiny campaign (`tests.maps.tiny_env` at 85 deg, the whole map and Merge 1, the
smallest grid the report draws every part of) runs into a temporary ``runs/thesis``;
it is published into a temporary raw folder, and the report built from the runs and
from the raw rows must be the same bytes, tables, PNG and PDF alike.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pandas as pd
import pytest

import dicpp.campaign.publish as publish_mod
from dicpp.campaign.config import CampaignConfig, EnvConfig, FovConfig, JobConfig, MergeConfig
from dicpp.campaign.folder import JobFolder, stored_config
from dicpp.campaign.job import run_job
from dicpp.campaign.publish import finished_jobs, publish, summarise
from dicpp.cli import main as dicpp_main
from dicpp.errors import ResultsFileError
from dicpp.io.mcap_log import read_config
from dicpp.planning.options import Method
from dicpp.report import write_raw_report, write_report
from dicpp.world import save
from tests.maps import tiny_env

METHODS = ("whole_map", "merge1")
RECORD = {"rows.parquet", "waypoints.parquet", "done.json", "config.yaml"}
DPI = {"dpi": 30, "tour_dpi": 25}


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> Path:
    """``runs/thesis/<job>/`` of the tiny campaign, and ``runs/other`` with one job."""
    root = tmp_path_factory.mktemp("publish")
    save(tiny_env(), root / "maps" / "tiny")
    for campaign, methods in (("thesis", METHODS), ("other", METHODS[:1])):
        for m in methods:
            cfg = JobConfig(env=EnvConfig(name="tiny", path=str(root / "maps" / "tiny")),
                            fov=FovConfig(alpha_deg=85.0), merge=MergeConfig(Method(m)),
                            campaign=CampaignConfig(campaign))
            run_job(cfg, root / "runs" / campaign / cfg.job_name, cache_dir=root / "cache")
    return root / "runs"


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _copy_runs(runs: Path, tmp_path: Path) -> Path:
    out = tmp_path / "runs"
    shutil.copytree(runs, out)
    return out


def test_the_report_from_the_raw_rows_is_the_report_from_the_runs(runs, tmp_path):
    raw = tmp_path / "raw"
    done = publish(runs, raw, ["thesis"])
    assert [(p.campaign, len(p.jobs)) for p in done] == [("thesis", 2)]
    from_runs = write_report(runs / "thesis", tmp_path / "a", **DPI)
    from_raw = write_raw_report(raw, tmp_path / "b", **DPI)
    a, b = _files(tmp_path / "a"), _files(tmp_path / "b")
    assert {Path(n).suffix for n in a} >= {".md", ".tex", ".png", ".pdf"}
    assert sorted(a) == sorted(b) and len(a) == len(from_runs.all_files) == len(from_raw.all_files)
    for name in a:
        assert a[name] == b[name], name
    # and built again: the charts carry no date (PDF CreationDate, PNG Software)
    write_raw_report(raw, tmp_path / "c", **DPI)
    assert _files(tmp_path / "c") == b
    # (built within one second, the stamps could agree anyway: they must not be there)
    for name, data in b.items():
        if name.endswith(".pdf"):
            assert b"CreationDate" not in data, name
        if name.endswith(".png"):
            assert b"Software" not in data and b"Matplotlib" not in data, name


def test_a_raw_job_folder_is_its_record_without_the_mcap_log(runs, tmp_path):
    raw = tmp_path / "raw"
    publish(runs, raw)
    assert sorted(p.name for p in raw.iterdir()) == ["README.md", "other", "thesis"]
    for job in finished_jobs(runs / "thesis"):
        mine = raw / "thesis" / job.path.name
        assert {p.name for p in mine.iterdir()} == RECORD
        for name in RECORD:
            assert (mine / name).read_bytes() == (job.path / name).read_bytes(), name
        assert (mine / "config.yaml").read_text() == read_config(job.file("mcap"))
        assert stored_config(mine) == stored_config(job.path)
    assert not list(raw.rglob("log.mcap")) and not list(raw.rglob("run.log"))


def test_an_unfinished_job_is_not_published(runs, tmp_path):
    runs = _copy_runs(runs, tmp_path)
    jobs = sorted(p for p in (runs / "thesis").iterdir())
    JobFolder(jobs[0]).drop_done()  # interrupted: the files are there, done.json not
    raw = tmp_path / "raw"
    done = publish(runs, raw, ["thesis"])
    assert done[0].jobs == (jobs[1].name,)
    assert sorted(p.name for p in (raw / "thesis").iterdir()) == [jobs[1].name]
    # a named campaign without a finished job is refused, and nothing is touched
    JobFolder(jobs[1]).drop_done()
    before = _files(raw)
    with pytest.raises(ResultsFileError, match="thesis: no finished job to publish"):
        publish(runs, raw, ["thesis"])
    assert _files(raw) == before


def test_re_publishing_replaces_the_jobs_it_copies_and_keeps_the_others(runs, tmp_path):
    """A job the runs lack (the exact covers only make reproduce-exact runs) stays."""
    raw = tmp_path / "raw"
    publish(runs, raw)
    jobs = sorted(p.name for p in (raw / "thesis").iterdir())
    kept = raw / "thesis" / "A-fov60-exact"
    shutil.copytree(raw / "thesis" / jobs[0], kept)
    (raw / "thesis" / jobs[1] / "rows.parquet").write_bytes(b"stale")  # replaced below
    other = _files(raw / "other")
    (raw / "elsewhere").mkdir()
    (raw / "elsewhere" / "note.txt").write_text("kept")
    done = publish(runs, raw, ["thesis"])
    assert done[0].jobs == tuple(jobs) and done[0].kept == ("A-fov60-exact",)
    assert _files(kept) == _files(raw / "thesis" / jobs[0])
    assert (raw / "thesis" / jobs[1] / "rows.parquet").read_bytes() == (
        runs / "thesis" / jobs[1] / "rows.parquet").read_bytes()
    assert _files(raw / "other") == other and (raw / "elsewhere" / "note.txt").is_file()
    assert not [p for p in raw.iterdir() if p.name.startswith(".")]


def test_a_publish_that_fails_midway_leaves_the_campaign_as_it_was(runs, tmp_path, monkeypatch):
    raw = tmp_path / "raw"
    publish(runs, raw, ["thesis"])
    before = _files(raw)
    calls, copyfile = [], shutil.copyfile

    def failing(src, dst, **kw):
        calls.append(src)
        if len(calls) == 3:
            raise OSError("disk full")
        return copyfile(src, dst, **kw)

    monkeypatch.setattr(publish_mod.shutil, "copyfile", failing)
    with pytest.raises(OSError, match="disk full"):
        publish(runs, raw, ["thesis"])
    assert _files(raw) == before
    assert not [p for p in raw.iterdir() if p.name.startswith(".")]  # no staging left


def test_a_folder_from_before_config_yaml_gets_it_from_its_mcap_log(runs, tmp_path):
    runs = _copy_runs(runs, tmp_path)
    job = finished_jobs(runs / "thesis")[0]
    job.file("config").unlink()
    publish(runs, tmp_path / "raw", ["thesis"])
    mine = tmp_path / "raw" / "thesis" / job.path.name
    assert (mine / "config.yaml").read_text() == read_config(job.file("mcap"))
    assert stored_config(mine) == stored_config(job.path)


def test_the_index_counts_the_jobs_rows_and_bytes(runs, tmp_path):
    raw = tmp_path / "raw"
    publish(runs, raw)
    expect = []
    for campaign in ("other", "thesis"):
        d = raw / campaign
        size = sum(os.path.getsize(Path(w) / f) for w, _, fs in os.walk(d) for f in fs)
        n_rows = sum(len(pd.read_parquet(p)) for p in d.glob("*/rows.parquet"))
        n_wp = sum(len(pd.read_parquet(p)) for p in d.glob("*/waypoints.parquet"))
        jobs = len(list(d.iterdir()))
        expect.append({"campaign": campaign, "jobs": jobs, "rows": n_rows, "waypoints": n_wp,
                       "bytes": size})
    assert summarise(raw) == expect
    page = (raw / "README.md").read_text()
    total = sum(e["bytes"] for e in expect)
    assert f"| thesis | 2 | {expect[1]['rows']} | {expect[1]['waypoints']} |" in page
    assert f"({total} bytes)" in page


def test_the_publish_and_report_commands(runs, tmp_path, capsys):
    raw = tmp_path / "raw"
    assert dicpp_main(["publish", str(runs), str(raw), "thesis"]) == 0
    out = capsys.readouterr().out
    assert f"thesis: 2 jobs -> {raw / 'thesis'}" in out and "README.md" in out
    assert dicpp_main(["report", "--raw", str(raw), "--out", str(tmp_path / "rep"),
                       "--no-tours"]) == 0
    assert (tmp_path / "rep" / "README.md").is_file()
    assert dicpp_main(["publish", str(tmp_path / "nowhere"), str(raw)]) == 2
    assert "nowhere: results folder does not exist" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    empty = ["report", "--raw", str(tmp_path / "empty"), "--out", str(tmp_path / "x")]
    assert dicpp_main(empty) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "empty: no thesis campaign in the raw rows" in err
    with pytest.raises(SystemExit):  # --raw reads its own campaigns
        dicpp_main(["report", str(runs), "--raw", str(raw), "--out", str(tmp_path / "x")])
