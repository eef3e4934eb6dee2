"""Fixtures shared by every test folder: map folders on disk, stored tours, result rows.

* ``make_map`` (and the plain ``write_map_folder``): a map folder (h0.png, ...,
  map.yaml) written under tmp_path from an occupancy array, for the loader tests.
* ``walls_tours``: two tours through ``tests.maps.walls_env`` (a wall with a gap,
  three levels, cell_m = 1.7, one obstacle on level 1 only), the tours the io and
  campaign tests write to Parquet and MCAP files and read back.
* ``make_row``: a complete result row for a row key, what the Parquet writers and
  the result store read and write.

The maps themselves are plain builders in tests/maps.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from dicpp.io.results import WORK_COLUMNS
from dicpp.planning.tour import KIND_VIA, PointTable, tour_from_sequence
from tests.maps import walls_env


def write_map_folder(folder: Path, occ, meta: dict, *, images: dict | None = None) -> Path:
    """Write ``occ`` (K, R, C) bool as h0.png.. (8-bit grey, black = obstacle) and map.yaml.

    ``images`` maps extra file names to PIL images or uint8 arrays (e.g. zones.png),
    or to None to delete a level image that ``occ`` would have written.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for k, level in enumerate(np.asarray(occ, dtype=bool)):
        Image.fromarray(np.where(level, 0, 255).astype(np.uint8)).save(folder / f"h{k}.png")
    for name, img in (images or {}).items():
        if img is None:
            (folder / name).unlink()
            continue
        if not isinstance(img, Image.Image):
            img = Image.fromarray(np.asarray(img))
        img.save(folder / name)
    (folder / "map.yaml").write_text(yaml.safe_dump(meta, sort_keys=False), encoding="utf-8")
    return folder


@pytest.fixture
def make_map(tmp_path):
    """``make_map(occ, **meta)`` writes a map folder under tmp_path and returns its path.

    Defaults: heights 0, 2, 4, ... for the levels of ``occ``, cell_m 2, depot [0, 0].
    Pass ``images={...}`` for extra or replaced files, ``folder="name"`` to choose it.
    """
    counter = iter(range(10**6))

    def make(occ, *, images=None, folder=None, **meta):
        occ = np.asarray(occ, dtype=bool)
        base = {
            "heights_m": [2 * k for k in range(occ.shape[0])],
            "cell_m": 2,
            "depot": [0, 0],
        }
        base.update(meta)
        base = {k: v for k, v in base.items() if v is not None}
        path = tmp_path / (folder or f"map{next(counter)}")
        return write_map_folder(path, occ, base, images=images)

    return make


@pytest.fixture(scope="module")
def walls_tours():
    """``(env, {row_key: tour})``: two tours on ``walls_env``, the first with via points.

    Module-scoped: each test module gets its own.
    """
    env = walls_env(one_level_obstacle=True)  # so the levels' grids differ
    pts_a = [[1, 1, 2], [2, 1, 6], [1, 3, 7]]
    pts_b = [[2, 5, 8], [1, 0, 0]]
    table = PointTable.build(env, pts_a + pts_b)
    tour_a = tour_from_sequence(
        table, table.rows(pts_a), perception=0.75, zone="west", levels=(1, 2)
    )
    tour_b = tour_from_sequence(table, table.rows(pts_b), zone="east", levels=(1, 2))
    assert (tour_a.kinds == KIND_VIA).any()  # the wall forces a detour
    return env, {"walls|60|merge1|1|2|0": tour_a, "walls|60|merge2|2|1|0": tour_b}


def _make_row(key: str, *, ok: bool = True, job: str = "j") -> dict:
    env, alpha, method, single, two, seed = key.split("|")
    cost = 123.25 if ok else float("nan")
    return {
        "row_key": key,
        "campaign": "c",
        "job": job,
        "env": env,
        "alpha_deg": float(alpha),
        "method": method,
        "single_level": int(single),
        "two_level": int(two),
        "cost": cost,
        "cost_m": cost * 2.0,
        "length": 100.5 if ok else float("nan"),
        "flight_s": 55.0 if ok else float("nan"),
        "coverage": 1.0 if ok else float("nan"),
        "feasible": ok,
        "n_points": 31,
        "n_points_zone1": 12,
        "n_points_zone2": 19,
        "n_zones": 1 if method in ("whole_map", "lawnmower") else 2,
        "zone_levels": two if method in ("whole_map", "lawnmower") else f"{single},{two}",
        "division": "none" if method in ("whole_map", "lawnmower") else "manual",
        "sec_sensing": 0.5,
        "sec_art_gallery": 1.25,
        "sec_theta_star": 0.125,
        "sec_tsp": 3.0,
        "sec_merge": 0.0625,
        "sec_total": 4.9375,
        **{c: n + 1 for n, c in enumerate(WORK_COLUMNS)},
        "cold_stages": "sensing,tsp",
        "tsp_solver": "highs",
        "tsp_gap": 0.0,
        "tsp_optimal": True,
        "seed": int(seed),
        "config_hash": "abc123",
        "dicpp_version": "0.1.0",
        "git_rev": "7f7bcbf",
        "machine_cores": 2,
        "machine_cpu": "x86_64",
        "status": "ok" if ok else "infeasible",
        "message": "" if ok else "zone 2 cannot be covered at level 1",
    }


@pytest.fixture
def make_row():
    """``make_row(key, ok=True, job="j")``: a complete result row for ``key``
    (``env|alpha|method|single|two|seed``), infeasible with NaN costs when not ``ok``."""
    return _make_row
