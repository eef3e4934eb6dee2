"""The comparison page's speed column: the thesis's seconds over ours, entry by entry."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from dicpp.report import check_findings
from dicpp.report.comparison import comparison_markdown, speedup, speedup_line
from dicpp.report.thesis import load_thesis


def _ours(rows) -> pd.DataFrame:
    cols = ["env", "alpha_deg", "method", "cost", "single_level", "two_level", "heights",
            "n_points", "seconds"]
    return pd.DataFrame(rows, columns=cols)


def test_speedup_divides_the_thesis_seconds_by_ours():
    t = pd.DataFrame({"seconds": [119.0150]})
    assert speedup(t, pd.DataFrame({"seconds": [2.0]})) == pytest.approx(59.5075)
    assert math.isnan(speedup(t, pd.DataFrame({"seconds": []})))
    assert math.isnan(speedup(t, pd.DataFrame({"seconds": [0.0]})))
    assert math.isnan(speedup(t, pd.DataFrame({"seconds": [float("nan")]})))


def test_speedup_line_counts_the_tours_at_the_goal():
    assert speedup_line([100.0, 99.9, 250.0]) == (
        "Thesis time over ours: at least 100x on 2 of 3 tours (99.9x to 250.0x).")
    assert speedup_line([10.0], goal=5.0).startswith("Thesis time over ours: at least 5x on 1 of 1")
    assert speedup_line([float("nan")]) == "Thesis time over ours: no tour has both times."
    # shown rounded down: a ratio just under the goal never reads as 100.0x
    assert speedup_line([99.96]) == (
        "Thesis time over ours: at least 100x on 0 of 1 tours (99.9x to 99.9x).")


def test_comparison_page_shows_each_entrys_speedup_against_the_thesis_table():
    # Table 5.8: A 60 deg Merge 1 119.0150 s; Table 5.10: A 85 deg 69.5740 s; Table 5.9:
    # C 85 deg Merge 2 282.3175 s, a time equal to a cost of Table 5.7 (a misprint).
    ours = _ours([
        ("A", 60.0, "merge1", 500.0, 5, 4, "Single h5, Two h1,4", 90, 1.19),       # 100.01x
        ("A", 85.0, "tsp_union", 300.0, 3, 2, "Single h3, Two h1,2", 40, 2.0),     # 34.787x
        ("B", 60.0, "merge2", 600.0, 5, 3, "Single h5, Two h1,3", 80, 1.4533),     # 99.996x
        ("C", 85.0, "merge2", 340.0, 4, 3, "Single h4, Two h1,3", 26, 1.0),        # 282.3x
    ])  # fmt: skip
    page = comparison_markdown(ours, [], check_findings(ours), load_thesis())
    assert "| A | 60° | 453.2294 | Single h5, Two h1,4 | 119.0 | 500.0000 | " in page
    assert "| 1.190 | 100.0x |" in page
    assert "| 2.000 | 34.7x |" in page
    assert "| 1.453 | 99.9x |" in page
    assert "| 1.000 | 282.3x † |" in page
    # the other 14 entries have no tour of ours: no ratio, and they are not counted
    assert page.count("| — | — | — | — |") == 14
    assert ("Thesis time over ours: at least 100x on 1 of 3 tours (34.7x to 100.0x); "
            "1 left out (†).") in page
    assert page.index("### Speed against the thesis") > page.index("Table 5.10")
