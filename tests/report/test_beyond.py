"""dicpp.report.beyond: the "Beyond the thesis" page, from campaigns the real pipeline ran.

Three campaigns on the tiny map (thesis methods; the beyond options; the exact regime)
go through `run_job`; every number checked on the page is recomputed here from the
stored rows and ``done.json`` records, not from the page's own helpers.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pandas as pd
import pytest

from dicpp.campaign.config import (
    AgpConfig,
    CampaignConfig,
    EnvConfig,
    FovConfig,
    HeightsConfig,
    JobConfig,
    MergeConfig,
    TspConfig,
)
from dicpp.campaign.job import run_job
from dicpp.planning.options import AgpMethod, Method
from dicpp.report import write_report
from dicpp.report.beyond import BeyondInputs, beyond_markdown, fit_power
from dicpp.report.findings import check_findings
from dicpp.report.stored import job_times, read_stored
from dicpp.report.tables import summary_frame
from dicpp.tsp import TspMethod
from dicpp.world import save
from tests.maps import tiny_env

ALPHA = 85.0
THESIS = ("whole_map", "merge1", "merge2", "tsp_union")


def _cfg(root, campaign: str, method: str, **kw) -> JobConfig:
    return JobConfig(env=EnvConfig(name="tiny", path=str(root / "maps" / "tiny")),
                     fov=FovConfig(alpha_deg=ALPHA), merge=MergeConfig(Method(method)),
                     campaign=CampaignConfig(campaign), **kw)


def _run(root, campaign: str, method: str, **kw):
    cfg = _cfg(root, campaign, method, **kw)
    return run_job(cfg, root / "runs" / campaign / cfg.job_name, cache_dir=root / "cache")


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    root = tmp_path_factory.mktemp("beyond")
    save(tiny_env(), root / "maps" / "tiny")
    out = {}
    for m in THESIS:
        out[("thesis", m)] = _run(root, "thesis", m)
    for m in ("merge1_opt", "merge2_opt", "lawnmower", "survey_hybrid"):
        out[("beyond", m)] = _run(root, "beyond", m)
    for m in THESIS:
        out[("pruned", m)] = _run(root, "beyond", m, heights=HeightsConfig(prune=True))
    for agp in (AgpMethod.reduced, AgpMethod.exact):
        for m in ("merge2", "whole_map"):
            out[(str(agp), m)] = _run(root, "beyond", m, agp=AgpConfig(method=agp))
    for m in ("whole_map", "merge1", "merge2"):
        out[("exact", m)] = _run(root, "thesis_exact", m, tsp=TspConfig(TspMethod.exact))
    rep = write_report(root / "runs" / "thesis", root / "out", dpi=30, tour_dpi=20,
                       tours=False, beyond_dir=root / "runs" / "beyond",
                       exact_dir=root / "runs" / "thesis_exact")
    text = (root / "out" / "beyond.md").read_text()
    return {"root": root, "jobs": out, "report": rep, "text": text}


def _best(outcome) -> float:
    ok = outcome.rows[outcome.rows["status"] == "ok"]
    return float(ok["cost"].min())


def _section(text: str, number: int) -> str:
    parts = re.split(r"^## ", text, flags=re.M)
    return next(p for p in parts if p.startswith(f"{number}. "))


def _table_row(section: str, *first: str) -> list[str]:
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[:len(first)] == list(first):
            return cells
    raise AssertionError(f"no row {first} in:\n{section}")


def test_the_readme_links_the_page(page):
    readme = (page["root"] / "out" / "README.md").read_text()
    assert "## Beyond the thesis" in readme and "(beyond.md)" in readme
    assert page["report"].files["beyond"][0].name == "beyond.md"


def test_reoptimised_merges_show_each_jobs_best(page):
    row = _table_row(_section(page["text"], 1), "tiny", "85°")
    jobs = page["jobs"]
    want = [jobs[("thesis", "whole_map")], jobs[("thesis", "merge1")],
            jobs[("beyond", "merge1_opt")], jobs[("thesis", "merge2")],
            jobs[("beyond", "merge2_opt")], jobs[("thesis", "tsp_union")]]
    assert [float(c) for c in row[2:8]] == pytest.approx([_best(j) for j in want], abs=5e-5)
    # a re-optimised merge is never longer than its merge
    assert _best(jobs[("beyond", "merge2_opt")]) <= _best(jobs[("thesis", "merge2")])


def test_pruned_search_is_compared_with_the_exhaustive_one(page):
    sec = _section(page["text"], 2)
    jobs = page["jobs"]
    for m, label in (("merge2", "Merge 2"), ("whole_map", "Whole map")):
        pr, ex = jobs[("pruned", m)], jobs[("thesis", m)]
        row = _table_row(sec, "tiny", "85°", label)
        n_pruned = int((pr.rows["status"] == "pruned").sum())
        assert row[3] == f"{len(pr.rows) - n_pruned} / {len(pr.rows)}" and row[4] == str(n_pruned)
        assert float(row[5]) == pytest.approx(_best(ex), abs=5e-5)
        assert float(row[6]) == pytest.approx(_best(pr), abs=5e-5)
        assert row[7] == ("✓" if _best(pr) == _best(ex) else "✗")
    assert "returned the exhaustive search's best tour (cost and pair) in 4 of 4 jobs" in sec


def test_covers_show_points_and_costs_per_method(page):
    row = _table_row(_section(page["text"], 3), "tiny", "85°", "Merge 2")
    jobs = page["jobs"]
    for n, key in enumerate(["thesis", "reduced", "exact"]):
        out = jobs[(key, "merge2")]
        ok = out.rows[out.rows["status"] == "ok"]
        best = ok.loc[ok["cost"].idxmin()]
        assert float(row[3 + 2 * n]) == pytest.approx(float(best["cost"]), abs=5e-5)
        assert int(row[4 + 2 * n]) == int(best["n_points"])


def test_exact_regime_fits_the_whole_map_seconds(page):
    sec = _section(page["text"], 4)
    rows = page["jobs"][("exact", "whole_map")].rows
    ok = rows[rows["status"] == "ok"]
    fit = fit_power(ok["n_points"].astype(float), ok["sec_tsp"].astype(float))
    line = next(s for s in sec.splitlines() if s.startswith("- exact: k = ")) if fit else ""
    if fit is not None:
        assert line.startswith(f"- exact: k = {fit[0]:.2f}")
    n_opt = sum(int(j.rows.loc[j.rows.status == "ok", "tsp_optimal"].sum())
                for k, j in page["jobs"].items() if k[0] == "exact")
    n_ok = sum(int((j.rows.status == "ok").sum()) for k, j in page["jobs"].items()
               if k[0] == "exact")
    gaps = [float(g) for k, j in page["jobs"].items() if k[0] == "exact"
            for g, o in zip(j.rows.loc[j.rows.status == "ok", "tsp_gap"],
                            j.rows.loc[j.rows.status == "ok", "tsp_optimal"], strict=True)
            if not o]
    n_within = sum(g <= 1e-4 * (1 + 1e-9) for g in gaps)  # a tour stopped at the gap
    assert f"{n_opt} of {n_ok} stored tours are proven optimal and {n_within} more" in sec
    assert f"the largest gap is {max(gaps, default=0.0):.4%}" in sec
    assert "- default regime: **" in sec and "- exact regime: **" in sec
    assert (page["root"] / "out" / "charts" / "exact_tsp_seconds.png").stat().st_size > 0


def test_exact_regime_names_the_jobs_it_has_no_rows_for(page):
    root = page["root"]
    thesis, exact = (read_stored(root / "runs" / c) for c in ("thesis", "thesis_exact"))
    assert "Jobs without rows" not in _section(page["text"], 4)  # all three ran
    rows = exact.rows[exact.rows["method"].astype(str) != "merge1"]
    partial = BeyondInputs(thesis=thesis, exact=dataclasses.replace(exact, rows=rows))
    def findings(stored):
        summary = summary_frame(stored.rows)
        return check_findings(summary.assign(**job_times(summary, stored)))

    sec = _section(beyond_markdown(partial, findings), 4)
    assert "Jobs without rows (not run, or stopped before they finished): tiny 85° Merge 1." in sec
    n_ok = int(rows["ok"].sum())
    assert f"of {n_ok} stored tours are proven optimal" in sec


def test_survey_grid_rows_show_the_recounted_coverage(page):
    sec = _section(page["text"], 5)
    lm = page["jobs"][("beyond", "lawnmower")].rows
    for r in lm[lm["status"] == "ok"].itertuples():
        row = _table_row(sec, "tiny", "85°", f"h{int(r.two_level)}")
        assert float(row[3]) == pytest.approx(float(r.cost), abs=5e-5)
        assert row[5] == str(int(r.n_points))
        assert row[6] == f"{100 * float(r.coverage):.1f} %"


def test_survey_with_art_gallery_is_compared_at_equal_coverage(page):
    sec = _section(page["text"], 5)
    assert "### Survey + AGP (equal coverage, `merge=survey_hybrid`)" in sec
    hy = page["jobs"][("beyond", "survey_hybrid")].rows
    ok = hy[hy["status"] == "ok"]
    assert len(ok) == len(hy) and (ok["coverage"] == 1.0).all()  # every level sees all
    best = ok.loc[ok["cost"].idxmin()]
    row = _table_row(sec.split("### Survey + AGP")[1], "tiny", "85°")
    assert float(row[3]) == pytest.approx(float(best["cost"]), abs=5e-5)
    assert row[5:8] == [str(int(best["n_points_zone1"])), str(int(best["n_points_zone2"])),
                        "100.0 %"]
    whole = _best(page["jobs"][("thesis", "whole_map")])
    assert float(row[8]) == pytest.approx(whole, abs=5e-5)
    assert float(row[9]) == pytest.approx(float(best["cost"]) / whole, abs=5e-4)
    assert row[10] == f"{len(ok)} of {len(hy)}"
    ratio = float(best["cost"]) / whole
    assert (f"costs {ratio:.2f} to {ratio:.2f} times dicpp's whole-map tour, more on "
            f"{int(ratio > 1)} of 1 map × FOV pairs.") in sec


def test_stage_seconds_come_from_done_json(page):
    # the pruned job's seconds on the page are its done.json stage seconds, summed
    root, job = page["root"], page["jobs"][("pruned", "merge2")]
    done = json.loads((root / "runs" / "beyond" / job.job / "done.json").read_text())
    total = sum(done["stage_seconds"].values())
    row = _table_row(_section(page["text"], 2), "tiny", "85°", "Merge 2")
    assert math.isclose(float(row[9]), total, rel_tol=0.06, abs_tol=6e-3)


def test_fit_power_recovers_an_exact_power_law():
    n = np.array([30.0, 60.0, 120.0, 240.0])
    k, c = fit_power(n, 0.002 * n**2.5)
    assert (k, c) == (pytest.approx(2.5), pytest.approx(0.002))
    assert fit_power([10.0, 10.0], [1.0, 2.0]) is None  # one size: no growth to fit
    assert fit_power(pd.Series([5.0, 0.0]), pd.Series([1.0, 1.0])) is None
