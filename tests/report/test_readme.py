"""README facts computed from the rows: cell size, TSP solvers."""

from __future__ import annotations

import pandas as pd

from dicpp.io.results import rows_frame
from dicpp.report.readme import render_readme, run_metadata
from tests.report.report_helpers import base_row


def _meta_rows(**per_env) -> pd.DataFrame:
    rows = []
    for env, (cell_m, solvers) in per_env.items():
        for n, sol in enumerate(solvers):
            rows.append(base_row(env=env, single_level=n + 1, cost=10.0 + n,
                                 cost_m=(10.0 + n) * cell_m, tsp_solver=sol))
    return rows_frame(rows)


def test_readme_cell_size_comes_from_the_rows(tmp_path):
    def text(df):
        return render_readme(run_metadata(df, {}), tmp_path, {}, {}, "", [], [])

    one = _meta_rows(A=(3.0, ["x", "x"]), B=(3.0, ["x"]))
    assert "multiply by the cell size, 3 m, for metres" in text(one)
    two = _meta_rows(A=(2.0, ["x"]), B=(0.5, ["x"]))
    assert "multiply by the cell size per environment (A 2 m, B 0.5 m) for metres" in text(two)


def test_readme_counts_tsp_solvers_per_stored_tour(tmp_path):
    df = _meta_rows(A=(2.0, ["a+a", "a+b", "c"]))
    meta = run_metadata(df, {})
    assert meta["tsp_solvers"] == {"a": 2, "b": 1, "c": 1}  # "a+a" is one tour using a
    text = render_readme(meta, tmp_path, {}, {}, "", [], [])
    assert "stored tours whose zone or union TSP used each): a (2), b (1), c (1)" in text
