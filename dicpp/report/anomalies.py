"""The thesis's anomalies, in one place: each found from the numbers, and how the report
handles it everywhere (the evidence page prints `anomalies`; the comparison and beyond
pages link to it, `dicpp.report.links`).

1. Table 5.10's TSP over the union against the thesis's own whole-map optimum;
2. the text on B at 60 deg (section 5.3.2) against its Table 5.4;
3. the claim that the TSP's time grows linearly, against the fitted growth;
4. the summary time that equals a grid's cost (`ThesisData.misprinted_times`): left
   out of the speed count and of every finding (`ThesisData.findings_frame`);
5. censored runs: jobs stopped before they finished, listed with a lower bound.

Examples
--------
>>> from dicpp.report.thesis import load_thesis
>>> "1.6 to 2.9 times" in _union_vs_whole(load_thesis())
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dicpp.campaign.config import job_name
from dicpp.planning.options import Method
from dicpp.report.bootstrap import TIE_TOLERANCE, cost_side, exponent_interval
from dicpp.report.data import alpha_label, fmt_seconds
from dicpp.report.exact import fit_power, tsp_points
from dicpp.report.links import ANOMALIES_TITLE
from dicpp.report.stored import Stored, censored_seconds
from dicpp.report.thesis import ThesisData

__all__ = ["AnomalyInputs", "anomalies"]

#: The tie tolerance as the page prints it ("1 %").
_TOL = f"{TIE_TOLERANCE * 100:g} %"
_DIV, _WHOLE = Method.merge2, Method.whole_map


@dataclass(frozen=True, eq=False)
class AnomalyInputs:
    """The stored campaigns the anomalies read: the thesis campaign, the exact regime
    (None: not stored) and every other stored campaign (for their censored runs)."""

    thesis: Stored
    exact: Stored | None = None
    others: list[Stored] = field(default_factory=list)


def _union_vs_whole(th: ThesisData) -> str:
    s = th.summaries[th.summaries["method"] == Method.tsp_union]
    ratios = []
    for r in s.itertuples(index=False):
        g = th.grids.get((r.env, r.alpha_deg))
        if g is not None:
            ratios.append(float(np.nanmin(g.blocks[Method.whole_map])) / float(r.cost))
    if not ratios:
        return "Table 5.10 has no entry next to a whole-map grid."
    return (f"Table 5.10's TSP over the union costs {min(ratios):.1f} to {max(ratios):.1f} "
            f"times less than the thesis's own whole-map optimum (Tables 5.2-5.7) on the "
            f"{len(ratios)} environments x FOV. Both are tours through points that cover the "
            "whole map, under one cost model; a tour over a different cover may be somewhat "
            "shorter, not by that factor. **Handled:** kept as printed (Table 5.10 next to "
            "ours on the comparison page, finding 6 on the thesis's numbers) and never "
            "compared with a whole-map cost.")


def _b60_text(th: ThesisData) -> str:
    g = th.grids.get(("B", 60.0))
    if g is None:
        return "Table 5.4 (B, 60°) is not in the data file."
    whole = float(np.nanmin(g.blocks[Method.whole_map]))
    m2 = float(np.nanmin(g.blocks[Method.merge2]))
    m1 = float(np.nanmin(g.blocks[Method.merge1]))
    side = cost_side((m2 / whole, m2 / whole))
    tie = (f"; within the {_TOL} tie tolerance, so on this page's rule the two cost the same"
           if side == "same cost" else "")
    return (f"Section 5.3.2 says that on B at 60° the merges' costs are worse than the CPP "
            f"over the entire map; its Table {th.table_ref[('B', 60.0)]} has Merge 2 at "
            f"{m2:.4f}, {abs(whole - m2) / whole * 100:.1f} % "
            f"{'below' if m2 < whole else 'above'} the whole map's {whole:.4f}{tie} (Merge 1: "
            f"{m1:.4f}, {abs(m1 - whole) / whole * 100:.1f} % "
            f"{'above' if m1 > whole else 'below'}). **Handled:** the tables are the thesis's "
            "data (findings, comparison); the text is not used.")


def _linear_claim(inp: AnomalyInputs) -> str:
    fits, verdicts = [], []
    for label, s in (("default regime", inp.thesis), ("exact regime", inp.exact)):
        if s is None:
            continue
        p = tsp_points(s.rows)
        f = fit_power(p["n_points"], p["sec_tsp"])
        if f is None:
            continue
        lo, hi = exponent_interval(p["n_points"], p["sec_tsp"])
        fits.append(f"n^{f[0]:.2f}, 95 % interval of the exponent [{lo:.2f}, {hi:.2f}] "
                    f"({label}, {len(p)} whole-map tours)")
        if lo > 1.0:
            verdicts.append(f"the {label} contradicts it (the interval lies above 1)")
        elif hi < 1.0:
            verdicts.append(f"the {label} grows slower than linearly")
        else:
            verdicts.append(f"the {label} does not contradict it (1 is inside the interval)")
    if not fits:
        return ("Section 5.3.5 says that the TSP's computational time grows linearly with the "
                "number of covering points; no regime has enough whole-map tours to fit.")
    exact = ("" if inp.exact is not None else " The thesis solved every TSP exactly; the "
             "exact regime (campaign `thesis_exact`, `make reproduce-exact`) is the one its "
             "claim is about, and it is not stored.")
    return ("Section 5.3.5 says that the TSP's computational time grows linearly with the "
            f"number of covering points. The fitted growth of our whole-map TSP seconds "
            f"(`seconds = c · n^k`, `beyond.md` section 4 draws it): {'; '.join(fits)}: "
            f"{'; '.join(verdicts)}.{exact} **Handled:** the claim is used by no finding; "
            "the fits are the report's statement on growth.")


def _misprint(th: ThesisData) -> str:
    bad = sorted(th.misprinted_times())
    if not bad:
        return "No summary time looks misprinted."
    which = ", ".join(f"{m} {e} {alpha_label(a)}" for m, e, a in bad)
    lines = [ln for ln in th.inconsistencies() if "equals a cost" in ln]
    return (f"The time of {which} equals a cost of one of the thesis's grids ("
            f"{'; '.join(lines)}). **Handled:** left out of the speed count (comparison "
            "page, †) and of every finding on the thesis's numbers "
            "(`ThesisData.findings_frame` gives it no time).")


def _censored(inp: AnomalyInputs) -> str:
    notes = []
    for s in (inp.thesis, inp.exact, *inp.others):
        for d in (s.unfinished if s is not None else []):
            low = censored_seconds(d)
            bound = (f"at least {fmt_seconds(low)} s" if math.isfinite(low)
                     else "no seconds recorded")
            notes.append(f"{s.results_dir.name}/{d.relative_to(s.results_dir).as_posix()} "
                         f"({bound})")
    if inp.exact is not None:
        have = set(inp.exact.rows["job"].astype(str))
        want = {job_name(e, a, m, tsp_method="exact") for e, a in
                sorted({(str(e), float(a)) for e, a in
                        inp.thesis.rows[["env", "alpha_deg"]].itertuples(index=False)})
                for m in (Method.merge1, _DIV, _WHOLE)}
        lost = sorted(want - have)
        if lost:
            notes.append(f"thesis_exact jobs without finished rows: {', '.join(lost)} (not "
                         "run, or stopped before they finished; no seconds recorded)")
    body = "; ".join(notes) if notes else "none in the stored campaigns"
    return (f"A run stopped before it finished is censored: its time is at least what it ran, "
            f"its cost unknown. Censored runs: {body}. **Handled:** listed here with that lower "
            "bound, never dropped: a verdict or finding that needs the job says not measured.")


def anomalies(inp: AnomalyInputs, th: ThesisData) -> list[str]:
    """The thesis's anomalies section, each with how the report handles it (one owner)."""
    return [f"## {ANOMALIES_TITLE}", "",
            "Each is handled one way everywhere; the other pages link here.", "",
            f"1. **Table 5.10 against the whole map.** {_union_vs_whole(th)}",
            f"2. **B 60° text against Table 5.4.** {_b60_text(th)}",
            f"3. **The linear-time claim.** {_linear_claim(inp)}",
            f"4. **The misprinted time.** {_misprint(th)}",
            f"5. **Censored runs.** {_censored(inp)}", ""]
