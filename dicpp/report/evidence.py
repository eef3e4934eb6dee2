"""The report's evidence page: does dividing pay, with intervals; fair baselines; anomalies.

`evidence_markdown` answers the thesis's question, "does dividing the map pay?",
once per environment x FOV and regime, from the stored rows only:

* **divided** is the Merge 2 job; Merge 1 shares every stage with it but the few
  milliseconds of merging (finding 2), so it is not a separate comparison. **Whole
  map** is the ``whole_map`` job of the same settings.
* A job's **cost** is its best ``ok`` tour (`dicpp.report.data.job_best`), its
  **time** its table time (`dicpp.report.stored.table_time`: every stage once, the
  median of its repeats when it has them) and its **work** its counts
  ``work_<stage>_<what>`` (`dicpp.report.stored.job_work`; rows of an older run
  have none, and the page says "no work counts").
* A **unit** is a pair of jobs planned both ways: a seed (campaign ``seeds``: A, B, C
  x 60/85 deg x seeds 0..9), a generated map (campaign ``family``, maps F00..F29,
  one verdict per FOV over all maps), or the one run of a campaign of one seed
  (``thesis``, ``thesis_exact``, the pruned jobs of ``beyond``: n = 1, no interval).
* The **ratios** are divided over whole map (ratio of sums over the units) with a 95 %
  paired percentile bootstrap interval (`dicpp.report.bootstrap.ratio_interval`).
  The time axis of the verdict is the work when every unit has work counts
  (`dicpp.report.bootstrap.work_ratios` and `work_side`: a counter equal on both
  sides in every unit says nothing, one only the division does is more work, the
  merge's evaluations are not judged; faster when no counter's interval lies above 1
  and one below, slower the other way round), else the seconds. Campaign ``timing``
  (the thesis's jobs timed 3 times) judges the seconds, as the range of the ratio
  over the repeats' spread: a difference inside the spread is a tie.
* The **verdict** is `dicpp.report.bootstrap.verdict`: "pays", "does not pay", "tie".

Then the fair baselines (a division that only shaves off a strip, and the division
search against a whole map given the same compute: best of k seeds) and the thesis's
anomalies, each handled once (`dicpp.report.anomalies`); the other pages link here.
A campaign that is not stored is named with the command that writes it.

(The module passes 500 lines: the comparisons, the tables and the sentences that
print them read the same `Comparison`, so one file shows how each verdict is reached.)

Examples
--------
>>> print(fmt_ratio(0.9123, (0.9, 0.93), 10))
0.912 [0.900, 0.930]
>>> print(fmt_ratio(0.9123, (0.9123, 0.9123), 1))
0.912 (n = 1)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from dicpp.campaign.config import job_name
from dicpp.planning.options import Method
from dicpp.report.anomalies import AnomalyInputs, anomalies
from dicpp.report.bootstrap import (
    LEVEL,
    N_RESAMPLES,
    SEED,
    TIE_TOLERANCE,
    cost_side,
    envelope,
    ratio_interval,
    time_side,
    verdict,
    work_ratios,
    work_side,
)
from dicpp.report.data import alpha_label, fmt_seconds, job_best
from dicpp.report.division import STRIP_RULE
from dicpp.report.links import ANOMALIES_ANCHOR, EVIDENCE_PAGE
from dicpp.report.spans import how_long_lines
from dicpp.report.stored import Stored, TableTime, job_work, table_time
from dicpp.report.thesis import ThesisData

__all__ = ["ANOMALIES_ANCHOR", "EVIDENCE_CAMPAIGNS", "PAGE", "REPRODUCE", "Comparison",
           "EvidenceInputs", "Job", "best_of_k", "compare", "evidence_markdown",
           "work_table",
           "fmt_ratio", "frame", "jobs_of", "summary_lines"]

#: The page's file name in the report folder (`dicpp.report.links`).
PAGE = EVIDENCE_PAGE
#: The campaigns of the page beyond the thesis's own (``results/raw/<name>``).
EVIDENCE_CAMPAIGNS = ("seeds", "family", "timing")
#: The command that writes them.
REPRODUCE = "make reproduce-evidence"
_DIV, _WHOLE = Method.merge2, Method.whole_map
#: The tie tolerance as the page prints it ("1 %").
_TOL = f"{TIE_TOLERANCE * 100:g} %"


@dataclass(frozen=True)
class Job:
    """One stored job as the page reads it (module docstring)."""

    campaign: str
    job: str
    env: str
    alpha_deg: float
    method: str
    seed: int
    cost: float
    time: TableTime
    work: dict[str, int] = field(default_factory=dict)


def jobs_of(stored: Stored | None) -> list[Job]:
    """Every job of ``stored`` with its best cost, table time and work counts."""
    if stored is None or stored.rows.empty:
        return []
    out = []
    for (campaign, job), rows in stored.rows.groupby(["campaign", "job"], sort=True):
        first = rows.iloc[0]
        best = job_best(rows)
        done = stored.jobs.get((str(campaign), str(job)))
        out.append(Job(str(campaign), str(job), str(first["env"]), float(first["alpha_deg"]),
                       str(first["method"]), int(first["seed"]),
                       math.nan if best is None else float(best["cost"]),
                       table_time(done), job_work(done, rows)))
    return out


@dataclass(frozen=True)
class Comparison:
    """Divided against whole map on one environment x FOV of one regime.

    Attributes
    ----------
    env : str
        The environment, or "family" (one verdict over the generated maps).
    alpha_deg : float
    n : int
        Paired units.
    cost, time : (float, (float, float))
        Ratio (divided / whole map) and its interval.
    work : dict of str to (float, (float, float))
        Ratio and interval of every judged work counter (`work_ratios`; {}: no work counts).
    time_axis : str
        "work", "seconds" or "repeats" (what the verdict's time axis is).
    verdict : str
    dropped : tuple of str
        The units left out because one side is missing (a job stopped or failed before
        it stored rows) or has no finite cost or time: named, never silently dropped.
    """

    env: str
    alpha_deg: float
    n: int
    cost: tuple[float, tuple[float, float]]
    time: tuple[float, tuple[float, float]]
    work: dict[str, tuple[float, tuple[float, float]]]
    time_axis: str
    verdict: str
    dropped: tuple[str, ...] = ()

    @property
    def time_side(self) -> str:
        """"faster", "slower" or "same time" on the verdict's time axis (`work_side`)."""
        if self.time_axis == "work":
            return work_side([ci for _, ci in self.work.values()])
        return time_side(self.time_interval)

    @property
    def time_interval(self) -> tuple[float, float]:
        """The interval the verdict's time axis is judged on."""
        if self.time_axis == "work":
            return envelope([ci for _, ci in self.work.values()])
        return self.time[1]


def _ratio(d: Sequence[float], w: Sequence[float]) -> tuple[float, tuple[float, float]]:
    sd, sw = float(np.sum(d)), float(np.sum(w))
    r = sd / sw if sw > 0 else math.nan
    return r, ratio_interval(d, w)


def compare(pairs: Sequence[tuple[Job, Job]], env: str, alpha: float, *,
            repeats: bool = False, dropped: Sequence[str] = ()) -> Comparison | None:  # fmt: skip
    """The `Comparison` of paired (divided, whole-map) jobs; None without a usable pair.

    ``dropped``: units already known to be missing on one side (`Comparison.dropped`).
    ``repeats``: the time axis is the ratio over the repeats' spread (campaign
    ``timing``, one pair, both jobs timed more than once), work counts or not: from the
    fastest divided over the slowest whole map to the slowest over the fastest.

    >>> t = TableTime(2.0, 2.0, 2.0, 1)
    >>> d = [Job("s", f"d{i}", "A", 60.0, "merge2", i, c, t) for i, c in enumerate((9, 10))]
    >>> w = [Job("s", f"w{i}", "A", 60.0, "whole_map", i, 10.0, TableTime(4.0, 4.0, 4.0, 1))
    ...      for i in range(2)]
    >>> c = compare(list(zip(d, w)), "A", 60.0)
    >>> c.n, round(c.cost[0], 3), c.time[0], c.time_axis, c.verdict
    (2, 0.95, 0.5, 'seconds', 'pays')
    """
    ok = [(d, w) for d, w in pairs if all(math.isfinite(x) for x in
                                          (d.cost, w.cost, d.time.seconds, w.time.seconds))]
    dropped = tuple(sorted({*dropped, *(_unit_name(d) for d, w in pairs if (d, w) not in ok)}))
    if not ok:
        return None
    cost = _ratio([d.cost for d, _ in ok], [w.cost for _, w in ok])
    time = _ratio([d.time.seconds for d, _ in ok], [w.time.seconds for _, w in ok])
    work: dict[str, tuple[float, tuple[float, float]]] = {}
    if all(d.work and w.work for d, w in ok):
        work = work_ratios([d.work for d, _ in ok], [w.work for _, w in ok])
    axis = "work" if work else "seconds"
    if repeats and len(ok) == 1:
        # the timing campaign is there for its spread: it judges the seconds even when
        # the jobs have work counts (those are judged over seeds and maps)
        d, w = ok[0]
        if w.time.lo > 0 and d.time.repeats > 1 and w.time.repeats > 1:
            time = (time[0], (d.time.lo / w.time.hi, d.time.hi / w.time.lo))
            axis = "repeats"
    c = Comparison(env, alpha, len(ok), cost, time, work, axis, "")
    return Comparison(env, alpha, len(ok), cost, time, work, axis,
                      verdict(cost[1], c.time_interval, side=c.time_side), dropped)


def fmt_ratio(r: float, ci: tuple[float, float], n: int) -> str:
    """``0.912 [0.900, 0.930]``, or ``0.912 (n = 1)`` without an interval."""
    if not math.isfinite(r):
        return "—"
    if n <= 1:
        return f"{r:.3f} (n = 1)"
    return f"{r:.3f} [{ci[0]:.3f}, {ci[1]:.3f}]"


# -- the regimes ----------------------------------------------------------------------


def _unit_name(j: Job) -> str:
    return j.env if j.campaign == "family" else f"seed {j.seed}"


def _pairs_by(jobs: list[Job], key) -> dict[tuple, tuple[list[tuple[Job, Job]], list[str]]]:
    """(divided, whole) pairs grouped by ``key(job)`` -> (config, unit), with the units
    of each config that only one side has (named by `_unit_name`)."""
    div = {key(j): j for j in jobs if j.method == _DIV}
    whole = {key(j): j for j in jobs if j.method == _WHOLE}
    out: dict[tuple, tuple[list[tuple[Job, Job]], list[str]]] = {}
    for k in sorted(set(div) | set(whole)):
        cfg, _unit = k
        pairs, missing = out.setdefault(cfg, ([], []))
        if k in div and k in whole:
            pairs.append((div[k], whole[k]))
        else:
            missing.append(_unit_name(div.get(k) or whole[k]))
    return out


def _by_seed(j: Job):
    return ((j.env, j.alpha_deg), j.seed)


def _by_map(j: Job):
    return (("family", j.alpha_deg), j.env)


def _comparisons(jobs: list[Job], key, *, repeats: bool = False) -> list[Comparison]:
    out = []
    for (env, alpha), (pairs, missing) in _pairs_by(jobs, key).items():
        c = compare(pairs, env, alpha, repeats=repeats, dropped=missing)
        if c is not None:
            out.append(c)
    return out


def _pruned_jobs(beyond: Stored | None) -> list[Job]:
    """The beyond campaign's pruned Merge 2 and whole-map jobs (named ``-pruned``)."""
    names = {job_name(e, a, m, prune=True) for e in ("A", "B", "C") for a in (60.0, 85.0)
             for m in (_DIV, _WHOLE)}
    return [j for j in jobs_of(beyond) if j.job in names]


def _cell(c: Comparison) -> list[str]:
    work = ("no work counts" if not c.work else
            f"{fmt_ratio(*envelope_point(c), c.n)} over {len(c.work)} counters: "
            f"{work_side([ci for _, ci in c.work.values()])}")  # the work's own side
    # the repeats' range is an interval of one pair (n = 1)
    time = (fmt_ratio(*c.time, 2) + " over the repeats" if c.time_axis == "repeats"
            else fmt_ratio(*c.time, c.n))
    n = str(c.n) + (f" ({len(c.dropped)} not measured: {', '.join(c.dropped)})"
                    if c.dropped else "")
    return [c.env, alpha_label(c.alpha_deg), n, fmt_ratio(*c.cost, c.n), time, work,
            c.time_axis, f"**{c.verdict}**"]


def envelope_point(c: Comparison) -> tuple[float, tuple[float, float]]:
    """The work counters' ratios as one: the largest ratio and the envelope interval."""
    return max(r for r, _ in c.work.values()), envelope([ci for _, ci in c.work.values()])


def _verdict_table(cs: list[Comparison]) -> list[str]:
    head = ["Env", "FOV", "n", "Cost ratio", "Time ratio (s)", "Work ratio (largest)",
            "Time judged on", "Verdict"]
    return ["| " + " | ".join(head) + " |", "|---|---|---:|---:|---:|---:|---|---|",
            *("| " + " | ".join(_cell(c)) + " |" for c in cs), ""]


def _sentence(what: str, cs: list[Comparison]) -> str:
    """What a regime's verdicts say, in words, from the numbers."""
    counts = {v: [f"{c.env} {alpha_label(c.alpha_deg)}" for c in cs if c.verdict == v]
              for v in ("pays", "does not pay", "tie")}
    parts = [f"{v} on {len(names)} of {len(cs)} ({', '.join(names)})"
             for v, names in counts.items() if names]
    cheaper = sum(cost_side(c.cost[1]) == "cheaper" for c in cs)
    dearer = sum(cost_side(c.cost[1]) == "dearer" for c in cs)
    faster = sum(c.time_side == "faster" for c in cs)
    slower = sum(c.time_side == "slower" for c in cs)
    return (f"{what}: dividing {'; '.join(parts)}. The divided tour is cheaper beyond the "
            f"{_TOL} tolerance on {cheaper} and dearer on {dearer}; it is "
            f"faster on {faster} and slower on {slower} (time axis as in the table).")


@dataclass(frozen=True, eq=False)
class EvidenceInputs:
    """The stored campaigns of the page (None: not stored)."""

    thesis: Stored
    beyond: Stored | None = None
    exact: Stored | None = None
    seeds: Stored | None = None
    family: Stored | None = None
    timing: Stored | None = None


def _regimes(inp: EvidenceInputs) -> list[tuple[str, str, list[Comparison] | None]]:
    """(title, how it was made, comparisons or None when the campaign is missing)."""
    def of(stored, key, **kw):
        return None if stored is None else _comparisons(jobs_of(stored), key, **kw)

    return [
        ("Default TSP regime over seeds", "campaign `seeds`: seeds 0..9 on A, B, C",
         of(inp.seeds, _by_seed)),
        ("Default TSP regime over maps", "campaign `family`: the generated maps, one "
         "verdict per FOV over all of them", of(inp.family, _by_map)),
        ("Default TSP regime, repeated timings", "campaign `timing`: seed 0, each job "
         "timed 3 times", of(inp.timing, _by_seed, repeats=True)),
        ("Default TSP regime, one run", "campaign `thesis`: seed 0", of(inp.thesis, _by_seed)),
        ("Exact TSP regime, one run", "campaign `thesis_exact`: seed 0",
         of(inp.exact, _by_seed)),
        ("Pruned search, one run", "campaign `beyond`, `heights.prune=true` jobs: seed 0",
         None if inp.beyond is None else _comparisons(_pruned_jobs(inp.beyond), _by_seed)),
    ]


def _rules() -> list[str]:
    return [
        "Divided is the Merge 2 job; Merge 1 shares every stage with it but the few "
        "milliseconds of merging (finding 2), so it is not a separate comparison. Ratios "
        "are divided over whole map, summed over the paired units (the same seed or map "
        "planned both ways): cost is the job's best tour, time its table time (every stage "
        "once), work its counts `work_<stage>_<what>`. Intervals: "
        f"{LEVEL * 100:g} % paired percentile bootstrap over the units (every resample when "
        f"there are at most 5 units, else {N_RESAMPLES} drawn with seed {SEED}). "
        "Verdict: **pays** when the cost interval lies at or below "
        f"{1 + TIE_TOLERANCE:g} (cheaper, or dearer by at most {_TOL}) and the "
        "time interval below 1; **does not pay** when the cost interval lies above "
        f"{1 + TIE_TOLERANCE:g} or the time interval above 1; **tie** otherwise. A cost "
        f"within {_TOL} is a tie, not a win: that much is a different "
        "tie-break of the greedy cover. The time axis is the work when every unit has "
        "work counts, else the seconds. On the work, each counter's ratio has its "
        f"interval; a counter whose interval lies within {_TOL} of 1 (the same work "
        "both ways, as the sensing of the same levels) says nothing; the division is "
        "faster when no other counter's interval lies above 1 and one lies below, slower "
        "the other way round, "
        "and neither (a tie) when they disagree. A counter only the division does (the "
        "whole map's count 0) is infinitely more work; the merge's evaluations, the "
        "division's own step of a few milliseconds, are not judged (they are in the "
        "seconds); the timing campaign judges the seconds by the ratio's range over the "
        "repeats, so that a difference inside the spread is a tie. n = 1: one run, no "
        "interval; its verdict is of that run only.",
        "",
    ]


def _range(values: list[float]) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.3f}" if f"{lo:.3f}" == f"{hi:.3f}" else f"{lo:.3f} to {hi:.3f}"


def summary_lines(regimes: list[tuple[str, str, list[Comparison] | None]]) -> list[str]:
    """What the evidence shows, in words: the regimes with intervals first, then the runs
    of one seed, each with its verdict counts and the range of its ratios."""
    stored = [(t, cs) for t, _, cs in regimes if cs]
    if not stored:
        return ["No campaign holds both a Merge 2 and a whole-map job: there is no evidence "
                "either way.", ""]
    with_ci = [(t, cs) for t, cs in stored if any(c.n > 1 or c.time_axis == "repeats"
                                                   for c in cs)]
    out = []
    for t, cs in stored:
        counts = {v: sum(c.verdict == v for c in cs) for v in ("pays", "does not pay", "tie")}
        said = ", ".join(f"{v} on {k}" for v, k in counts.items() if k)
        units = sorted({c.n for c in cs})
        n = f"n = {units[0]}" if len(units) == 1 else f"n = {units[0]} to {units[-1]}"
        out.append(f"- {t} ({n}, {len(cs)} environment x FOV): dividing {said} of {len(cs)}; "
                   f"cost ratio {_range([c.cost[0] for c in cs])}, time ratio "
                   f"{_range([c.time[0] for c in cs])}.")
    lead = ("With intervals: " + "; ".join(t for t, _ in with_ci) + "." if with_ci else
            "Only runs of one seed are stored: their verdicts have no interval and say what "
            "one run did, not what dividing does in general; the campaigns over seeds, maps "
            f"and repeated timings (`{REPRODUCE}`) give the intervals.")
    return ["### What the evidence shows", "", lead, "", *out, ""]


def work_table(cs: list[Comparison]) -> list[str]:
    """Every judged work counter's ratio (divided / whole map) and interval, by column.

    What the work axis of the verdicts weighed: "only divided" is a counter the whole
    map does not do (an infinite ratio), "=" one equal on both sides in every unit
    (`work_side` also leaves out one within the tie tolerance of 1).
    No table when no comparison has work counts.

    >>> c = Comparison("A", 60.0, 2, (1.0, (1.0, 1.0)), (1.0, (1.0, 1.0)),
    ...                {"work_a": (0.5, (0.4, 0.6)), "work_b": (math.inf, (math.inf,) * 2)},
    ...                "work", "tie")
    >>> for line in work_table([c])[2:5]:
    ...     print(line)
    | Env | FOV | a | b |
    |---|---|---:|---:|
    | A | 60° | 0.500 [0.400, 0.600] | only divided |
    """
    names = sorted({k for c in cs for k in c.work})
    if not names:
        return []

    def cell(v) -> str:
        if v is None:
            return ""
        r, ci = v
        if math.isinf(r):
            return "only divided"
        return "=" if ci == (1.0, 1.0) and r == 1.0 else fmt_ratio(r, ci, c.n)

    out = ["Work ratio by counter (divided / whole map, `work_<stage>_<what>` without its "
           "prefix; the merge's evaluations are not judged):", "",
           "| Env | FOV | " + " | ".join(n.removeprefix("work_") for n in names) + " |",
           "|---|---|" + "---:|" * len(names)]
    for c in cs:
        if c.work:
            out.append(f"| {c.env} | {alpha_label(c.alpha_deg)} | "
                       + " | ".join(cell(c.work.get(n)) for n in names) + " |")
    return [*out, ""]


def _verdict_section(inp: EvidenceInputs) -> list[str]:
    regimes = _regimes(inp)
    out = ["## Does dividing pay? One verdict per environment x FOV", "", *_rules(),
           *summary_lines(regimes)]
    missing = []
    for title, how, cs in regimes:
        out += [f"### {title}", "", f"From {how}.", ""]
        if cs is None:
            name = how.split("`")[1]
            missing.append(name)
            out += [f"Not stored: no `{name}` campaign in the raw rows.", ""]
            continue
        if not cs:
            out += ["No environment x FOV has both a Merge 2 and a whole-map job.", ""]
            continue
        out += [*_verdict_table(cs), _sentence(title, cs), "", *work_table(cs)]
    if any(m in EVIDENCE_CAMPAIGNS for m in missing):
        todo = [m for m in missing if m in EVIDENCE_CAMPAIGNS]
        out += [f"Missing campaigns: {', '.join(todo)}; `{REPRODUCE}` runs and publishes "
                "them.", ""]
    return out


# -- fair baselines ---------------------------------------------------------------------


def best_of_k(whole: list[Job], seconds: float) -> tuple[int, float, float] | None:
    """The whole map given ``seconds`` of compute: (k, best cost of seeds 0..k-1, their
    seconds), k the fewest seeds whose summed table times reach ``seconds`` (all seeds,
    short of it, when they never do); None without whole-map jobs.

    >>> t = [TableTime(s, s, s, 1) for s in (3.0, 4.0, 5.0)]
    >>> jobs = [Job("s", f"w{i}", "A", 60.0, "whole_map", i, c, t[i])
    ...         for i, c in enumerate((10.0, 8.0, 7.0))]
    >>> best_of_k(jobs, 6.0)
    (2, 8.0, 7.0)
    """
    ok = sorted((j for j in whole if math.isfinite(j.cost) and math.isfinite(j.time.seconds)),
                key=lambda j: j.seed)
    if not ok:
        return None
    total, best = 0.0, math.inf
    for k, j in enumerate(ok, 1):
        total += j.time.seconds
        best = min(best, j.cost)
        if total >= seconds:
            return k, best, total
    return len(ok), best, total


def _same_compute_section(inp: EvidenceInputs) -> list[str]:
    out = ["## The division search against a whole map given the same compute", "",
           "The automatic division (`env.division=auto`, campaign `beyond`) scores many "
           "candidate divisions and plans the best; the whole map is planned once. Here "
           "the whole map gets as much compute: the best of its first k seeds (campaign "
           "`seeds`), k the fewest whose summed table seconds reach the search's.", ""]
    if inp.seeds is None or inp.beyond is None:
        miss = [n for n, s in (("seeds", inp.seeds), ("beyond", inp.beyond)) if s is None]
        return [*out, f"Not measured: no {' or '.join(f'`{m}`' for m in miss)} campaign "
                f"in the raw rows (`{REPRODUCE}` writes the seeds campaign).", ""]
    seeds, auto = jobs_of(inp.seeds), {j.job: j for j in jobs_of(inp.beyond)}
    rows = ["| Env | FOV | Search cost | Search (s) | k | Best of k whole map | k seeds (s) "
            "| Cost ratio | |", "|---|---|---:|---:|---:|---:|---:|---:|---|"]
    for env, a in sorted({(j.env, j.alpha_deg) for j in seeds}):
        s = auto.get(job_name(env, a, _DIV, division="auto"))
        whole = [j for j in seeds if (j.env, j.alpha_deg, j.method) == (env, a, _WHOLE)]
        b = best_of_k(whole, s.time.seconds) if s is not None else None
        if s is None or b is None or not math.isfinite(s.cost):
            continue
        k, cost, secs = b
        r = s.cost / cost
        rows.append(f"| {env} | {alpha_label(a)} | {s.cost:.2f} | {fmt_seconds(s.time.seconds)}"
                    f" | {k} | {cost:.2f} | {fmt_seconds(secs)} | {r:.3f} | "
                    f"{cost_side((r, r))} |")
    return [*out, *rows, ""]


def strip_lines() -> list[str]:
    """The pointer to the division page's strip rule (`dicpp.report.division`)."""
    return ["## A division that only shaves off a strip", "",
            f"{STRIP_RULE} The automatic divisions are labelled so on `beyond.md` section 6, "
            "and its goal count is given with and without them.", ""]


def evidence_markdown(inp: EvidenceInputs, thesis: ThesisData) -> str:
    """The whole evidence page (module docstring)."""
    out = ["# Research-grade evidence: does dividing pay?", "",
           "Built from the stored rows only; no figure on this page is typed by hand.", ""]
    out += _verdict_section(inp)
    out += strip_lines()
    out += _same_compute_section(inp)
    out += how_long_lines([("thesis", inp.thesis), ("timing", inp.timing),
                           ("seeds", inp.seeds), ("family", inp.family)])
    out += anomalies(AnomalyInputs(inp.thesis, inp.exact, [
        s for s in (inp.beyond, inp.seeds, inp.family, inp.timing) if s is not None]), thesis)
    return "\n".join(out) + "\n"


def frame(cs: list[Comparison]) -> pd.DataFrame:
    """The comparisons as a table (one row each), for tests and notebooks."""
    return pd.DataFrame([{"env": c.env, "alpha_deg": c.alpha_deg, "n": c.n,
                          "cost": c.cost[0], "cost_lo": c.cost[1][0], "cost_hi": c.cost[1][1],
                          "time": c.time[0], "time_lo": c.time[1][0], "time_hi": c.time[1][1],
                          "time_axis": c.time_axis, "verdict": c.verdict} for c in cs])
