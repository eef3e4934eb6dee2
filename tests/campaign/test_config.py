"""The Hydra configuration (conf/, run.py's schema registration) composed with Hydra's API."""

from __future__ import annotations

import importlib.util
import itertools
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import ConfigCompositionException, MissingConfigException
from omegaconf import OmegaConf
from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

from dicpp.campaign.config import (
    ConfigError,
    EnvConfig,
    FovConfig,
    HeightsConfig,
    JobConfig,
    MergeMethod,
    TspConfig,
    TspMethod,
    config_hash,
    job_name,
)

ROOT = Path(__file__).resolve().parents[2]


def _load_run():
    # run.py is a top-level script, not part of the package: load it by path.
    spec = importlib.util.spec_from_file_location("dicpp_run_script", ROOT / "run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


RUN = _load_run()


@pytest.fixture
def hydra_conf():
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        yield
    GlobalHydra.instance().clear()


def job(overrides=()) -> JobConfig:
    cfg = compose(config_name="config", overrides=RUN.quote_group_numbers(list(overrides)))
    return OmegaConf.to_object(cfg)


def test_defaults(hydra_conf):
    j = job()
    assert isinstance(j, JobConfig)
    assert (j.env.name, j.env.path, j.fov.alpha_deg, j.merge.method) == (
        "B", None, 85.0, MergeMethod.merge2,
    )
    assert (j.heights.single, j.heights.two, j.heights.K) == (None, None, 1)
    assert (j.seed, j.force, j.campaign.name, j.tsp.method) == (0, False, "default", TspMethod.auto)
    assert j.tsp.time_limit == 2.0


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_env_builtin(hydra_conf, name):
    j = job([f"env={name}"])
    assert (j.env.name, j.env.path) == (name, None)
    j.check()


def test_env_custom(hydra_conf, tmp_path):
    d = tmp_path / "my_map"
    d.mkdir()
    j = job(["env=custom", f"env.path={d}"])
    assert (j.env.name, j.env.path) == ("my_map", str(d))
    j.check()
    assert job(["env=custom", f"env.path={d}", "env.name=other"]).env.name == "other"
    with pytest.raises(MissingMandatoryValue, match="path"):
        job(["env=custom"])  # the path is mandatory


@pytest.mark.parametrize(("opt", "alpha"), [("60", 60.0), ("85", 85.0)])
def test_fov(hydra_conf, opt, alpha):
    assert job([f"fov={opt}"]).fov.alpha_deg == alpha


def test_fov_any_angle(hydra_conf):
    assert job(["fov.alpha_deg=72.5"]).fov.alpha_deg == 72.5


@pytest.mark.parametrize(
    ("opt", "method"),
    [("1", "merge1"), ("2", "merge2"), ("tsp_union", "tsp_union"), ("whole_map", "whole_map")],
)
def test_merge(hydra_conf, opt, method):
    assert job([f"merge={opt}"]).merge.method == MergeMethod(method)


def test_heights_pair(hydra_conf):
    j = job(["heights.single=5", "heights.two=4"])
    assert (j.heights.single, j.heights.two) == (5, 4)
    assert j.job_name == "B-fov85-merge2-s5-t4"


@pytest.mark.parametrize(
    ("opt", "limit"), [("auto", 2.0), ("gurobi", 10.0), ("highs", 30.0), ("heuristic", 1.0)]
)
def test_tsp(hydra_conf, opt, limit):
    j = job([f"tsp={opt}"])
    assert (j.tsp.method, j.tsp.time_limit) == (TspMethod(opt), limit)
    assert job([f"tsp={opt}", "tsp.time_limit=null"]).tsp.time_limit is None


def test_seed_force(hydra_conf):
    j = job(["seed=7", "force=true"])
    assert (j.seed, j.force) == (7, True)


@pytest.mark.parametrize(
    ("override", "error", "match"),
    [
        ("env=D", MissingConfigException, "env/D"),
        ("fov=70", MissingConfigException, "fov/70"),
        ("merge=3", MissingConfigException, "merge/3"),
        ("fov.alpah_deg=60", ConfigCompositionException, "alpah_deg"),  # typo'd key
        ("sed=1", ConfigCompositionException, "sed"),  # typo'd top-level key
        ("seed=abc", ConfigCompositionException, "seed"),  # wrong type
        ("fov.alpha_deg=wide", ConfigCompositionException, "alpha_deg"),
        ("heights.single=1.5", ConfigCompositionException, "single"),
        ("merge.method=merge3", ConfigCompositionException, "merge3"),
        ("tsp.method=cplex", ConfigCompositionException, "cplex"),
    ],
)
def test_bad_overrides_rejected_by_hydra(hydra_conf, override, error, match):
    with pytest.raises(error, match=match):
        job([override])


def test_check_rejects_what_types_cannot(hydra_conf, tmp_path):
    with pytest.raises(ConfigError, match="env.path"):
        job(["env=custom", f"env.path={tmp_path / 'nowhere'}"]).check()
    with pytest.raises(ConfigError, match="fov.alpha_deg"):
        job(["fov.alpha_deg=95"]).check()
    with pytest.raises(ConfigError, match="heights.two"):
        job(["heights.two=0"]).check()
    with pytest.raises(ConfigError, match="env.name"):
        JobConfig(env=EnvConfig(name="Q")).check()


def test_output_dirs(hydra_conf):
    cfg = compose(config_name="config", overrides=["env=A", "fov='60'"], return_hydra_config=True)
    assert cfg.hydra.run.dir == "results/runs/default/A-fov60-merge2"
    assert cfg.hydra.sweep.dir == "results/runs/default"
    assert cfg.hydra.sweep.subdir == "A-fov60-merge2"
    cfg = compose(
        config_name="config",
        overrides=["campaign=thesis", "merge=whole_map", "heights.two=3"],
        return_hydra_config=True,
    )
    assert cfg.hydra.run.dir == "results/runs/thesis/B-fov85-whole_map-t3"


def test_default_launcher_is_joblib_on_two_workers(hydra_conf):
    cfg = compose(config_name="config", return_hydra_config=True)
    assert cfg.hydra.launcher._target_.endswith("JoblibLauncher")
    assert cfg.hydra.launcher.n_jobs == 2


def test_slurm_launcher_composes(hydra_conf):
    cfg = compose(
        config_name="config",
        overrides=["hydra/launcher=slurm", "hydra.launcher.partition=cpu"],
        return_hydra_config=True,
    )
    la = cfg.hydra.launcher
    assert la._target_ == "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"
    assert (la.cpus_per_task, la.timeout_min, la.mem_gb, la.partition) == (2, 120, 8, "cpu")
    assert list(la.setup) == ["export NUMBA_NUM_THREADS=2"]
    with pytest.raises(ConfigCompositionException):
        compose(
            config_name="config",
            overrides=["hydra/launcher=slurm", "hydra.launcher.cpus_per_tsk=4"],
            return_hydra_config=True,
        )


def test_thesis_campaign_sweep(hydra_conf):
    cfg = compose(config_name="config", overrides=["campaign=thesis"], return_hydra_config=True)
    assert cfg.campaign.name == "thesis"
    params = OmegaConf.to_container(cfg.hydra.sweeper.params)
    assert list(params) == ["merge", "env", "fov"]
    parser = OverridesParser.create()
    axes = []
    for key, value in params.items():
        (ov,) = parser.parse_overrides([f"{key}={value}"])
        axes.append([f"{key}={v}" for v in ov.sweep_string_iterator()])
    jobs = list(itertools.product(*axes))
    assert len(jobs) == 24
    got = set()
    for overrides in jobs:
        j = job(["campaign=thesis", *overrides])
        got.add((j.env.name, j.fov.alpha_deg, j.merge.method.value))
        assert j.campaign.name == "thesis"
    want = set(itertools.product(
        ["merge1", "merge2", "tsp_union", "whole_map"], ["A", "B", "C"], [60.0, 85.0]
    ))
    assert got == {(e, a, m) for m, e, a in want}


def test_quote_group_numbers():
    q = RUN.quote_group_numbers
    assert q(["env=B", "fov=85", "merge=2"]) == ["env=B", "fov='85'", "merge='2'"]
    assert q(["fov=60,85", "merge=1,2,tsp_union"]) == ["fov='60','85'", "merge='1','2',tsp_union"]
    kept = ["fov.alpha_deg=70", "fov='60'", "seed=3", "fov=range(60,90,5)"]
    assert q(kept) == kept


def test_job_name_and_hash():
    assert job_name("A", 85.0, MergeMethod.tsp_union) == "A-fov85-tsp_union"
    assert job_name("C", 72.5, "merge1", 3, 1) == "C-fov72.5-merge1-s3-t1"
    a = JobConfig()
    assert config_hash(a) == config_hash(JobConfig(force=True, cache_dir="/elsewhere"))
    assert config_hash(a) != config_hash(JobConfig(seed=1))
    assert config_hash(a) != config_hash(JobConfig(tsp=type(a.tsp)(time_limit=5.0)))


def test_job_name_suffixes_for_non_defaults():
    base = JobConfig(env=EnvConfig(name="B"), fov=FovConfig(85.0))
    assert base.job_name == "B-fov85-merge2"
    assert job_name("B", 85.0, "merge2", None, None, 0, 1, 0.0, "auto", 2.0) == "B-fov85-merge2"
    variants = {
        "seed": (JobConfig(env=base.env, fov=base.fov, seed=1), "-seed1"),
        "K": (JobConfig(env=base.env, fov=base.fov, heights=HeightsConfig(K=2)), "-K2"),
        "P": (JobConfig(env=base.env, fov=base.fov, perception=0.5), "-P0.5"),
        "method": (JobConfig(env=base.env, fov=base.fov, tsp=TspConfig(TspMethod.highs)),
                   "-tsp_highs"),
        "limit": (JobConfig(env=base.env, fov=base.fov, tsp=TspConfig(time_limit=10.0)), "-tl10"),
        "none": (JobConfig(env=base.env, fov=base.fov, tsp=TspConfig(time_limit=None)),
                 "-tlnone"),
    }
    for cfg, suffix in variants.values():
        assert cfg.job_name == "B-fov85-merge2" + suffix
    # the positional form (the conf/ resolver's) agrees with the keywords
    assert job_name("A", 60.0, "whole_map", None, 3, 4, 2, 0.25, "heuristic", 1.0) == (
        "A-fov60-whole_map-t3-K2-P0.25-tsp_heuristic-tl1-seed4"
    )
    # different configurations of one map get different folders, even close floats
    cfgs = [base] + [c for c, _ in variants.values()] + [
        JobConfig(env=base.env, fov=base.fov, perception=0.1 + 0.2),
        JobConfig(env=base.env, fov=base.fov, perception=0.3),
        JobConfig(env=base.env, fov=base.fov, seed=1, perception=0.5),
    ]
    assert len({c.job_name for c in cfgs}) == len({config_hash(c) for c in cfgs}) == len(cfgs)


@pytest.mark.parametrize(
    ("overrides", "suffix"),
    [
        (["seed=1"], "-seed1"),
        (["heights.K=2"], "-K2"),
        (["perception=0.5"], "-P0.5"),
        (["tsp=highs"], "-tsp_highs-tl30"),
        (["tsp.time_limit=10"], "-tl10"),
        (["tsp.time_limit=null"], "-tlnone"),
        (["tsp=heuristic", "seed=3", "heights.two=2"], "-t2-tsp_heuristic-tl1-seed3"),
    ],
)
def test_output_dirs_name_non_default_settings(hydra_conf, overrides, suffix):
    cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
    assert cfg.hydra.run.dir == "results/runs/default/B-fov85-merge2" + suffix
    assert cfg.hydra.sweep.subdir == "B-fov85-merge2" + suffix
    assert job(overrides).job_name == "B-fov85-merge2" + suffix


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


def test_missing_value_error_names_the_dotted_key(hydra_conf):
    with pytest.raises(OmegaConfBaseException) as info:
        job(["env=custom"])
    assert RUN.config_error_line(info.value).startswith("error: env.path: ")
    res = subprocess.run([sys.executable, "run.py", "env=custom"], cwd=ROOT, capture_output=True,
                         text=True, timeout=60)  # fmt: skip
    assert res.returncode == 2
    assert res.stderr.strip().splitlines()[-1].startswith("error: env.path: ")


def test_yaml_errors_are_omegaconf_errors(hydra_conf):
    # run.py turns these into one line on stderr; make sure they are this family.
    with pytest.raises(OmegaConfBaseException):
        job(["env=custom"])
