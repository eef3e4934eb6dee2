"""The evidence campaigns of issue 25 (family, seeds, timing) and the family's names in Hydra."""

from __future__ import annotations

import itertools

import pytest

from dicpp.campaign.config import JobConfig
from dicpp.io.results import read_rows
from dicpp.planning.options import PlanOptions
from dicpp.world.family import family_names
from tests.campaign.test_conf_compose import job, sweep_jobs, with_hydra

THESIS = set(itertools.product(["merge1", "merge2", "tsp_union", "whole_map"], ["A", "B", "C"],
                               [60.0, 85.0]))  # fmt: skip


@pytest.mark.parametrize("overrides", [["env=F00"], ["env=F29"], ["env.name=F07"]])
def test_a_family_member_is_selected_like_a_builtin_map(hydra_conf, overrides):
    j = job(overrides)
    name = overrides[0].split("=")[1]
    assert (j.env.name, j.env.path) == (name, None)
    assert j.check() is j and j.job_name == f"{name}-fov85-merge2"
    assert with_hydra(overrides).hydra.job.name == j.job_name


def test_an_unknown_member_is_refused_naming_the_family(hydra_conf):
    from dicpp.errors import ConfigError

    with pytest.raises(ConfigError, match=r"'F30' is not a built-in map .*F00\.\.F29"):
        job(["env.name=F30"]).check()


def test_family_campaign(hydra_conf):
    keys, jobs = sweep_jobs("family")
    assert keys == ["env", "merge", "fov"] and len(jobs) == 30 * 2 * 2
    first = job(["campaign=family", *jobs[0]])
    assert first.env.name == "F29"  # the largest member first (its jobs are the longest)
    names, got = set(), set()
    for overrides in jobs[:8] + jobs[-4:]:
        j = job(["campaign=family", *overrides])
        assert j.campaign.name == "family" and j.repeats == 1
        names.add(j.job_name)
    for overrides in jobs:  # the axes, from the overrides alone (composing 120 is slow)
        d = dict(o.split("=", 1) for o in overrides)
        got.add((d["env"], d["merge"], d["fov"]))
    assert {e for e, _, _ in got} == set(family_names())
    assert {m for _, m, _ in got} == {"'2'", "whole_map"}
    assert {f for _, _, f in got} == {"'60'", "'85'"}
    assert "F29-fov60-merge2-faithful" in names and "F29-fov60-whole_map-faithful" in names


def test_seeds_campaign_seed_0_is_the_thesis_campaign(hydra_conf):
    keys, jobs = sweep_jobs("seeds")
    assert keys == ["seed", "merge", "env", "fov"] and len(jobs) == 24 * 10
    assert job(["campaign=thesis"]).plan_options() == PlanOptions()  # the thesis jobs' options
    seen = set()
    for overrides in jobs[:24]:  # seed 0 comes first
        j = job(["campaign=seeds", *overrides])
        m, e, a = j.merge.method.value, j.env.name, j.fov.alpha_deg
        assert j.seed == 0 and j.campaign.name == "seeds" and j.repeats == 1
        # the thesis job's name and planning options: the same stage-cache entries
        assert j.job_name == f"{e}-fov{a:g}-{m}"
        assert j.plan_options() == PlanOptions()
        seen.add((m, e, a))
    assert seen == THESIS
    assert {dict(o.split("=", 1) for o in ov)["seed"] for ov in jobs} == {str(s) for s in range(10)}
    last = job(["campaign=seeds", *jobs[-1]])
    assert last.seed == 9 and last.job_name.endswith("-seed9")


def test_timing_campaign(hydra_conf):
    keys, jobs = sweep_jobs("timing")
    assert keys == ["merge", "env", "fov"] and len(jobs) == 24
    got = set()
    for overrides in jobs:
        j = job(["campaign=timing", *overrides])
        m, e, a = j.merge.method.value, j.env.name, j.fov.alpha_deg
        assert j.repeats == 3 and j.seed == 0 and j.campaign.name == "timing"
        assert j.job_name == f"{e}-fov{a:g}-{m}-rep3"
        assert j.plan_options() == PlanOptions()  # the thesis jobs' (the schema's defaults)
        got.add((m, e, a))
    assert got == THESIS


def test_run_py_plans_a_family_member_by_name(run_py, tmp_path):
    res = run_py("env=F00", "fov=85", "merge=2", "heights.single=1", "heights.two=1",
                 f"paths.results_dir={tmp_path / 'out'}")  # fmt: skip
    assert res.returncode == 0, res.stderr
    rows = read_rows(tmp_path / "out" / "runs" / "default" / "F00-fov85-merge2-s1-t1"
                     / "rows.parquet")  # fmt: skip
    assert set(rows["env"]) == {"F00"} and (rows["status"] == "ok").all()
    assert JobConfig().repeats == 1


def test_a_seed_0_job_of_another_campaign_reads_the_thesis_jobs_stage_cache(tmp_path):
    # the cache keys hold the map, the angle, the options and the code, not the campaign
    from dicpp.campaign.config import CampaignConfig, EnvConfig, FovConfig, MergeConfig
    from dicpp.campaign.job import run_job
    from dicpp.planning.options import Method
    from dicpp.world import save
    from tests.campaign.test_job import small_env

    save(small_env(), tmp_path / "small")

    def cfg(campaign: str) -> JobConfig:
        return JobConfig(env=EnvConfig(name="small", path=str(tmp_path / "small")),
                         fov=FovConfig(alpha_deg=70.0), merge=MergeConfig(Method.merge2),
                         campaign=CampaignConfig(campaign))  # fmt: skip

    cache = tmp_path / "cache"
    thesis = run_job(cfg("thesis"), tmp_path / "thesis", cache_dir=cache)
    seeds = run_job(cfg("seeds"), tmp_path / "seeds", cache_dir=cache)
    assert "tsp" in thesis.cold_stages and seeds.cold_stages == ("merge",)
    # the same rows, the cached stages' seconds too (the merge ran again: its seconds differ)
    moved = ("campaign", "config_hash", "cold_stages", "sec_merge", "sec_total")
    keep = [c for c in thesis.rows.columns if c not in moved]
    assert thesis.rows[keep].equals(seeds.rows[keep])
