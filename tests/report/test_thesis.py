"""The thesis's published numbers: transcription, its own inconsistencies, its findings."""

from __future__ import annotations

import pytest

from dicpp.report import check_findings, load_thesis
from tests.report.report_helpers import THESIS_MD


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


@pytest.mark.skipif(not THESIS_MD.is_file(),
                    reason=f"no thesis text at {THESIS_MD} (shared/ beside the repository)")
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


def test_thesis_findings_use_its_five_levels():
    th = load_thesis()
    assert th.n_levels == 5
    frame = th.findings_frame()
    assert [f.verdict for f in th.findings()] == [
        f.verdict for f in check_findings(frame, levels=5)]
    # Claim 2 on the thesis's per-tour times, counted here from Tables 5.8 and 5.9, without
    # the misprinted time (Merge 2, C 85 deg: it equals a cost), which no finding uses.
    s = th.summaries
    t = {(r.env, r.alpha_deg, r.method): r.seconds for r in s.itertuples(index=False)}
    k = [t[(e, a, "merge1")] < t[(e, a, "merge2")] for e, a, m in t
         if m == "merge1" and (e, a) != ("C", 85.0)]
    assert len(k) == 5
    assert th.findings()[1].verdict == ("holds" if all(k) else f"partly ({sum(k)} of {len(k)})")
    assert len(th.findings()[1].evidence) == 5
    assert not any("C 85°" in e for e in th.findings()[1].evidence)
    assert not any("C Merge 2" in e for e in th.findings()[3].evidence)  # claim 4 too
