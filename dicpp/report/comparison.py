"""The comparison with the thesis: its numbers next to ours, and the six findings on both.

Examples
--------
>>> import pandas as pd
>>> from dicpp.report.findings import check_findings
>>> ours = pd.DataFrame(columns=["env", "alpha_deg", "method", "cost", "single_level",
...                              "two_level", "heights", "n_points", "seconds"])
>>> text = comparison_markdown(ours, [], check_findings(ours))
>>> "re-creations" in text and "Table 5.8" in text
True
"""

from __future__ import annotations

import math

import pandas as pd

from dicpp.planning.grid import fmt_cost
from dicpp.planning.options import MERGES
from dicpp.report.data import METHOD_LABELS, alpha_label, fmt_seconds, heights_label
from dicpp.report.findings import Finding
from dicpp.report.links import ANOMALIES_ANCHOR, EVIDENCE_PAGE
from dicpp.report.tables import ConfigTable, markdown_table
from dicpp.report.thesis import ThesisData, load_thesis

__all__ = ["INTRO", "SPEEDUP_GOAL", "comparison_markdown", "findings_markdown", "speedup",
           "speedup_line"]

#: What a cell shows when one side has no entry.
_NOT_AVAILABLE = "—"

#: The project's speed goal for a minimum-cost tour: its computational time at least this
#: many times below the thesis's (Tables 5.8-5.10).
SPEEDUP_GOAL = 100.0

INTRO = (
    "The thesis's maps are published only as pictures; dicpp's environments A, B and C "
    "are re-creations of them (same sizes, heights, division and zone types, buildings "
    "drawn from descriptions), and the planners differ in details the thesis leaves open "
    "(design note). The costs are therefore not expected to match the thesis's. What can "
    "be compared are the thesis's findings, checked below on its numbers and on ours."
)


def findings_markdown(ours: list[Finding], theirs: list[Finding] | None = None) -> str:
    """A verdict table (claim, thesis, ours) followed by one line per finding with numbers."""
    out = []
    if theirs is not None:
        out += ["| # | Finding | Thesis's numbers | Our numbers |", "|---:|---|---|---|"]
        for a, b in zip(theirs, ours, strict=True):
            out.append(f"| {b.number} | {b.claim} | {a.verdict} | {b.verdict} |")
        out.append("")
    out.append("Our numbers:")
    out.append("")
    out += [f.line() for f in ours]
    if theirs is not None:
        out += ["", "The thesis's numbers (costs and heights from Tables 5.2-5.7, times "
                "from Tables 5.8-5.10):", ""]
        out += [f.line() for f in theirs]
    return "\n".join(out)


def _thesis_cells(t: pd.DataFrame) -> list[str]:
    """Cost, heights and seconds of the thesis's summary entry ``t`` (one row or none)."""
    if not len(t):
        return [_NOT_AVAILABLE] * 3
    r = t.iloc[0]
    return [fmt_cost(r["cost"]), heights_label(int(r["single_level"]), int(r["two_level"])),
            fmt_seconds(r["seconds"])]


def _our_cells(o: pd.DataFrame) -> list[str]:
    """Cost, heights and seconds of our best tour ``o`` (one row or none)."""
    if not len(o):
        return [_NOT_AVAILABLE] * 3
    r = o.iloc[0]
    return [fmt_cost(r["cost"]), str(r["heights"]), fmt_seconds(r["seconds"])]


def speedup(t: pd.DataFrame, o: pd.DataFrame) -> float:
    """The thesis's seconds over ours for one summary entry (NaN when either is missing).

    Examples
    --------
    >>> speedup(pd.DataFrame({"seconds": [69.6]}), pd.DataFrame({"seconds": [3.0]}))
    23.2
    >>> speedup(pd.DataFrame({"seconds": []}), pd.DataFrame({"seconds": [3.0]}))
    nan
    """
    if not (len(t) and len(o)):
        return math.nan
    theirs, mine = float(t.iloc[0]["seconds"]), float(o.iloc[0]["seconds"])
    if not (math.isfinite(theirs) and math.isfinite(mine) and mine > 0):
        return math.nan
    return theirs / mine


def _fmt_speedup(ratio: float) -> str:
    # rounded down, so that a ratio shown as 100.0x is one the count takes as at the goal
    return f"{math.floor(ratio * 10) / 10:.1f}x" if math.isfinite(ratio) else _NOT_AVAILABLE


def speedup_line(ratios: list[float], goal: float = SPEEDUP_GOAL, left_out: int = 0) -> str:
    """How many minimum-cost tours are at least ``goal`` times faster than the thesis's.

    ``left_out`` entries (thesis times that look misprinted) are not in ``ratios``.

    Examples
    --------
    >>> speedup_line([150.0, 23.2, float("nan")])
    'Thesis time over ours: at least 100x on 1 of 2 tours (23.2x to 150.0x).'
    >>> speedup_line([23.2], left_out=1)
    'Thesis time over ours: at least 100x on 0 of 1 tours (23.2x to 23.2x); 1 left out (†).'
    """
    known = [r for r in ratios if math.isfinite(r)]
    if not known:
        return "Thesis time over ours: no tour has both times."
    hits = sum(r >= goal for r in known)
    out = (f"Thesis time over ours: at least {goal:g}x on {hits} of {len(known)} tours "
           f"({_fmt_speedup(min(known))} to {_fmt_speedup(max(known))})")
    return out + (f"; {left_out} left out (†)." if left_out else ".")


def _summary_vs(th: ThesisData, ours: pd.DataFrame) -> list[str]:
    out = []
    ratios: list[float] = []
    misprinted = th.misprinted_times()
    left_out = 0
    for method in MERGES:
        out += [f"### {METHOD_LABELS[method]} (thesis Table {th.summary_ref(method)})", "",
                "| Environment | α | Thesis cost | Thesis heights | Thesis time (s) "
                "| Our cost | Our heights | Our time (s) | Thesis time / ours |",
                "|---|---|---:|---|---:|---:|---|---:|---:|"]
        ts = th.summaries[th.summaries["method"] == method]
        mine = ours[ours["method"] == method] if len(ours) else ours
        keys = {(r.env, r.alpha_deg) for r in ts.itertuples(index=False)}
        keys |= {(str(r.env), float(r.alpha_deg)) for r in mine.itertuples(index=False)}
        for env, a in sorted(keys):
            t = ts[(ts["env"] == env) & (ts["alpha_deg"] == a)]
            o = mine[(mine["env"].astype(str) == env) & (mine["alpha_deg"] == a)] if len(
                mine) else mine
            ratio = speedup(t, o)
            shown = _fmt_speedup(ratio)
            if (str(method), env, float(a)) in misprinted and math.isfinite(ratio):
                shown, left_out = f"{shown} †", left_out + 1
            else:
                ratios.append(ratio)
            cells = [*_thesis_cells(t), *_our_cells(o), shown]
            out.append(f"| {env} | {alpha_label(a)} | " + " | ".join(cells) + " |")
        out.append("")
    out += ["### Speed against the thesis", "",
            speedup_line(ratios, left_out=left_out) + " Ratios are rounded down to a tenth."]
    if left_out:
        out += ["", "† The thesis's time for this entry equals a cost of one of its grids "
                "(see *Inconsistencies in the thesis's own tables* below), so it is left "
                "out of the count."]
    return [*out, "", *_where_seconds_go(ours)]


#: The stages of a tour's time, as the speed table names them (`STAGE_COLUMNS` order).
_STAGE_NAMES = {"sec_sensing": "sensing", "sec_art_gallery": "Art Gallery",
                "sec_theta_star": "Theta*", "sec_tsp": "TSP", "sec_merge": "merge"}


def _where_seconds_go(ours: pd.DataFrame) -> list[str]:
    """Per summary row, our tour's seconds split by stage, the largest named."""
    if not len(ours) or not all(c in ours for c in _STAGE_NAMES):
        return []
    out = ["### Where our seconds go", "",
           "Each tour's time above is the sum of its stages (what `computational_time` "
           "charges it): its share of the sensing of its levels, its Art Gallery calls, its "
           "points' share of the Theta* table, its TSPs (the zone tours', and the union's "
           "for the TSP over the union; the whole map has one) and its merge.", "",
           "| Method | Environment | α | " + " | ".join(_STAGE_NAMES.values())
           + " | total (s) | largest |",
           "|---|---|---|" + "---:|" * (len(_STAGE_NAMES) + 1) + "---|"]
    for r in ours.itertuples(index=False):
        secs = {name: float(getattr(r, col)) for col, name in _STAGE_NAMES.items()}
        if not all(math.isfinite(v) for v in secs.values()):
            continue
        top = max(secs, key=lambda k: secs[k])
        total = sum(secs.values())
        share = f"{top} ({secs[top] / total:.0%})" if total > 0 else "—"
        out.append(f"| {METHOD_LABELS[r.method]} | {r.env} | {alpha_label(r.alpha_deg)} | "
                   + " | ".join(fmt_seconds(v) for v in secs.values())
                   + f" | {fmt_seconds(total)} | {share} |")
    return [*out, ""]


def comparison_markdown(
    ours: pd.DataFrame,
    our_tables: list[ConfigTable],
    our_findings: list[Finding],
    thesis: ThesisData | None = None,
) -> str:
    """The whole comparison page (Markdown).

    Parameters
    ----------
    ours : DataFrame
        Our best tours (`dicpp.report.tables.summary_frame`).
    our_tables : list of ConfigTable
        Our Tables 5.2-5.7 layout (`dicpp.report.tables.config_tables`).
    our_findings : list of Finding
        `check_findings` of ``ours``.
    thesis : ThesisData, optional
        Default `load_thesis`.
    """
    th = thesis or load_thesis()
    theirs = th.findings()
    out = ["# Comparison with the thesis", "", INTRO, "",
           "Costs are in cell units, as in the thesis; times are the computational "
           "time of the minimum-cost tour (ours: the sum of the stage seconds that tour "
           "needed, see README; the thesis: Matlab on a 2.4 GHz Core i5).", "",
           "## The six findings", "", findings_markdown(our_findings, theirs), "",
           "## Minimum-cost tours (Tables 5.8-5.10)", ""]
    out += _summary_vs(th, ours)
    out += ["## Cost grids (Tables 5.2-5.7)", ""]
    mine = {(t.env, t.alpha_deg): t for t in our_tables}
    for key in sorted(set(th.grids) | set(mine)):
        env, a = key
        out += [f"### Environment {env}, α = {alpha_label(a)}", ""]
        if key in th.grids:
            out += [f"Thesis, Table {th.table_ref[key]}:", "", markdown_table(th.grids[key]), ""]
        else:
            out += ["The thesis has no table for this environment x FOV.", ""]
        if key in mine:
            out += ["Ours:", "", markdown_table(mine[key]), ""]
        else:
            out += ["Not in our results.", ""]
    out += ["## Inconsistencies in the thesis's own tables", "",
            "Summary entries (Tables 5.8, 5.9) that do not match the grid they summarise; "
            "both are kept as printed in the data file, and the findings on the thesis's "
            "numbers use the grids for costs and heights.", ""]
    out += [f"- {line}" for line in th.inconsistencies()] or ["- none"]
    out += ["", "Every anomaly of the thesis (these, Table 5.10 against its whole map, the B 60° "
            "text, the linear-time claim, censored runs) and how the report handles it: "
            f"[{EVIDENCE_PAGE}]({EVIDENCE_PAGE}#{ANOMALIES_ANCHOR})."]
    out += ["", "## Published results not available as numbers", ""]
    out += [f"- {m['what']}: {m['why']}" for m in th.missing]
    return "\n".join(out) + "\n"
