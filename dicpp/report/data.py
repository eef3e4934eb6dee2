"""What every part of the report reads from the result rows: labels, usable rows, best tours.

The vocabulary is the planning layer's: methods are `dicpp.planning.options.Method`
members, stages `dicpp.planning.options.Stage`, row statuses
`dicpp.io.results.RowStatus`, and the thesis grid's labels and cost format come
from `dicpp.planning.grid`. What is the report's own is presentation: the order in
which methods appear (`METHOD_ORDER`: the undivided baseline first, then the merges
in the thesis's order) and their printed names (`METHOD_LABELS`).

Computational time (the thesis's "ct", Tables 5.8-5.10 and Figures 5.4, 5.10,
5.13) is defined here once: for a result row, the sum of the stage seconds
``sec_sensing + sec_art_gallery + sec_theta_star + sec_tsp + sec_merge`` of
everything that row's tour needed (coverage sets of its levels, Art Gallery and
TSP of its zone tours, the Theta* table, and the merge itself). Cached stages
count with the seconds their cold computation took, so the number does not depend
on what an earlier job had already computed. A missing (NaN) stage counts as 0.

Examples
--------
>>> import pandas as pd
>>> df = pd.DataFrame({"sec_sensing": [1.0], "sec_art_gallery": [2.0], "sec_theta_star": [3.0],
...                    "sec_tsp": [4.0], "sec_merge": [float("nan")]})
>>> computational_time(df).tolist()
[10.0]
>>> [str(m) for m in METHOD_ORDER], METHOD_LABELS["merge1"]
(['whole_map', 'merge1', 'merge2', 'tsp_union'], 'Merge 1')
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from dicpp.errors import ReportInputError
from dicpp.io.results import RowStatus
from dicpp.planning.grid import INFEASIBLE, pair_label, single_label
from dicpp.planning.options import MERGES, Method, Stage

__all__ = [
    "METHOD_LABELS",
    "METHOD_ORDER",
    "STAGE_COLUMNS",
    "alpha_label",
    "best_rows",
    "computational_time",
    "config_tag",
    "configurations",
    "fmt_seconds",
    "heights_label",
    "job_best",
    "method_label",
    "prepare",
    "safe_name",
    "usable",
]

#: The order of the methods in every table, chart and list of the report.
METHOD_ORDER: tuple[Method, ...] = (Method.whole_map, *MERGES)
#: The printed name of each method (a `Method` is equal to its plain string, so
#: ``METHOD_LABELS["merge1"]`` works as well).
METHOD_LABELS: dict[Method, str] = {
    Method.whole_map: "Whole map",
    Method.merge1: "Merge 1",
    Method.merge2: "Merge 2",
    Method.tsp_union: "TSP over the union",
}
#: The result rows' stage-seconds columns, in pipeline order.
STAGE_COLUMNS: tuple[str, ...] = tuple(f"sec_{s}" for s in Stage)
_NEEDED = ("row_key", "env", "alpha_deg", "method", "single_level", "two_level", "cost",
           "feasible", "status", "n_points", "seed") + STAGE_COLUMNS


def method_label(method: str) -> str:
    """The printed name of ``method``, or the name itself when it is not a `Method`.

    >>> method_label("tsp_union"), method_label("other")
    ('TSP over the union', 'other')
    """
    return METHOD_LABELS.get(method, str(method))


def alpha_label(alpha: float) -> str:
    """``60°``."""
    return f"{alpha:g}°"


def safe_name(name: str) -> str:
    """``name`` usable in a file name: every character but letters, digits, - and _ -> "-".

    >>> safe_name("B/2 x")
    'B-2-x'
    """
    return "".join(c if c.isalnum() or c in "-_" else "-" for c in str(name))


def config_tag(env: str, alpha: float) -> str:
    """File-name stem of an environment x FOV: ``A_fov60`` (`safe_name` of the env)."""
    return f"{safe_name(env)}_fov{alpha:g}"


def computational_time(df: pd.DataFrame) -> pd.Series:
    """Seconds of every stage the row's tour needed (module docstring), one value per row."""
    return df[list(STAGE_COLUMNS)].astype(float).fillna(0.0).sum(axis=1)


def prepare(df: pd.DataFrame, *, all_seeds: bool = False) -> tuple[pd.DataFrame, list[str]]:
    """Check the columns, keep one seed and one row per row key, add ``ct`` and ``ok``.

    ``all_seeds``: keep the rows of every seed (the evidence page's campaigns
    ``seeds``, whose row keys repeat across seeds, are told apart by job); the
    thesis's tables show one seed.

    Returns
    -------
    frame : DataFrame
        The rows, with ``ct`` (`computational_time`) and ``ok`` (status ok, feasible
        and a finite cost).
    notes : list of str
        What was dropped and why (for the README).

    Raises
    ------
    ReportInputError
        When a needed column is missing.
    """
    missing = [c for c in _NEEDED if c not in df.columns]
    if missing:
        raise ReportInputError(f"result rows: missing column {missing[0]!r}")
    notes: list[str] = []
    out = df.copy()
    key = [out["row_key"], out["job"]] if all_seeds and "job" in out else [out["row_key"]]
    dup = pd.concat(key, axis=1).duplicated(keep="last")
    if dup.any():
        notes.append(f"{int(dup.sum())} rows repeat a row key of a later file; the later kept")
        out = out[~dup]
    seeds = sorted(int(s) for s in out["seed"].unique())
    if len(seeds) > 1 and not all_seeds:
        notes.append(f"rows of seeds {seeds}; the report shows seed {seeds[0]} only")
        out = out[out["seed"] == seeds[0]]
    out = out.reset_index(drop=True)
    out["alpha_deg"] = out["alpha_deg"].astype(float)
    out["ct"] = computational_time(out)
    cost = out["cost"].astype(float).to_numpy()
    out["ok"] = (
        (out["status"].astype(str) == RowStatus.ok).to_numpy()
        & out["feasible"].astype(bool).to_numpy()
        & np.isfinite(cost)
    )
    return out, notes


def usable(df: pd.DataFrame) -> pd.DataFrame:
    """The rows with a stored, feasible tour (``ok``; see `prepare`)."""
    return df[df["ok"]]


def configurations(df: pd.DataFrame) -> list[tuple[str, float]]:
    """Sorted (env, alpha_deg) pairs present in ``df``."""
    pairs = {(str(e), float(a)) for e, a in zip(df["env"], df["alpha_deg"], strict=True)}
    return sorted(pairs)


def best_rows(df: pd.DataFrame) -> pd.DataFrame:
    """The minimum-cost usable row of every (env, alpha_deg, method), in a stable order.

    Ties are broken by the lower SingleHeight level, then the lower TwoHeights
    level, so the choice does not depend on the row order.
    """
    ok = usable(df).sort_values(
        ["env", "alpha_deg", "method", "cost", "single_level", "two_level"], kind="stable"
    )
    best = ok.groupby(["env", "alpha_deg", "method"], sort=True).head(1)
    order = {m: n for n, m in enumerate(METHOD_ORDER)}
    best = best.assign(_m=best["method"].map(lambda m: order.get(m, len(order))))
    best = best.sort_values(["env", "alpha_deg", "_m"], kind="stable").drop(columns="_m")
    return best.reset_index(drop=True)


def job_best(rows: pd.DataFrame) -> pd.Series | None:
    """The cheapest ``ok`` row of one job's rows (ties: the first), or None.

    >>> df = pd.DataFrame({"cost": [3.0, 2.0, float("nan")], "ok": [True, True, False]})
    >>> float(job_best(df)["cost"])
    2.0
    """
    ok = rows[rows["ok"]] if len(rows) else rows
    if ok.empty:
        return None
    return ok.loc[ok["cost"].astype(float).idxmin()]


def fmt_seconds(value: float) -> str:
    """Seconds with a precision that suits their size; `INFEASIBLE` when there are none.

    >>> fmt_seconds(2.0), fmt_seconds(42.25), fmt_seconds(float("nan")) == INFEASIBLE
    ('2.000', '42.2', True)
    """
    if value is None or not math.isfinite(value):
        return INFEASIBLE
    return f"{value:.3f}" if value < 10 else f"{value:.1f}"


def heights_label(single: int | None, two: int) -> str:
    """The flight heights of a summary entry: ``Single h4, Two h1,5``.

    ``single`` None or negative: the entry has no type-1 zone (the whole-map
    baseline), only ``Two ...``; ``two`` negative as well: no tour (`INFEASIBLE`).

    >>> heights_label(4, 5), heights_label(None, 1), heights_label(-1, -1) == INFEASIBLE
    ('Single h4, Two h1,5', 'Two h1', True)
    """
    if single is None or single < 0:
        return INFEASIBLE if two < 0 else f"Two {pair_label(two)}"
    return f"{single_label(single)}, Two {pair_label(two)}"
