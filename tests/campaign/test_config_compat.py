"""Job names and config hashes stay those of the stored results (a compatibility contract).

The fixture ``data/job_names_hashes.json`` was produced by the code at commit 1f92ce5
(before the schema's field metadata drove `job_name` and `config_hash`), by running
this module as a script on that checkout::

    PYTHONPATH=/path/to/1f92ce5 python tests/campaign/test_config_compat.py \\
        --conf /path/to/1f92ce5/conf --out tests/campaign/data/job_names_hashes.json

One change since, on purpose: ``export`` left the hash (it says which files a job's
stored tours become, not what is planned), so the 23 recorded cases that set it
(22 composed, ``export=[kmz]`` of the schema cases) carry the hash of the same
configuration without it; their names did not move.

Another, on purpose (issue 23): the default TSP method changed from ``auto`` to
``local``, and ``auto`` became ``certified``. A recorded configuration at the old default
is today's at ``local``: its name did not move, its hash did (a different computation
must not be served the old results). ``data/issue23_hashes.json`` maps each recorded hash
of those cases to today's and holds the records of the campaign added with the change
(``thesis_certified``); it was written by running this module with ``--issue23``, which
checks that every such case composes to the recorded configuration but for the method.

Issue 25 added ``merge=survey_hybrid`` (a new `Method` value) to the beyond_merges
campaign: its six jobs are new names and hashes, none of the records moved;
``data/issue25_added.json`` holds them (run this module with ``--issue25``).

The stored results' ``done.json`` files and rows carry those hashes and live in folders
of those names: a job whose name or hash moved would be recomputed (or, worse, two
configurations would share a folder). The cases are every campaign of conf/campaign
expanded over its sweep (and the Makefile's ``reproduce-exact`` lines), each
non-default option one at a time, and random combinations from a fixed seed; each is
composed through conf/ with Hydra's compose API (the job name also as Hydra's
``hydra.job.name``) and, for the plain keys, through the schema alone.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import random
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import OmegaConf, open_dict, read_write

from dicpp.campaign.config import JobConfig, config_dict, config_hash
from dicpp.cli import _lines
from dicpp.cli.hydra_app import register_configs

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = Path(__file__).parent / "data" / "job_names_hashes.json"
ISSUE23 = FIXTURE.parent / "issue23_hashes.json"
ISSUE25 = FIXTURE.parent / "issue25_added.json"

#: The Makefile's reproduce-exact lines narrow a campaign's sweep from the command line.
MAKE_NARROWED = [
    ["campaign=beyond_agp_exact", "fov=60"],
    ["campaign=beyond_agp_exact", "fov=85", "merge=2"],
    ["campaign=beyond_agp_exact", "fov=85", "merge=whole_map", "env=B"],
]

#: One non-default setting at a time (typed as users type them).
SINGLE = [
    [], ["env=A"], ["env=C"], ["env=custom", "env.path=/maps/site"],
    ["env=custom", "env.path=/maps/site", "env.name=farm"], ["fov=60"], ["fov.alpha_deg=72.5"],
    ["merge=1"], ["merge=1+opt"], ["merge=2+opt"], ["merge=tsp_union"], ["merge=whole_map"],
    ["merge=lawnmower"], ["heights.single=3"], ["heights.two=2"],
    ["heights.single=3", "heights.two=2"], ["merge=whole_map", "heights.single=3"],
    ["merge=lawnmower", "heights.single=3", "heights.two=1"], ["heights.K=2"],
    ["heights.prune=true"], ["tsp=exact"], ["tsp=gurobi"], ["tsp=highs"], ["tsp=heuristic"],
    ["tsp.time_limit=2"], ["tsp.time_limit=2.5"], ["tsp.time_limit=30"], ["agp=reduced"],
    ["agp=exact"], ["agp.node_limit=500"], ["agp=exact", "agp.node_limit=500"],
    ["agp=reduced", "agp.node_limit=500"], ["agp=exact", "agp.node_limit=10000"],
    ["env.division=auto"], ["seed=1"], ["seed=12"], ["perception=0.5"],
    ["perception=0.30000000000000004"], ["perception=0.3"], ["perception=1e-9"],
    ["env.geo.lat=45.5"], ["env.geo.lat=45.5", "env.geo.lon=7.25"],
    ["env.geo.yaw_deg=10"], ["flight.speed_m_s=4"], ["flight.hold_s=0"],
    ["export=plan,kml"], ["export=geojson"], ["force=true"], ["cache_dir=/x"],
    ["paths.results_dir=/r"], ["paths.runs_dir=/fast"], ["campaign.name=mine"],
    ["campaign=smoke"], ["campaign=thesis"], ["campaign=beyond_pruned"],
]

#: The values random combinations draw from, per key (the first is the default).
CHOICES = {
    "env": ["B", "A", "C"],
    "fov": ["85", "60", None],
    "fov.alpha_deg": [None, "72.5", "45"],
    "merge": ["2", "1", "tsp_union", "whole_map", "1+opt", "2+opt", "lawnmower"],
    "heights.single": [None, "1", "4"],
    "heights.two": [None, "1", "3"],
    "heights.K": [None, "2"],
    "heights.prune": [None, "true", "false"],
    "tsp": [None, "highs", "heuristic", "exact"],
    "tsp.time_limit": [None, "5", "0.5"],
    "agp": [None, "reduced", "exact"],
    "agp.node_limit": [None, "250", "10000"],
    "seed": [None, "3"],
    "perception": [None, "0.25", "2"],
    "env.division": [None, "auto", "manual"],
    "export": [None, "plan", "kml,wpl"],
    "flight.climb_m_s": [None, "2"],
}

#: Plain keys set on the schema alone (no conf/): its own defaults (env B, fov 60).
SCHEMA_ONLY = [
    [], ["env.name=A"], ["fov.alpha_deg=85"], ["merge.method=whole_map"], ["seed=2"],
    ["heights.K=3", "perception=0.75"], ["tsp.method=highs", "tsp.time_limit=30"],
    ["agp.method=exact", "agp.node_limit=123"], ["heights.prune=true", "env.division=auto"],
    ["env.geo.alt_amsl=300"], ["flight.descent_m_s=1"], ["export=[kmz]"],
]


def campaign_jobs(conf: Path) -> list[list[str]]:
    """Every job of every campaign of ``conf``, expanded as Hydra's basic sweeper does."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper  # the reference

    jobs = []
    starts = [[f"campaign={p.stem}"] for p in sorted((conf / "campaign").glob("*.yaml"))]
    for start in starts + MAKE_NARROWED:
        cfg = compose(config_name="config", overrides=_typed(start[:1]), return_hydra_config=True)
        params = cfg.hydra.sweeper.get("params") or {}
        args = [f"{k}={v}" for k, v in params.items()] + _typed(start[1:])
        parsed = OverridesParser.create().parse_overrides(args)
        for batch in BasicSweeper.split_arguments(parsed, None):
            jobs += [[start[0], *job] for job in batch]
    return jobs


def random_jobs(n: int = 60, seed: int = 22) -> list[list[str]]:
    rng = random.Random(seed)
    out = []
    for _ in range(n):
        picked = {k: rng.choice(v) for k, v in CHOICES.items() if rng.random() < 0.5}
        out.append([f"{k}={v}" for k, v in picked.items() if v is not None])
    return out


def _typed(overrides: list[str]) -> list[str]:
    """What the command line hands Hydra (numeric group options quoted, lists bracketed)."""
    return _lines.bracket_lists(_lines.quote_group_numbers(list(overrides)))


def composed(overrides: list[str]) -> dict:
    """The job name and hash of ``overrides`` composed through conf/ (Hydra's name too)."""
    cfg = compose(config_name="config", overrides=_typed(overrides), return_hydra_config=True)
    name = str(cfg.hydra.job.name)
    with read_write(cfg), open_dict(cfg):
        del cfg["hydra"]
    job: JobConfig = OmegaConf.to_object(cfg)
    return {"job_name": job.job_name, "hydra_job_name": name, "config_hash": config_hash(job),
            "config": config_dict(job)}  # fmt: skip


def schema_only(dotted: list[str]) -> dict:
    """The job name and hash of ``dotted`` keys set on the bare schema (no conf/)."""
    cfg = OmegaConf.merge(OmegaConf.structured(JobConfig), OmegaConf.from_dotlist(dotted))
    job: JobConfig = OmegaConf.to_object(cfg)
    return {"job_name": job.job_name, "config_hash": config_hash(job)}


def all_cases(conf: Path) -> dict:
    compose_cases = campaign_jobs(conf) + SINGLE + random_jobs()
    unique = list(dict.fromkeys(tuple(c) for c in compose_cases))
    return {
        "composed": [[list(c), composed(list(c))] for c in unique],
        "schema": [[c, schema_only(c)] for c in SCHEMA_ONLY],
    }


@pytest.fixture(scope="module")
def conf_dir():
    saved = os.environ.pop("DICPP_CACHE", None)  # the recorded cache_dir is conf/'s own
    register_configs()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        yield ROOT / "conf"
    GlobalHydra.instance().clear()
    if saved is not None:
        os.environ["DICPP_CACHE"] = saved


def _at_old_default(record: dict) -> bool:
    return record["config"]["tsp"]["method"] == "auto"


#: Options added after the records were made (issues 24, 25), at their defaults: a
#: recorded configuration composes with them today, its name and hash unchanged.
ADDED_OPTIONS = {"regime": "auto",
                 "scalable": {"zone_cells": None, "n_jobs": -1, "scheduler": None},
                 "repeats": 1}


def _with_added(record: dict) -> dict:
    return {**record, "config": {**record["config"], **copy.deepcopy(ADDED_OPTIONS)}}


def _today(record: dict, moved: dict) -> dict:
    """A recorded case as today's code must give it (the module docstring, issues 23, 24)."""
    if not _at_old_default(record):
        return _with_added(record)
    cfg = copy.deepcopy(record["config"])
    cfg["tsp"]["method"] = "local"
    return _with_added({**record, "config": cfg, "config_hash": moved[record["config_hash"]]})


def _recorded() -> dict:
    return json.loads(FIXTURE.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def stored() -> dict:
    old, new = _recorded(), json.loads(ISSUE23.read_text(encoding="utf-8"))
    moved = new["moved"]
    schema = [[c, {**w, "config_hash": moved.get(w["config_hash"], w["config_hash"])}
               if not any(d.startswith("tsp.method=") for d in c) else w]
              for c, w in old["schema"]]  # fmt: skip
    later = json.loads(ISSUE25.read_text(encoding="utf-8"))["added"]  # already today's
    return {"composed": [[c, _today(w, moved)] for c, w in old["composed"]]
            + [[c, _with_added(w)] for c, w in new["added"]] + later,
            "schema": schema}


def test_the_fixture_covers_many_distinct_jobs(stored):
    names = {r["job_name"] for _, r in stored["composed"]}
    hashes = {r["config_hash"] for _, r in stored["composed"]}
    assert len(stored["composed"]) > 200 and len(names) > 150 and len(hashes) > 150
    # every campaign's jobs are in it (24 of the thesis's among them)
    thesis = [c for c, _ in stored["composed"] if c[:1] == ["campaign=thesis"] and len(c) == 4]
    assert len(thesis) == 24


def test_stored_configurations_keep_their_names_and_hashes(stored):
    # the schema alone, on every recorded configuration (what a stored done.json holds)
    for overrides, want in stored["composed"]:
        cfg = OmegaConf.merge(OmegaConf.structured(JobConfig), want["config"])
        job: JobConfig = OmegaConf.to_object(cfg)
        assert (job.job_name, config_hash(job)) == (want["job_name"], want["config_hash"]), (
            overrides)


def test_schema_jobs_keep_their_names_and_hashes(stored):
    for dotted, want in stored["schema"]:
        assert schema_only(dotted) == want, dotted


def _check_composed(cases) -> None:
    bad = [(o, want, got) for o, want in cases if (got := composed(o)) != want]
    assert not bad, bad[:3]


def test_composed_jobs_keep_their_names_hashes_and_configs(conf_dir, stored):
    # conf/ composes the same configuration, name and hash: one option at a time and
    # the thesis campaign here, every recorded case in the slow test below
    cases = [(o, w) for o, w in stored["composed"]
             if o in SINGLE or o[:1] == ["campaign=thesis"]]  # fmt: skip
    assert len(cases) > 70
    _check_composed(cases)


@pytest.mark.slow
def test_every_composed_job_keeps_its_name_hash_and_config(conf_dir, stored):
    _check_composed(stored["composed"])


#: The campaigns added with issue 25 (the evidence: a generated map family, seeds,
#: repeated timings). None of their jobs has results stored under a recorded name, so
#: there is no name or hash of theirs to keep; what they must keep -- the seeds
#: campaign's seed-0 jobs named and planned as the thesis campaign's, so they share its
#: stage cache -- is tests/campaign/test_evidence_campaigns.py's.
ISSUE25_CAMPAIGNS = ("family", "seeds", "timing")


def test_every_campaign_job_of_conf_is_in_the_fixture(conf_dir, stored):
    # a campaign changed or added after 1f92ce5 would have no recorded name: say so
    known = {tuple(c) for c, _ in stored["composed"]}
    new = tuple(f"campaign={c}" for c in ISSUE25_CAMPAIGNS)
    missing = [j for j in campaign_jobs(conf_dir) if tuple(j) not in known and j[0] not in new]
    assert not missing, missing[:5]


def test_the_survey_hybrid_is_a_new_name_and_hash_beside_the_stored_ones(conf_dir, stored):
    # Method.survey_hybrid (after the records) names its own folder and hash; like the
    # whole map it has no type-1 zone, so heights.single adds nothing to the name
    got = composed(["merge=survey_hybrid", "heights.single=3"])
    assert got["job_name"] == got["hydra_job_name"] == "B-fov85-survey_hybrid"
    assert composed(["merge=survey_hybrid", "heights.two=2"])["job_name"] == (
        "B-fov85-survey_hybrid-t2")
    old = [r for c, r in stored["composed"] if not any("survey_hybrid" in o for o in c)]
    assert got["job_name"] not in {r["job_name"] for r in old}
    assert got["config_hash"] not in {r["config_hash"] for r in old}
    # the beyond campaign runs it (recorded in data/issue25_added.json) beside the stored
    # jobs, whose names and hashes the tests above hold
    added = json.loads(ISSUE25.read_text(encoding="utf-8"))["added"]
    assert len(added) == 6 and all("merge=survey_hybrid" in c for c, _ in added)
    assert {r["job_name"] for _, r in added} == {
        f"{e}-fov{a}-survey_hybrid" for e in "ABC" for a in (60, 85)}


def issue23_cases(conf: Path) -> dict:
    """The hashes moved by the new default TSP method, checked, and the added campaign's."""
    old = _recorded()
    moved: dict[str, str] = {}
    for overrides, want in old["composed"]:
        if _at_old_default(want):
            got = composed(overrides)
            cfg = copy.deepcopy(want["config"])
            cfg["tsp"]["method"] = "local"
            same = (got["job_name"], got["hydra_job_name"], got["config"]) == (
                want["job_name"], want["hydra_job_name"], cfg)
            assert same, (overrides, want, got)  # nothing but the method may move
            moved[want["config_hash"]] = got["config_hash"]
    for dotted, want in old["schema"]:
        if not any(d.startswith("tsp.method=") for d in dotted):
            got = schema_only(dotted)
            assert got["job_name"] == want["job_name"], dotted
            moved[want["config_hash"]] = got["config_hash"]
    known = {tuple(c) for c, _ in old["composed"]}
    added = [[j, composed(j)] for j in campaign_jobs(conf) if tuple(j) not in known]
    return {"moved": moved, "added": added}


def issue25_cases(conf: Path) -> dict:
    """The campaign jobs added by issue 25 (``merge=survey_hybrid`` in beyond_merges)."""
    known = {tuple(c) for c, _ in _recorded()["composed"]}
    known |= {tuple(c) for c, _ in json.loads(ISSUE23.read_text(encoding="utf-8"))["added"]}
    return {"added": [[j, composed(j)] for j in campaign_jobs(conf) if tuple(j) not in known]}


def main() -> None:
    p = argparse.ArgumentParser(description="write the names-and-hashes fixture")
    p.add_argument("--conf", type=Path, default=ROOT / "conf")
    p.add_argument("--out", type=Path, default=FIXTURE)
    p.add_argument("--issue23", action="store_true",
                   help="write data/issue23_hashes.json (to --out) instead")
    p.add_argument("--issue25", action="store_true",
                   help="write data/issue25_added.json (to --out) instead")
    a = p.parse_args()
    os.environ.pop("DICPP_CACHE", None)
    register_configs()
    with initialize_config_dir(config_dir=str(a.conf.resolve()), version_base="1.3"):
        data = (issue23_cases(a.conf) if a.issue23 else issue25_cases(a.conf) if a.issue25
                else all_cases(a.conf))
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(data, indent=0, sort_keys=True) + "\n", encoding="utf-8")
    if a.issue23:
        print(f"{a.out}: {len(data['moved'])} hashes moved, {len(data['added'])} cases added")
    elif a.issue25:
        print(f"{a.out}: {len(data['added'])} cases added")
    else:
        print(f"{a.out}: {len(data['composed'])} composed, {len(data['schema'])} schema cases")


if __name__ == "__main__":
    main()

