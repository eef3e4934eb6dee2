"""The report tests' fixture: a results folder made by the real pipeline, and its report."""

from __future__ import annotations

import pytest

from dicpp.campaign.config import (
    CampaignConfig,
    EnvConfig,
    FovConfig,
    JobConfig,
    MergeConfig,
)
from dicpp.planning.options import Method
from dicpp.report import write_report
from dicpp.world import save
from tests.maps import tiny_env
from tests.report.report_helpers import ALPHAS, DPI, METHODS, TOUR_DPI


# Session scope: the pipeline runs once per test process, whichever test files need it.
@pytest.fixture(scope="session")
def stored(tmp_path_factory):
    """A results folder made by the real pipeline, and its report."""
    root = tmp_path_factory.mktemp("report")
    env = tiny_env()
    save(env, root / "maps" / "tiny")
    res = root / "results"
    for a in ALPHAS:
        for m in METHODS:
            cfg = JobConfig(env=EnvConfig(name="tiny", path=str(root / "maps" / "tiny")),
                            fov=FovConfig(alpha_deg=a), merge=MergeConfig(Method(m)),
                            campaign=CampaignConfig("test"))
            from dicpp.campaign.job import run_job

            run_job(cfg, res / "runs" / "test" / cfg.job_name, cache_dir=root / "cache")
    rep = write_report(res, root / "out", dpi=DPI, tour_dpi=TOUR_DPI)
    return {"root": root, "results": res, "out": root / "out", "report": rep, "env": env}
