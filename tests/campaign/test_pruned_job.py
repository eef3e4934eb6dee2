"""heights.prune=true through run_job: the exhaustive job's best, pruned rows, a shared cache."""

from __future__ import annotations

import json
import math

import pytest

from dicpp.campaign.config import EnvConfig, FovConfig, HeightsConfig, JobConfig, MergeConfig
from dicpp.campaign.job import run_job
from dicpp.planning.options import ALL_MERGES, Method
from dicpp.world import save
from tests.maps import hand_env


@pytest.fixture(scope="module")
def map_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("maps") / "hand"
    save(hand_env().replace(name="hand"), d)
    return d


def cfg(method, prune: bool, *, map_dir=None, name="hand", alpha=85.0) -> JobConfig:
    env = EnvConfig(name=name, path=None if map_dir is None else str(map_dir))
    return JobConfig(env=env, fov=FovConfig(alpha_deg=alpha),
                     merge=MergeConfig(method=Method(method)),
                     heights=HeightsConfig(prune=prune))  # fmt: skip


def _cells(rows):
    return {(int(s), int(t)): (st, c, m) for s, t, st, c, m in zip(
        rows.single_level, rows.two_level, rows.status, rows.cost, rows.message, strict=True)}


def _best_cell(out):
    key, cost = out.best
    row = out.rows[out.rows.row_key == key].iloc[0]
    return (int(row.single_level), int(row.two_level)), cost


@pytest.mark.parametrize("method", ["merge2", "tsp_union", "whole_map"])
def test_pruned_job_rows_and_best(map_dir, tmp_path, method):
    cache = tmp_path / "cache"
    pruned = run_job(cfg(method, True, map_dir=map_dir), tmp_path / "p", cache_dir=cache)
    full = run_job(cfg(method, False, map_dir=map_dir), tmp_path / "f", cache_dir=cache)
    assert _best_cell(pruned) == _best_cell(full)
    p, f = _cells(pruned.rows), _cells(full.rows)
    assert p.keys() == f.keys()
    n_pruned = 0
    for cell, (status, cost, message) in p.items():
        if status == "pruned":
            n_pruned += 1
            bound, best = (float(v) for v in message.split("lower bound ")[1].split(" >= best "))
            assert math.isnan(cost) and bound >= best and f[cell][1] >= best - 1e-9
        else:
            assert status == "ok" and cost == f[cell][1]  # the exhaustive job's tour
    assert n_pruned > 0 and "pruned" in pruned.table and "pruned" in pruned.summary()
    done = json.loads(pruned.paths["done"].read_text())
    assert done["counts"]["pruned"] == n_pruned and "bound" in done["stage_seconds"]
    # the saving as a work count, not a clock (a timing comparison failed under load):
    # every pruned cell is a tour the pruned job did not compute
    full_done = json.loads(full.paths["done"].read_text())
    assert done["counts"]["ok"] + n_pruned == full_done["counts"]["ok"] == len(f)


def test_pruned_and_exhaustive_jobs_share_the_cache(map_dir, tmp_path):
    cache = tmp_path / "cache"
    first = run_job(cfg("merge2", True, map_dir=map_dir), tmp_path / "p", cache_dir=cache)
    assert "theta_star" in first.cold_stages and "tsp" in first.cold_stages
    full = run_job(cfg("merge1", False, map_dir=map_dir), tmp_path / "f", cache_dir=cache)
    assert "theta_star" not in full.cold_stages and "tsp" in full.cold_stages  # table reused
    again = run_job(cfg("tsp_union", True, map_dir=map_dir), tmp_path / "u", cache_dir=cache)
    assert "tsp" not in again.cold_stages  # zone tours from the zone stage just written


@pytest.mark.slow
@pytest.mark.parametrize("method", [*ALL_MERGES, Method.whole_map])
def test_thesis_configuration_pruned_best_is_exhaustive_best(tmp_path_factory, method):
    cache = tmp_path_factory.getbasetemp() / "thesis-prune-cache"
    out = tmp_path_factory.mktemp("jobs")
    pruned = run_job(cfg(method, True, name="B"), out / "p", cache_dir=cache)
    full = run_job(cfg(method, False, name="B"), out / "f", cache_dir=cache)
    assert _best_cell(pruned) == _best_cell(full)
    assert pruned.counts()["pruned"] > 0
