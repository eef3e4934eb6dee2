"""The six findings on hand-made tables of best tours, where the verdict is known."""

from __future__ import annotations

import pandas as pd

from dicpp.report import check_findings


def summary(rows) -> pd.DataFrame:
    cols = ["env", "alpha_deg", "method", "cost", "single_level", "two_level", "seconds",
            "n_points"]
    return pd.DataFrame(rows, columns=cols)


def _cfg_rows(env, a, m1, m2, *, t1=1.0, t2=2.0, tw=3.0, tsp=None, pts=(9, 9), pw=20,
              lv=(5, 4)):
    rows = [(env, a, "merge1", m1, *lv, t1, pts[0]), (env, a, "merge2", m2, *lv, t2, pts[1]),
            (env, a, "whole_map", 99.0, -1, lv[1], tw, pw)]
    if tsp is not None:
        rows.append((env, a, "tsp_union", tsp, *lv, 2.5, pts[1]))
    return rows


def test_finding_verdicts_on_hand_made_data():
    s = summary(_cfg_rows("A", 60.0, 10.0, 9.0, tsp=8.0) + _cfg_rows("B", 60.0, 12.0, 12.0,
                                                                      tsp=11.0))
    f = check_findings(s)
    assert [x.number for x in f] == [1, 2, 3, 4, 5, 6]
    assert f[0].verdict == "holds"          # 9 <= 10, 12 <= 12
    assert f[1].verdict == "holds"          # 1 s < 2 s
    assert f[2].verdict == "holds"          # 1 s, 2 s < 3 s
    assert f[3].verdict == "not testable"   # one FOV only
    assert f[4].verdict == "not testable"
    assert f[5].verdict == "holds"
    assert "✓ A 60°: Merge 2 9.0000 vs Merge 1 10.0000" in f[0].line()

    s = summary(_cfg_rows("A", 60.0, 10.0, 11.0, t1=3.0, t2=2.6, tw=2.5, tsp=10.0)
                + _cfg_rows("B", 60.0, 12.0, 11.0, tsp=11.0))
    f = check_findings(s)
    assert f[0].verdict == "partly (1 of 2)"
    assert f[1].verdict == "partly (1 of 2)"
    # A: Merge 2 2.6 s > 2.5 s; B: 2 s < 3 s. Merge 1's own time is not a comparison:
    # it shares every stage with Merge 2 but the merge (claim 2).
    assert f[2].verdict == "partly (1 of 2)"
    assert f[5].verdict == "fails"            # 10 = merge1; 11 = merge2: not strictly less
    assert "✗ A 60°: Merge 2 11.0000 vs Merge 1 10.0000" in f[0].line()


def test_findings_fov_and_heights():
    narrow = _cfg_rows("A", 60.0, 10.0, 9.0, t1=5.0, t2=6.0, tw=7.0, pts=(30, 30), pw=50,
                       lv=(5, 4))
    wide = _cfg_rows("A", 85.0, 8.0, 7.0, t1=1.0, t2=2.0, tw=3.0, pts=(10, 10), pw=20,
                     lv=(2, 1))
    f = check_findings(summary(narrow + wide), levels=5)
    assert f[3].verdict == "holds"           # fewer points and less time at 85
    assert f[4].verdict == "holds"           # (5, 4) high at 60; (2, 1) low at 85
    wide_bad = _cfg_rows("A", 85.0, 8.0, 7.0, t1=1.0, t2=2.0, tw=3.0, pts=(40, 40), lv=(4, 4))
    f = check_findings(summary(narrow + wide_bad), levels={"A": 5})
    assert f[3].verdict == "partly (1 of 3)"  # only the whole map (20 < 50 points) agrees
    assert f[4].verdict == "partly (2 of 4)"  # 85 deg bests at h4 are high


def test_findings_compare_table_times_when_present():
    """Claims 2-4 use the whole-table time when the summary has it (see findings.py)."""
    base = {"env": "A", "alpha_deg": 60.0, "single_level": 5, "two_level": 4, "n_points": 7}
    rows = [
        # per-tour seconds say Merge 2 is faster, table times say Merge 1 is.
        {**base, "method": "merge1", "cost": 10.0, "seconds": 2.0, "table_seconds": 5.0},
        {**base, "method": "merge2", "cost": 9.0, "seconds": 1.0, "table_seconds": 6.0},
    ]
    f = check_findings(pd.DataFrame(rows))
    assert f[1].verdict == "holds"
    no_table = pd.DataFrame(rows).drop(columns="table_seconds")
    assert check_findings(no_table)[1].verdict == "fails"


def _f5_rows() -> pd.DataFrame:
    """No best tour uses level 5; the best at 60° is at h3 and h4."""
    rows = []
    for a, (sl, tl) in ((60.0, (3, 4)), (85.0, (2, 2))):
        for m in ("merge1", "merge2"):
            rows.append(dict(env="A", alpha_deg=a, method=m, cost=100.0, single_level=sl,
                             two_level=tl, seconds=1.0, n_points=5))
    return pd.DataFrame(rows)


def test_finding5_high_is_relative_to_the_maps_levels_not_the_best_tours():
    s = _f5_rows()
    # Levels 1..5: high is 4 and 5 (above 3), so h3 at 60° is not high; 85° (2, 2) is low.
    for levels in (5, {"A": 5}):
        f5 = check_findings(s, levels=levels)[4]
        assert f5.verdict == "partly (2 of 4)"
        assert f5.evidence[0] == "✗ A 60° Merge 1: Single h3, Two h1,4 (want high of h1..h5)"
    # Levels 1..4: high is 3 and 4 (above 2.5), so every comparison agrees.
    assert check_findings(s, levels=4)[4].verdict == "holds"
    # Without the map's levels the claim cannot be judged.
    assert check_findings(s)[4].verdict == "not testable"
    assert check_findings(s, levels={"B": 5})[4].verdict == "not testable"


def test_finding2_compares_the_merge_stage_in_milliseconds():
    base = {"env": "A", "alpha_deg": 60.0, "single_level": 5, "two_level": 4, "n_points": 7,
            "cost": 10.0, "seconds": 2.0}
    rows = [
        # Table times differ by noise in the shared stages; the merge stage says Merge 1.
        {**base, "method": "merge1", "table_seconds": 22.5104, "merge_seconds": 0.0498538},
        {**base, "method": "merge2", "table_seconds": 22.5101, "merge_seconds": 0.1061404},
    ]
    f2 = check_findings(pd.DataFrame(rows))[1]
    assert f2.verdict == "holds"
    assert f2.evidence == ["✓ A 60°: merge stage Merge 1 49.854 ms vs Merge 2 106.140 ms"]
    # Without merge seconds (the thesis's data) the other times are compared.
    no_merge = pd.DataFrame(rows).drop(columns="merge_seconds")
    assert check_findings(no_merge)[1].verdict == "fails"


def _f3_rows(**extra) -> pd.DataFrame:
    base = {"env": "A", "alpha_deg": 60.0, "single_level": 5, "two_level": 4, "n_points": 7,
            "cost": 10.0, "seconds": 1.0}
    return pd.DataFrame([{**base, "method": m, **{k: v[i] for k, v in extra.items()}}
                         for i, m in enumerate(("merge2", "whole_map"))])


def test_finding3_a_time_inside_the_repeats_spread_is_a_tie():
    # medians 10 s against 11 s, but the repeats overlap (9-12 s against 10.5-13 s)
    f = check_findings(_f3_rows(table_seconds=[10.0, 11.0], table_seconds_lo=[9.0, 10.5],
                                table_seconds_hi=[12.0, 13.0]))[2]
    assert f.verdict == "tie"
    assert f.evidence[0].startswith("= A 60°") and "spread" in f.evidence[0]
    # the same medians with tight repeats: the division is faster
    f = check_findings(_f3_rows(table_seconds=[10.0, 11.0], table_seconds_lo=[9.9, 10.9],
                                table_seconds_hi=[10.1, 11.1]))[2]
    assert f.verdict == "holds"


def test_finding3_is_judged_on_work_counts_when_both_jobs_have_them():
    # seconds say the division is faster; its work counts say it does more Theta* work
    work = [{"work_theta_star_expansions": 120, "work_tsp_moves": 5,
             "work_merge_evaluations": 40},
            {"work_theta_star_expansions": 100, "work_tsp_moves": 50,
             "work_merge_evaluations": 0}]
    f = check_findings(_f3_rows(table_seconds=[1.0, 9.0], table_work=work))[2]
    assert f.verdict == "tie" and "work counts" in f.evidence[0]  # 1.2 and 0.1: mixed
    work[0]["work_theta_star_expansions"] = 90  # now less of every kind the whole map does
    assert check_findings(_f3_rows(table_seconds=[9.0, 1.0], table_work=work))[2].verdict \
        == "holds"
    work[0].update(work_theta_star_expansions=130, work_tsp_moves=60)
    assert check_findings(_f3_rows(table_seconds=[1.0, 9.0], table_work=work))[2].verdict \
        == "fails"
    # one job without work counts (an old run): the seconds decide
    work[1] = {}
    assert check_findings(_f3_rows(table_seconds=[1.0, 9.0], table_work=work))[2].verdict \
        == "holds"
