"""The survey grid completed to full coverage (``merge=survey_hybrid``) through a job.

The map: 4 x 8 cells, levels 0, 2, 4, 6 m, a roof at level 2 over rows 1-2, columns
5-6 (the map of tests/campaign/test_lawnmower_job.py with its clear level as one of its
own). At alpha = 70 deg the sweep rule gives, by hand (`dicpp.planning.lawnmower`):

* h1 (z = 1, r = 2.75, spacing 3): lines at rows 1 and 3, photos at columns 1, 4, 7
  (6 photos); rays from z = 1 pass under the roof's slab (from z = 1.5): it sees all,
  so no Art Gallery point is added;
* h2 (z = 2, r = 5.49, spacing 7): one line at row 3, photos at columns 3 and 7 (2
  photos), beside the roof at its own level: the rays under it leave row 3 at z <= 1.5,
  so it sees all too;
* h3 (z = 3, r = 8.24, spacing 11): one photo at (3, 3, 5), whose rays to the ground
  under the roof cross it: the Art Gallery covers those cells.

The job flies the map's own levels (no level is added, unlike ``merge=lawnmower``),
and every row sees the whole ground (validated, coverage 1).
"""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.campaign.config import EnvConfig, FovConfig, HeightsConfig, JobConfig, MergeConfig
from dicpp.campaign.job import run_job
from dicpp.errors import ConfigError
from dicpp.io.results import WORK_COLUMNS, read_rows
from dicpp.planning.options import Method
from dicpp.planning.tour import validate
from dicpp.world import Environment, load, save


def _cfg(tmp_path, **kw) -> JobConfig:
    occ = np.zeros((3, 4, 8), bool)
    occ[2, 1:3, 5:7] = True
    occ = np.concatenate([occ, np.zeros((1, 4, 8), bool)])
    save(Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="roofed"), tmp_path / "roofed")
    return JobConfig(env=EnvConfig(name="roofed", path=str(tmp_path / "roofed")),
                     fov=FovConfig(alpha_deg=70.0), merge=MergeConfig(Method.survey_hybrid),
                     **kw)  # fmt: skip


def test_one_full_coverage_row_per_level_of_the_map(tmp_path):
    cfg = _cfg(tmp_path)
    assert cfg.job_name == "roofed-fov70-survey_hybrid"
    out = run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "c")
    rows = read_rows(tmp_path / "job" / "rows.parquet").sort_values("two_level")
    assert rows["two_level"].tolist() == [1, 2, 3]  # the map's levels, none added
    assert rows["single_level"].tolist() == [-1, -1, -1]
    assert rows["status"].tolist() == ["ok", "ok", "ok"]
    assert set(rows["method"]) == {"survey_hybrid"}
    assert rows["coverage"].tolist() == [1.0, 1.0, 1.0]
    assert rows["n_points_zone1"].tolist() == [6, 2, 1]  # the survey photos, by hand
    assert rows["n_points_zone2"].tolist()[:2] == [0, 0] and rows["n_points_zone2"].iloc[2] > 0
    assert (rows["n_points"] == rows["n_points_zone1"] + rows["n_points_zone2"]).all()
    assert rows["n_zones"].tolist() == [1, 1, 1] and set(rows["division"]) == {"none"}
    assert "merge" in rows["cold_stages"].iloc[0]
    # its stages are not all counted: no partial work counts (a level the survey sees
    # whole had rays 0 and Theta* 0 beside its merge's evaluations)
    assert rows[list(WORK_COLUMNS)].isna().all().all()
    # the stored tours see every cell: recounted by the validator from the map on disk
    env = load(tmp_path / "roofed")
    for key in rows["row_key"]:
        validate(env, out.tours[key], env.free_ground, alpha_deg=70.0)
    assert "survey + AGP" in out.table
    assert "best" in out.summary() and "survey + AGP h" in out.summary()


def test_no_pruning_for_a_survey(tmp_path):
    with pytest.raises(ConfigError, match=r"^heights.prune: not with merge=survey_hybrid"):
        run_job(_cfg(tmp_path, heights=HeightsConfig(prune=True)), tmp_path / "job",
                cache_dir=tmp_path / "c")  # fmt: skip
