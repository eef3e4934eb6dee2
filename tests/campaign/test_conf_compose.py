"""The Hydra configuration (conf/, run.py's schema registration) composed with Hydra's API."""

from __future__ import annotations

import itertools
import logging
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.utils import configure_log
from hydra.errors import ConfigCompositionException, MissingConfigException
from omegaconf import OmegaConf, open_dict, read_write
from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

from dicpp.campaign.config import (
    EnvConfig,
    FovConfig,
    JobConfig,
    PathsConfig,
    config_hash,
)
from dicpp.errors import ConfigError
from dicpp.planning.options import Method
from dicpp.tsp import TspMethod

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "conf"


from dicpp.cli import _lines as RUN  # noqa: E402
from dicpp.cli.hydra_app import register_configs  # noqa: E402

register_configs()

#: Every option of every job group, read from conf/ (a new file is tested without edits here).
GROUPS = ("env", "fov", "merge", "heights", "tsp", "campaign", "paths")
OPTIONS = [(g, p.stem) for g in GROUPS for p in sorted((CONF / g).glob("*.yaml"))]


def job(overrides=()) -> JobConfig:
    cfg = compose(config_name="config", overrides=RUN.quote_group_numbers(list(overrides)))
    return OmegaConf.to_object(cfg)


def with_hydra(overrides=()):
    overrides = RUN.quote_group_numbers(list(overrides))
    return compose(config_name="config", overrides=overrides, return_hydra_config=True)


def sweep_jobs(campaign: str) -> tuple[list[str], list[tuple[str, ...]]]:
    """The swept keys of ``campaign`` and the overrides of each of its jobs."""
    params = OmegaConf.to_container(with_hydra([f"campaign={campaign}"]).hydra.sweeper.params)
    parser = OverridesParser.create()
    axes = []
    for key, value in params.items():
        (ov,) = parser.parse_overrides([f"{key}={value}"])
        values = ov.sweep_string_iterator() if ov.is_sweep_override() else [ov.value()]
        axes.append([f"{key}={v}" for v in values])
    return list(params), list(itertools.product(*axes))


def test_defaults(hydra_conf):
    j = job()
    assert isinstance(j, JobConfig)
    assert (j.env.name, j.env.path, j.fov.alpha_deg, j.merge.method) == (
        "B", None, 85.0, Method.merge2,
    )
    assert (j.heights.single, j.heights.two, j.heights.K) == (None, None, 1)
    assert (j.seed, j.force, j.campaign.name, j.tsp.method) == (0, False, "default",
                                                               TspMethod.local)
    assert j.tsp.time_limit is None  # no clock decides a default result


def test_defaults_hash_as_the_schema_defaults(hydra_conf):
    # what conf/ composes computes what JobConfig spells, wherever it is written
    want = config_hash(JobConfig(env=EnvConfig(name="B"), fov=FovConfig(85.0)))
    assert config_hash(job()) == want
    assert config_hash(job(["paths.results_dir=/x", "cache_dir=/y", "force=true"])) == want


@pytest.mark.parametrize(("group", "option"), OPTIONS, ids=[f"{g}={o}" for g, o in OPTIONS])
def test_every_option_composes_and_validates(hydra_conf, tmp_path, group, option):
    extra = [f"env.path={tmp_path}"] if (group, option) == ("env", "custom") else []
    overrides = [f"{group}={option}", *extra]
    j = job(overrides)
    assert isinstance(j, JobConfig) and j.check() is j
    assert isinstance(j.merge.method, Method) and isinstance(j.tsp.method, TspMethod)
    assert isinstance(j.paths, PathsConfig)
    hc = with_hydra(overrides).hydra
    assert hc.job.name == j.job_name
    assert hc.run.dir == f"{j.paths.runs_dir}/{j.campaign.name}/{j.job_name}"
    assert (hc.sweep.dir, hc.sweep.subdir) == (f"{j.paths.runs_dir}/{j.campaign.name}", j.job_name)


def test_every_group_has_options():
    assert {g for g, _ in OPTIONS} == set(GROUPS)
    assert {o for g, o in OPTIONS if g == "campaign"} >= {"default", "thesis", "smoke"}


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
    assert job([f"merge={opt}"]).merge.method == Method(method)
    # the shared enum, also when the method is given by value
    assert job([f"merge.method={method}"]).merge.method is Method(method)


def test_heights_pair(hydra_conf):
    j = job(["heights.single=5", "heights.two=4"])
    assert (j.heights.single, j.heights.two) == (5, 4)
    assert j.job_name == "B-fov85-merge2-s5-t4"


@pytest.mark.parametrize("opt", ["local", "certified", "gurobi", "highs", "heuristic"])
def test_tsp(hydra_conf, opt):
    j = job([f"tsp={opt}"])
    assert (j.tsp.method, j.tsp.time_limit) == (TspMethod(opt), None)  # no clock
    assert j.tsp.method is TspMethod(opt)
    assert job([f"tsp={opt}", "tsp.time_limit=30"]).tsp.time_limit == 30.0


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
        ("paths.result_dir=/x", ConfigCompositionException, "result_dir"),  # typo'd path key
        ("paths=elsewhere", MissingConfigException, "paths/elsewhere"),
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


def test_paths_move_every_folder(hydra_conf, monkeypatch):
    monkeypatch.delenv("DICPP_CACHE", raising=False)
    j = job()
    assert j.paths == PathsConfig("results", "results/runs", "results/cache")
    assert j.cache_dir == "results/cache"
    moved = ["paths.results_dir=/data/dicpp"]
    hc = with_hydra(moved).hydra
    assert hc.run.dir == "/data/dicpp/runs/default/B-fov85-merge2"
    assert (hc.sweep.dir, hc.sweep.subdir) == ("/data/dicpp/runs/default", "B-fov85-merge2")
    j = job(moved)
    assert (j.paths.runs_dir, j.paths.cache_dir, j.cache_dir) == (
        "/data/dicpp/runs", "/data/dicpp/cache", "/data/dicpp/cache",
    )
    # the runs alone elsewhere: the cache stays in results/
    assert with_hydra(["paths.runs_dir=/fast"]).hydra.run.dir == "/fast/default/B-fov85-merge2"
    assert job(["paths.runs_dir=/fast"]).cache_dir == "results/cache"
    # $DICPP_CACHE (a cluster's shared scratch) wins over results_dir ...
    monkeypatch.setenv("DICPP_CACHE", "/shared/cache")
    assert job(moved).cache_dir == "/shared/cache"
    # ... and cache_dir= over both; null hands the choice to dicpp.campaign.cache.cache_dir
    assert job([*moved, "cache_dir=/mine"]).cache_dir == "/mine"
    assert job(["cache_dir=null"]).cache_dir is None


def test_an_empty_cache_variable_reads_as_unset(hydra_conf, monkeypatch):
    # conf/ passes DICPP_CACHE="" through; the check reads it as unset, as cache_dir() does
    monkeypatch.setenv("DICPP_CACHE", "")
    j = job()
    assert (j.paths.cache_dir, j.cache_dir) == ("", "")
    assert j.check().cache_dir is None


@pytest.fixture
def restore_logging():
    root, lib = logging.getLogger(), logging.getLogger("dicpp")
    saved = (root.handlers[:], root.level, lib.handlers[:], lib.level)
    yield
    for h in root.handlers:
        if h not in saved[0]:
            h.close()
    root.handlers[:], lib.handlers[:] = saved[0], saved[2]
    root.setLevel(saved[1])
    lib.setLevel(saved[3])


def test_job_logging_sends_dicpp_info_to_stderr_and_run_log(
    hydra_conf, tmp_path, restore_logging, capsys
):
    cfg = with_hydra()
    with open_dict(cfg.hydra.runtime):
        cfg.hydra.runtime.output_dir = str(tmp_path)
    configure_log(cfg.hydra.job_logging, cfg.hydra.verbose)  # what Hydra does before a job
    lib = logging.getLogger("dicpp.campaign.job")
    lib.info("zone tours computed")
    lib.debug("a detail")
    for h in logging.getLogger().handlers:
        h.flush()
    line = "[dicpp.campaign.job][INFO] - [B-fov85-merge2] zone tours computed"
    text = (tmp_path / "run.log").read_text(encoding="utf-8")
    assert line in text and "a detail" not in text
    console = capsys.readouterr()
    assert line in console.err and console.out == ""  # logs on stderr, stdout for results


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


def test_slurm_array_is_named_after_the_campaign(hydra_conf):
    # not after hydra.job.name, the name of one job of the sweep
    cfg = with_hydra(["campaign=thesis", "hydra/launcher=slurm"])
    assert cfg.hydra.launcher.name == "dicpp-thesis"


def test_submitit_local_launcher_composes(hydra_conf):
    cfg = with_hydra(["hydra/launcher=submitit_local"])
    assert cfg.hydra.launcher._target_.endswith("submitit_launcher.LocalLauncher")


def test_thesis_campaign_sweep(hydra_conf):
    cfg = compose(config_name="config", overrides=["campaign=thesis"], return_hydra_config=True)
    assert cfg.campaign.name == "thesis"
    keys, jobs = sweep_jobs("thesis")
    assert keys == ["merge", "env", "fov"]
    assert len(jobs) == 24
    got, names = set(), set()
    for overrides in jobs:
        j = job(["campaign=thesis", *overrides])
        got.add((j.env.name, j.fov.alpha_deg, j.merge.method.value))
        names.add(j.job_name)
        assert j.campaign.name == "thesis"
        assert with_hydra(["campaign=thesis", *overrides]).hydra.sweep.subdir == j.job_name
    want = set(itertools.product(
        ["merge1", "merge2", "tsp_union", "whole_map"], ["A", "B", "C"], [60.0, 85.0]
    ))
    assert got == {(e, a, m) for m, e, a in want}
    assert names == {f"{e}-fov{a:g}-{m}" for m, e, a in want}


def test_smoke_campaign_sweep(hydra_conf):
    keys, jobs = sweep_jobs("smoke")
    assert set(keys) == {"merge", "env", "fov"} and len(jobs) == 2
    names = set()
    for overrides in jobs:
        j = job(["campaign=smoke", *overrides])
        assert (j.campaign.name, j.env.name, j.fov.alpha_deg) == ("smoke", "A", 85.0)
        assert (j.heights.single, j.heights.two, j.heights.K) == (1, 1, 1)
        names.add(j.job_name)
        hc = with_hydra(["campaign=smoke", *overrides]).hydra
        assert (hc.sweep.dir, hc.sweep.subdir) == ("results/runs/smoke", j.job_name)
    assert names == {"A-fov85-merge1-s1-t1", "A-fov85-merge2-s1-t1"}


def test_quote_group_numbers():
    q = RUN.quote_group_numbers
    assert q(["env=B", "fov=85", "merge=2"]) == ["env=B", "fov='85'", "merge='2'"]
    assert q(["fov=60,85", "merge=1,2,tsp_union"]) == ["fov='60','85'", "merge='1','2',tsp_union"]
    kept = ["fov.alpha_deg=70", "fov='60'", "seed=3", "fov=range(60,90,5)"]
    assert q(kept) == kept


@pytest.mark.parametrize(
    ("overrides", "suffix"),
    [
        (["seed=1"], "-seed1"),
        (["heights.K=2"], "-K2"),
        (["perception=0.5"], "-P0.5"),
        (["tsp=highs"], "-tsp_highs"),
        (["tsp.time_limit=10"], "-tl10"),
        (["tsp.time_limit=null"], ""),
        (["tsp=heuristic", "seed=3", "heights.two=2"], "-t2-tsp_heuristic-seed3"),
    ],
)
def test_output_dirs_name_non_default_settings(hydra_conf, overrides, suffix):
    cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
    assert cfg.hydra.run.dir == "results/runs/default/B-fov85-merge2" + suffix
    assert cfg.hydra.sweep.subdir == "B-fov85-merge2" + suffix
    assert cfg.hydra.job.name == "B-fov85-merge2" + suffix
    assert job(overrides).job_name == "B-fov85-merge2" + suffix


def test_missing_value_error_names_the_dotted_key(hydra_conf, tmp_path):
    with pytest.raises(OmegaConfBaseException) as info:
        job(["env=custom"])
    assert RUN.config_error_line(info.value).startswith("error: env.path: ")
    # refused before Hydra makes the job's folder: one line, nothing under results_dir
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "run.py", "env=custom", f"paths.results_dir={out}"],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)  # fmt: skip
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        "error: env.path: Structured config of type `EnvConfig` has missing mandatory value: path"
    ]
    assert not out.exists()


def test_yaml_errors_are_omegaconf_errors(hydra_conf):
    # run.py turns these into one line on stderr; make sure they are this family.
    with pytest.raises(OmegaConfBaseException):
        job(["env=custom"])


#: Multiruns whose jobs Preflight must list as Hydra's sweeper runs them (docs/campaigns.md,
#: Makefile).
MULTIRUNS = [
    *[[f"campaign={p.stem}"] for p in sorted((CONF / "campaign").glob("*.yaml"))],
    ["campaign=beyond_agp_exact", "fov=60"],
    ["campaign=beyond_agp_exact", "fov=85", "merge=2"],
    ["campaign=beyond_agp_exact", "fov=85", "merge=whole_map", "env=B"],
    ["env=A,B", "fov=60,85", "merge=1,2"],
    ["seed=range(0,3)", "env=C"],
]


def multirun_config(overrides: list[str]):
    """The config a ``-m`` run starts from: the sweeps are only recorded (hydra.overrides.task)."""
    typed = RUN.quote_group_numbers(list(overrides))
    cfg = with_hydra([o for o in overrides if o.startswith("campaign=")])
    with read_write(cfg), open_dict(cfg):
        cfg.hydra.overrides.task = typed
    return cfg


@pytest.mark.parametrize("overrides", MULTIRUNS, ids=" ".join)
def test_preflight_lists_the_jobs_hydras_sweeper_runs(hydra_conf, overrides):
    # the reference: the basic sweeper's own expansion (a private module, read here only)
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

    from dicpp.cli.hydra_app import sweep_jobs as preflight_jobs

    cfg = multirun_config(overrides)
    params = cfg.hydra.sweeper.get("params") or {}
    args = [f"{k}={v}" for k, v in params.items()] + RUN.quote_group_numbers(list(overrides))
    (want,) = BasicSweeper.split_arguments(OverridesParser.create().parse_overrides(args), None)
    got = preflight_jobs(cfg)
    assert got == [list(j) for j in want] and len(got) >= 1
    counts = {"campaign=thesis": 24, "campaign=smoke": 2, "fov=60": 6, "merge=2": 3, "env=B": 1,
              "merge=1,2": 8, "env=C": 3}  # fmt: skip
    assert len(got) == counts.get(overrides[-1], len(got))


def test_an_interval_sweep_is_refused_as_the_sweeper_refuses_it(hydra_conf):
    from hydra.errors import HydraException

    from dicpp.cli.hydra_app import sweep_jobs as preflight_jobs

    with pytest.raises(HydraException, match="does not support sweep type"):
        preflight_jobs(multirun_config(["perception=interval(0,1)"]))


def test_the_job_name_resolver_reads_the_config_itself(hydra_conf):
    # ${dicpp_job:} takes no arguments: a custom map's name needs no path to be resolved
    assert with_hydra(["env=custom"]).hydra.job.name == "custom-fov85-merge2"
    assert (CONF / "hydra" / "default.yaml").read_text().count("${dicpp_job:}") == 1
    hc = with_hydra(["agp=exact", "agp.node_limit=7", "heights.prune=true", "seed=2"]).hydra
    assert hc.job.name == "B-fov85-merge2-agp_exact-nl7-pruned-seed2"


#: The key that makes each group's option that option (kept even when it is the default).
DEFINING = {"env": {"name", "path"}, "fov": {"alpha_deg"}, "merge": {"method"},
            "tsp": {"method"}, "agp": {"method"}, "campaign": {"name"}}  # fmt: skip


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        out.update(_flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


def test_conf_writes_no_schema_default_twice():
    # conf/ holds what differs from the schema (dicpp.campaign.config.JobConfig) only
    defaults = _flat(OmegaConf.to_container(OmegaConf.structured(JobConfig)))
    repeated = []
    for group in (*GROUPS, "agp"):
        for path in sorted((CONF / group).glob("*.yaml")):
            data = OmegaConf.to_container(OmegaConf.load(path)) or {}
            if data.get("hydra") is not None or "defaults" in data:
                data = {k: v for k, v in data.items() if k not in ("hydra", "defaults")}
                flat, prefix = _flat(data), ""  # a campaign: @package _global_
            else:
                flat, prefix = _flat(data), f"{group}."
            for key, value in flat.items():
                if key in DEFINING.get(group, set()) and not prefix == "":
                    continue
                full = prefix + key
                if full in defaults and defaults[full] == value and "${" not in str(value):
                    repeated.append(f"{path.relative_to(CONF)}: {key}")
    top = OmegaConf.to_container(OmegaConf.load(CONF / "config.yaml"))
    repeated += [f"config.yaml: {k}" for k, v in top.items() if k in defaults and defaults[k] == v]
    assert not repeated
