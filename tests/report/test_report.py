"""The report stage (issue 6): files, tables, LaTeX, figures, findings, thesis data.

The main fixture runs the real pipeline (`dicpp.campaign.run_job`, every method at
two FOVs) on a small divided map, then the report on what it stored; the other
tests build result frames by hand where the right answer is known.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from dicpp.campaign import store as results
from dicpp.campaign.config import (
    CampaignConfig,
    EnvConfig,
    FovConfig,
    JobConfig,
    MergeConfig,
    MergeMethod,
)
from dicpp.io.results import rows_frame
from dicpp.report import ReportInputError, check_findings, load_thesis, write_report
from dicpp.report.__main__ import main
from dicpp.report.charts import chart_pixels
from dicpp.report.data import prepare
from dicpp.report.tables import config_tables, latex_table, markdown_table
from dicpp.report.tours import background, stretches, tour_figure, tour_pixels
from dicpp.world import Division, Environment, Zone, save

ALPHAS = (60.0, 85.0)
METHODS = ("whole_map", "merge1", "merge2", "tsp_union")
DPI, TOUR_DPI = 40, 30  # small PNGs keep the test fast; sizes are checked exactly
THESIS_MD = Path("/work/shared/thesis.md")


def tiny_env() -> Environment:
    occ = np.zeros((4, 10, 14), bool)
    occ[:3, 2:4, 2:4] = True       # west: a building up to level 2
    occ[:2, 6:8, 4:6] = True       # west: a lower one
    occ[2:, 3:6, 9:12] = True      # east: a roof over free ground (type 2)
    occ[:, 7:9, 10:11] = True      # east: a pillar through every level
    west = np.zeros((10, 14), bool)
    west[:, :7] = True
    div = Division((Zone("west", 1, west), Zone("east", 2, ~west)))
    return Environment(occ, [0, 2, 4, 6], cell_m=2.0, name="tiny", division=div)


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """A results folder made by the real pipeline, and its report."""
    root = tmp_path_factory.mktemp("report")
    env = tiny_env()
    save(env, root / "maps" / "tiny")
    res = root / "results"
    for a in ALPHAS:
        for m in METHODS:
            cfg = JobConfig(env=EnvConfig(name="tiny", path=str(root / "maps" / "tiny")),
                            fov=FovConfig(alpha_deg=a), merge=MergeConfig(MergeMethod(m)),
                            campaign=CampaignConfig("test"))
            from dicpp.campaign.job import run_job

            run_job(cfg, res / "runs" / "test" / cfg.job_name, cache_dir=root / "cache")
    rep = write_report(res, root / "out", dpi=DPI, tour_dpi=TOUR_DPI)
    return {"root": root, "results": res, "out": root / "out", "report": rep, "env": env}


# -- helpers ------------------------------------------------------------------------------


def md_blocks(text: str) -> list[tuple[str, list[list[str]]]]:
    """(title, body rows as cell lists) of every pipe table after a **title** line."""
    out, title, rows = [], None, None
    for line in text.splitlines():
        m = re.fullmatch(r"\*\*(.+)\*\*", line.strip())
        if m:
            title, rows = m.group(1), []
            out.append((title, rows))
        elif line.startswith("|") and rows is not None:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if set("".join(cells)) <= set("-:"):
                continue
            rows.append(cells)
    return [(t, r[1:]) for t, r in out]  # drop each table's header row


def cell_value(c: str) -> float:
    c = c.strip("*")
    return math.nan if c == "—" else float(c)


def base_row(**kw) -> dict:
    r = dict(
        row_key="", campaign="c", job="j", env="A", alpha_deg=60.0, method="merge1",
        single_level=1, two_level=1, cost=10.0, cost_m=20.0, length=10.0, feasible=True,
        n_points=5, n_points_zone1=2, n_points_zone2=3, sec_sensing=0.1, sec_art_gallery=0.1,
        sec_theta_star=0.1, sec_tsp=0.1, sec_merge=0.1, sec_total=0.5, cold_stages="",
        tsp_solver="x", tsp_gap=0.0, tsp_optimal=True, seed=0, config_hash="h",
        dicpp_version="0", git_rev="g", machine_cores=2, machine_cpu="cpu", status="ok",
        message="",
    )
    r.update(kw)
    if not r["row_key"]:
        r["row_key"] = (f"{r['env']}|{r['alpha_deg']:g}|{r['method']}|{r['single_level']}|"
                        f"{r['two_level']}|{r['seed']}")
    return r


# -- files --------------------------------------------------------------------------------


def test_every_expected_file_is_written(stored):
    out = stored["out"]
    want = {"README.md", "comparison.md", "charts/time_tiny.png", "charts/time_tiny.pdf"}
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


def test_markdown_bold_is_the_block_minimum_of_the_stored_rows(stored):
    rows = results.load(stored["results"])
    ok = rows[rows["status"] == "ok"]
    for a in ALPHAS:
        text = (stored["out"] / "tables" / f"tiny_fov{a:g}.md").read_text()
        blocks = md_blocks(text)
        assert [t.split()[0] for t, _ in blocks] == ["Whole", "Merge", "Merge", "TSP"]
        for (title, body), m in zip(blocks, METHODS, strict=True):
            vals = [cell_value(c) for r in body for c in r[1:]]
            bold = [cell_value(c) for r in body for c in r[1:] if c.startswith("**")]
            assert bold, title
            # Independent of the table code: the minimum over the stored rows.
            true_min = ok[(ok["alpha_deg"] == a) & (ok["method"] == m)]["cost"].min()
            assert all(b == pytest.approx(true_min, abs=5e-5) for b in bold)
            assert min(v for v in vals if not math.isnan(v)) == min(bold)
            n_rows = 1 if m == "whole_map" else 3
            assert len(body) == n_rows and all(len(r) == 4 for r in body)


def test_markdown_dash_for_infeasible_and_error_cells():
    rows = [base_row(method="merge2", single_level=s, two_level=t, cost=float(10 * s + t))
            for s in (1, 2) for t in (1, 2)]
    rows[0].update(status="infeasible", feasible=False, cost=math.nan, n_points=-1)
    rows[3].update(status="error", cost=math.nan, message="validation failed: x")
    rows += [base_row(method="merge1", single_level=s, two_level=t, cost=math.nan,
                      status="infeasible", feasible=False) for s in (1, 2) for t in (1, 2)]
    df, _ = prepare(rows_frame(rows))
    (t,) = config_tables(df)
    text = markdown_table(t)
    blocks = dict(md_blocks(text))
    m2 = next(v for k, v in blocks.items() if k.startswith("Merge 2"))
    assert m2 == [["Single h1", "—", "**12.0000**"], ["Single h2", "21.0000", "—"]]
    m1 = next(v for k, v in blocks.items() if k.startswith("Merge 1"))
    assert all(c == "—" for r in m1 for c in r[1:])  # no bold in an all-infeasible block
    tex = latex_table(t)
    assert r"\textbf{12.0000}" in tex and tex.count("---") >= 6


# -- LaTeX ----------------------------------------------------------------------------------


def _tex_files(stored) -> list[Path]:
    return sorted((stored["out"] / "tables").glob("*.tex"))


def test_latex_tables_are_clean_booktabs(stored):
    for p in _tex_files(stored):
        tex = p.read_text()
        assert tex.isascii(), p
        body = "\n".join(line for line in tex.splitlines() if not line.startswith("%"))
        assert "\\documentclass" not in body and "\\usepackage" not in body
        stack = []
        for kind, name in re.findall(r"\\(begin|end)\{(\w+)\}", body):
            if kind == "begin":
                stack.append(name)
            else:
                assert stack and stack.pop() == name, p
        assert not stack, p
        assert body.count("{") == body.count("}"), p
        pos = [body.index(r) for r in (r"\toprule", r"\midrule", r"\bottomrule")]
        assert pos == sorted(pos), p
        # Underscores only escaped or in math mode.
        plain = re.sub(r"\$[^$]*\$", "", body).replace(r"\_", "")
        assert "_" not in plain, p
        ncol = len(re.search(r"\\begin\{tabular\}\{(\w+)\}", body).group(1))
        for line in body.splitlines():
            if line.endswith(r"\\") and "multicolumn" not in line:
                assert len(re.findall(r"(?<!\\)&", line)) == ncol - 1, line


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="no pdflatex on PATH")
def test_latex_tables_compile(stored, tmp_path):
    inputs = "\n".join(f"\\input{{{p.as_posix()}}}" for p in _tex_files(stored))
    (tmp_path / "w.tex").write_text(
        "\\documentclass{article}\n\\usepackage{booktabs}\n\\begin{document}\n"
        f"{inputs}\n\\end{{document}}\n"
    )
    r = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "w.tex"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-2000:]


# -- figures ------------------------------------------------------------------------------


def _nonblank(path: Path) -> Image.Image:
    im = Image.open(path)
    im.load()
    a = np.asarray(im.convert("L"))
    assert a.std() > 1.0, path  # something is drawn
    return im


def test_charts_have_the_expected_size(stored):
    d = stored["out"] / "charts"
    assert _nonblank(d / "time_tiny.png").size == chart_pixels(DPI)
    assert (d / "time_tiny.pdf").read_bytes()[:5] == b"%PDF-"


def test_tour_figures_have_one_panel_per_level_with_covering_points(stored):
    wp = results.load_waypoints(stored["results"])
    summary = stored["report"].summary
    for r in summary.itertuples(index=False):
        sub = wp[(wp["row_key"] == r.row_key) & (wp["kind"] == "cover")]
        n_panels = sub["level"].nunique()
        assert n_panels >= 1
        path = stored["out"] / "tours" / f"tiny_fov{r.alpha_deg:g}_{r.method}.png"
        im = _nonblank(path)
        assert im.size == tour_pixels(n_panels, TOUR_DPI, stored["env"].shape), path


def test_tour_figure_panels_and_stretch_markers():
    wp = pd.DataFrame({
        "seq": range(7), "kind": ["depot", "cover", "via", "cover", "cover", "cover", "depot"],
        "level": [0, 1, 1, 3, 3, 1, 0], "x": [0.5, 2.5, 3.5, 4.5, 5.5, 2.5, 0.5],
        "y": [0.5, 1.5, 1.5, 2.5, 2.5, 3.5, 0.5], "z": [0, 1, 1, 3, 3, 1, 0.0]})
    assert [(s.level, s.start, s.stop) for s in stretches(wp)] == [
        (0, 0, 1), (1, 1, 3), (3, 3, 5), (1, 5, 6), (0, 6, 7)]
    fig = tour_figure(wp, None, title="t")
    axes = [a for a in fig.axes if a.get_visible()]
    assert [a.get_title() for a in axes] == ["Tour at h1", "Tour at h3"]
    h3 = axes[1]
    diamonds = [ln for ln in h3.lines if ln.get_marker() == "D"]
    circles = [ln for ln in h3.lines if ln.get_marker() == "o" and ln.get_markerfacecolor()
               != "none"]
    # One stretch at h3: starts at cover point 2 (4.5, 2.5), ends at cover point 3.
    assert [tuple(ln.get_xydata()[0]) for ln in circles] == [(4.5, 2.5)]
    assert [tuple(ln.get_xydata()[0]) for ln in diamonds] == [(5.5, 2.5)]
    labels = sorted(t.get_text() for t in h3.texts)
    assert labels == ["2", "3"]
    assert "map not available" in fig.texts[0].get_text()


def test_background_grey_by_obstacle_top_and_black_at_the_level():
    env = tiny_env()
    for k in range(env.n_levels):
        g = background(env, k)
        assert np.array_equal(g == 0.0, env.occ[k])
        assert np.array_equal(g == 1.0, ~env.occ.any(axis=0))
    g = background(env, 3)
    # West building top at level 2 (lighter) vs the lower one, top at level 1 (darker).
    assert 0.0 < g[7, 4] < g[2, 2] < 1.0


# -- findings -------------------------------------------------------------------------------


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

    s = summary(_cfg_rows("A", 60.0, 10.0, 11.0, t1=3.0, tw=2.5, tsp=10.0)
                + _cfg_rows("B", 60.0, 12.0, 11.0, tsp=11.0))
    f = check_findings(s)
    assert f[0].verdict == "partly (1 of 2)"
    assert f[1].verdict == "partly (1 of 2)"
    assert f[2].verdict == "partly (3 of 4)"  # A: merge1 3 s > 2.5 s; the other three faster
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


# -- thesis data ----------------------------------------------------------------------------


def test_thesis_transcription_spot_checks():
    th = load_thesis()
    assert th.grids[("A", 85.0)].blocks["merge1"][0, 2] == 350.8713      # bold in the source
    assert th.grids[("B", 85.0)].blocks["merge2"][0, 3] == 473.7134      # had a stray "\|"
    assert th.grids[("B", 60.0)].blocks["merge1"][2, 3] == 589.71471     # as printed
    assert th.grids[("C", 60.0)].blocks["whole_map"][0].tolist() == [
        993.108, 553.1403, 449.9711, 440.9308, 423.2185]
    assert th.grids[("A", 60.0)].blocks["merge2"][4].tolist() == [
        755.1784, 469.246, 418.5112, 408.0476, 459.0962]
    assert sorted(th.table_ref.values()) == ["5.2", "5.3", "5.4", "5.5", "5.6", "5.7"]
    assert len(th.summaries) == 18
    r = th.summaries[(th.summaries["table"] == "5.8") & (th.summaries["env"] == "A")
                     & (th.summaries["alpha_deg"] == 60.0)].iloc[0]
    assert (r.cost, r.single_level, r.two_level, r.seconds) == (453.2294, 5, 4, 119.015)


def test_thesis_inconsistencies_are_the_hand_checked_ones():
    bad = load_thesis().inconsistencies()
    # Checked by hand against Tables 5.5-5.7: 5.8 C 60 quotes a Table 5.7 cell, 5.8 C 85
    # quotes no cell, 5.9 B 85 names Single h1 for Table 5.5's minimum at Single h2, and
    # 5.9 C 85 is not in Table 5.7 and its time equals 5.7's Merge 2 minimum.
    assert [b.split(":")[0] for b in bad] == [
        "Table 5.8 (C, 60°)", "Table 5.8 (C, 85°)", "Table 5.9 (B, 85°)", "Table 5.9 (C, 85°)"]
    assert "Single h2, Two h1, not Single h1, Two h1" in bad[2]
    assert "282.3175 s equals a cost in Table 5.7" in bad[3]


@pytest.mark.skipif(not THESIS_MD.is_file(), reason="thesis.md not available here")
def test_every_thesis_grid_number_occurs_in_the_thesis_text():
    text = THESIS_MD.read_text()
    th = load_thesis()
    for key, t in th.grids.items():
        for a in t.blocks.values():
            for v in a.ravel():
                s = repr(float(v))
                variants = {s, s.rstrip("0").rstrip("."), f"{v:.4f}", " ".join(f"{v:.4f}"),
                            " ".join(s)}
                assert any(x in text for x in variants), (key, v)


# -- command line, re-runs, missing maps ------------------------------------------------


def test_cli_and_bad_input(stored, tmp_path, capsys):
    assert main([str(stored["results"]), "--out", str(tmp_path / "r"), "--no-tours",
                 "--dpi", "30"]) == 0
    assert (tmp_path / "r" / "README.md").is_file()
    assert not (tmp_path / "r" / "tours").exists()
    assert main([str(tmp_path / "nothing")]) == 2
    assert "does not exist" in capsys.readouterr().err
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
    assert "drawn without the map" in (tmp_path / "out" / "README.md").read_text()
    wp = results.load_waypoints(res)
    r = rep.summary.iloc[0]
    sub = wp[wp["row_key"] == r.row_key]
    shape = (math.ceil(sub["y"].max() + 1), math.ceil(sub["x"].max() + 1))
    n = sub[sub["kind"] == "cover"]["level"].nunique()
    im = Image.open(tmp_path / "out" / "tours" / f"tiny_fov{r.alpha_deg:g}_{r.method}.png")
    assert im.size == tour_pixels(n, TOUR_DPI, shape)


def test_findings_compare_table_times_when_present():
    """Claims 2-4 use the whole-table time when the summary has it (see findings.py)."""
    import pandas as pd

    from dicpp.report.findings import check_findings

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


# -- review 3 fixes -------------------------------------------------------------------------


def _reviewer_f5_rows() -> pd.DataFrame:
    """/tmp/review3_f5.py: no best tour uses level 5, the best at 60° is at h3 and h4."""
    rows = []
    for a, (sl, tl) in ((60.0, (3, 4)), (85.0, (2, 2))):
        for m in ("merge1", "merge2"):
            rows.append(dict(env="A", alpha_deg=a, method=m, cost=100.0, single_level=sl,
                             two_level=tl, seconds=1.0, n_points=5))
    return pd.DataFrame(rows)


def test_finding5_high_is_relative_to_the_maps_levels_not_the_best_tours():
    s = _reviewer_f5_rows()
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


def test_thesis_findings_use_its_five_levels():
    th = load_thesis()
    assert th.n_levels == 5
    frame = th.findings_frame()
    assert [f.verdict for f in th.findings()] == [
        f.verdict for f in check_findings(frame, levels=5)]
    # Claim 2 on the thesis's per-tour times, counted here from Tables 5.8 and 5.9.
    s = th.summaries
    t = {(r.env, r.alpha_deg, r.method): r.seconds for r in s.itertuples(index=False)}
    k = [t[(e, a, "merge1")] < t[(e, a, "merge2")] for e, a, m in t if m == "merge1"]
    assert th.findings()[1].verdict == ("holds" if all(k) else f"partly ({sum(k)} of {len(k)})")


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


def _done(d: Path) -> dict:
    import json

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


def test_unfinished_job_folders_are_skipped_and_named(stored, tmp_path):
    import json

    from dicpp.io.results import write_rows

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


def _meta_rows(**per_env) -> pd.DataFrame:
    rows = []
    for env, (cell_m, solvers) in per_env.items():
        for n, sol in enumerate(solvers):
            rows.append(base_row(env=env, single_level=n + 1, cost=10.0 + n,
                                 cost_m=(10.0 + n) * cell_m, tsp_solver=sol))
    return rows_frame(rows)


def test_readme_cell_size_comes_from_the_rows(tmp_path):
    from dicpp.report.readme import render_readme, run_metadata

    def text(df):
        return render_readme(run_metadata(df, {}), tmp_path, {}, {}, "", [], [])

    one = _meta_rows(A=(3.0, ["x", "x"]), B=(3.0, ["x"]))
    assert "multiply by the cell size, 3 m, for metres" in text(one)
    two = _meta_rows(A=(2.0, ["x"]), B=(0.5, ["x"]))
    assert "multiply by the cell size per environment (A 2 m, B 0.5 m) for metres" in text(two)


def test_readme_counts_tsp_solvers_per_stored_tour(tmp_path):
    from dicpp.report.readme import render_readme, run_metadata

    df = _meta_rows(A=(2.0, ["a+a", "a+b", "c"]))
    meta = run_metadata(df, {})
    assert meta["tsp_solvers"] == {"a": 2, "b": 1, "c": 1}  # "a+a" is one tour using a
    text = render_readme(meta, tmp_path, {}, {}, "", [], [])
    assert "stored tours whose zone or union TSP used each): a (2), b (1), c (1)" in text


def test_chart_file_names_use_the_shared_name_cleaning(tmp_path):
    from dicpp.report.charts import save_time_charts
    from dicpp.report.data import config_tag, safe_name

    env = "x y/z"
    s = pd.DataFrame({"env": [env], "alpha_deg": [60.0], "method": ["merge1"],
                      "seconds": [1.0]})
    paths = save_time_charts(s, tmp_path, dpi=20)
    assert [p.name for p in paths] == ["time_x-y-z.png", "time_x-y-z.pdf"]
    assert config_tag(env, 60.0) == f"{safe_name(env)}_fov60" == "x-y-z_fov60"
