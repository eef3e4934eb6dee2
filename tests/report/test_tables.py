"""The cost grids (Tables 5.2-5.7 layout) in Markdown and LaTeX."""

from __future__ import annotations

import math
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from dicpp.campaign import store as results
from dicpp.io.results import rows_frame
from dicpp.report.data import prepare
from dicpp.report.tables import config_tables, latex_table, markdown_table
from tests.report.report_helpers import ALPHAS, METHODS, base_row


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
