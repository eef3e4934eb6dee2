"""The report stage end to end: files written, README, command line, re-runs, inputs skipped.

Every test reads the report the `stored` fixture (conftest.py) made from a real
campaign on a small divided map.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pandas as pd
import pytest
from PIL import Image

from dicpp.campaign import store as results
from dicpp.cli.report import main
from dicpp.errors import ReportInputError
from dicpp.io.results import write_rows
from dicpp.report import write_report
from dicpp.report.tours import tour_pixels
from tests.report.report_helpers import ALPHAS, DPI, METHODS, TOUR_DPI


def test_every_expected_file_is_written(stored):
    out = stored["out"]
    want = {"README.md", "comparison.md", "evidence.md", "charts/time_tiny.png",
            "charts/time_tiny.pdf"}
    for a in ALPHAS:
        want |= {f"tables/tiny_fov{a:g}.md", f"tables/tiny_fov{a:g}.tex"}
        want |= {f"tours/tiny_fov{a:g}_{m}.png" for m in METHODS}
    want |= {f"tables/summary_{m}.{e}" for m in METHODS for e in ("md", "tex")}
    got = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert got == want
    assert {p.relative_to(out).as_posix() for p in stored["report"].all_files} == want
    for p in out.rglob("*"):
        if p.is_file():
            assert p.stat().st_size > 0, p


def test_readme_links_every_file_and_states_the_run(stored):
    out = stored["out"]
    text = (out / "README.md").read_text()
    for p in stored["report"].all_files:
        rel = p.relative_to(out).as_posix()
        if rel != "README.md" and not rel.endswith(".pdf"):
            assert f"({rel})" in text, rel
    rows = results.load(stored["results"])
    assert f"{len(rows)} result rows" in text
    assert str(rows["machine_cpu"].iloc[0]) in text
    assert f"git {rows['git_rev'].iloc[0]}" in text
    assert "8 jobs took" in text
    assert "Computational time" in text and "re-creations" in text


def test_findings_of_the_pipeline_results_match_the_summary(stored):
    rep = stored["report"]
    rows = results.load(stored["results"])
    best = rows[rows["status"] == "ok"].groupby(["alpha_deg", "method"])["cost"].min()
    k = sum(best[(a, "merge2")] <= best[(a, "merge1")] + 1e-9 for a in ALPHAS)
    assert rep.findings[0].verdict == {2: "holds", 1: "partly (1 of 2)", 0: "fails"}[k]
    k = sum(best[(a, "tsp_union")] < min(best[(a, "merge1")], best[(a, "merge2")])
            for a in ALPHAS)
    assert rep.findings[5].verdict == {2: "holds", 1: "partly (1 of 2)", 0: "fails"}[k]
    text = (stored["out"] / "README.md").read_text()
    for f in rep.findings:
        assert f.line() in text


def _done(d: Path) -> dict:

    return json.loads((d / "done.json").read_text())


def test_pipeline_findings_use_merge_stage_and_map_levels(stored):
    rep = stored["report"]
    merge = {}
    for d in (stored["results"] / "runs" / "test").iterdir():
        rows = results.load(d)
        (m,), (a,) = rows["method"].unique(), rows["alpha_deg"].unique()
        merge[(float(a), m)] = _done(d)["stage_seconds"].get("merge")
    for a in ALPHAS:
        s1, s2 = merge[(a, "merge1")], merge[(a, "merge2")]
        mark = "✓" if s1 < s2 else "✗"
        want = (f"{mark} tiny {a:g}°: merge stage Merge 1 {1e3 * s1:.3f} ms vs Merge 2 "
                f"{1e3 * s2:.3f} ms")
        assert want in rep.findings[1].evidence
    # Finding 5 with the map's flight levels 1..3: high is level 3 only.
    top = stored["env"].n_levels - 1
    assert rep.levels == {"tiny": top}
    ok = []
    for r in rep.summary.itertuples(index=False):
        if r.method in ("merge1", "merge2"):
            hs = (r.single_level, r.two_level)
            ok.append(all(h > (top + 1) / 2 for h in hs) if r.alpha_deg == 60.0
                      else all(h <= (top + 1) / 2 for h in hs))
    k = sum(ok)
    assert rep.findings[4].verdict == {4: "holds", 0: "fails"}.get(k, f"partly ({k} of 4)")


def test_cli_and_bad_input(stored, tmp_path, capsys):
    assert main([str(stored["results"]), "--out", str(tmp_path / "r"), "--no-tours",
                 "--dpi", "30"]) == 0
    assert (tmp_path / "r" / "README.md").is_file()
    assert not (tmp_path / "r" / "tours").exists()
    assert main([str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and err.startswith("error: ") and err.count("\n") == 1
    (tmp_path / "file").write_text("not a folder")
    out = tmp_path / "file" / "report"  # under a file: the OS refuses to make the folder
    assert main([str(stored["results"]), "--out", str(out), "--no-tours", "--dpi", "30"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and str(tmp_path / "file") in err and err.count("\n") == 1
    (tmp_path / "empty").mkdir()
    with pytest.raises(ReportInputError, match="no result rows"):
        write_report(tmp_path / "empty")


def test_rerun_removes_stale_outputs_only(stored, tmp_path):
    out = tmp_path / "r"
    (out / "tables").mkdir(parents=True)
    (out / "tables" / "Z_fov10.md").write_text("old")
    (out / "mine.txt").write_text("keep")
    write_report(stored["results"], out, dpi=DPI, tours=False)
    assert not (out / "tables" / "Z_fov10.md").exists()
    assert (out / "mine.txt").read_text() == "keep"
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")]


def test_missing_custom_map_draws_without_background(stored, tmp_path):
    res = tmp_path / "results"
    shutil.copytree(stored["results"], res)
    moved = tmp_path / "gone"
    shutil.move(str(stored["root"] / "maps"), str(moved))
    try:
        rep = write_report(res, tmp_path / "out", dpi=DPI, tour_dpi=TOUR_DPI)
    finally:
        shutil.move(str(moved), str(stored["root"] / "maps"))
    assert any("drawn without the map" in n for n in rep.notes)
    assert sum("drawn without the map" in n for n in rep.notes) == 1  # once per map
    assert "drawn without the map" in (tmp_path / "out" / "README.md").read_text()
    wp = results.load_waypoints(res)
    r = rep.summary.iloc[0]
    sub = wp[wp["row_key"] == r.row_key]
    shape = (math.ceil(sub["y"].max() + 1), math.ceil(sub["x"].max() + 1))
    n = sub[sub["kind"] == "cover"]["level"].nunique()
    im = Image.open(tmp_path / "out" / "tours" / f"tiny_fov{r.alpha_deg:g}_{r.method}.png")
    assert im.size == tour_pixels(n, TOUR_DPI, shape)


def test_unfinished_job_folders_are_skipped_and_named(stored, tmp_path):

    res = tmp_path / "results"
    shutil.copytree(stored["results"], res)
    runs = res / "runs" / "test"
    src = next(d for d in sorted(runs.iterdir()) if d.name.endswith("merge1"))
    # A re-run interrupted after its rows: same row keys, lower costs, no done.json.
    part = runs / "zz-partial"
    shutil.copytree(src, part)
    (part / "done.json").unlink()
    rows = results.load(part)
    write_rows(rows.assign(cost=rows["cost"] / 2, cost_m=rows["cost_m"] / 2),
               part / "rows.parquet")
    # A job that crashed before writing rows, and the lower costs again with a done.json
    # that is not "done".
    (runs / "crashed").mkdir()
    shutil.copy(src / "log.mcap", runs / "crashed" / "log.mcap")
    running = runs / "zz-running"
    shutil.copytree(part, running)
    (running / "done.json").write_text(json.dumps({**_done(src), "status": "running"}))

    rep = write_report(res, tmp_path / "out", dpi=DPI, tours=False)
    pd.testing.assert_frame_equal(rep.summary, stored["report"].summary)
    note = rep.notes[0]
    assert note.startswith("3 unfinished job folders")
    for name in ("runs/test/crashed", "runs/test/zz-partial", "runs/test/zz-running"):
        assert name in note
    assert f"- {note}" in (tmp_path / "out" / "README.md").read_text()

    only = tmp_path / "only"
    shutil.copytree(part, only / "zz-partial")
    with pytest.raises(ReportInputError, match="1 unfinished job folders"):
        write_report(only)


def test_summary_tables_give_each_best_tours_estimated_flight_time(stored):
    rows = results.load(stored["results"])
    shown = 0
    for r in stored["report"].summary.itertuples(index=False):
        if not r.row_key:
            continue
        want = float(rows.loc[rows["row_key"] == r.row_key, "flight_s"].iloc[0])
        assert want > 0 and r.flight_s == want
        table = (stored["out"] / "tables" / f"summary_{r.method}.md").read_text()
        assert "| Flight time (s) |" in table
        assert f"| {r.n_points} | {want:.0f} |" in table
        shown += 1
    assert shown > 0
