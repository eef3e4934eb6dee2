"""The job schema (dicpp.campaign.config) on its own: names, hashes, checks, vocabularies.

The same schema composed from conf/ with Hydra is tested in test_conf_compose.py.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

import dicpp.tsp
from dicpp.campaign.cache import cache_dir
from dicpp.campaign.config import (
    EnvConfig,
    FovConfig,
    HeightsConfig,
    JobConfig,
    MergeConfig,
    PathsConfig,
    TspConfig,
    TspMethod,
    config_dict,
    config_hash,
    job_name,
)
from dicpp.errors import ConfigError
from dicpp.planning.options import Method, PlanOptions


def test_job_name_and_hash():
    assert job_name("A", 85.0, Method.tsp_union) == "A-fov85-tsp_union"
    assert job_name("C", 72.5, "merge1", 3, 1) == "C-fov72.5-merge1-s3-t1"
    a = JobConfig()
    assert config_hash(a) == config_hash(JobConfig(force=True, cache_dir="/elsewhere"))
    assert config_hash(a) != config_hash(JobConfig(seed=1))
    assert config_hash(a) != config_hash(JobConfig(tsp=type(a.tsp)(time_limit=5.0)))


def test_job_name_suffixes_for_non_defaults():
    base = JobConfig(env=EnvConfig(name="B"), fov=FovConfig(85.0))
    assert base.job_name == "B-fov85-merge2"
    assert job_name("B", 85.0, "merge2", None, None, seed=0, K=1, perception=0.0,
                    tsp_method="local", time_limit=None) == "B-fov85-merge2"  # fmt: skip
    variants = {
        "seed": (JobConfig(env=base.env, fov=base.fov, seed=1), "-seed1"),
        "K": (JobConfig(env=base.env, fov=base.fov, heights=HeightsConfig(K=2)), "-K2"),
        "P": (JobConfig(env=base.env, fov=base.fov, perception=0.5), "-P0.5"),
        "method": (JobConfig(env=base.env, fov=base.fov, tsp=TspConfig(TspMethod.highs)),
                   "-tsp_highs"),
        "limit": (JobConfig(env=base.env, fov=base.fov, tsp=TspConfig(time_limit=10.0)), "-tl10"),
        "clock": (JobConfig(env=base.env, fov=base.fov, tsp=TspConfig(time_limit=2.0)),
                  "-tl2"),
    }
    for cfg, suffix in variants.values():
        assert cfg.job_name == "B-fov85-merge2" + suffix
    # the keyword form (the report's) agrees with the configuration's name
    assert job_name("A", 60.0, "whole_map", None, 3, seed=4, K=2, perception=0.25,
                    tsp_method="heuristic", time_limit=1.0) == (
        "A-fov60-whole_map-t3-K2-P0.25-tsp_heuristic-tl1-seed4"
    )  # fmt: skip
    with pytest.raises(TypeError, match="nodes"):
        job_name("A", 60.0, "merge2", nodes=3)  # a misspelt option is no silent default
    # different configurations of one map get different folders, even close floats
    cfgs = [base] + [c for c, _ in variants.values()] + [
        JobConfig(env=base.env, fov=base.fov, perception=0.1 + 0.2),
        JobConfig(env=base.env, fov=base.fov, perception=0.3),
        JobConfig(env=base.env, fov=base.fov, seed=1, perception=0.5),
    ]
    assert len({c.job_name for c in cfgs}) == len({config_hash(c) for c in cfgs}) == len(cfgs)


@pytest.mark.parametrize(
    ("field", "kwargs"),
    [
        ("perception", {"perception": float("nan")}),
        ("perception", {"perception": float("inf")}),
        ("fov.alpha_deg", {"fov": FovConfig(float("inf"))}),
        ("fov.alpha_deg", {"fov": FovConfig(float("nan"))}),
        ("tsp.time_limit", {"tsp": TspConfig(time_limit=float("inf"))}),
        ("tsp.time_limit", {"tsp": TspConfig(time_limit=float("nan"))}),
    ],
)
def test_check_rejects_non_finite_numbers(field, kwargs):
    with pytest.raises(ConfigError, match=f"^{field}: "):
        JobConfig(**kwargs).check()


def test_check_treats_an_empty_cache_dir_as_unset(monkeypatch):
    # what ${oc.env:DICPP_CACHE,...} gives for DICPP_CACHE set to "": the rule of
    # dicpp.campaign.cache.cache_dir, which reads the empty variable as unset too
    monkeypatch.setenv("DICPP_CACHE", "")
    for empty in ("", "  "):
        cfg = JobConfig(cache_dir=empty).check()
        assert cfg.cache_dir is None
        assert cache_dir(cfg.cache_dir) == Path("results") / "cache"
    assert JobConfig(cache_dir=None).check().cache_dir is None
    assert JobConfig(cache_dir="/c").check().cache_dir == "/c"


def test_fields_hold_the_shared_vocabularies():
    assert TspMethod is dicpp.tsp.TspMethod
    cfg = JobConfig()
    assert cfg.merge.method is Method.merge2 and cfg.tsp.method is dicpp.tsp.TspMethod.local
    # StrEnum members are their strings: names, rows and hashes read the same
    assert job_name("B", 85.0, Method.whole_map, 4, 3) == job_name("B", 85.0, "whole_map", 4, 3)
    assert config_dict(JobConfig(merge=MergeConfig(Method.tsp_union)))["merge"] == {
        "method": "tsp_union"
    }


def test_paths_are_recorded_but_not_hashed():
    moved = JobConfig(paths=PathsConfig("/scratch/r", "/scratch/r/runs", "/scratch/c"))
    assert config_dict(moved)["paths"] == {
        "results_dir": "/scratch/r", "runs_dir": "/scratch/r/runs", "cache_dir": "/scratch/c",
    }
    assert config_dict(JobConfig())["paths"] == {
        "results_dir": "results", "runs_dir": "results/runs", "cache_dir": "results/cache",
    }
    assert config_hash(moved) == config_hash(JobConfig())
    # (the hashes recorded before the schema had `paths` were of the old default TSP method,
    # auto, which issue 23 renamed; tests/campaign/test_config_compat.py holds the recorded
    # hashes of 238 configurations, and which of them that change moved)


def test_plan_options_carry_the_job_settings():
    cfg = JobConfig(seed=3, perception=0.5, heights=HeightsConfig(K=2),
                    tsp=TspConfig(TspMethod.highs, 30.0))  # fmt: skip
    opts = cfg.plan_options()
    assert opts == PlanOptions(K=2, perception=0.5, tsp_method="highs", tsp_time_limit=30.0,
                               seed=3)  # fmt: skip
    assert opts.tsp_method is dicpp.tsp.TspMethod.highs
    assert JobConfig().plan_options() == PlanOptions(tsp_time_limit=None)


def test_every_plan_option_is_fed_by_one_schema_field():
    # the schema's metadata names each PlanOptions field once, and its default is PlanOptions'
    from dataclasses import fields

    from dicpp.campaign.config import _leaves

    fed = {f.metadata["plan"]: (path, f.default) for path, f in _leaves(JobConfig)
           if f.metadata.get("plan")}  # fmt: skip
    assert set(fed) == {f.name for f in fields(PlanOptions)}
    assert {k: d for k, (_, d) in fed.items()} == {f.name: f.default for f in fields(PlanOptions)}
    # each one reaches the options: a non-default value of each, one at a time
    changed = {"K": 3, "perception": 0.5, "tsp_method": TspMethod.highs, "tsp_time_limit": 9.0,
               "seed": 4, "agp": "exact", "agp_node_limit": 77}  # fmt: skip
    for name, value in changed.items():
        path = fed[name][0]
        head, _, leaf = path.rpartition(".")
        cfg = JobConfig()
        setattr(cfg if not head else getattr(cfg, head), leaf, value)
        assert cfg.plan_options() == PlanOptions(**{name: value}), path


def test_hash_omits_the_marked_options_only_at_their_defaults():
    from dicpp.campaign.config import (
        UNHASHED,
        AgpConfig,
        FlightConfig,
        GeoConfig,
        ScalableConfig,
    )

    assert UNHASHED == ("force", "cache_dir", "paths", "export")
    base = config_hash(JobConfig())
    # the export formats say which files the stored tours become, not what is planned
    assert config_hash(JobConfig(export=["kml", "plan"])) == base
    # each option added after results were stored moves the hash once it is set ...
    moved = [JobConfig(agp=AgpConfig(node_limit=5)), JobConfig(flight=FlightConfig(hold_s=2)),
             JobConfig(env=EnvConfig(geo=GeoConfig(lat=1.0))),
             JobConfig(heights=HeightsConfig(prune=True)),
             JobConfig(env=EnvConfig(division="auto")), JobConfig(regime="scalable"),
             JobConfig(scalable=ScalableConfig(zone_cells=1024)), JobConfig(repeats=3)]
    # an unhashed field of a hashed section leaves the section at its default
    assert config_hash(JobConfig(scalable=ScalableConfig(n_jobs=2))) == base
    assert len({base, *(config_hash(c) for c in moved)}) == len(moved) + 1
    # ... and at its default it is absent from the hashed text, by hand:
    d = config_dict(JobConfig())
    for key in UNHASHED + ("agp", "flight", "regime", "scalable", "repeats"):
        d.pop(key)
    d["env"].pop("geo"), d["env"].pop("division"), d["heights"].pop("prune")
    text = json.dumps(d, sort_keys=True, separators=(",", ":"))
    assert base == hashlib.sha256(text.encode()).hexdigest()[:16]


def test_flight_defaults_are_the_flight_options():
    from dataclasses import asdict, fields

    from dicpp.campaign.config import FlightConfig
    from dicpp.planning.flight import FlightOptions

    assert [f.name for f in fields(FlightConfig)] == [f.name for f in fields(FlightOptions)]
    assert asdict(FlightConfig()) == asdict(FlightOptions())
    assert JobConfig().flight_options() == FlightOptions()


def test_regime_and_scalable_settings_are_checked_and_named():
    from dicpp.campaign.config import ScalableConfig

    assert JobConfig(regime="scalable").job_name == "B-fov60-merge2-scalable"
    named = JobConfig(regime="scalable", scalable=ScalableConfig(zone_cells=1024), seed=2)
    assert named.job_name == "B-fov60-merge2-scalable-zc1024-seed2"
    assert JobConfig(regime="auto").job_name == "B-fov60-merge2"  # the default names nothing
    with pytest.raises(ConfigError, match="regime: scalable merges zone cycles with merge2"):
        JobConfig(regime="scalable", merge=MergeConfig(Method.tsp_union)).check()
    with pytest.raises(ConfigError, match="scalable.zone_cells"):
        JobConfig(scalable=ScalableConfig(zone_cells=3)).check()
    with pytest.raises(ConfigError, match="scalable.n_jobs"):
        JobConfig(scalable=ScalableConfig(n_jobs=0)).check()
