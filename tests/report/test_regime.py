"""The regime page: the moved cells and best costs, checked against hand-made rows."""

from __future__ import annotations

import pandas as pd

from dicpp.report.comparison import _where_seconds_go
from dicpp.report.regime import moved_cells, regime_markdown


def _rows(costs: dict, gaps: dict | None = None) -> pd.DataFrame:
    """Prepared rows of A 60 deg, Merge 2, SingleHeight 1 x TwoHeights 1..3."""
    gaps = gaps or {}
    return pd.DataFrame([
        {"env": "A", "alpha_deg": 60.0, "method": "merge2", "single_level": 1, "two_level": t,
         "cost": c, "tsp_gap": gaps.get(t, 0.0), "ok": True}
        for t, c in costs.items()])


def test_only_the_cells_whose_cost_differs_are_listed():
    local = _rows({1: 10.0, 2: 12.0, 3: 9.0}, {2: 0.004})
    certified = _rows({1: 10.0 + 1e-12, 2: 11.5, 3: 9.0})  # 1e-12: the same tour, summed anew
    moved = moved_cells(local, certified)
    assert [(int(r.two_level), r.cost_local, r.cost_certified, r.tsp_gap_local)
            for r in moved.itertuples()] == [(2, 12.0, 11.5, 0.004)]


def test_a_cell_one_campaign_lacks_is_not_a_move():
    assert moved_cells(_rows({1: 10.0, 2: 12.0}), _rows({1: 10.0})).empty


def test_the_page_counts_best_costs_and_lists_the_moved_cell():
    # best cost 9.0 (h1,3) in both; the cell h1,2 moved by (12 - 11.5) / 11.5 = 4.348 %
    text = regime_markdown(_rows({1: 10.0, 2: 12.0, 3: 9.0}), _rows({1: 10.0, 2: 11.5, 3: 9.0}))
    assert "The best cost of 0 of 1 (environment, FOV, method) entries differs" in text
    assert "1 of the 3 cells both campaigns stored have a different cost" in text
    assert "| 12.0000 | 0.000 % | 11.5000 | 0.000 % | 4.348 % |" in text


def test_a_changed_best_cost_is_counted():
    text = regime_markdown(_rows({1: 10.0, 2: 12.0}), _rows({1: 9.5, 2: 12.0}))
    assert "The best cost of 1 of 1" in text


def test_the_seconds_table_splits_each_tour_and_names_the_largest_stage():
    ours = pd.DataFrame([{"method": "merge2", "env": "B", "alpha_deg": 85.0,
                          "sec_sensing": 3.0, "sec_art_gallery": 0.0, "sec_theta_star": 0.5,
                          "sec_tsp": 0.25, "sec_merge": 0.25}])
    line = [s for s in _where_seconds_go(ours) if s.startswith("| Merge 2")][0]
    # 3 + 0 + 0.5 + 0.25 + 0.25 = 4 s, sensing 3 / 4 = 75 %
    assert line == ("| Merge 2 | B | 85° | 3.000 | 0.000 | 0.500 | 0.250 | 0.250 | 4.000 "
                    "| sensing (75%) |")


def test_a_zero_cost_cell_is_shown_without_a_ratio():
    text = regime_markdown(_rows({1: 0.0, 2: 3.0}), _rows({1: 0.0, 2: 0.0}))
    assert "| 3.0000 | 0.000 % | 0.0000 | 0.000 % | — |" in text
