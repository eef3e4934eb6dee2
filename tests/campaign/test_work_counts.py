"""Work counts in the rows and done.json: the same cold or cached, for any workers or load.

The ``work_*`` columns (`dicpp.planning.options.WORK_KEYS`) and ``done.json``'s
``stage_work`` are integers meant to be identical on any machine: these tests run the
same jobs with a cold and a warm stage cache, sequentially and in two joblib workers,
alone and beside busy-loop processes, and compare every count. The sensing count is
checked against `ray_counts` computed from freshly computed coverage sets.
"""

from __future__ import annotations

import json
import multiprocessing as mp
from pathlib import Path

import pandas as pd
import pytest
from joblib import Parallel, delayed

from dicpp.campaign.config import EnvConfig, FovConfig, HeightsConfig, JobConfig, MergeConfig
from dicpp.campaign.job import run_job
from dicpp.geometry.sensing import coverage, ray_counts
from dicpp.io.results import WORK_COLUMNS
from dicpp.planning.options import Method
from dicpp.report.evidence import compare, jobs_of
from dicpp.report.findings import check_findings
from dicpp.report.stored import job_times, read_stored
from dicpp.report.tables import summary_frame
from dicpp.world import save
from tests.campaign.test_job import cfg_for, small_env


def _work(out) -> tuple[pd.DataFrame, dict]:
    rows = out.rows.sort_values("row_key").reset_index(drop=True)
    done = json.loads(out.paths["done"].read_text())
    return rows[["row_key", *WORK_COLUMNS]], done["stage_work"]


@pytest.fixture(scope="module")
def map_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("maps") / "small"
    save(small_env(), d)
    return d


def test_counts_are_filled_and_a_cached_stage_restores_them(map_dir, tmp_path):
    cache = tmp_path / "cache"
    cold = run_job(cfg_for(map_dir, "merge2"), tmp_path / "m2", cache_dir=cache)
    warm = run_job(cfg_for(map_dir, "merge2"), tmp_path / "m2", cache_dir=cache, force=True)
    assert warm.cold_stages == ("merge",)  # every other stage came from the cache
    other = run_job(cfg_for(map_dir, "merge2"), tmp_path / "again", cache_dir=tmp_path / "c2")
    rows, stage_work = _work(cold)
    assert all(rows[c].dtype == pd.Int64Dtype() and rows[c].notna().all() for c in WORK_COLUMNS)
    for out in (warm, other):
        r, s = _work(out)
        pd.testing.assert_frame_equal(r, rows)
        assert s == stage_work
    assert cold.stage_work == stage_work and run_job(
        cfg_for(map_dir, "merge2"), tmp_path / "m2", cache_dir=cache).stage_work == stage_work
    # every row shares the configuration's one table, counted once per row and per job
    assert set(rows.work_theta_star_expansions) == {stage_work["theta_star"]["expansions"]}
    assert (rows.work_merge_evaluations > 0).all() and (rows.work_sensing_rays > 0).all()
    # sensing: every level's rays, counted again from freshly computed coverage sets
    env = small_env()
    rays = {k: int(ray_counts(env, coverage(env, k, 85.0)).sum()) for k in (1, 2, 3)}
    assert stage_work["sensing"]["rays"] == sum(rays.values())
    # the two zones' shares of a level add up to it: the (1, 1) cell uses level 1 alone
    assert int(rows.set_index("row_key").loc["small|85|merge2|1|1|0", "work_sensing_rays"]) \
        == rays[1]  # fmt: skip


def _burn(stop) -> None:
    while not stop.is_set():
        pass


def _a85(method: str) -> JobConfig:
    return JobConfig(env=EnvConfig(name="A"), fov=FovConfig(alpha_deg=85.0),
                     merge=MergeConfig(method=Method(method)),
                     heights=HeightsConfig(single=1, two=1))  # fmt: skip


def _jobs(base: Path, n_jobs: int) -> list[tuple[pd.DataFrame, dict]]:
    """A, 85 deg, h1 x h1: Merge 1, Merge 2 and the whole map, on a cold cache.

    Each job's folder is ``base/<campaign>/<job name>``, as a campaign stores it, so that
    the report's reader finds it (`read_stored`).
    """
    run = delayed(run_job)
    cfgs = [_a85(m) for m in ("merge1", "merge2", "whole_map")]
    outs = Parallel(n_jobs=n_jobs)(
        run(c, base / c.campaign.name / c.job_name, cache_dir=base / "cache") for c in cfgs
    )
    return [_work(o) for o in outs]


def _work_findings(base: Path) -> tuple:
    """What the evidence page and finding 3 conclude from the work counts of ``base``."""
    stored = read_stored(base)
    jobs = {j.method: j for j in jobs_of(stored)}
    c = compare([(jobs["merge2"], jobs["whole_map"])], "A", 85.0)
    assert c is not None and c.time_axis == "work"  # judged on the counts, not the clock
    summary = summary_frame(stored.rows)
    f3 = check_findings(summary.assign(**job_times(summary, stored)), levels=5)[2]
    assert f3.evidence and all(t.endswith("judged on work counts") for t in f3.evidence)
    return c.cost, c.work, c.time_interval, c.verdict, f3.verdict, f3.evidence


@pytest.mark.slow
def test_work_counts_are_the_same_alone_and_beside_cpu_load(tmp_path):
    # The acceptance test of issue 25: every finding computed from work counts is the same
    # on an idle machine and beside CPU load; here with one worker, then two.
    quiet = _jobs(tmp_path / "quiet", n_jobs=1)
    stop = mp.Event()
    burners = [mp.Process(target=_burn, args=(stop,), daemon=True) for _ in range(2)]
    for p in burners:
        p.start()
    try:
        loaded = _jobs(tmp_path / "loaded", n_jobs=2)
    finally:
        stop.set()
        for p in burners:
            p.join(timeout=10)
    for (rows_q, work_q), (rows_l, work_l) in zip(quiet, loaded, strict=True):
        assert rows_q[list(WORK_COLUMNS)].notna().all().all()
        pd.testing.assert_frame_equal(rows_q, rows_l)
        assert work_q == work_l
    assert quiet[0][1]["theta_star"]["expansions"] > 0 and quiet[1][1]["merge"]["evaluations"] > 0
    # the findings the report computes from the counts: the evidence page's verdict and
    # its intervals, and finding 3 (whose text quotes the seconds: compared without them)
    fq, fl = _work_findings(tmp_path / "quiet"), _work_findings(tmp_path / "loaded")
    assert fq[:5] == fl[:5]
    assert [t[0] for t in fq[5]] == [t[0] for t in fl[5]]  # each comparison's mark
