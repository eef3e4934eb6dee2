"""studies/cell_size.py: the cell size sets every footprint radius in cells, as by hand.

Level k sits at z = h_k / cell_m cells and sees a ground disc of radius z tan(alpha)
cells; the study changes ``cell_m`` only (grid and heights in metres kept).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dicpp.geometry.sensing import coverage, ground_radius
from dicpp.world import Environment
from studies import cell_size


@pytest.mark.parametrize("cell, radius", [(1.0, 17.3205), (2.0, 8.6603), (3.0, 5.7735)])
def test_the_top_level_radius_of_a_thesis_map_at_60_deg(cell, radius):
    env = cell_size.scaled("A", cell)
    base = cell_size.scaled("A", 2.0)
    assert env.cell_m == cell and np.array_equal(env.occ, base.occ)
    assert env.heights_m.tolist() == base.heights_m.tolist()  # metres kept
    # 10 m / cell m * tan 60 deg = 17.32 / cell cells
    assert ground_radius(env, env.n_levels - 1, 60.0) == pytest.approx(radius, abs=5e-5)


@pytest.mark.parametrize("cell, seen", [(1.0, 13), (2.0, 5), (4.0, 1)])
def test_the_cells_one_photo_sees_follow_the_cell_size(cell, seen):
    # one flight level at 2 m, 45 deg: r = 2 / cell cells; the cells of an open field
    # within r of the centre cell: radius 2 -> 13 (the 5 x 5 square less its 12 far
    # cells), radius 1 -> 5 (a plus), radius 0.5 -> 1
    env = Environment(np.zeros((2, 7, 7), bool), [0, 2], cell_m=cell)
    cov = coverage(env, 1, 45.0)
    assert cov.radius == pytest.approx(2.0 / cell)
    centre = cov.viewpoint_index(env.shape)[3, 3]
    assert cov.matrix[centre].nnz == seen


def test_finding_5_of_the_stored_runs_is_the_reports_rule():
    def run(fov, single, two):
        return {"env": "A", "fov": fov, "cell_m": 2.0, "levels": 5, "seconds": 1.0,
                "merge2": {"cost": 1.0, "single_level": single, "two_level": two,
                           "n_points": 3}}  # fmt: skip

    # L = 5: high is above 3. 60 deg at (5, 4) is high (holds), 85 deg at (5, 5) is not
    # low or middle (fails); 85 deg at (3, 1) is (holds)
    f = cell_size.finding5([run(60.0, 5, 4), run(85.0, 5, 5)], 2.0)
    assert f.number == 5 and f.verdict == "partly (1 of 2)"
    assert cell_size.finding5([run(60.0, 5, 4), run(85.0, 3, 1)], 2.0).verdict == "holds"
    assert cell_size.finding5([run(60.0, 5, 4)], 1.0) is None  # no run of that size
    assert math.isclose(cell_size.SIZES[1], 2.0)


def test_the_page_says_which_cell_size_reproduces_the_85_deg_finding():
    def run(cell, fov, single, two):
        return {"env": "A", "fov": fov, "cell_m": cell, "levels": 5, "seconds": 1.0,
                "radius_top": 1.0, "merge2": {"cost": 10.0, "cost_m": 10.0 * cell,
                                              "single_level": single, "two_level": two,
                                              "n_points": 3}}  # fmt: skip

    runs = [run(1.0, 60.0, 5, 5), run(1.0, 85.0, 2, 3), run(3.0, 60.0, 5, 5),
            run(3.0, 85.0, 5, 4)]  # fmt: skip
    page = cell_size.render({"machine": "m", "load": "0", "runs": runs})
    assert "holds with a cell of 1 m; on 1 of 1 maps at 1 m, 0 of 1 maps at 3 m." in page
    assert "| 3 m | A | 85° | 1.0 | — | — | Single h5 × h1,4 | 30.0 | 1.0 |" in page
