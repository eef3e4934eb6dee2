"""The rows' key suffix is the job name without its head and its selecting parts.

Checked against the job names the code at 1f92ce5 recorded for 238 configurations
(tests/campaign/data/job_names_hashes.json): dropping ``{env}-fov{alpha}-{method}``,
``-s<n>``, ``-t<n>`` and ``-seed<n>`` from a recorded name leaves the suffix.
"""

import json
import re
from pathlib import Path

from dicpp.campaign.config import HeightsConfig, JobConfig, computing_suffix
from dicpp.campaign.folder import _build

DATA = Path(__file__).parent / "data" / "job_names_hashes.json"


def _by_hand(name: str, head: str) -> str:
    rest = name[len(head):]
    rest = re.sub(r"-(s|t|seed)\d+(?=-|$)", "", rest)
    return rest.lstrip("-")


def test_the_suffix_of_every_recorded_configuration():
    composed = json.loads(DATA.read_text())["composed"]
    for _, rec in composed:
        # issue 23: a recorded configuration at the old default TSP method (auto) is today's
        # at the new default (local), under the same name
        if rec["config"]["tsp"]["method"] == "auto":
            rec["config"]["tsp"]["method"] = "local"
        cfg = _build(JobConfig, rec["config"], "fixture")
        head = f"{cfg.env.name}-fov{float(cfg.fov.alpha_deg):g}-{cfg.merge.method.value}"
        assert rec["hydra_job_name"].startswith(head)
        assert computing_suffix(cfg) == _by_hand(rec["hydra_job_name"], head), rec


def test_selecting_pairs_or_a_seed_leaves_the_suffix_alone():
    base = JobConfig(heights=HeightsConfig(K=2), perception=0.5)
    picked = JobConfig(heights=HeightsConfig(K=2, single=3, two=4), perception=0.5, seed=7)
    assert computing_suffix(base) == computing_suffix(picked) == "K2-P0.5"


def test_a_record_of_the_old_default_reads_as_the_certificate():
    # records written before issue 23 call tsp=certified "auto" (stored_config reads them)
    cfg = _build(JobConfig, {"env": {"name": "A"}, "tsp": {"method": "auto"}}, "done.json")
    assert cfg.tsp.method == "certified" and cfg.job_name == "A-fov60-merge2-tsp_certified"


def test_a_list_where_an_enum_belongs_is_a_results_file_error():
    import pytest

    from dicpp.errors import ResultsFileError

    with pytest.raises(ResultsFileError, match=r"done.json.tsp.method: \['auto'\] is not"):
        _build(JobConfig, {"env": {"name": "A"}, "tsp": {"method": ["auto"]}}, "done.json")
