"""The report's "Beyond the thesis" page: options beside the faithful methods, measured.

`beyond_markdown` reads the stored rows of the ``beyond`` campaign (and, when given,
of the ``thesis_exact`` campaign) next to the thesis campaign's and renders one
section per option, each on A, B, C x 60/85 deg with cost and time next to the plain
methods and the whole-map baseline:

1. re-optimised merges (``merge=1+opt``, ``merge=2+opt``) against Merge 1, Merge 2
   and the TSP over the union: how much of the gap to the union they close, and at
   what share of the union's time;
2. height-pair pruning by certified bounds (``heights.prune=true``): pairs planned
   and pruned, the best tour against the exhaustive search's, the seconds spent;
3. the Art Gallery step's cover (``agp=reduced``, ``agp=exact``) against the greedy:
   covering points and best costs;
4. the exact-TSP regime (``campaign=thesis_exact``): the thesis's finding 3 under
   both regimes, and the TSP seconds against the number of points;
5. the survey grid a ground-station tool draws (``merge=lawnmower``): its length,
   flight time and the share of the ground it sees, next to dicpp's full-coverage
   tours; and the survey completed to full coverage (``merge=survey_hybrid``: survey
   lines at the map's own levels plus Art Gallery and TSP over what they miss), the
   baseline at equal coverage;
6. the division searched for (``env.division=auto``, `dicpp.report.division`) against
   the hand-drawn one and the undivided map.

A job is found by its name (`dicpp.campaign.config.job_name` of its settings), so
one campaign folder may hold every variant. A section whose jobs are missing says so
instead of a table. Nothing is recomputed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from dicpp._atomic import write_text_atomic
from dicpp.campaign.config import job_name
from dicpp.io.results import RowStatus
from dicpp.planning.grid import fmt_cost, pair_label
from dicpp.planning.options import Method
from dicpp.report.charts import save_figure
from dicpp.report.data import METHOD_LABELS, alpha_label, configurations, fmt_seconds, job_best
from dicpp.report.division import division_section
from dicpp.report.exact import fit_line, fit_power, gap_counts, tsp_chart, tsp_points
from dicpp.report.findings import Finding, check_findings
from dicpp.report.links import ANOMALIES_ANCHOR, EVIDENCE_PAGE
from dicpp.report.stored import Stored, job_times
from dicpp.report.tables import summary_frame
from dicpp.tsp import TspSettings

__all__ = [
    "BeyondInputs", "beyond_markdown", "fit_power", "job_best", "tsp_chart", "tsp_points",
    "write_beyond",
]

#: The printed names of the methods of this page.
LABELS = {
    Method.whole_map: "Whole map",
    Method.merge1: "Merge 1",
    Method.merge1_opt: "Merge 1+opt",
    Method.merge2: "Merge 2",
    Method.merge2_opt: "Merge 2+opt",
    Method.tsp_union: "TSP over the union",
    Method.lawnmower: "Survey grid",
    Method.survey_hybrid: "Survey + AGP (equal coverage)",
}


@dataclass(frozen=True, eq=False)
class BeyondInputs:
    """The stored campaigns the page compares.

    Attributes
    ----------
    thesis : Stored
        The thesis campaign (the plain methods, the exhaustive search, greedy cover).
    beyond : Stored or None
        The ``beyond`` campaign (every option of this page but the exact regime).
    exact : Stored or None
        The ``thesis_exact`` campaign.
    """

    thesis: Stored
    beyond: Stored | None = None
    exact: Stored | None = None


def _job_rows(stored: Stored | None, name: str) -> pd.DataFrame:
    if stored is None:
        return pd.DataFrame()
    return stored.rows[stored.rows["job"].astype(str) == name]


def _stage_seconds(stored: Stored | None, name: str) -> dict[str, float]:
    """The stage seconds of a job's ``done.json`` (computed once per stage), by stage."""
    if stored is None:
        return {}
    for (_, job), rec in stored.jobs.items():
        if job == name:
            return {k: float(v) for k, v in rec.get("stage_seconds", {}).items()}
    return {}


def _table_seconds(stored: Stored | None, name: str) -> float:
    """The seconds a job's whole grid took, every stage once (nan when unknown)."""
    sec = _stage_seconds(stored, name)
    return float(sum(sec.values())) if sec else math.nan


def _table(head: Sequence[str], rows: Sequence[Sequence[str]], align: str = "") -> list[str]:
    align = align or "l" * len(head)
    marks = {"l": "---", "r": "---:"}
    return [
        "| " + " | ".join(head) + " |",
        "|" + "|".join(marks[a] for a in align) + "|",
        *("| " + " | ".join(r) + " |" for r in rows),
        "",
    ]


def _pct(x: float, digits: int = 1) -> str:
    return "—" if not math.isfinite(x) else f"{x:.{digits}f} %"


def _cost(r: pd.Series | None) -> str:
    return "—" if r is None else fmt_cost(float(r["cost"]))


def _cfgs(inputs: BeyondInputs) -> list[tuple[str, float]]:
    return configurations(inputs.thesis.rows)


# -- 1. re-optimised merges -------------------------------------------------------------


_OPT_METHODS = (Method.whole_map, Method.merge1, Method.merge1_opt, Method.merge2,
                Method.merge2_opt, Method.tsp_union)


def _source(inputs: BeyondInputs, method: Method) -> Stored | None:
    beyond = method.reoptimised or method in (Method.lawnmower, Method.survey_hybrid)
    return inputs.beyond if beyond else inputs.thesis


def _reopt_section(inputs: BeyondInputs) -> list[str]:
    out = ["## 1. Re-optimised merges (`merge=1+opt`, `merge=2+opt`)", ""]
    rows, time_rows, have = [], [], False
    for env, a in _cfgs(inputs):
        best, secs = {}, {}
        for m in _OPT_METHODS:
            name = job_name(env, a, m)
            best[m] = job_best(_job_rows(_source(inputs, m), name))
            secs[m] = _stage_seconds(_source(inputs, m), name).get("merge", math.nan)
        have = have or best[Method.merge2_opt] is not None
        rows.append([env, alpha_label(a), *(_cost(best[m]) for m in _OPT_METHODS),
                     _closed(best, Method.merge1), _closed(best, Method.merge2)])
        time_rows.append([env, alpha_label(a), *(fmt_seconds(secs[m]) for m in _OPT_METHODS[1:])])
    if not have:
        return [*out, "Not run: no `merge=2+opt` job in the beyond campaign.", ""]
    out += [
        "The merged tour of Merge 1 or Merge 2, then a deterministic local search (2-opt, "
        "Or-opt) over the same distances; a re-optimised tour is never longer than its "
        "merge and passes the same validation. Best cost (cells) of each method, and the "
        "share of the gap between the merge and the TSP over the union that the local "
        "search closes:",
        "",
        *_table(["Env", "α", *(LABELS[m] for m in _OPT_METHODS),
                 "Gap closed, Merge 1", "Gap closed, Merge 2"], rows, "ll" + "r" * 8),
        "Seconds of the merge stage of each job (every merged tour of its grid; the TSP "
        "over the union's are its TSP solves):",
        "",
        *_table(["Env", "α", *(LABELS[m] for m in _OPT_METHODS[1:])], time_rows,
                "ll" + "r" * 5),
    ]
    return out


def _closed(best: dict, base: Method) -> str:
    opt = {Method.merge1: Method.merge1_opt, Method.merge2: Method.merge2_opt}[base]
    b, o, u = best.get(base), best.get(opt), best.get(Method.tsp_union)
    if b is None or o is None or u is None:
        return "—"
    gap = float(b["cost"]) - float(u["cost"])
    if gap <= 0:
        return "no gap"
    return _pct(100.0 * (float(b["cost"]) - float(o["cost"])) / gap, 0)


# -- 2. pruning -----------------------------------------------------------------------------


_PRUNE_METHODS = (Method.whole_map, Method.merge1, Method.merge2, Method.tsp_union)


def _prune_section(inputs: BeyondInputs) -> list[str]:
    out = ["## 2. Height pairs pruned by certified bounds (`heights.prune=true`)", ""]
    rows, n_same, n_all, saved = [], 0, 0, []
    for env, a in _cfgs(inputs):
        for m in _PRUNE_METHODS:
            full_name, pruned_name = job_name(env, a, m), job_name(env, a, m, prune=True)
            pr = _job_rows(inputs.beyond, pruned_name)
            if pr.empty:
                continue
            ex = _job_rows(inputs.thesis, full_name)
            bp, be = job_best(pr), job_best(ex)
            same = (bp is not None and be is not None
                    and float(bp["cost"]) == float(be["cost"])
                    and (int(bp["single_level"]), int(bp["two_level"]))
                    == (int(be["single_level"]), int(be["two_level"])))
            n_same += bool(same)
            n_all += 1
            n_pruned = int((pr["status"].astype(str) == RowStatus.pruned).sum())
            t_pr = _table_seconds(inputs.beyond, pruned_name)
            t_ex = _table_seconds(inputs.thesis, full_name)
            saved.append((t_ex, t_pr))
            rows.append([env, alpha_label(a), LABELS[m], f"{len(pr) - n_pruned} / {len(pr)}",
                         str(n_pruned), _cost(be), _cost(bp), "✓" if same else "✗",
                         fmt_seconds(t_ex), fmt_seconds(t_pr)])
    if not rows:
        return [*out, "Not run: no `heights.prune=true` job in the beyond campaign.", ""]
    t_ex = sum(e for e, _ in saved if math.isfinite(e))
    t_pr = sum(p for e, p in saved if math.isfinite(e) and math.isfinite(p))
    out += [
        "Every pair's tour is a closed tour through the depot and the union of its covering "
        "points under the Theta* distances, so the Held–Karp bound of that union on the "
        "same distances (plus the perception cost) is a lower bound of every method's "
        "cost for the pair. Pairs are planned in increasing order of bound; a pair whose "
        "bound exceeds the best cost found so far is pruned and its zone TSPs are never "
        "solved. Pairs planned / all pairs, the best tour of the exhaustive search (the "
        "thesis campaign) and of the pruned one, and each job's seconds for its grid "
        "(every stage once, cached stages at their cold cost):",
        "",
        *_table(["Env", "α", "Method", "Planned", "Pruned", "Exhaustive best",
                 "Pruned best", "Same", "Exhaustive (s)", "Pruned (s)"], rows,
                "lll" + "r" * 7),
        f"The pruned search returned the exhaustive search's best tour (cost and pair) in "
        f"{n_same} of {n_all} jobs; together the jobs took {fmt_seconds(t_pr)} s against "
        f"{fmt_seconds(t_ex)} s exhaustive.",
        "",
    ]
    return out


# -- 3. the Art Gallery cover ------------------------------------------------------------


_AGP = ("greedy", "reduced", "exact")


def _agp_section(inputs: BeyondInputs) -> list[str]:
    out = ["## 3. The Art Gallery cover: greedy, reduced, exact (`agp=reduced`, `agp=exact`)",
           ""]
    rows, have = [], False
    for env, a in _cfgs(inputs):
        for m in (Method.whole_map, Method.merge2):
            cells = [env, alpha_label(a), LABELS[m]]
            for agp in _AGP:
                stored = inputs.thesis if agp == "greedy" else inputs.beyond
                b = job_best(_job_rows(stored, job_name(env, a, m, agp=agp)))
                have = have or (agp != "greedy" and b is not None)
                cells += [_cost(b), "—" if b is None else str(int(b["n_points"]))]
            rows.append(cells)
    if not have:
        return [*out, "Not run: no `agp=reduced` or `agp=exact` job in the beyond campaign.",
                ""]
    head = ["Env", "α", "Method"]
    for agp in _AGP:
        head += [f"{agp} cost", f"{agp} points"]
    out += [
        "The set cover of every zone and level chosen by the thesis's greedy, by the greedy "
        "with redundant points removed and point-saving swaps (`reduced`), and as an "
        "integer programme (`exact`, HiGHS under a node limit). Best cost (cells) and its "
        "number of covering points, per method and cover; the counts of every zone and "
        "level, with the LP bounds, are in [agp_gap.md](../beyond/agp_gap.md):",
        "",
        *_table(head, rows, "lll" + "r" * 6),
    ]
    return out


# -- 4. the exact regime -----------------------------------------------------------------


_EXACT_METHODS = (Method.merge1, Method.merge2, Method.whole_map)


def _missing_exact_jobs(inputs: BeyondInputs) -> list[str]:
    """The (env, FOV, method) cells of the thesis campaign the exact regime has no row for."""
    ex = inputs.exact.rows
    have = {(str(e), float(a), str(m))
            for e, a, m in zip(ex["env"], ex["alpha_deg"], ex["method"], strict=True)}
    return [f"{env} {alpha_label(a)} {METHOD_LABELS[m]}" for env, a in _cfgs(inputs)
            for m in _EXACT_METHODS if (env, a, str(m)) not in have]


def _exact_section(inputs: BeyondInputs, findings: Callable[[Stored], list[Finding]],
                   chart: str | None) -> list[str]:
    out = ["## 4. The thesis's regime: every TSP solved exactly (`campaign=thesis_exact`)", ""]
    if inputs.exact is None:
        return [*out, "Not run: `make reproduce-exact` writes the thesis_exact campaign.", ""]
    f_default, f_exact = findings(inputs.thesis)[2], findings(inputs.exact)[2]
    gap = TspSettings().exact_rel_gap
    n_ok, n_opt, n_within, worst = gap_counts(inputs.exact.rows, gap)
    missing = _missing_exact_jobs(inputs)
    out += [
        "The thesis solved every TSP to optimality with Gurobi, whose time grows steeply "
        "with the number of points; dicpp's default (`tsp=local`) keeps the local search's "
        "tour and its Held–Karp gap above 63 points, and `tsp=certified` certifies it within "
        "1 % above 200 points. Here the campaign runs with `tsp=exact` (Gurobi where its "
        "licence takes the model, else HiGHS under generous node and round counts, "
        f"stopping within {gap:.2%} of the bound as Gurobi's default `MIPGap` does): "
        f"{n_opt} of {n_ok} stored tours are proven optimal and {n_within} more are "
        f"within {gap:.2%}; the largest gap is {worst:.4%}."
        + (f" Jobs without rows (not run, or stopped before they finished): {', '.join(missing)}."
           if missing else ""),
        "",
        f"Finding 3 ({f_default.claim.lower()}):",
        "",
        f"- default regime: **{f_default.verdict}**. " + "; ".join(f_default.evidence),
        f"- exact regime: **{f_exact.verdict}**. " + "; ".join(f_exact.evidence),
        "",
    ]
    fits = [fit_line(label, s.rows) for label, s in (("default", inputs.thesis),
                                                       ("exact", inputs.exact))]
    out += [
        "TSP seconds of the whole-map tours (one TSP each) against their number of points, "
        "with a fitted growth `seconds = c · n^k`:",
        "",
        *(f"- {line}" for line in fits),
        "",
    ]
    out += ["The thesis's claim that the TSP's time grows linearly, against these fits: "
            f"[{EVIDENCE_PAGE}]({EVIDENCE_PAGE}#{ANOMALIES_ANCHOR}).", ""]
    if chart:
        out += [f"![TSP seconds against points]({chart})", ""]
    return out


# -- 5. the survey grid ------------------------------------------------------------------


def _lawn_section(inputs: BeyondInputs) -> list[str]:
    out = ["## 5. The survey grid a pilot would fly instead (`merge=lawnmower`)", ""]
    rows, blocked = [], []
    for env, a in _cfgs(inputs):
        lm = _job_rows(inputs.beyond, job_name(env, a, Method.lawnmower))
        if lm.empty:
            continue
        whole = job_best(_job_rows(inputs.thesis, job_name(env, a, Method.whole_map)))
        ref = "—" if whole is None else f"{_cost(whole)} ({_flight(whole['flight_s'])} s)"
        ok = lm[lm["ok"]].sort_values("two_level")
        for r in ok.itertuples(index=False):
            rows.append([env, alpha_label(a), f"h{int(r.two_level)}", fmt_cost(float(r.cost)),
                         _flight(r.flight_s), str(int(r.n_points)),
                         _pct(100.0 * float(r.coverage)), ref])
        levels = sorted(int(v) for v in lm.loc[~lm["ok"], "two_level"])
        if levels:
            blocked.append(f"{env} {alpha_label(a)}: " + ", ".join(f"h{v}" for v in levels))
    if not rows:
        return [*out, "Not run: no `merge=lawnmower` job in the beyond campaign.", ""]
    out += [
        "The boustrophedon pattern of ground-station survey tools, lines and photos spaced "
        "by the square inscribed in the camera's ground footprint, at each level where it "
        "is collision-free (a level above the tallest obstacle is added to the map for "
        "it), judged by the same sensing model: its length (cells), estimated flight time, "
        "photos and the share of the ground cells it sees (cells under roofs and in "
        "occlusion are missed), next to dicpp's whole-map tour, which sees every cell:",
        "",
        *_table(["Env", "α", "Level", "Length", "Flight (s)", "Photos", "Ground seen",
                 "dicpp whole map: cost (flight s)"], rows, "lll" + "r" * 5),
    ]
    if blocked:
        out += ["Levels where the sweep would hit an obstacle (no row): "
                + "; ".join(blocked) + ".", ""]
    return [*out, *_hybrid_lines(inputs)]


def _hybrid_lines(inputs: BeyondInputs) -> list[str]:
    """The survey + AGP (equal coverage) table: each map and FOV's best level."""
    rows, ratios = [], []
    for env, a in _cfgs(inputs):
        hy = _job_rows(inputs.beyond, job_name(env, a, Method.survey_hybrid))
        best = job_best(hy)
        if best is None:
            continue
        whole = job_best(_job_rows(inputs.thesis, job_name(env, a, Method.whole_map)))
        ratio = math.nan if whole is None else float(best["cost"]) / float(whole["cost"])
        n_ok = int(hy["ok"].sum())
        if math.isfinite(ratio):
            ratios.append(ratio)
        rows.append([env, alpha_label(a), pair_label(int(best["two_level"])),
                     fmt_cost(float(best["cost"])), _flight(best["flight_s"]),
                     str(int(best["n_points_zone1"])), str(int(best["n_points_zone2"])),
                     _pct(100.0 * float(best["coverage"])), _cost(whole),
                     "—" if not math.isfinite(ratio) else f"{ratio:.3f}",
                     f"{n_ok} of {len(hy)}"])  # fmt: skip
    head = ["### Survey + AGP (equal coverage, `merge=survey_hybrid`)", ""]
    if not rows:
        return [*head, "Not run: no `merge=survey_hybrid` job in the beyond campaign.", ""]
    return [
        *head,
        "The hybrid of Galceran et al. (the thesis's bibliography): the same survey lines "
        "at a level of the map itself (every flight level h planned, the best kept; photos "
        "inside obstacles dropped, legs flown along Theta* paths), then the Art Gallery "
        "over the ground cells they miss (at h, then at K = 1 for what h leaves) with the "
        "TSP over those points, the two cycles joined by Merge 2 into one tour that sees "
        "every cell (validated like every tour). Against dicpp's whole-map tour at the "
        "same coverage; ratio = survey + AGP / whole map:",
        "",
        *_table(["Env", "α", "Levels", "Cost", "Flight (s)", "Survey photos", "AGP points",
                 "Ground seen", "dicpp whole map", "Ratio", "Levels ok"], rows,
                "lll" + "r" * 8),
        *_ratio_words(ratios),
    ]


def _ratio_words(ratios: list[float]) -> list[str]:
    """One sentence on the ratios of the survey + AGP table (nothing when there are none)."""
    if not ratios:
        return []
    above = sum(r > 1.0 for r in ratios)
    return [f"At equal coverage the survey + AGP tour costs {min(ratios):.2f} to "
            f"{max(ratios):.2f} times dicpp's whole-map tour, more on {above} of "
            f"{len(ratios)} map × FOV pairs.", ""]


def _flight(seconds) -> str:
    v = float(seconds)
    return "—" if not math.isfinite(v) else f"{v:.0f}"


def beyond_markdown(inputs: BeyondInputs, findings: Callable[[Stored], list[Finding]],
                    chart: str | None = None, division: Sequence[str] = ()) -> str:
    """The whole page (module docstring); ``findings`` checks the thesis's six on a campaign,
    ``chart`` is the relative path of the TSP-seconds scatter plot, if one was drawn, and
    ``division`` the lines of the automatic-division section
    (`dicpp.report.division.division_section`)."""
    lines = [
        "# Beyond the thesis",
        "",
        "Options beside the faithful methods, never replacements, each on the thesis's "
        "maps and fields of view. Generated by `python -m dicpp.report` from the stored "
        "results only. Costs in cells.",
        "",
        *_reopt_section(inputs),
        *_prune_section(inputs),
        *_agp_section(inputs),
        *_exact_section(inputs, findings, chart),
        *_lawn_section(inputs),
        *division,
    ]
    return "\n".join(lines).rstrip() + "\n"


# -- writing ------------------------------------------------------------------------------


def write_beyond(out_dir: str | Path, inputs: BeyondInputs, levels: dict[str, int], *,
                 dpi: float = 150) -> list[Path]:
    """Write ``beyond.md`` (and the exact regime's chart) into ``out_dir``; the paths."""
    out_dir = Path(out_dir)
    written: list[Path] = []
    chart = None
    if inputs.exact is not None:
        fig = tsp_chart({"default": tsp_points(inputs.thesis.rows),
                         "exact": tsp_points(inputs.exact.rows)})
        for ext in ("png", "pdf"):
            written.append(save_figure(fig, out_dir / "charts" / f"exact_tsp_seconds.{ext}",
                                       dpi=dpi))
        chart = "charts/exact_tsp_seconds.png"

    def findings(stored: Stored) -> list[Finding]:
        summary = summary_frame(stored.rows)
        return check_findings(summary.assign(**job_times(summary, stored)), levels=levels)

    division, figures = division_section(inputs.thesis, inputs.beyond, out_dir)
    page = out_dir / "beyond.md"
    write_text_atomic(page, beyond_markdown(inputs, findings, chart, division))
    return [page, *written, *figures]
