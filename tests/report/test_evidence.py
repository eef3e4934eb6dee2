"""The evidence page: the bootstrap against exact enumeration, the verdict rules on
hand-made jobs, the strip rule on hand-made divisions, the page on the committed rows."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dicpp.report.bootstrap import ratio_interval, resample_indices, verdict
from dicpp.report.division import is_strip
from dicpp.report.evidence import (
    EvidenceInputs,
    Job,
    _by_seed,
    _cell,
    _comparisons,
    best_of_k,
    compare,
    evidence_markdown,
)
from dicpp.report.findings import work_comparison
from dicpp.report.stored import Stored, TableTime, job_work, read_stored, table_time
from dicpp.report.thesis import load_thesis

RAW = Path(__file__).resolve().parents[2] / "results" / "raw"


def _multinomial_quantiles(d, w, q):
    """The exact bootstrap distribution by counts: each composition c of n with weight
    n! / prod(c_i!), its ratio sum(c d) / sum(c w); quantiles of the weighted list."""
    n = len(d)
    values = []
    for c in itertools.product(range(n + 1), repeat=n):
        if sum(c) != n:
            continue
        weight = math.factorial(n) // math.prod(math.factorial(k) for k in c)
        r = (sum(ci * di for ci, di in zip(c, d, strict=True))
             / sum(ci * wi for ci, wi in zip(c, w, strict=True)))
        values += [r] * weight
    assert len(values) == n ** n
    return np.quantile(values, q)


def test_the_bootstrap_enumerates_every_resample_exactly():
    d, w = [9.0, 10.5, 8.0, 12.0], [10.0, 10.0, 9.0, 11.0]
    assert resample_indices(4).shape == (256, 4)
    lo, hi = ratio_interval(d, w)
    want = _multinomial_quantiles(d, w, [0.025, 0.975])
    assert (lo, hi) == pytest.approx(tuple(want), abs=1e-12)
    # the drawn bootstrap (forced) is deterministic and close to the exact one
    drawn = ratio_interval(d, w, exhaustive=False)
    assert drawn == ratio_interval(d, w, exhaustive=False)
    assert drawn == pytest.approx((lo, hi), abs=0.01)


def test_the_bootstrap_of_two_units_by_hand():
    # resamples (0,0) 2/4, (0,1) 4/4, (1,0) 4/4, (1,1) 6/4: linear quantiles at
    # positions 0.075 and 2.925 of [0.5, 1, 1, 1.5]
    assert ratio_interval([1.0, 3.0], [2.0, 2.0]) == pytest.approx((0.5375, 1.4625))
    # one unit: the point; equal ratios: the point
    assert ratio_interval([3.0], [4.0]) == (0.75, 0.75)
    assert ratio_interval([1.0] * 12, [2.0] * 12) == (0.5, 0.5)


def test_verdict_rules():
    assert verdict((0.90, 1.01), (0.5, 0.99)) == "pays"       # dearer by at most 1 %: same
    assert verdict((0.90, 1.02), (0.5, 0.99)) == "tie"        # the cost might be 2 % more
    assert verdict((1.011, 1.2), (0.1, 0.2)) == "does not pay"  # dearer beyond 1 %
    assert verdict((0.8, 0.9), (1.01, 1.2)) == "does not pay"   # certainly slower
    assert verdict((0.8, 0.9), (0.9, 1.1)) == "tie"             # time interval across 1
    assert verdict((math.nan, math.nan), (0.5, 0.6)) == "tie"


def _t(s, lo=None, hi=None, n=1):
    return TableTime(s, s if lo is None else lo, s if hi is None else hi, n)


def _pairs(costs, times, *, work=None, env="A"):
    """(divided, whole) jobs per seed from [(divided, whole)] costs and times."""
    out = []
    for i, ((cd, cw), (td, tw)) in enumerate(zip(costs, times, strict=True)):
        wd, ww = (work[i] if work else ({}, {}))
        out.append((Job("seeds", f"d{i}", env, 60.0, "merge2", i, cd, _t(td), wd),
                    Job("seeds", f"w{i}", env, 60.0, "whole_map", i, cw, _t(tw), ww)))
    return out


def test_compare_pays_does_not_pay_and_ties_on_hand_made_seeds():
    faster = [(1.0, 2.0)] * 6
    pays = compare(_pairs([(99.5, 100.0)] * 3 + [(100.5, 100.0)] * 3, faster), "A", 60.0)
    assert (pays.n, pays.verdict, pays.time_axis) == (6, "pays", "seconds")
    assert pays.cost[0] == pytest.approx(1.0)
    dearer = compare(_pairs([(110.0, 100.0), (105.0, 100.0)] * 3, faster), "A", 60.0)
    assert dearer.verdict == "does not pay" and dearer.cost[1][0] > 1.01
    # half the seeds 20 % cheaper, half 20 % dearer: the interval spans the tolerance
    mixed = compare(_pairs([(80.0, 100.0), (120.0, 100.0)] * 3, faster), "A", 60.0)
    assert mixed.verdict == "tie" and mixed.cost[1][0] < 0.99 < 1.01 < mixed.cost[1][1]


def test_compare_judges_time_on_work_counts_when_every_unit_has_them():
    work = [({"work_tsp_moves": 5, "work_merge_evaluations": 9}, {"work_tsp_moves": 10})] * 4
    # seconds say slower, work says faster: work decides
    c = compare(_pairs([(9.0, 10.0)] * 4, [(3.0, 2.0)] * 4, work=work), "A", 60.0)
    assert c.time_axis == "work" and list(c.work) == ["work_tsp_moves"]
    assert c.work["work_tsp_moves"][0] == 0.5 and c.verdict == "pays"
    # one unit without counts (an old run): the seconds decide
    work = [*work[:3], ({}, {})]
    c = compare(_pairs([(9.0, 10.0)] * 4, [(3.0, 2.0)] * 4, work=work), "A", 60.0)
    assert c.time_axis == "seconds" and c.work == {} and c.verdict == "does not pay"


def test_a_counter_equal_on_both_sides_does_not_block_the_work_verdict():
    # Both plans sense every level (the same rays): that ratio is exactly 1 and says
    # nothing; the division's Theta* work is twice the whole map's, so it is slower (a
    # rule needing every counter above 1 read this as a tie whatever Theta* did)
    work = [({"work_sensing_rays": 100, "work_theta_star_expansions": 20 + i},
             {"work_sensing_rays": 100, "work_theta_star_expansions": 10}) for i in range(4)]
    c = compare(_pairs([(9.0, 10.0)] * 4, [(1.0, 2.0)] * 4, work=work), "A", 60.0)
    assert c.work["work_sensing_rays"] == (1.0, (1.0, 1.0))
    assert (c.time_side, c.verdict) == ("slower", "does not pay")
    fewer = [({"work_sensing_rays": 100, "work_theta_star_expansions": 5},
              {"work_sensing_rays": 100, "work_theta_star_expansions": 10})] * 4
    c = compare(_pairs([(9.0, 10.0)] * 4, [(1.0, 2.0)] * 4, work=fewer), "A", 60.0)
    assert (c.time_side, c.verdict) == ("faster", "pays")
    # one counter less, another more: neither
    both = [({"work_a": 5, "work_b": 20}, {"work_a": 10, "work_b": 10})] * 4
    assert compare(_pairs([(9.0, 10.0)] * 4, [(1.0, 2.0)] * 4, work=both),
                   "A", 60.0).verdict == "tie"


def test_work_only_the_division_does_counts_as_more_work():
    # exact solves of zone TSPs small enough for them, none on the whole map: not left out
    # for the whole map's 0 (it was, and this pair read "pays")
    work = [({"work_tsp_moves": 5, "work_tsp_lp_iterations": 10 ** 6},
             {"work_tsp_moves": 10, "work_tsp_lp_iterations": 0})] * 4
    c = compare(_pairs([(9.0, 10.0)] * 4, [(2.5, 2.0)] * 4, work=work), "A", 60.0)
    assert c.work["work_tsp_lp_iterations"][0] == math.inf
    assert c.verdict == "tie" and c.time_side == "same time"
    assert work_comparison(work[0][0], work[0][1]) is None
    only = [({"work_tsp_lp_iterations": 7}, {"work_tsp_lp_iterations": 0})] * 4
    assert compare(_pairs([(9.0, 10.0)] * 4, [(2.5, 2.0)] * 4, work=only),
                   "A", 60.0).verdict == "does not pay"


def test_a_unit_one_side_lacks_is_named_not_dropped():
    # a stopped job (no rows) leaves its unit with one side: the verdict is on the others
    # and says which unit it could not measure
    jobs = [j for pair in _pairs([(9.0, 10.0)] * 3, [(1.0, 2.0)] * 3) for j in pair]
    jobs = [j for j in jobs if not (j.seed == 2 and j.method == "whole_map")]
    (c,) = _comparisons(jobs, _by_seed)
    assert (c.n, c.dropped) == (2, ("seed 2",))
    assert "1 not measured: seed 2" in _cell(c)[2]
    # a unit whose divided job has no feasible tour: named too
    pairs = _pairs([(math.nan, 10.0), (9.0, 10.0)], [(1.0, 2.0)] * 2)
    assert compare(pairs, "A", 60.0).dropped == ("seed 0",)


def test_repeated_timings_inside_their_spread_are_a_tie():
    d = Job("timing", "d", "A", 60.0, "merge2", 0, 90.0, _t(10.0, 9.0, 12.0, 3))
    w = Job("timing", "w", "A", 60.0, "whole_map", 0, 100.0, _t(11.0, 10.5, 13.0, 3))
    c = compare([(d, w)], "A", 60.0, repeats=True)
    assert c.time_axis == "repeats" and c.time[1] == pytest.approx((9 / 13, 12 / 10.5))
    assert c.verdict == "tie"
    tight = Job("timing", "d", "A", 60.0, "merge2", 0, 90.0, _t(10.0, 9.9, 10.1, 3))
    assert compare([(tight, w)], "A", 60.0, repeats=True).verdict == "pays"


def test_table_time_and_work_from_done_records():
    t = table_time({"stage_seconds_repeats": {"a": [1.0, 5.0, 2.0], "b": [1.0, 1.0, 2.0]}})
    assert (t.seconds, t.lo, t.hi, t.repeats) == (4.0, 2.0, 6.0, 3)  # sums 2, 6, 4
    assert math.isnan(table_time(None).seconds)
    rows = pd.DataFrame({"work_tsp_moves": pd.array([3, None, 4], dtype="Int64"),
                         "work_merge_evaluations": pd.array([None] * 3, dtype="Int64")})
    assert job_work({}, rows) == {"work_tsp_moves": 7}
    assert job_work({"stage_work": {"tsp": {"moves": 1}}}, rows) == {"work_tsp_moves": 1}


def test_best_of_k_gives_the_whole_map_the_search_compute():
    jobs = [Job("seeds", f"w{i}", "A", 60.0, "whole_map", i, c, _t(s))
            for i, (c, s) in enumerate(((10.0, 3.0), (9.0, 3.0), (7.0, 3.0), (8.0, 3.0)))]
    assert best_of_k(jobs, 3.0) == (1, 10.0, 3.0)
    assert best_of_k(jobs, 7.0) == (3, 7.0, 9.0)
    assert best_of_k(jobs, 100.0) == (4, 7.0, 12.0)  # short of it: every seed
    assert best_of_k([], 1.0) is None


def _cut(shape, col):
    m = np.zeros(shape, bool)
    m[:, :col] = True
    return [m, ~m]


def test_the_strip_rule_on_hand_made_divisions():
    assert is_strip(_cut((60, 70), 1))         # cut at column 1
    assert is_strip(_cut((63, 71), 68))        # cut at column 68 of 71: 3 columns
    assert not is_strip(_cut((63, 71), 67))    # 4 columns, 5.6 % of the cells
    assert not is_strip(_cut((60, 70), 35))
    # a 10 x 10 corner of a 60 x 70 map: wide, but 2.4 % of the cells
    m = np.zeros((60, 70), bool)
    m[:10, :10] = True
    assert is_strip([m, ~m])


@pytest.fixture(scope="module")
def committed():
    if not (RAW / "thesis").is_dir():
        pytest.skip("no committed raw rows")
    return EvidenceInputs(read_stored(RAW / "thesis"),
                          read_stored(RAW / "beyond") if (RAW / "beyond").is_dir() else None)


def test_the_page_on_the_committed_rows_names_the_missing_campaigns(committed):
    page = evidence_markdown(committed, load_thesis())
    for name in ("seeds", "family", "timing"):
        assert f"Not stored: no `{name}` campaign in the raw rows." in page
    assert "Missing campaigns: seeds, family, timing; `make reproduce-evidence`" in page
    # the one-run verdicts: one row per environment x FOV of the thesis campaign
    table = page.split("### Default TSP regime, one run")[1].split("###")[0]
    rows = [ln for ln in table.splitlines() if ln.startswith("| ") and ln.endswith("** |")]
    assert len(rows) == 6 and all("(n = 1)" in r for r in rows)
    # the committed thesis rows carry work counts (a fresh make reproduce): the time axis
    # is the work, and every judged counter's ratio is printed below the verdicts
    stored_work = committed.thesis.rows.filter(like="work_").notna().all().all()
    assert all(("| work |" in r) == stored_work for r in rows)
    assert ("Work ratio by counter" in table) == stored_work
    # the anomalies, each once
    for title in ("Table 5.10 against the whole map", "B 60° text against Table 5.4",
                  "The linear-time claim", "The misprinted time", "Censored runs"):
        assert page.count(f"**{title}.**") == 1


def test_the_one_run_cost_ratio_is_the_stored_costs(committed):
    page = evidence_markdown(committed, load_thesis())
    rows = committed.thesis.rows
    ok = rows[rows["ok"]]
    best = ok.groupby(["env", "alpha_deg", "method"])["cost"].min()
    want = best["A", 60.0, "merge2"] / best["A", 60.0, "whole_map"]
    line = next(ln for ln in page.split("### Default TSP regime, one run")[1].splitlines()
                if ln.startswith("| A | 60° |"))
    assert f"{want:.3f} (n = 1)" in line


def _stored(campaign, jobs) -> Stored:
    """A stored campaign of one row per job: (env, alpha, method, seed, cost, done record)."""
    rows, done = [], {}
    for env, a, m, seed, cost, rec in jobs:
        name = f"{env}-fov{a:g}-{m}-seed{seed}"
        rows.append(dict(campaign=campaign, job=name, env=env, alpha_deg=a, method=m,
                         seed=seed, cost=cost, ok=True))
        done[(campaign, name)] = rec
    return Stored(Path(campaign), pd.DataFrame(rows), {}, done)


def test_the_page_over_seeds_and_maps_gives_intervals():
    rng = np.random.default_rng(7)
    seeds = []
    for seed in range(10):  # A 60: divided 5 % dearer on every seed, never faster
        noise = float(rng.uniform(-3, 3))
        seeds += [("A", 60.0, "merge2", seed, 105.0 + noise, {"stage_seconds": {"tsp": 2.0}}),
                  ("A", 60.0, "whole_map", seed, 100.0, {"stage_seconds": {"tsp": 2.5}})]
    family = []
    for k in range(30):  # at 85 deg: half the maps 8 % cheaper, half 8 % dearer, faster
        cd = 92.0 if k % 2 else 108.0
        family += [(f"F{k:02d}", 85.0, "merge2", 0, cd, {"stage_seconds": {"tsp": 1.0}}),
                   (f"F{k:02d}", 85.0, "whole_map", 0, 100.0, {"stage_seconds": {"tsp": 2.0}})]
    thesis = read_stored(RAW / "thesis") if (RAW / "thesis").is_dir() else None
    if thesis is None:
        pytest.skip("no committed raw rows")
    inp = EvidenceInputs(thesis, seeds=_stored("seeds", seeds), family=_stored("family", family))
    page = evidence_markdown(inp, load_thesis())
    over_seeds = page.split("### Default TSP regime over seeds")[1].split("###")[0]
    row = next(ln for ln in over_seeds.splitlines() if ln.startswith("| A | 60° | 10 |"))
    lo, hi = (float(x) for x in row.split("|")[4].split("[")[1].rstrip("] ").split(","))
    assert 1.01 < lo < hi < 1.08 and row.endswith("**does not pay** |")  # certainly dearer
    over_maps = page.split("### Default TSP regime over maps")[1].split("###")[0]
    row = next(ln for ln in over_maps.splitlines() if ln.startswith("| family | 85° | 30 |"))
    # half the time, but the cost may be 1-3 % more: a tie
    lo, hi = (float(x) for x in row.split("|")[4].split("[")[1].rstrip("] ").split(","))
    assert lo < 1.0 < 1.01 < hi and "| 0.500 " in row and row.endswith("**tie** |")
    assert "With intervals: Default TSP regime over seeds; Default TSP regime over maps" in page
    assert "Missing campaigns: timing;" in page


def test_prepare_keeps_every_seed_for_the_evidence_campaigns():
    from dicpp.report.data import STAGE_COLUMNS, prepare

    base = dict(row_key="A|60|merge2|5|4|0", env="A", alpha_deg=60.0, method="merge2",
                single_level=5, two_level=4, cost=1.0, feasible=True, status="ok",
                n_points=3, **dict.fromkeys(STAGE_COLUMNS, 0.0))
    df = pd.DataFrame([{**base, "seed": s, "job": f"A-fov60-merge2-seed{s}"} for s in (0, 1)])
    one, notes = prepare(df)
    assert len(one) == 1  # a repeated row key: the later row kept
    both, notes = prepare(df, all_seeds=True)
    assert list(both["seed"]) == [0, 1] and notes == []


def test_a_censored_run_is_listed_with_its_lower_bound(tmp_path):
    import shutil

    from dicpp.report.anomalies import AnomalyInputs, anomalies

    src = RAW / "thesis" / "A-fov85-merge2"
    if not src.is_dir():
        pytest.skip("no committed raw rows")
    camp = tmp_path / "thesis"
    shutil.copytree(src, camp / "A-fov85-merge2")
    shutil.copytree(src, camp / "A-fov85-whole_map")
    (camp / "A-fov85-whole_map" / "done.json").unlink()  # stopped before it finished
    stored = read_stored(camp)
    assert [d.name for d in stored.unfinished] == ["A-fov85-whole_map"]
    low = pd.read_parquet(camp / "A-fov85-whole_map" / "rows.parquet")["sec_total"].sum()
    text = "\n".join(anomalies(AnomalyInputs(stored), load_thesis()))
    line = next(ln for ln in text.splitlines() if ln.startswith("5. **Censored runs.**"))
    want = f"{low:.3f}" if low < 10 else f"{low:.1f}"
    assert f"thesis/A-fov85-whole_map (at least {want} s)" in line


def test_the_timing_campaign_judges_seconds_even_with_work_counts():
    work = {"work_tsp_moves": 1}
    d = Job("timing", "d", "A", 60.0, "merge2", 0, 90.0, _t(10.0, 9.0, 12.0, 3), work)
    w = Job("timing", "w", "A", 60.0, "whole_map", 0, 100.0, _t(11.0, 10.5, 13.0, 3),
            {"work_tsp_moves": 5})
    c = compare([(d, w)], "A", 60.0, repeats=True)
    assert c.time_axis == "repeats" and c.verdict == "tie"   # inside the spread
    assert compare([(d, w)], "A", 60.0).time_axis == "work"  # elsewhere work decides
    # the work column says what the counts say (faster), not the seconds' tie
    assert c.time_side == "same time" and _cell(c)[5].endswith("counters: faster")


def test_the_timing_table_prints_the_spread():
    from dicpp.report.evidence import _cell

    d = Job("timing", "d", "A", 60.0, "merge2", 0, 90.0, _t(10.0, 9.0, 12.0, 3))
    w = Job("timing", "w", "A", 60.0, "whole_map", 0, 100.0, _t(10.0, 10.0, 12.0, 3))
    cells = _cell(compare([(d, w)], "A", 60.0, repeats=True))
    assert cells[4] == "1.000 [0.750, 1.200] over the repeats" and cells[-1] == "**tie**"


def _tsp_stored(n_points, seconds) -> Stored:
    rows = pd.DataFrame({"method": "whole_map", "ok": True, "n_points": n_points,
                         "sec_tsp": seconds, "tsp_optimal": True, "alpha_deg": 60.0,
                         "job": "x", "env": "A"})
    return Stored(Path("exact"), rows, {}, {})


def test_the_linear_claim_is_judged_by_the_exponents_interval():
    from dicpp.report.anomalies import AnomalyInputs, _linear_claim
    from dicpp.report.bootstrap import exponent_interval

    n = np.array([20, 30, 40, 60, 80, 100, 120, 150], float)
    wobble = np.array([1.1, 0.9, 1.05, 0.95, 1.1, 0.9, 1.0, 1.05])
    steep = 1e-4 * n ** 2.6 * wobble
    lo, hi = exponent_interval(n, steep)
    k = np.polyfit(np.log(n), np.log(steep), 1)[0]
    assert 1.0 < lo < k < hi
    linear = 0.01 * n * wobble
    text = _linear_claim(AnomalyInputs(_tsp_stored(n, linear), _tsp_stored(n, steep)))
    assert "the default regime does not contradict it" in text
    assert "the exact regime contradicts it (the interval lies above 1)" in text
    assert f"n^{k:.2f}" in text and "is not stored" not in text
