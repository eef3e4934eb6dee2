"""One real sweep: ``python run.py -m campaign=smoke`` on Hydra's default launcher."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from dicpp.campaign.store import load

ROOT = Path(__file__).resolve().parents[2]
JOBS = {"A-fov85-merge1-s1-t1", "A-fov85-merge2-s1-t1"}
#: What every job folder holds when the job is done (docs/campaigns.md, "What a job writes").
JOB_FILES = ("rows.parquet", "waypoints.parquet", "config.yaml", "log.mcap", "done.json",
             "run.log", ".hydra/config.yaml", ".hydra/overrides.yaml")  # fmt: skip


@pytest.mark.slow
def test_smoke_campaign_writes_every_job_under_paths_results_dir(tmp_path):
    out = tmp_path / "out"
    env = {k: v for k, v in os.environ.items() if k != "DICPP_CACHE"}  # the cache under out/
    cmd = [sys.executable, str(ROOT / "run.py"), "-m", "campaign=smoke",
           f"paths.results_dir={out}"]  # fmt: skip
    # from another folder: nothing may depend on running in the repository
    res = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "Joblib.Parallel(n_jobs=2," in res.stdout + res.stderr

    sweep = out / "runs" / "smoke"
    summary = [ln for ln in res.stdout.splitlines() if ln.startswith("A-fov85-merge")]
    assert {ln.split(":")[0] for ln in summary} == JOBS and len(summary) == 2
    assert (sweep / "multirun.yaml").is_file()
    for j in JOBS:
        for name in JOB_FILES:
            assert (sweep / j / name).is_file(), f"{j}/{name}"
        log = (sweep / j / "run.log").read_text(encoding="utf-8")
        assert any("][dicpp." in ln and f"][INFO] - [{j}] " in ln for ln in log.splitlines()), log
    assert any((out / "cache").iterdir())
    assert not (tmp_path / "results").exists()  # nothing under the working directory's results/

    rows = load(sweep)
    assert len(rows) == 2 and set(rows.job) == JOBS
    assert set(rows.campaign) == {"smoke"} and set(rows.env) == {"A"}
    assert set(rows.method) == {"merge1", "merge2"} and set(rows.status) == {"ok"}
    assert set(zip(rows.single_level, rows.two_level, strict=True)) == {(1, 1)}
    assert (rows.alpha_deg == 85.0).all() and (rows.cost > 0).all()
