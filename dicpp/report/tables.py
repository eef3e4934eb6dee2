"""The thesis's tables from the result rows, in Markdown and LaTeX (booktabs).

Two kinds of table:

* per environment x FOV, the layout of thesis Tables 5.2-5.7 (`ConfigTable`):
  the whole-map baseline row (TwoHeights over the undivided map at h1, h1,2 ..
  h1,5), then one grid per merge method (rows SingleHeight h1..h5 of the type-1
  zone, columns TwoHeights h1 .. h1,5 of the type-2 zone; the thesis has Merge 1
  and Merge 2, the TSP over the union is a third grid when it was run). The
  minimum of every block is bold, cells without a feasible tour are "—";
* per method, the summary of Tables 5.8-5.10 (`summary_frame`): for every
  environment x FOV the minimum-cost tour, its heights, its number of covering
  points and its computational time (`dicpp.report.data.computational_time`).

LaTeX output is a ``table`` float with a ``tabular`` using ``\\toprule``,
``\\midrule`` and ``\\bottomrule`` and no preamble, so a document that loads
``booktabs`` can ``\\input`` it.

Examples
--------
>>> import numpy as np
>>> t = ConfigTable("A", 60.0, (1, 2), (1, 2),
...                 {"whole_map": np.array([[5.0, 4.0]]),
...                  "merge1": np.array([[3.0, np.nan], [2.5, 7.0]])})
>>> print(markdown_table(t).splitlines()[-1])
| Single h2 | **2.5000** | 7.0000 |
>>> "\\\\textbf{2.5000}" in latex_table(t) and "---" in latex_table(t)
True
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from dicpp.planning.grid import INFEASIBLE, ThesisGrid, fmt_cost, pair_label, single_label
from dicpp.planning.options import Method
from dicpp.report.data import (
    METHOD_ORDER,
    STAGE_COLUMNS,
    alpha_label,
    best_rows,
    config_tag,
    configurations,
    fmt_seconds,
    heights_label,
    method_label,
    usable,
)

__all__ = [
    "ConfigTable",
    "config_tables",
    "latex_escape",
    "latex_summary",
    "latex_table",
    "markdown_summary",
    "markdown_table",
    "summary_frame",
]

_BLOCK_TITLES: dict[Method, str] = {
    Method.whole_map: "Whole map (TwoHeights over the undivided map)",
    Method.merge1: "Merge 1 (thesis Algorithm 5)",
    Method.merge2: "Merge 2 (thesis Algorithm 6)",
    Method.tsp_union: "TSP over the union of the zones' covering points (thesis 5.3.5)",
}
#: What a LaTeX cell without a feasible tour shows (the Markdown tables show `INFEASIBLE`).
_TEX_INFEASIBLE = "---"


@dataclass(frozen=True, eq=False)
class ConfigTable:
    """The cost blocks of one environment x FOV (thesis Tables 5.2-5.7).

    Attributes
    ----------
    env : str
    alpha_deg : float
    single_levels : tuple of int
        Rows of the merge grids (SingleHeight level of the type-1 zone).
    two_levels : tuple of int
        Columns of every block (h of the TwoHeights pair (h, 1); 1 is "h1").
    blocks : dict of str to ndarray
        By method, in `METHOD_ORDER`: ``whole_map`` of shape (1, n), the merge
        methods (m, n); cost in cell units, nan where there is no feasible tour.
    """

    env: str
    alpha_deg: float
    single_levels: tuple[int, ...]
    two_levels: tuple[int, ...]
    blocks: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def tag(self) -> str:
        return config_tag(self.env, self.alpha_deg)

    def row_labels(self, method: str) -> list[str]:
        if method == Method.whole_map:
            return ["TwoHeights"]
        return [single_label(s) for s in self.single_levels]

    def grid(self, method: str) -> ThesisGrid:
        """The block of ``method`` as a `ThesisGrid` (marked cells: the block's minimum).

        >>> t = ConfigTable("A", 60.0, (1,), (1, 3), {"merge1": np.array([[4.0, 3.0]])})
        >>> g = t.grid("merge1")
        >>> g.title, g.row_labels, g.col_labels
        ('Merge 1', ('Single h1',), ('h1', 'h1,3'))
        """
        return ThesisGrid(
            method_label(method),
            tuple(self.row_labels(method)),
            tuple(pair_label(v) for v in self.two_levels),
            self.blocks[method],
        )


def _block(sub: pd.DataFrame, method: Method, single: tuple[int, ...],
           two: tuple[int, ...]) -> np.ndarray:
    """The costs of ``method``'s usable rows of one environment x FOV, nan elsewhere."""
    col = {v: n for n, v in enumerate(two)}
    row = {v: n for n, v in enumerate(single)}
    whole = method == Method.whole_map
    a = np.full((1, len(two)) if whole else (len(single), len(two)), np.nan)
    ok = usable(sub)
    for r in ok[ok["method"] == method].itertuples(index=False):
        a[0 if whole else row[int(r.single_level)], col[int(r.two_level)]] = float(r.cost)
    return a


def config_tables(df: pd.DataFrame) -> list[ConfigTable]:
    """One `ConfigTable` per environment x FOV of a prepared frame (`dicpp.report.data.prepare`).

    Rows and columns are the levels that occur in the rows of that environment x
    FOV; a cell whose row is missing, infeasible or an error is nan.
    """
    out = []
    for env, alpha in configurations(df):
        sub = df[(df["env"].astype(str) == env) & (df["alpha_deg"] == alpha)]
        two = tuple(sorted(int(v) for v in sub["two_level"].unique()))
        merges = sub[sub["method"] != Method.whole_map]
        single = tuple(sorted(int(v) for v in merges["single_level"].unique() if int(v) >= 0))
        blocks = {m: _block(sub, m, single, two) for m in METHOD_ORDER
                  if (sub["method"] == m).any()}
        out.append(ConfigTable(env, alpha, single, two, blocks))
    return out


def _bold_mask(a: np.ndarray) -> np.ndarray:
    """The cells at the block's minimum (none when no cell is finite), for LaTeX."""
    if not np.isfinite(a).any():
        return np.zeros(a.shape, bool)
    return a == np.nanmin(a)


def markdown_table(t: ConfigTable, digits: int = 4) -> str:
    """The blocks of ``t`` as Markdown: a bold title line and a `ThesisGrid` pipe table each."""
    out: list[str] = []
    for m in t.blocks:
        out += [f"**{_BLOCK_TITLES.get(m, m)}**", "", t.grid(m).markdown(digits), ""]
    return "\n".join(out).rstrip("\n")


_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
    "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
}


def latex_escape(text: str) -> str:
    """Escape LaTeX's special characters in plain text.

    Examples
    --------
    >>> latex_escape("tsp_union 50%")
    'tsp\\\\_union 50\\\\%'
    """
    return "".join(_LATEX_SPECIAL.get(c, c) for c in str(text))


def _tex_level(label: str) -> str:
    # "h1,4" -> $h_{1,4}$, the thesis's notation.
    return f"$h_{{{label[1:]}}}$"


def _tex_heights(label: str) -> str:
    # "Single h5, Two h1,4" -> "Single $h_{5}$, Two $h_{1,4}$"; "TwoHeights" stays.
    return ", ".join(
        f"{w.split()[0]} {_tex_level(w.split()[1])}" if " " in w else w
        for w in label.split(", ")
    )


def _tex_cost(v: float, digits: int, bold: bool) -> str:
    s = fmt_cost(v, digits)
    if s == INFEASIBLE:
        return _TEX_INFEASIBLE
    return rf"\textbf{{{s}}}" if bold else s


def _tex_block(t: ConfigTable, method: str, digits: int) -> list[str]:
    """The ``\\midrule``, the title row and the cost rows of one block."""
    g = t.grid(method)
    title = latex_escape(_BLOCK_TITLES.get(method, method))
    lines = [r"\midrule", rf"\multicolumn{{{g.n_cols + 1}}}{{l}}{{\emph{{{title}}}}} \\"]
    for label, vals, b in zip(g.row_labels, g.costs, _bold_mask(g.costs), strict=True):
        cells = [_tex_cost(v, digits, bool(bb)) for v, bb in zip(vals, b, strict=True)]
        lines.append(f"{_tex_heights(label)} & " + " & ".join(cells) + r" \\")
    return lines


def latex_table(t: ConfigTable, digits: int = 4, *, caption: str | None = None) -> str:
    """The blocks of ``t`` as one booktabs ``table`` float (no preamble; needs booktabs)."""
    n = len(t.two_levels)
    cap = caption or (
        f"Tour cost (cells) in environment {latex_escape(t.env)} with "
        rf"$\alpha={t.alpha_deg:g}^\circ$: whole map, then one grid per merge method "
        r"(rows: SingleHeight level of the type-1 zone; columns: TwoHeights pair of the "
        r"type-2 zone). Bold: minimum of each block; ---: no feasible tour."
    )
    lines = [
        f"% dicpp report: environment {t.env}, alpha = {t.alpha_deg:g} deg."
        " Needs \\usepackage{booktabs}.",
        r"\begin{table}[htbp]",
        r"\centering",
        rf"\caption{{{cap}}}",
        rf"\label{{tab:dicpp-{latex_escape(t.tag).replace(chr(92) + '_', '-')}}}",
        rf"\begin{{tabular}}{{l{'r' * n}}}",
        r"\toprule",
        " & " + " & ".join(_tex_level(pair_label(v)) for v in t.two_levels) + r" \\",
    ]
    for m in t.blocks:
        lines += _tex_block(t, m, digits)
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}", ""]
    return "\n".join(lines)


# -- summaries (Tables 5.8-5.10) --------------------------------------------------------


def _summary_row(env: str, alpha: float, method: Method, best: pd.DataFrame) -> dict:
    """The summary row of one environment x FOV x method from its best row, if any."""
    method = str(method)  # a plain string in the frame, as read from the rows
    if best.empty:
        return dict(env=env, alpha_deg=alpha, method=method, cost=np.nan, single_level=-1,
                    two_level=-1, heights=INFEASIBLE, n_points=-1, flight_s=np.nan,
                    seconds=np.nan, row_key="", **dict.fromkeys(STAGE_COLUMNS, np.nan))
    r = best.iloc[0]
    single = None if method == Method.whole_map else int(r["single_level"])  # no type-1 zone
    return dict(
        env=env, alpha_deg=alpha, method=method, cost=float(r["cost"]),
        single_level=int(r["single_level"]), two_level=int(r["two_level"]),
        heights=heights_label(single, int(r["two_level"])),
        n_points=int(r["n_points"]), flight_s=float(r.get("flight_s", np.nan)),
        seconds=float(r["ct"]), row_key=str(r["row_key"]),
        **{c: float(r[c]) if pd.notna(r[c]) else 0.0 for c in STAGE_COLUMNS},
    )


def summary_frame(df: pd.DataFrame) -> pd.DataFrame:
    """Minimum-cost tour of every (env, alpha_deg, method) of a prepared frame.

    Columns: env, alpha_deg, method, cost, single_level, two_level, heights,
    n_points, flight_s (its estimated flight time), seconds (computational time of that
    tour), row_key, and the tour's seconds per stage (`STAGE_COLUMNS`: ``sec_sensing``
    ... ``sec_merge``, whose sum is ``seconds``). An
    environment x FOV x method whose rows are all infeasible has cost nan.
    """
    best = best_rows(df)
    rows = []
    for env, alpha in configurations(df):
        sub = df[(df["env"].astype(str) == env) & (df["alpha_deg"] == alpha)]
        for m in METHOD_ORDER:
            if not (sub["method"] == m).any():
                continue
            b = best[(best["env"].astype(str) == env) & (best["alpha_deg"] == alpha)
                     & (best["method"] == m)]
            rows.append(_summary_row(env, alpha, m, b))
    cols = ["env", "alpha_deg", "method", "cost", "single_level", "two_level", "heights",
            "n_points", "flight_s", "seconds", "row_key", *STAGE_COLUMNS]
    return pd.DataFrame(rows, columns=cols)


_SUMMARY_HEAD = ("Environment", "α", "Minimum-cost tour (cells)", "Heights",
                 "Covering points", "Flight time (s)", "Computational time (s)")


def _summary_cells(r, table_time: bool) -> list[str]:
    cells = [
        str(r.env), alpha_label(r.alpha_deg), fmt_cost(r.cost), r.heights,
        str(r.n_points) if r.n_points >= 0 else INFEASIBLE, _flight(r.flight_s),
        fmt_seconds(r.seconds),
    ]
    if table_time:
        cells.append(fmt_seconds(r.table_seconds))
    return cells


def _flight(seconds: float) -> str:
    """Estimated flight time in whole seconds (`dicpp.planning.flight`), or the dash."""
    return f"{seconds:.0f}" if np.isfinite(seconds) else INFEASIBLE


def markdown_summary(summary: pd.DataFrame, method: str) -> str:
    """Tables 5.8-5.10 layout for one method, as a Markdown pipe table.

    With a ``table_seconds`` column (the job's time for its whole grid) a last
    column "Table time (s)" is added.
    """
    tt = "table_seconds" in summary.columns
    head = [*_SUMMARY_HEAD, "Table time (s)"] if tt else list(_SUMMARY_HEAD)
    out = ["| " + " | ".join(head) + " |", "|---|---|---:|---|---:|---:|---:|" + "---:|" * tt]
    for r in summary[summary["method"] == method].itertuples(index=False):
        out.append("| " + " | ".join(_summary_cells(r, tt)) + " |")
    return "\n".join(out)


def _tex_summary_cells(r, table_time: bool) -> list[str]:
    heights = _tex_heights(r.heights) if r.heights != INFEASIBLE else _TEX_INFEASIBLE
    cells = [
        latex_escape(r.env), rf"${r.alpha_deg:g}^\circ$",
        fmt_cost(r.cost).replace(INFEASIBLE, _TEX_INFEASIBLE), heights,
        str(r.n_points) if r.n_points >= 0 else _TEX_INFEASIBLE,
        _flight(r.flight_s).replace(INFEASIBLE, _TEX_INFEASIBLE),
        fmt_seconds(r.seconds).replace(INFEASIBLE, _TEX_INFEASIBLE),
    ]
    if table_time:
        cells.append(fmt_seconds(r.table_seconds).replace(INFEASIBLE, _TEX_INFEASIBLE))
    return cells


def latex_summary(summary: pd.DataFrame, method: str) -> str:
    """Tables 5.8-5.10 layout for one method, as a booktabs ``table`` float."""
    label = method_label(method)
    tt = "table_seconds" in summary.columns
    lines = [
        f"% dicpp report: minimum-cost tours, {method}. Needs \\usepackage{{booktabs}}.",
        r"\begin{table}[htbp]",
        r"\centering",
        rf"\caption{{Minimum-cost tour with {latex_escape(label)}: cost (cells), heights, "
        r"covering points, estimated flight time and computational time (sum of the "
        r"stage seconds the tour needed).}",
        rf"\label{{tab:dicpp-summary-{method.replace('_', '-')}}}",
        r"\begin{tabular}{llrlrrr" + "r" * tt + "}",
        r"\toprule",
        r"Environment & $\alpha$ & Minimum-cost tour & Heights & Covering points & "
        r"Flight time (s) & Computational time (s)" + (r" & Table time (s)" if tt else "")
        + r" \\",
        r"\midrule",
    ]
    for r in summary[summary["method"] == method].itertuples(index=False):
        lines.append(" & ".join(_tex_summary_cells(r, tt)) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}", ""]
    return "\n".join(lines)
