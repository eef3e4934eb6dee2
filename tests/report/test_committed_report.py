"""The committed report is the report of the committed raw rows.

``make report`` builds ``results/report/`` from ``results/raw/`` alone
(`dicpp.report.build.write_raw_report`); building it again here, into a temporary
folder, must give the committed pages byte for byte and the same charts and figures
(by name: their pixels depend on the Matplotlib and FreeType builds).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dicpp.report import write_raw_report

ROOT = Path(__file__).resolve().parents[2]
RAW, REPORT = ROOT / "results" / "raw", ROOT / "results" / "report"
PAGES = (".md", ".tex")


def _files(folder: Path) -> dict[str, Path]:
    return {p.relative_to(folder).as_posix(): p for p in sorted(folder.rglob("*"))
            if p.is_file() and not p.name.startswith(".")}


@pytest.mark.slow
def test_the_committed_report_is_the_report_of_the_committed_raw_rows(tmp_path):
    # a committed report without the rows it was built from is what this test is for
    assert (RAW / "thesis").is_dir(), (
        "results/report/ is committed without results/raw/thesis: run make reproduce")
    write_raw_report(RAW, tmp_path)  # the defaults of make report (dicpp report --raw)
    built, committed = _files(tmp_path), _files(REPORT)
    assert sorted(built) == sorted(committed)
    for name, path in built.items():
        if path.suffix in PAGES:
            assert path.read_bytes() == committed[name].read_bytes(), (
                f"results/report/{name} is not the report of results/raw: run make report")
