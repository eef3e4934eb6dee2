"""``repeats`` (issue 25): the grid planned several times cold, median seconds, same rows."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dicpp.campaign.repeats as repeats
from dicpp.campaign.config import (
    EnvConfig,
    FovConfig,
    JobConfig,
    MergeConfig,
    config_hash,
)
from dicpp.campaign.job import run_job
from dicpp.errors import ConfigError, PlanningError
from dicpp.io.results import read_rows
from dicpp.planning.options import Method, Stage
from dicpp.world import save
from tests.campaign.test_job import small_env

#: The columns that name the job or its configuration (they differ by ``-rep2``).
NAMING = ["job", "config_hash"]


@pytest.fixture(scope="module")
def map_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("maps") / "small"
    save(small_env(), d)
    return d


def cfg(map_dir, method="merge2", **kw) -> JobConfig:
    return JobConfig(env=EnvConfig(name="small", path=str(map_dir)),
                     fov=FovConfig(alpha_deg=70.0), merge=MergeConfig(Method(method)), **kw)


def untimed(rows):
    return rows.drop(columns=[c for c in rows.columns if c.startswith("sec_")] + NAMING)


def test_name_and_hash_unchanged_at_one_and_set_above():
    base = JobConfig()
    assert JobConfig(repeats=1).job_name == base.job_name == "B-fov60-merge2"
    assert config_hash(JobConfig(repeats=1)) == config_hash(base)
    three = JobConfig(repeats=3)
    assert three.job_name == "B-fov60-merge2-rep3"
    assert config_hash(three) != config_hash(base)
    with pytest.raises(ConfigError, match="repeats: expected an integer >= 1"):
        JobConfig(repeats=0).check()


@pytest.mark.parametrize("method", ["merge2", "whole_map"])
def test_two_repeats_write_two_timings_and_the_same_rows(map_dir, tmp_path, method):
    cache = tmp_path / "cache"
    run_job(cfg(map_dir, method), tmp_path / "once", cache_dir=cache)
    twice = run_job(cfg(map_dir, method, repeats=2), tmp_path / "twice", cache_dir=cache)
    assert twice.job.endswith("-rep2")
    # planned cold although the cache holds every stage of this configuration
    assert {"sensing", "art_gallery", "theta_star", "tsp"} <= set(twice.cold_stages)
    done = json.loads((tmp_path / "twice" / "done.json").read_text())
    reps = done["stage_seconds_repeats"]
    assert set(reps) == set(done["stage_seconds"]) and all(len(v) == 2 for v in reps.values())
    for stage, values in reps.items():  # the median of two is their mean
        assert done["stage_seconds"][stage] == pytest.approx(np.mean(values), abs=1e-12)
    assert "stage_seconds_repeats" not in json.loads((tmp_path / "once" / "done.json").read_text())
    a = read_rows(tmp_path / "once" / "rows.parquet")
    b = read_rows(tmp_path / "twice" / "rows.parquet")
    assert untimed(a).equals(untimed(b))
    assert (a["row_key"] == b["row_key"]).all()  # repeats does not enter a row's key
    stages = [f"sec_{s}" for s in Stage]
    assert np.allclose(b["sec_total"], b[stages].sum(axis=1))
    assert (b[stages].to_numpy() >= 0).all()


def test_median_of_three_rows_seconds(map_dir, tmp_path, monkeypatch):
    # every repeat's seconds made known (1, 2, 3 x the real ones): the rows hold the middle
    real, calls = repeats.plan_once, []

    def scaled(job, stages):
        planned, maker, rows = real(job, stages)
        calls.append(len(calls) + 1)
        for c in rows.columns:
            if c.startswith("sec_"):
                rows[c] = float(calls[-1])
        return planned, maker, rows

    monkeypatch.setattr(repeats, "plan_once", scaled)
    out = run_job(cfg(map_dir, repeats=3), tmp_path / "j", cache_dir=tmp_path / "c")
    assert calls == [1, 2, 3]
    for s in Stage:
        assert (out.rows[f"sec_{s}"] == 2.0).all()
    assert (out.rows["sec_total"] == 2.0 * len(Stage)).all()


def test_a_repeat_that_differs_is_an_error_naming_the_job(map_dir, tmp_path, monkeypatch):
    real, n = repeats.plan_once, []

    def drifting(job, stages):
        planned, maker, rows = real(job, stages)
        n.append(1)
        if len(n) == 2:
            rows.loc[rows.index[0], "cost"] += 1.0
        return planned, maker, rows

    monkeypatch.setattr(repeats, "plan_once", drifting)
    with pytest.raises(PlanningError, match=r"small-fov70-merge2-rep2: repeat 2 of 2 .*'cost'"):
        run_job(cfg(map_dir, repeats=2), tmp_path / "j", cache_dir=tmp_path / "c")
    assert not (tmp_path / "j" / "done.json").exists()
