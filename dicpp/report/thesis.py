"""The thesis's published numbers (Tables 5.2-5.10), from the package data file.

``thesis_tables.yaml`` beside this module was transcribed once from the thesis's
Chapter 5 (its header says how); this module only reads it. `load_thesis` gives

* ``grids``: per (env, alpha) the whole-map row and the Merge 1 / Merge 2 grids
  of Tables 5.2-5.7, as a `dicpp.report.tables.ConfigTable` so that they print
  in the same layout as ours;
* ``summaries``: Tables 5.8-5.10 (method, cost, heights, seconds) as printed;
* ``missing``: what the thesis publishes only as figures (no numbers in the text).

`ThesisData.findings_frame` is the thesis side of the findings check: costs and
heights from the grids (the complete data), seconds from the summary tables,
the TSP over the union from Table 5.10 (it has no grid); `ThesisData.findings`
checks them with the 5 flight levels of the thesis's tables. `ThesisData.inconsistencies`
lists the summary entries that disagree with their own grid.

Examples
--------
>>> th = load_thesis()
>>> t = th.grids[("A", 85.0)]
>>> t.blocks["merge1"][0, 2], th.table_ref[("A", 85.0)]
(np.float64(350.8713), '5.3')
>>> sorted(th.summaries["table"].unique())
['5.10', '5.8', '5.9']
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from importlib import resources

import numpy as np
import pandas as pd
import yaml

from dicpp.errors import FileFormatError
from dicpp.planning.options import Method
from dicpp.report.data import METHOD_LABELS, alpha_label, heights_label
from dicpp.report.findings import Finding, check_findings
from dicpp.report.tables import ConfigTable

__all__ = ["DATA_FILE", "ThesisData", "load_thesis"]

DATA_FILE = "thesis_tables.yaml"


@dataclass(frozen=True, eq=False)
class ThesisData:
    """The thesis's Chapter 5 numbers (see the module docstring)."""

    source: str
    grids: dict[tuple[str, float], ConfigTable]
    table_ref: dict[tuple[str, float], str]
    summaries: pd.DataFrame
    missing: list[dict] = field(default_factory=list)
    levels: tuple[int, ...] = (1, 2, 3, 4, 5)

    @property
    def n_levels(self) -> int:
        """Number L of flight levels 1..L of the thesis's maps (5; finding 5 needs it)."""
        return max(self.levels)

    def findings(self) -> list[Finding]:
        """The six findings on the thesis's numbers (`findings_frame`, `n_levels`)."""
        return check_findings(self.findings_frame(), levels=self.n_levels)

    def summary_ref(self, method: str) -> str | None:
        """Table number of the summary of ``method`` ("5.8" for merge1), or None."""
        t = self.summaries.loc[self.summaries["method"] == method, "table"]
        return str(t.iloc[0]) if len(t) else None

    def findings_frame(self) -> pd.DataFrame:
        """Best tour per (env, alpha, method) in the columns `dicpp.report.findings` reads.

        Columns: env, alpha_deg, method, cost, single_level, two_level, seconds,
        n_points (-1: not published). A time that looks misprinted (`misprinted_times`)
        is nan: it is left out of every finding, as of the speed count (one owner of the
        anomaly: `dicpp.report.evidence.anomalies`).
        """
        misprinted = self.misprinted_times()
        rows = []
        for (env, alpha), t in sorted(self.grids.items()):
            for m, a in t.blocks.items():
                i, j = np.unravel_index(int(np.nanargmin(a)), a.shape)
                single = -1 if m == Method.whole_map else t.single_levels[i]
                s = self.summaries[(self.summaries["env"] == env)
                                   & (self.summaries["alpha_deg"] == alpha)
                                   & (self.summaries["method"] == m)]
                known = len(s) and (str(m), env, float(alpha)) not in misprinted
                rows.append(dict(env=env, alpha_deg=alpha, method=m, cost=float(a[i, j]),
                                 single_level=int(single), two_level=int(t.two_levels[j]),
                                 seconds=float(s["seconds"].iloc[0]) if known else math.nan,
                                 n_points=-1))
        tsp = self.summaries[self.summaries["method"] == Method.tsp_union]
        for r in tsp.itertuples(index=False):
            rows.append(dict(env=r.env, alpha_deg=r.alpha_deg, method=str(Method.tsp_union),
                             cost=r.cost, single_level=r.single_level, two_level=r.two_level,
                             seconds=r.seconds, n_points=-1))
        return pd.DataFrame(rows)

    def inconsistencies(self) -> list[str]:
        """Summary entries (Tables 5.8, 5.9) that disagree with their grid (Tables 5.2-5.7).

        An entry agrees when its cost is the grid's minimum and sits at the heights it
        names (costs compared to the 4 printed decimals). A disagreeing entry whose time
        equals a cost of some grid says so too.
        """
        out = []
        for r, line, hits in self._disagreeing():
            if hits:
                line += f"; its time {r.seconds:.10g} s equals a cost in {', '.join(hits)}"
            out.append(line)
        return out

    def misprinted_times(self) -> set[tuple[str, str, float]]:
        """``(method, env, alpha_deg)`` of the summary entries whose time looks misprinted:
        the entry disagrees with its grid and its time equals a cost of some grid
        (`inconsistencies` says which). A speed comparison leaves those times out.

        Examples
        --------
        >>> sorted(load_thesis().misprinted_times())
        [('merge2', 'C', 85.0)]
        """
        return {(str(r.method), str(r.env), float(r.alpha_deg))
                for r, _, hits in self._disagreeing() if hits}

    def _disagreeing(self):
        """``(entry, how it disagrees, grids holding its time)`` of every summary entry
        that disagrees with its grid (`_disagreement`, `_tables_holding`)."""
        for r in self.summaries.itertuples(index=False):
            t = self.grids.get((r.env, r.alpha_deg))
            if t is None or r.method not in t.blocks:
                continue
            line = self._disagreement(r, t)
            if line is not None:
                yield r, line, self._tables_holding(r.seconds)

    def _tables_holding(self, value: float) -> list[str]:
        """"Table 5.x" of every grid with a cell equal to ``value`` (to 4 decimals)."""
        return [f"Table {self.table_ref[k]}" for k, g in sorted(self.grids.items())
                if any(_close(b, value).any() for b in g.blocks.values())]

    def _disagreement(self, r, t: ConfigTable) -> str | None:
        """How the summary entry ``r`` disagrees with its grid ``t``, or None when it agrees."""
        a = t.blocks[r.method]
        ref = f"Table {r.table} ({r.env}, {alpha_label(r.alpha_deg)})"
        grid = f"Table {self.table_ref[(r.env, r.alpha_deg)]}"
        what = f"{ref}: {METHOD_LABELS[r.method]} {r.cost:.10g}"
        at = float(a[t.single_levels.index(r.single_level), t.two_levels.index(r.two_level)])
        lo = float(np.nanmin(a))
        where = np.argwhere(_close(a, r.cost))
        if abs(at - r.cost) <= _PRINTED and abs(lo - r.cost) <= _PRINTED:
            return None
        if abs(lo - r.cost) <= _PRINTED:
            ii, jj = where[0]
            return (f"{what} is the minimum of {grid}, but at "
                    f"{heights_label(t.single_levels[ii], t.two_levels[jj])}, not "
                    f"{heights_label(r.single_level, r.two_level)} as printed")
        if len(where):
            return f"{what} is in {grid} but is not its minimum ({lo:.10g})"
        others = self._tables_holding(r.cost)
        found = f"; the value appears in {', '.join(others)}" if others else ""
        return f"{what} does not occur in {grid} (its minimum is {lo:.10g}){found}"


#: The merges the thesis's Tables 5.2-5.7 have a grid of (the TSP over the union has none).
_GRID_MERGES = (Method.merge1, Method.merge2)
#: Half a unit of the thesis's 4th printed decimal: two costs this close are the same number.
_PRINTED = 5e-5


def _close(a: np.ndarray, value: float) -> np.ndarray:
    return np.isclose(a, value, atol=_PRINTED, rtol=0)


def _grid(entry: dict, levels: tuple[int, ...]) -> ConfigTable:
    blocks = {Method.whole_map: np.asarray([entry[Method.whole_map]], dtype=float)}
    for m in _GRID_MERGES:
        blocks[m] = np.asarray(entry[m], dtype=float)
        if blocks[m].shape != (len(levels), len(levels)):
            raise FileFormatError(f"{DATA_FILE}: Table {entry['table']} {m} is not 5 x 5")
    return ConfigTable(str(entry["env"]), float(entry["alpha_deg"]), levels, levels, blocks)


@cache
def load_thesis() -> ThesisData:
    """Read the package's ``thesis_tables.yaml`` (cached; treat the result as read-only)."""
    text = resources.files("dicpp.report").joinpath(DATA_FILE).read_text(encoding="utf-8")
    d = yaml.safe_load(text)
    levels = tuple(int(v) for v in d["levels"])
    grids, refs = {}, {}
    for e in d["grids"]:
        key = (str(e["env"]), float(e["alpha_deg"]))
        grids[key] = _grid(e, levels)
        refs[key] = str(e["table"])
    rows = []
    for s in d["summaries"]:
        for r in s["rows"]:
            rows.append(dict(table=str(s["table"]), method=s["method"], env=str(r["env"]),
                             alpha_deg=float(r["alpha_deg"]), cost=float(r["cost"]),
                             single_level=int(r["single_level"]),
                             two_level=int(r["two_level"]), seconds=float(r["seconds"])))
    return ThesisData(str(d["source"]), grids, refs, pd.DataFrame(rows), list(d["missing"]),
                      levels)
