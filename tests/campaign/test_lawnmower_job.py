"""The survey sweep (``merge=lawnmower``) through a job: rows, waypoints, log, missions.

The map: 4 x 8 cells, levels 0, 2, 4 m, a roof at level 2 over rows 1-2, columns 5-6.
At alpha = 70 deg the sweep rule (`dicpp.planning.lawnmower`) gives, by hand:

* h1 (z = 1, r = 2.75, spacing 3): lines at rows 1 and 3, photos at columns 1, 4, 7;
  level 1 is free and the roof above it hides nothing from below, so it sees all;
* h2 (z = 2, r = 5.49, spacing 7): one line at row 3, photos at columns 3 and 7; the
  straight leg home from (2, 3, 7) to (2, 0, 0) crosses the roof's box at x = 5,
  y = 2.43, so the level is infeasible;
* the roof is on the top level, so a clear level is added at 6 m (h3: r = 8.24,
  spacing 11): one photo at (3, 3, 5), whose rays to the ground under the roof cross it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from dicpp.campaign.config import EnvConfig, FovConfig, HeightsConfig, JobConfig, MergeConfig
from dicpp.campaign.job import run_job
from dicpp.io.results import JobStatus, read_rows, read_waypoints
from dicpp.planning.flight import FlightOptions, flight_time
from dicpp.planning.lawnmower import plan_sweep, survey_environment
from dicpp.planning.options import Method
from dicpp.world import Environment, load, save
from dicpp.world.georef import GeoOrigin


def _map(folder) -> None:
    occ = np.zeros((3, 4, 8), bool)
    occ[2, 1:3, 5:7] = True
    env = Environment(occ, [0, 2, 4], cell_m=2.0, name="roofed", geo=GeoOrigin(45.5, 9.25, 120.0))
    save(env, folder)


def _cfg(tmp_path, **kw) -> JobConfig:
    return JobConfig(env=EnvConfig(name="roofed", path=str(tmp_path / "roofed")),
                     fov=FovConfig(alpha_deg=70.0), merge=MergeConfig(Method.lawnmower),
                     **kw)  # fmt: skip


@pytest.fixture
def ran(tmp_path):
    _map(tmp_path / "roofed")
    out = run_job(_cfg(tmp_path, export=["plan"]), tmp_path / "job", cache_dir=tmp_path / "c")
    return tmp_path, out


def test_rows_one_per_level_with_the_clear_level_added(ran):
    tmp_path, out = ran
    rows = read_rows(tmp_path / "job" / "rows.parquet").sort_values("two_level")
    assert rows["single_level"].tolist() == [-1, -1, -1]
    assert rows["two_level"].tolist() == [1, 2, 3]
    assert rows["status"].tolist() == ["ok", "infeasible", "ok"]
    assert set(rows["method"]) == {"lawnmower"}
    assert rows["n_points"].tolist() == [6, -1, 1]
    msg = rows["message"].iloc[1]
    assert "the sweep at 4 m hits an obstacle on the leg from the last photo back above the " \
           "depot, from voxel (2, 3, 7) to (2, 0, 0)" in msg  # fmt: skip
    assert np.isnan(rows["coverage"].iloc[1]) and np.isnan(rows["cost"].iloc[1])
    assert rows["coverage"].iloc[0] == 1.0
    # the clear level sees less: the ground under the roof is hidden from above
    env = survey_environment(load(tmp_path / "roofed"))
    plan = plan_sweep(env, 3, 70.0)
    assert plan.tour.points.tolist() == [[3, 3, 5]]
    assert not plan.seen[1:3, 5:7].any()
    assert rows["coverage"].iloc[2] == pytest.approx(plan.seen.sum() / 32, abs=1e-15)
    assert rows["coverage"].iloc[2] <= 28 / 32
    assert rows["cost"].iloc[2] == pytest.approx(plan.tour.cost, abs=1e-9)
    assert "survey grid" in out.table and "h3" in out.table and "h1,3" not in out.table
    assert "best" in out.summary() and "survey grid h3" in out.summary()


def test_waypoints_fly_the_stored_length_and_time(ran):
    tmp_path, out = ran
    rows = read_rows(tmp_path / "job" / "rows.parquet")
    wp = read_waypoints(tmp_path / "job" / "waypoints.parquet")
    ok = rows[rows["status"] == "ok"]
    assert set(wp["row_key"]) == set(ok["row_key"])
    for r in ok.itertuples():
        w = wp[wp["row_key"] == r.row_key].sort_values("seq")
        xyz = w[["x_m", "y_m", "z_m"]].to_numpy()
        assert np.linalg.norm(np.diff(xyz, axis=0), axis=1).sum() == pytest.approx(
            r.length * 2.0, abs=1e-9
        )
        # the waypoints are the flown path itself: climb, photos, descent, no extra legs
        ft = flight_time(xyz, (w["kind"] == "cover").to_numpy(), FlightOptions())
        assert r.flight_s == pytest.approx(ft.seconds, abs=1e-9)
        assert ft.n_photos == r.n_points
    top = wp[wp["row_key"].str.endswith("|3|0")]
    assert top["z_m"].max() == 6.0  # the added clear level


def test_the_best_sweep_is_exported_and_a_rerun_is_skipped(ran):
    tmp_path, out = ran
    plan = json.loads((tmp_path / "job" / "mission.plan").read_text())
    best_key, _ = out.best
    assert best_key.endswith("|3|0") and plan["dicpp"]["row_key"] == best_key
    captures = [i for i in plan["mission"]["items"] if i.get("command") == 2000]
    assert len(captures) == 1
    again = run_job(_cfg(tmp_path, export=["plan"]), tmp_path / "job", cache_dir=tmp_path / "c")
    assert again.status == JobStatus.skipped and "survey grid" in again.table


def test_heights_two_selects_one_sweep_level(tmp_path):
    _map(tmp_path / "roofed")
    out = run_job(_cfg(tmp_path, heights=HeightsConfig(two=1)), tmp_path / "job",
                  cache_dir=tmp_path / "c")  # fmt: skip
    assert out.rows["two_level"].tolist() == [1] and out.rows["status"].tolist() == ["ok"]


def test_the_added_clear_level_can_be_selected(tmp_path):
    # the map has levels h1, h2; the sweep's map adds h3 above the roof, and only h3 sees it
    _map(tmp_path / "roofed")
    out = run_job(_cfg(tmp_path, heights=HeightsConfig(two=3)), tmp_path / "job",
                  cache_dir=tmp_path / "c")
    assert out.rows["two_level"].tolist() == [3] and out.rows["status"].tolist() == ["ok"]


def test_pruning_a_sweep_is_refused_and_nothing_written(tmp_path):
    from dicpp.errors import ConfigError

    _map(tmp_path / "roofed")
    with pytest.raises(ConfigError, match=r"^heights.prune: not with merge=lawnmower"):
        run_job(_cfg(tmp_path, heights=HeightsConfig(prune=True)), tmp_path / "job",
                cache_dir=tmp_path / "c")
    assert not (tmp_path / "job").exists()
