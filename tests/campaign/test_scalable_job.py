"""A campaign job under the scalable regime (`dicpp.campaign.planned`, ``regime=``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dicpp.campaign.config import (
    EnvConfig,
    FovConfig,
    HeightsConfig,
    JobConfig,
    MergeConfig,
    ScalableConfig,
)
from dicpp.campaign.job import check_job, run_job
from dicpp.campaign.planned import ZONES_FILE
from dicpp.errors import ConfigError
from dicpp.io.results import read_rows, read_waypoints
from dicpp.planning.options import Method, Regime
from dicpp.planning.tour import validate
from dicpp.world import Environment, save


@pytest.fixture
def field(tmp_path):
    """A 3 x 12 x 16 field with a shed (roof at level 2 over free ground) and no division."""
    occ = np.zeros((3, 12, 16), bool)
    occ[2, 3:6, 9:13] = True  # the roof
    occ[:, 8, 2] = True  # a post
    env = Environment(occ, [0, 2, 4], cell_m=2.0, name="field")
    save(env, tmp_path / "field")
    return env, tmp_path / "field"


def _cfg(path, **kw) -> JobConfig:
    kw.setdefault("merge", MergeConfig(Method.merge2))
    return JobConfig(env=EnvConfig(name="field", path=str(path)), fov=FovConfig(70.0), **kw)


def test_a_scalable_job_writes_one_validated_row_and_its_zones(field, tmp_path):
    env, path = field
    cfg = _cfg(path, regime="scalable", scalable=ScalableConfig(zone_cells=48, n_jobs=1))
    out = run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    rows = read_rows(out.paths["rows"])
    assert len(rows) == 1 and rows["status"].iloc[0] == "ok"
    row = rows.iloc[0]
    record = json.loads((out.out_dir / ZONES_FILE).read_text())
    zones = record["zones"]
    assert row["division"] == "scalable" and int(row["n_zones"]) == len(zones) > 1
    assert row["zone_levels"] == ",".join(str(z["level"]) for z in zones)
    # the zones' boxes respect the bound and their cells add up to the free ground
    assert all((z["bbox"][1] - z["bbox"][0]) * (z["bbox"][3] - z["bbox"][2]) <= 48
               for z in zones)  # fmt: skip
    assert record["regime"] == "scalable" and "asked for" in record["reason"]
    # the stored tour is whole-map valid, recomputed here from the waypoints' tour
    tour = out.tours[row["row_key"]]
    validate(env, tour, env.free_ground, alpha_deg=70.0)
    assert float(row["cost"]) == pytest.approx(tour.cost)
    wp = read_waypoints(out.paths["waypoints"])
    assert len(wp) == len(tour.polyline)
    # resume: the same configuration is up to date
    assert str(run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache").status) == "skipped"


def test_auto_keeps_a_small_map_faithful(field, tmp_path):
    _, path = field
    job = check_job(_cfg(path, merge=MergeConfig(Method.whole_map)), tmp_path / "j")
    assert job.regime.regime is Regime.faithful and "fits" in job.regime.reason
    # a merge on the undivided map needs the scalable regime (or a division)
    with pytest.raises(ConfigError, match="needs a map divided into two zones"):
        check_job(_cfg(path), tmp_path / "k")
    assert check_job(_cfg(path, regime="scalable"), tmp_path / "k").scalable


def test_the_scalable_regime_refuses_pruning(field, tmp_path):
    _, path = field
    with pytest.raises(ConfigError, match="heights.prune"):
        check_job(_cfg(path, regime="scalable", heights=HeightsConfig(prune=True)), tmp_path)


def test_zones_on_a_dask_scheduler_give_the_same_plan(field, tmp_path):
    distributed = pytest.importorskip("distributed", reason="the cluster extra is not installed")
    _, path = field
    here = run_job(_cfg(path, regime="scalable", scalable=ScalableConfig(zone_cells=48, n_jobs=1)),
                   tmp_path / "here", cache_dir=tmp_path / "c")  # fmt: skip
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:  # fmt: skip
        at = cluster.scheduler_address
        cfg = _cfg(path, regime="scalable",
                   scalable=ScalableConfig(zone_cells=48, n_jobs=2, scheduler=at))
        there = run_job(cfg, tmp_path / "there", cache_dir=tmp_path / "c")
    a, b = read_rows(here.paths["rows"]), read_rows(there.paths["rows"])
    assert a["cost"].tolist() == b["cost"].tolist()
    assert a["zone_levels"].tolist() == b["zone_levels"].tolist()


def test_an_unreachable_scheduler_is_one_config_error(field, tmp_path):
    pytest.importorskip("distributed", reason="the cluster extra is not installed")
    _, path = field
    cfg = _cfg(path, regime="scalable",
               scalable=ScalableConfig(zone_cells=48, scheduler="tcp://127.0.0.1:9"))
    with pytest.raises(ConfigError, match="scalable.scheduler: cannot connect"):
        run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "c")
    assert not (tmp_path / "job" / "done.json").exists()
