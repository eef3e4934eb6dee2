"""The default TSP regime against the 1 % certificate: every grid cell that moved.

The thesis campaign runs with the default TSP regime (``tsp=local``: the deterministic
local search with its Held–Karp bound, exact only up to 63 nodes). ``campaign=
thesis_certified`` (``make reproduce-certified``) runs the same 24 jobs with
``tsp=certified``, the default before it, which proves every tour optimal or certifies it
within 1 % by HiGHS rounds. `regime_markdown` compares the two campaigns' rows cell by
cell (environment, FOV, method, SingleHeight level, TwoHeights level): the best cost of
each of the four summary tables (Merge 1, Merge 2, the TSP over the union, the whole map)
in both regimes, and every cell whose cost differs, with both costs and both TSP gaps.

Examples
--------
>>> import pandas as pd
>>> def rows(cost, gap):
...     return pd.DataFrame({"env": ["A", "A"], "alpha_deg": [60.0, 60.0],
...         "method": ["merge2", "merge2"], "single_level": [1, 1], "two_level": [1, 2],
...         "cost": cost, "tsp_gap": gap, "ok": [True, True]})
>>> moved = moved_cells(rows([10.0, 12.0], [0.0, 0.003]), rows([10.0, 11.5], [0.0, 0.0]))
>>> [(int(r.two_level), r.cost_local, r.cost_certified) for r in moved.itertuples()]
[(2, 12.0, 11.5)]
"""

from __future__ import annotations

import math

import pandas as pd

from dicpp.planning.grid import fmt_cost
from dicpp.report.data import METHOD_ORDER, alpha_label, best_rows, heights_label, method_label

__all__ = ["CELL", "moved_cells", "regime_markdown"]

#: The columns naming one grid cell of the thesis campaign.
CELL = ["env", "alpha_deg", "method", "single_level", "two_level"]

#: Relative cost difference under which two cells count as equal (float sums of the same
#: edges in another order differ in the last digits).
SAME = 1e-9


def _cells(rows: pd.DataFrame) -> pd.DataFrame:
    ok = rows[rows["ok"]]
    out = ok[[*CELL, "cost", "tsp_gap"]].copy()
    out["env"] = out["env"].astype(str)
    out["method"] = out["method"].astype(str)
    out["alpha_deg"] = out["alpha_deg"].astype(float)
    return out


def moved_cells(local: pd.DataFrame, certified: pd.DataFrame) -> pd.DataFrame:
    """The cells of both campaigns whose costs differ, sorted; ``*_local``/``*_certified``.

    A cell stored by one campaign only is not listed (it did not move: it is missing).
    """
    both = _cells(local).merge(_cells(certified), on=CELL, suffixes=("_local", "_certified"))
    a, b = both["cost_local"].astype(float), both["cost_certified"].astype(float)
    moved = (a - b).abs() > SAME * b.abs().clip(lower=1.0)
    order = {m: n for n, m in enumerate(METHOD_ORDER)}
    out = both[moved].assign(_m=lambda d: d["method"].map(lambda m: order.get(m, len(order))))
    out = out.sort_values(["env", "alpha_deg", "_m", "single_level", "two_level"])
    return out.drop(columns="_m").reset_index(drop=True)


def _pct(x: float) -> str:
    return "—" if x is None or not math.isfinite(float(x)) else f"{100 * float(x):.3f} %"


def _rel(a: float, b: float) -> float:
    """(a - b) / b, nan when b is 0 (a cost of 0 cells: a tour that never leaves the depot)."""
    return (a - b) / b if b != 0 else math.nan


def _single(v) -> int | None:
    return None if pd.isna(v) else int(v)  # negative: the whole map (`heights_label`)


def _best_table(local: pd.DataFrame, certified: pd.DataFrame) -> tuple[list[str], int]:
    bl = best_rows(local).assign(env=lambda d: d["env"].astype(str))
    bc = best_rows(certified).assign(env=lambda d: d["env"].astype(str))
    key = ["env", "alpha_deg", "method"]
    both = bl.merge(bc, on=key, suffixes=("_l", "_c"))
    lines = ["| Environment | α | Method | best cost, local | heights | best cost, certified "
             "| heights | difference |", "|---|---|---|---:|---|---:|---|---:|"]
    changed = 0
    for r in both.itertuples(index=False):
        cl, cc = float(r.cost_l), float(r.cost_c)
        diff = _rel(cl, cc)
        if abs(cl - cc) > SAME * max(abs(cc), 1.0):
            changed += 1
        lines.append(
            f"| {r.env} | {alpha_label(r.alpha_deg)} | {method_label(r.method)} "
            f"| {fmt_cost(cl)} | {heights_label(_single(r.single_level_l), int(r.two_level_l))} "
            f"| {fmt_cost(cc)} | {heights_label(_single(r.single_level_c), int(r.two_level_c))} "
            f"| {'0' if abs(cl - cc) <= SAME * max(abs(cc), 1.0) else _pct(diff)} |")
    return lines, changed


def regime_markdown(local: pd.DataFrame, certified: pd.DataFrame) -> str:
    """The page (module docstring) from the prepared rows of both campaigns."""
    lines = ["# The default TSP regime against the 1 % certificate", "",
             "The thesis campaign runs with `tsp=local` (the default): the deterministic local "
             "search with its Held–Karp bound, the gap reported whatever it is, and an exact "
             "engine only up to 63 nodes, where a proof takes milliseconds "
             "([where exact solving is cheap](../bench/tsp_line.md)). `campaign="
             "thesis_certified` runs the same jobs with `tsp=certified`, the default before "
             "it, which proves each tour optimal or certifies it within 1 % with HiGHS. "
             "Generated by `python -m dicpp.report` from the stored rows. Costs in cells.", ""]
    table, changed = _best_table(local, certified)
    moved = moved_cells(local, certified)
    n_cells = len(_cells(local).merge(_cells(certified), on=CELL))
    lines += ["## The four summary tables' best costs", "",
              f"The best cost of {changed} of {len(table) - 2} (environment, FOV, method) "
              "entries differs between the regimes.", "", *table, "",
              "## Every grid cell that moved", "",
              f"{len(moved)} of the {n_cells} cells both campaigns stored have a different "
              "cost; *gap* is each tour's certified distance to its lower bound "
              "(`tsp_gap` of the row: the largest over the row's TSPs).", ""]
    if len(moved):
        lines += ["| Environment | α | Method | heights | cost, local | gap, local "
                  "| cost, certified | gap, certified | difference |",
                  "|---|---|---|---|---:|---:|---:|---:|---:|"]
        for r in moved.itertuples(index=False):
            cl, cc = float(r.cost_local), float(r.cost_certified)
            lines.append(
                f"| {r.env} | {alpha_label(r.alpha_deg)} | {method_label(r.method)} "
                f"| {heights_label(_single(r.single_level), int(r.two_level))} "
                f"| {fmt_cost(cl)} | {_pct(r.tsp_gap_local)} | {fmt_cost(cc)} "
                f"| {_pct(r.tsp_gap_certified)} | {_pct(_rel(cl, cc))} |")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
