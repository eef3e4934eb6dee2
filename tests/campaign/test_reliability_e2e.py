"""Real sweeps through run.py: killed with SIGKILL, run twice at once, run through submitit.

All on the ``hand`` map (tests/campaign/conftest.py), 8 jobs (fov 60, 85 x Merge 1,
Merge 2, TSP over the union, whole map) that each take under a second. Results are
deterministic (every TSP stops on counts), so a killed-and-resumed sweep, two sweeps
racing on one folder, and the submitit launcher must all give the reference sweep's
costs exactly: the reference runs every job once in this process (`run_job`), with
a cache of its own.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import time
from pathlib import Path

import joblib
import pandas as pd
import pytest

from dicpp._atomic import is_temp
from dicpp.campaign.config import EnvConfig, FovConfig, JobConfig, MergeConfig
from dicpp.campaign.job import run_job
from dicpp.campaign.store import load
from dicpp.io.mcap_log import read_tours
from dicpp.io.results import read_rows, read_waypoints
from dicpp.planning.options import Method

pytestmark = pytest.mark.slow

SWEEP = ["-m", "env=custom", "fov=60,85", "merge=1,2,tsp_union,whole_map"]
METHODS = ("merge1", "merge2", "tsp_union", "whole_map")
JOBS = {f"hand-fov{a}-{m}" for a in (60, 85) for m in METHODS}
COMPARED = ["job", "row_key", "status", "single_level", "two_level", "cost", "length"]


def sweep_args(hand_map: Path, results: Path, *extra: str) -> list[str]:
    return [*SWEEP, f"env.path={hand_map}", f"paths.results_dir={results}", *extra]


def final(results: Path) -> pd.DataFrame:
    rows = load(results / "runs" / "default", done_only=True)
    return rows[COMPARED].sort_values(["job", "row_key"]).reset_index(drop=True)


@pytest.fixture(scope="module")
def reference(hand_map, tmp_path_factory) -> pd.DataFrame:
    """The rows of every job run once, uninterrupted, in this process, with its own cache."""
    out = tmp_path_factory.mktemp("reference")
    frames = []
    for alpha in (60.0, 85.0):
        for method in METHODS:
            cfg = JobConfig(env=EnvConfig(name="hand", path=str(hand_map)),
                            fov=FovConfig(alpha_deg=alpha), merge=MergeConfig(Method(method)))
            frames.append(run_job(cfg, out / cfg.job_name, cache_dir=out / "cache").rows)
    rows = pd.concat(frames, ignore_index=True)[COMPARED]
    rows = rows.sort_values(["job", "row_key"]).reset_index(drop=True)
    assert set(rows.job) == JOBS and (rows.status == "ok").all()
    return rows


def times_planned(job_dir: Path) -> int:
    """How many runs computed this job: each logs one "planning ..." line to its run.log.

    (The workers' summary lines share one console and may interleave; run.log, which
    every run of the job appends to, says it per job.)
    """
    text = (job_dir / "run.log").read_text(encoding="utf-8")
    return sum("][dicpp.campaign.job][INFO] - " in ln and "] planning hand at " in ln
               for ln in text.splitlines())  # fmt: skip


def check_every_file_readable(runs: Path) -> set[str]:
    """Read every result file left below ``runs``; return the jobs that are done."""
    done = set()
    for job in (p for p in runs.iterdir() if p.is_dir() and not p.name.startswith(".")):
        for f in job.iterdir():
            if is_temp(f) or not f.is_file():
                continue
            if f.name == "rows.parquet":
                read_rows(f)
            elif f.name == "waypoints.parquet":
                read_waypoints(f)
            elif f.name == "log.mcap":
                read_tours(f)
            elif f.name == "done.json":
                assert json.loads(f.read_text())["status"] == "done"
                done.add(job.name)
        if job.name in done:
            for name in ("rows.parquet", "waypoints.parquet", "config.yaml", "log.mcap"):
                assert (job / name).is_file(), f"{job.name}/{name}"
    return done


def _written(runs: Path, name: str) -> int:
    return len(list(runs.glob(f"*/{name}"))) if runs.is_dir() else 0


def test_a_sweep_killed_with_sigkill_resumes_to_the_same_results(
    hand_map, tmp_path, reference, popen_run_py, run_py
):
    out = tmp_path / "out"
    runs = out / "runs" / "default"
    proc = popen_run_py(*sweep_args(hand_map, out), name="killed")
    deadline = time.monotonic() + 300
    # killed as the second job writes its results: the first is finished or finishing,
    # the second between its files, the others not started
    while _written(runs, "rows.parquet") < 2 and proc.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.005)
    os.killpg(proc.pid, signal.SIGKILL)  # the launcher and its workers, from outside
    proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL

    done = check_every_file_readable(runs)
    assert len(done) < len(JOBS), "the sweep finished before the kill; nothing was tested"
    before = {j: (runs / j / "done.json").read_bytes() for j in done}

    planned = {j: times_planned(runs / j) for j in JOBS if (runs / j / "run.log").is_file()}
    res = run_py(*sweep_args(hand_map, out))
    assert res.returncode == 0, res.stderr[-3000:]
    for j in JOBS:  # only what was missing is computed again
        assert times_planned(runs / j) == planned.get(j, 0) + (j not in done), j
    for j, data in before.items():
        assert (runs / j / "done.json").read_bytes() == data
    assert not [p for p in runs.rglob("*") if is_temp(p)]  # leftovers of the kill removed
    pd.testing.assert_frame_equal(final(out), reference)  # costs equal, digit for digit


def test_two_campaigns_at_once_compute_each_job_once(hand_map, tmp_path, reference, popen_run_py):
    out = tmp_path / "out"
    jobs = {j for j in JOBS if "fov85" in j}
    args = [*sweep_args(hand_map, out), "fov=85"]
    procs = [popen_run_py(*args, name=f"c{n}") for n in range(2)]
    for p in procs:
        p.wait(timeout=600)
    texts = [(tmp_path / f"c{n}.out").read_text() for n in range(2)]
    assert [p.returncode for p in procs] == [0, 0], texts[0][-2000:] + texts[1][-2000:]
    runs = out / "runs" / "default"
    assert {j: times_planned(runs / j) for j in jobs} == dict.fromkeys(jobs, 1)
    assert sum(t.count("skipped (up to date)") for t in texts) == len(jobs)  # by the other run
    assert check_every_file_readable(out / "runs" / "default") == jobs
    for entry in (out / "cache").rglob("output.pkl"):  # no cache entry corrupted
        value, seconds = joblib.load(entry)
        assert isinstance(seconds, float)
    expected = reference[reference.job.isin(jobs)].reset_index(drop=True)
    pd.testing.assert_frame_equal(final(out), expected)


def _modes(folder: Path) -> dict[str, int]:
    return {p.relative_to(folder).as_posix(): stat.S_IMODE(p.stat().st_mode)
            for p in folder.rglob("*") if p.is_file() and ".submitit" not in p.parts}  # fmt: skip


def test_submitit_and_joblib_give_equal_results_with_umask_permissions(hand_map, tmp_path, run_py):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    small = ["fov=85", "merge=1,2"]
    results = {}
    for launcher in ("joblib_local", "submitit_local"):
        out = tmp_path / launcher
        args = [*sweep_args(hand_map, out), *small, f"hydra/launcher={launcher}"]
        res = run_py(*args, umask=0o002, timeout=600)
        assert res.returncode == 0, res.stderr[-3000:]
        results[launcher] = final(out)
        assert set(results[launcher].job) == {"hand-fov85-merge1", "hand-fov85-merge2"}
        # every file a job writes, and the cache, get 0666 less the umask (002): 0664
        modes = _modes(out)
        assert any(k.endswith("/rows.parquet") for k in modes) and any("cache/" in k for k in modes)
        wrong = {k: oct(m) for k, m in modes.items() if m != 0o664}
        assert not wrong, wrong
    if launcher == "submitit_local":
        assert (tmp_path / launcher / "runs" / "default" / ".submitit").is_dir()
    pd.testing.assert_frame_equal(results["joblib_local"], results["submitit_local"])
    assert len(results["joblib_local"]) == 18
