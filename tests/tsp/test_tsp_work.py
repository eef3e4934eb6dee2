"""The TSP's work counts: ILS kicks, LP iterations, B&B nodes; repeatable, 0 where none ran."""

from __future__ import annotations

import re

import numpy as np
import pytest

from dicpp._solvers.highs import available as highs_available
from dicpp.tsp import TspSettings, solve_tsp


def _points(n: int, seed: int) -> np.ndarray:
    p = np.random.default_rng(seed).random((n, 2)) * 100
    return np.linalg.norm(p[:, None] - p[None], axis=-1)


def test_small_tours_do_no_search():
    for n in (3, 6):
        assert solve_tsp(_points(n, 1)).work == {"moves": 0, "lp_iterations": 0, "mip_nodes": 0}


def test_heuristic_moves_are_its_kicks_and_repeat():
    D = _points(40, 2)
    s = TspSettings(iterations=120)
    a = solve_tsp(D, method="heuristic", settings=s)
    b = solve_tsp(D, method="heuristic", settings=s)
    kicks = re.search(r"(\d+) kicks", a.status)
    assert kicks and a.work["moves"] == int(kicks.group(1)) <= 120
    assert a.work["lp_iterations"] == a.work["mip_nodes"] == 0
    assert a.work == b.work


@pytest.mark.skipif(not highs_available(), reason="highspy not importable")
def test_highs_counts_its_simplex_iterations_and_nodes():
    s = TspSettings(iterations=40)
    a, b = (solve_tsp(_points(30, 3), method="highs", settings=s) for _ in range(2))
    assert a.status.startswith("highs: optimal") and "MIP rounds" in a.status
    assert a.work == b.work
    assert a.work["moves"] == 40 and a.work["lp_iterations"] > 0 and a.work["mip_nodes"] >= 1
    # the bound meets the heuristic tour: no model is solved
    c = solve_tsp(_points(30, 5), method="highs", settings=s)
    assert "Held-Karp bound meets" in c.status
    assert c.work["lp_iterations"] == c.work["mip_nodes"] == 0 < c.work["moves"]
