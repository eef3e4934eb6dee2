"""Fixtures of the io tests: two tours through a wall on three levels, and result rows.

`case` is module-scoped (each test module gets its own); tests/io/test_waypoints.py
defines its own one-tour `case`, which takes precedence there.
"""

from __future__ import annotations

import numpy as np
import pytest

from dicpp.planning.tour import KIND_VIA, PointTable, tour_from_sequence
from dicpp.world import Environment


@pytest.fixture(scope="module")
def case():
    """A wall with a gap (so tours have via points), three levels, cell_m = 1.7, two tours."""
    occ = np.zeros((3, 7, 9), bool)
    occ[:, :5, 4] = True
    occ[1, 6, 0] = True  # an obstacle on one level only, so the levels' grids differ
    env = Environment(occ, [0, 2.5, 4.1], cell_m=1.7, depot=(0, 1), name="walls")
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
        "feasible": ok,
        "n_points": 31,
        "n_points_zone1": 12,
        "n_points_zone2": 19,
        "sec_sensing": 0.5,
        "sec_art_gallery": 1.25,
        "sec_theta_star": 0.125,
        "sec_tsp": 3.0,
        "sec_merge": 0.0625,
        "sec_total": 4.9375,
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
