"""The report's division section on stored tiny jobs: drawn, automatic and no division."""

from __future__ import annotations

import pytest

import dicpp.campaign.planned as planned
from dicpp.campaign.config import (
    CampaignConfig,
    EnvConfig,
    FovConfig,
    JobConfig,
    MergeConfig,
)
from dicpp.campaign.job import run_job
from dicpp.planning.options import Method
from dicpp.report.division import division_section
from dicpp.report.stored import read_stored
from dicpp.world import save
from tests.campaign.test_job import small_env
from tests.report.report_helpers import nonblank

ALPHA = 85.0


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """The thesis and beyond campaigns of the small map at 85 deg, run once."""
    root = tmp_path_factory.mktemp("division_report")
    save(small_env(), root / "small")
    mp = pytest.MonkeyPatch()
    mp.setattr(planned, "AUTO_SEARCH", {"n_full": 2, "max_zones": 3, "beam": 2, "stride": 4})
    outs = {}
    try:
        for campaign, division, methods in (
            ("thesis", "manual", ("merge2", "tsp_union", "whole_map")),
            ("beyond", "auto", ("merge2", "tsp_union")),
        ):
            for m in methods:
                cfg = JobConfig(env=EnvConfig(name="small", path=str(root / "small"),
                                              division=division),
                                fov=FovConfig(alpha_deg=ALPHA), merge=MergeConfig(Method(m)),
                                campaign=CampaignConfig(name=campaign))  # fmt: skip
                outs[division, m] = run_job(cfg, root / "runs" / campaign / cfg.job_name,
                                            cache_dir=root / "cache")  # fmt: skip
    finally:
        mp.undo()
    thesis, beyond = (read_stored(root / "runs" / c) for c in ("thesis", "beyond"))
    return root, outs, thesis, beyond


def _cell(out) -> str:
    """What the table should print for a job: its best ok cost and its stage seconds' sum."""
    ok = out.rows[out.rows.status == "ok"]
    seconds = sum(out.stage_seconds.values())
    text = f"{seconds:.3f}" if seconds < 10 else f"{seconds:.1f}"
    return f"{ok.cost.min():.2f} ({text} s)"


def test_section_puts_the_three_side_by_side(stored, tmp_path):
    _, outs, thesis, beyond = stored
    lines, figures = division_section(thesis, beyond, tmp_path, configs=[("small", ALPHA)])
    text = "\n".join(lines)
    row = next(line for line in lines if line.startswith("| small |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    want = [_cell(outs[k]) for k in (("manual", "merge2"), ("auto", "merge2"),
                                     ("manual", "tsp_union"), ("auto", "tsp_union"),
                                     ("manual", "whole_map"))]  # fmt: skip
    assert cells[2:7] == want
    auto = outs["auto", "merge2"]
    best = auto.rows.loc[auto.rows[auto.rows.status == "ok"].cost.idxmin()]
    found = f"{best.division} ({best.n_zones} zones, h {best.zone_levels})"
    # a straight cut "cut row|col N" of the 12 x 16 map: its smaller side is min(N, size - N)
    # rows or columns across, a strip at 3 or fewer (or under 5 % of the cells)
    kind, at = best.division.split()[1:3]
    size = {"row": 12, "col": 16}[kind]
    small = min(int(at), size - int(at))
    strip = small <= 3 or small * (192 // size) < 0.05 * 192
    assert cells[7].startswith(found + (": **strip** (" if strip else ""))
    assert f"Strips: {int(strip)} of 1" in text
    # the verdict follows from the numbers of the rows
    whole = outs["manual", "whole_map"]
    ca, cw = float(best.cost), float(whole.rows[whole.rows.status == "ok"].cost.min())
    ta, tw = sum(auto.stage_seconds.values()), sum(whole.stage_seconds.values())
    sentence = next(line for line in lines if line.startswith("- small at 85°: "))
    pct = f"{abs(ca - cw) / cw * 100:.1f} %"
    assert f"costs {ca:.2f}, {pct} {'below' if ca < cw else 'above'}" in sentence
    holds = ca < cw and ta < tw
    assert ("the goal holds" in sentence) == holds
    assert f"The goal holds on {int(holds)} of the 1 map x FOV pairs." in text
    # one figure of the division found, linked from the section
    assert [p.name for p in figures] == ["division_small_fov85.png"]
    nonblank(figures[0])
    assert "(charts/division_small_fov85.png)" in text


def test_missing_jobs_are_said_not_measured(stored, tmp_path):
    _, _, thesis, _ = stored
    lines, figures = division_section(thesis, None, tmp_path, configs=[("small", ALPHA)])
    row = next(line for line in lines if line.startswith("| small |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[3] == cells[5] == cells[7] == "—" and cells[2] != "—"
    assert "- small at 85°: not measured (no automatic Merge 2 job with a tour is stored)." in lines
    assert figures == []



def test_the_beyond_report_from_the_raw_rows_is_the_one_from_the_runs(stored, tmp_path):
    """The raw rows of a searched division hold its map and record (the division
    figure), and beyond.md, its charts and figures come out the same bytes."""
    from dicpp.campaign.publish import publish
    from dicpp.report import write_raw_report, write_report

    root, raw = stored[0], tmp_path / "raw"
    assert [p.campaign for p in publish(root / "runs", raw)] == ["beyond", "thesis"]
    auto = next(p for p in (raw / "beyond").iterdir() if p.name.endswith("-auto"))
    names = {p.relative_to(auto).parts[0] for p in auto.rglob("*")}
    assert names == {"rows.parquet", "waypoints.parquet", "done.json", "config.yaml",
                     "division.md", "division.json", "division_map"}
    kw = {"dpi": 30, "tour_dpi": 25}
    write_report(root / "runs" / "thesis", tmp_path / "a", beyond_dir=root / "runs" / "beyond",
                 **kw)
    write_raw_report(raw, tmp_path / "b", **kw)
    a, b = ({p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*"))
             if p.is_file()} for d in (tmp_path / "a", tmp_path / "b"))
    assert "beyond.md" in a and sorted(a) == sorted(b)
    assert [n for n in a if a[n] != b[n]] == []
    # the division figure (write_beyond draws A, B and C only): the same from the raw rows
    drawn = []
    for src, out in ((root / "runs", tmp_path / "fa"), (raw, tmp_path / "fb")):
        lines, figures = division_section(read_stored(src / "thesis"), read_stored(src / "beyond"),
                                          out, configs=[("small", ALPHA)])
        drawn.append((lines, [f.read_bytes() for f in figures]))
    assert drawn[0] == drawn[1] and len(drawn[0][1]) == 1
