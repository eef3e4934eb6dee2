"""The thesis's six findings (its Chapter 5 conclusions), checked against a table of best tours.

`check_findings` reads one row per (env, alpha_deg, method) with the columns
env, alpha_deg, method, cost, single_level, two_level, seconds, n_points (the
minimum-cost tour of that method; `dicpp.report.tables.summary_frame` for our
results, `dicpp.report.thesis.ThesisData.findings_frame` for the thesis's), and
returns one `Finding` per claim. A claim is a set of comparisons, each agreeing,
contradicting or (claim 3) a tie; its verdict is "holds" when every comparison
agrees with it, "fails" when every one contradicts it, "tie" when every one is a
tie, "partly (k of n)" or "partly (k of n, t ties)" otherwise, and "not testable"
when the data has none (a method or a second FOV missing, times not published, or
the number of flight levels not given).

The comparisons:

1. per environment x FOV: best Merge 2 cost <= best Merge 1 cost;
2. per environment x FOV: Merge 1's time < Merge 2's time;
3. per environment x FOV: the divided map's time < the whole-map time. The divided
   map is the Merge 2 job (Merge 1's when there is no Merge 2): the two merges share
   every stage but the few milliseconds of merging (claim 2), so comparing both with
   the whole map would count one comparison twice. With work counts in both jobs
   (``table_work``, `dicpp.report.stored.job_work`) they decide, and times are only
   printed: the evidence page's rule on one unit (`work_comparison`): a counter equal
   on both sides says nothing, one only the division does is more work, the merge's
   evaluations are not judged; faster when no counter is above 1 and one below,
   slower the other way round, else a tie.
   Without them the table times decide, and when the jobs' repeated timings
   (``table_seconds_lo`` / ``_hi``, campaign ``timing``) overlap the difference is
   inside the spread: a tie;
4. per environment and method, narrowest vs widest FOV: the wider one has fewer
   covering points (when known) and takes less time;
5. per environment, merge and FOV: with the narrowest FOV (60 deg in the thesis)
   both heights of the best tour are high, with the widest (85 deg) both are low
   or middle. With flight levels 1..L of that environment (``levels``), "high"
   means above (L + 1) / 2 (levels 4 and 5 of 1..5), "low or middle" the others.
   L is a property of the map, not of the best tours: it must be given, because
   the best tours may all avoid the top level;
6. per environment x FOV: the TSP over the union costs less than both merges.

Times of claim 2: when the summary has a ``merge_seconds`` column (our results:
the merge stage of the job, ``done.json`` ``stage_seconds["merge"]``) the two
merges' stage times are compared, printed in milliseconds. The Merge 1 and Merge 2
jobs of one environment x FOV share every other stage (coverage sets, Art Gallery,
Theta*, the zone TSPs) through the stage cache, and cached stages count at their
cold cost, so their whole-table times differ only by the merge stage: a few
milliseconds in tens of seconds, which a whole-table comparison would print as
"22.5 s vs 22.5 s". Without it (the thesis publishes only the best tours' times,
Tables 5.8-5.10) the times of claims 3-4 are compared.

Times of claims 3-4: when the summary has a ``table_seconds`` column (our results:
the job's time for its whole grid, every stage once, cached stages at their cold
cost) that is what is compared, because it is what a method costs to produce its
table; a single best tour's time is mostly its shares of stages that every method
shares (sensing, Theta*), so comparing it would compare noise. Without that column
the best tour's ``seconds`` are compared.

Examples
--------
>>> import pandas as pd
>>> s = pd.DataFrame({"env": ["A", "A"], "alpha_deg": [60.0, 60.0],
...                   "method": ["merge1", "merge2"], "cost": [10.0, 9.0],
...                   "single_level": [5, 5], "two_level": [4, 4],
...                   "seconds": [1.0, 2.0], "n_points": [7, 7]})
>>> f = check_findings(s, levels=5)
>>> f[0].verdict, f[1].verdict, f[2].verdict, f[4].verdict
('holds', 'holds', 'not testable', 'not testable')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pandas as pd

from dicpp.planning.grid import fmt_cost, pair_label, single_label
from dicpp.planning.options import Method
from dicpp.report.bootstrap import work_ratios, work_side
from dicpp.report.data import METHOD_LABELS, METHOD_ORDER, alpha_label, fmt_seconds

__all__ = ["CLAIMS", "Finding", "check_findings", "verdict", "work_comparison"]

CLAIMS: tuple[str, ...] = (
    "Merge 2 costs no more than Merge 1 for every environment x FOV",
    "Merge 1 is faster than Merge 2",
    "Dividing the map is faster than planning the whole map",
    "The larger FOV needs fewer covering points and less time",
    "With 60° the best heights are high; with 85° they are low or middle",
    "The TSP over the union costs less than either merge",
)
#: The thesis's two merges of zone tours (claims 3, 5 and 6 compare them with the others).
_MERGES = (Method.merge1, Method.merge2)


@dataclass(frozen=True)
class Finding:
    """One claim of the thesis and what the numbers say about it.

    Attributes
    ----------
    number : int
        1..6, the order of `CLAIMS`.
    claim : str
    verdict : str
        "holds", "fails", "partly (k of n)" or "not testable".
    evidence : list of str
        One entry per comparison, marked "✓" (agrees) or "✗" (contradicts), or the
        reason the claim could not be tested.
    """

    number: int
    claim: str
    verdict: str
    evidence: list[str] = field(default_factory=list)

    def line(self) -> str:
        """``3. claim: **holds**. A 60°: ...; B 60°: ...``"""
        ev = "; ".join(self.evidence)
        return f"{self.number}. {self.claim}: **{self.verdict}**." + (f" {ev}" if ev else "")


def verdict(results: list[bool | None]) -> str:
    """Verdict of a list of comparisons: True agrees, False contradicts, None is a tie.

    Examples
    --------
    >>> verdict([True, True]), verdict([False]), verdict([True, False, False]), verdict([])
    ('holds', 'fails', 'partly (1 of 3)', 'not testable')
    >>> verdict([True, None, False]), verdict([None, None])
    ('partly (1 of 3, 1 tie)', 'tie')
    """
    if not results:
        return "not testable"
    n = len(results)
    k = sum(r is True or (r is not None and bool(r)) for r in results)
    ties = sum(r is None for r in results)
    if k == n:
        return "holds"
    if ties == n:
        return "tie"
    if k == 0 and ties == 0:
        return "fails"
    return f"partly ({k} of {n}" + (f", {ties} tie{'s' if ties > 1 else ''})" if ties else ")")


def _mark(ok: bool | None) -> str:
    return "=" if ok is None else "✓" if ok else "✗"


def _finite(v) -> bool:
    return v is not None and isinstance(v, int | float) and math.isfinite(v)


def _index(summary: pd.DataFrame) -> dict[tuple[str, float, str], dict]:
    out = {}
    for r in summary.to_dict("records"):
        out[(str(r["env"]), float(r["alpha_deg"]), str(r["method"]))] = r
    return out


def _configs(idx) -> list[tuple[str, float]]:
    return sorted({(e, a) for e, a, _ in idx})


def _finding(n: int, results: list[tuple[bool, str]], why_none: str) -> Finding:
    ok = [r for r, _ in results]
    ev = [f"{_mark(r)} {t}" for r, t in results] if results else [why_none]
    return Finding(n, CLAIMS[n - 1], verdict(ok), ev)


def _f1(idx) -> Finding:
    res = []
    for env, a in _configs(idx):
        m1, m2 = idx.get((env, a, Method.merge1)), idx.get((env, a, Method.merge2))
        if m1 and m2 and _finite(m1["cost"]) and _finite(m2["cost"]):
            res.append((m2["cost"] <= m1["cost"] + 1e-9,
                        f"{env} {alpha_label(a)}: Merge 2 {fmt_cost(m2['cost'])} vs "
                        f"Merge 1 {fmt_cost(m1['cost'])}"))
    return _finding(1, res, "no environment x FOV has feasible tours of both merges")


def _t(row: dict) -> float:
    """The time compared for claims 3-4, and 2 without merge seconds (module docstring)."""
    t = row.get("table_seconds", math.nan)
    return float(t) if _finite(t) else float(row["seconds"])


def _merge_t(row: dict) -> float:
    """The merge stage's seconds of claim 2, nan when not known (module docstring)."""
    t = row.get("merge_seconds", math.nan)
    return float(t) if _finite(t) else math.nan


def _f2(idx) -> Finding:
    res = []
    for env, a in _configs(idx):
        m1, m2 = idx.get((env, a, Method.merge1)), idx.get((env, a, Method.merge2))
        if not (m1 and m2):
            continue
        s1, s2 = _merge_t(m1), _merge_t(m2)
        if math.isfinite(s1) and math.isfinite(s2):
            res.append((s1 < s2, f"{env} {alpha_label(a)}: merge stage Merge 1 "
                                 f"{1e3 * s1:.3f} ms vs Merge 2 {1e3 * s2:.3f} ms"))
        elif _finite(_t(m1)) and _finite(_t(m2)):
            res.append((_t(m1) < _t(m2),
                        f"{env} {alpha_label(a)}: Merge 1 {fmt_seconds(_t(m1))} s vs "
                        f"Merge 2 {fmt_seconds(_t(m2))} s"))
    return _finding(2, res, "no environment x FOV has times of both merges")


def work_comparison(divided: dict[str, int], whole: dict[str, int]) -> bool | None:
    """Does the division do less work (True), more (False) or neither (None)? (claim 3)

    The evidence page's rule on one unit (`dicpp.report.bootstrap.work_ratios` and
    `work_side`): a counter within 1 % on both sides says nothing, one only the division
    does is more work, the merge's evaluations are not judged; faster when no judged
    ratio is above 1 and one is below, slower the other way round.

    >>> work_comparison({"work_tsp_moves": 5, "work_merge_evaluations": 9},
    ...                 {"work_tsp_moves": 8, "work_merge_evaluations": 0})
    True
    >>> work_comparison({"work_a": 5, "work_b": 9}, {"work_a": 8, "work_b": 3}) is None
    True
    >>> work_comparison({"work_a": 5, "work_b": 9}, {"work_a": 5, "work_b": 0})
    False
    """
    side = work_side([ci for _, ci in work_ratios([divided], [whole]).values()])
    return {"faster": True, "slower": False}.get(side)


def _work(row: dict) -> dict[str, int]:
    w = row.get("table_work")
    return w if isinstance(w, dict) else {}


def _spread(row: dict) -> tuple[float, float]:
    lo, hi = row.get("table_seconds_lo", math.nan), row.get("table_seconds_hi", math.nan)
    if _finite(lo) and _finite(hi):
        return float(lo), float(hi)
    return _t(row), _t(row)


def _f3_one(r: dict, w: dict) -> tuple[bool | None, str]:
    """Claim 3 on one environment x FOV: the divided job ``r`` against the whole map ``w``."""
    times = f"{fmt_seconds(_t(r))} s vs whole map {fmt_seconds(_t(w))} s"
    wr, ww = _work(r), _work(w)
    if wr and ww:
        return work_comparison(wr, ww), f"{times}; judged on work counts"
    (rlo, rhi), (wlo, whi) = _spread(r), _spread(w)
    if rhi < wlo:
        return True, times
    if rlo > whi:
        return False, times
    if rlo == rhi and wlo == whi:  # one timing each, equal
        return None, times
    return None, f"{times} (inside the repeats' spread: {fmt_seconds(rlo)}–" \
                 f"{fmt_seconds(rhi)} s vs {fmt_seconds(wlo)}–{fmt_seconds(whi)} s)"


def _f3(idx) -> Finding:
    res = []
    for env, a in _configs(idx):
        w = idx.get((env, a, Method.whole_map))
        if not (w and _finite(_t(w))):
            continue
        for m in (Method.merge2, Method.merge1):
            r = idx.get((env, a, m))
            if r and _finite(_t(r)):
                ok, text = _f3_one(r, w)
                res.append((ok, f"{env} {alpha_label(a)}: divided ({METHOD_LABELS[m]}) {text}"))
                break
    return _finding(3, res, "no whole-map time next to a merge time (the thesis publishes "
                            "no whole-map time)")


def _f4(idx) -> Finding:
    res = []
    alphas = sorted({a for _, a, _ in idx})
    if len(alphas) >= 2:
        lo, hi = alphas[0], alphas[-1]
        envs = sorted({e for e, _, _ in idx})
        methods = sorted({m for _, _, m in idx}, key=list(METHOD_ORDER).index)
        for env in envs:
            for m in methods:
                n, w = idx.get((env, lo, m)), idx.get((env, hi, m))
                if not (n and w and _finite(_t(n)) and _finite(_t(w))):
                    continue
                pts = n["n_points"] >= 0 and w["n_points"] >= 0
                ok = _t(w) < _t(n)
                text = f"{env} {METHOD_LABELS[m]}: "
                if pts:
                    ok = ok and w["n_points"] < n["n_points"]
                    text += (f"{alpha_label(hi)} {w['n_points']} points, "
                             f"{fmt_seconds(_t(w))} s vs {alpha_label(lo)} "
                             f"{n['n_points']} points, {fmt_seconds(_t(n))} s")
                else:
                    text += (f"{alpha_label(hi)} {fmt_seconds(_t(w))} s vs "
                             f"{alpha_label(lo)} {fmt_seconds(_t(n))} s "
                             "(points not known)")
                res.append((ok, text))
    return _finding(4, res, "needs two FOVs with times of the same method")


def _levels_of(levels: dict[str, int] | int | None, env: str) -> int | None:
    if levels is None:
        return None
    if isinstance(levels, dict):
        v = levels.get(env)
        return None if v is None else int(v)
    return int(levels)


def _f5(idx, levels: dict[str, int] | int | None) -> Finding:
    res = []
    alphas = sorted({a for _, a, _ in idx})
    if len(alphas) >= 2:
        lo, hi = alphas[0], alphas[-1]
        for env, a in _configs(idx):
            top = _levels_of(levels, env)
            if a not in (lo, hi) or top is None:
                continue
            cut = (top + 1) / 2
            for m in _MERGES:
                r = idx.get((env, a, m))
                if not (r and _finite(r["cost"])):
                    continue
                hs = [r["single_level"], r["two_level"]]
                ok = all(h > cut for h in hs) if a == lo else all(h <= cut for h in hs)
                want = "high" if a == lo else "low/middle"
                res.append((ok, f"{env} {alpha_label(a)} {METHOD_LABELS[m]}: "
                                f"{single_label(r['single_level'])}, Two "
                                f"{pair_label(r['two_level'])} "
                                f"(want {want} of h1..h{top})"))
    why = ("needs two FOVs with feasible merged tours" if levels is not None
           else "the number of flight levels of the environments was not given")
    return _finding(5, res, why)


def _f6(idx) -> Finding:
    res = []
    for env, a in _configs(idx):
        t = idx.get((env, a, Method.tsp_union))
        ms = [idx.get((env, a, m)) for m in _MERGES]
        if not (t and _finite(t["cost"])) or not all(m and _finite(m["cost"]) for m in ms):
            continue
        res.append((all(t["cost"] < m["cost"] for m in ms),
                    f"{env} {alpha_label(a)}: TSP {fmt_cost(t['cost'])} vs Merge 1 "
                    f"{fmt_cost(ms[0]['cost'])}, Merge 2 {fmt_cost(ms[1]['cost'])}"))
    return _finding(6, res, "no environment x FOV has feasible tours of the TSP and both merges")


def check_findings(
    summary: pd.DataFrame, *, levels: dict[str, int] | int | None = None
) -> list[Finding]:
    """The six findings (`CLAIMS`) on a table of best tours (module docstring).

    Parameters
    ----------
    summary : DataFrame
        One best tour per (env, alpha_deg, method) (module docstring); optional
        columns ``merge_seconds`` (claim 2) and ``table_seconds`` (claims 3-4).
    levels : dict of str to int, or int, optional
        Number L of flight levels (1..L) of each environment, or one L for all;
        claim 5 needs it (an environment missing from the dict is not tested).

    Returns
    -------
    list of Finding
        Claims 1..6 in order.
    """
    idx = _index(summary)
    return [_f1(idx), _f2(idx), _f3(idx), _f4(idx), _f5(idx, levels), _f6(idx)]
