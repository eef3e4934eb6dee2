"""The campus map (studies/maps/campus): a drawn floor plan, divided automatically."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from dicpp.campaign.config import EnvConfig, FovConfig, JobConfig, MergeConfig
from dicpp.campaign.job import run_job
from dicpp.campaign.planned import DIVISION_FILES
from dicpp.planning.options import Method
from dicpp.planning.tour import validate
from dicpp.world import load
from dicpp.world.division_candidates import check_candidate, column_types
from dicpp.world.mapfolder import zones_auto

ROOT = Path(__file__).resolve().parents[2]
CAMPUS = ROOT / "studies" / "maps" / "campus"


def _plan_module():
    spec = importlib.util.spec_from_file_location("make_campus", CAMPUS.parent / "make_campus.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_campus_loads_as_its_floor_plan_draws_it(tmp_path):
    env = load(CAMPUS)
    assert zones_auto(CAMPUS) and env.division is None
    assert env.shape == (20, 32) and list(env.heights_m) == [0, 3, 6, 9] and env.depot == (0, 0)
    plan = _plan_module()
    occ, depot = plan.occupancy()
    assert np.array_equal(env.occ, occ) and tuple(depot) == env.depot
    # the roofed columns are exactly the walkway (^) and the bicycle shelter (c)
    rows = plan.PLAN.strip("\n").splitlines()
    roofed = np.array([[ch in "^c" for ch in line] for line in rows])
    assert np.array_equal(column_types(env.occ) == 2, roofed)
    plan.write(tmp_path / "again")  # the committed images are the script's
    for k in range(env.n_levels):
        again, committed = (np.asarray(Image.open(d / f"h{k}.png")) for d in (tmp_path / "again",
                                                                                  CAMPUS))
        assert np.array_equal(again, committed), k
    assert (tmp_path / "again" / "map.yaml").read_text() == (CAMPUS / "map.yaml").read_text()


@pytest.mark.parametrize("method", ["merge2", "tsp_union"])
def test_campus_divided_automatically_end_to_end(tmp_path, method):
    cfg = JobConfig(env=EnvConfig(name="campus", path=str(CAMPUS)), fov=FovConfig(alpha_deg=85.0),
                    merge=MergeConfig(method=Method(method)))  # fmt: skip
    out = run_job(cfg, tmp_path / "job", cache_dir=tmp_path / "cache")
    found = load(out.out_dir / DIVISION_FILES["map"])
    # the loader's own checks accept the division found, and it is the rows' division
    check_candidate(load(CAMPUS), found.division)
    assert set(out.rows.n_zones) == {len(found.division)} and len(found.division) >= 2
    assert set(out.rows.status) == {"ok"} and len(out.tours) == len(out.rows)
    for tour in out.tours.values():
        validate(found, tour, np.ones(found.shape, bool), alpha_deg=85.0)
    assert out.best[1] == pytest.approx(float(out.rows.cost.min()))
