"""The thesis grid: one renderer for every table of tour costs dicpp prints or writes.

A thesis table (Tables 5.2-5.7) has the SingleHeight levels of the type-1 zone as
rows and the TwoHeights pairs (h, K) of the type-2 zone as columns; the whole-map
baseline is a single row over the same columns. `ThesisGrid` holds such a block of
costs with its labels and renders it as a Markdown pipe table (the report, the
planners' ``markdown()``) or as aligned console text (a job's summary). The labels
are right for any fixed level K: the pair (h, K) reads ``hK`` when h == K and
``hmin,max`` otherwise.

Examples
--------
>>> import numpy as np
>>> g = ThesisGrid("merge2", ("Single h1", "Single h2"), ("h1", "h1,2"),
...                np.array([[9.0, 7.5], [np.nan, 8.0]]))
>>> print(g.markdown(digits=2))
| merge2 | h1 | h1,2 |
|---|---:|---:|
| Single h1 | 9.00 | **7.50** |
| Single h2 | — | 8.00 |
>>> print(g.text())
               h1    h1,2
Single h1    9.00    7.50*
Single h2       —    8.00
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from dicpp.errors import PlanInputError

__all__ = ["INFEASIBLE", "ThesisGrid", "fmt_cost", "pair_label", "single_label"]

#: What a cell without a feasible tour shows.
INFEASIBLE = "—"


def single_label(level: int) -> str:
    """Row label of a SingleHeight level: ``Single h3``."""
    return f"Single h{int(level)}"


def pair_label(h: int, K: int = 1) -> str:
    """Column label of the TwoHeights pair (h, K): ``h1`` when h == K, else ``h1,4``.

    >>> pair_label(1), pair_label(4), pair_label(4, K=2), pair_label(2, K=2)
    ('h1', 'h1,4', 'h2,4', 'h2')
    """
    h, K = int(h), int(K)
    return f"h{K}" if h == K else f"h{min(h, K)},{max(h, K)}"


def fmt_cost(value: float | None, digits: int = 4) -> str:
    """A cost with ``digits`` decimals, or `INFEASIBLE` when missing or not finite."""
    if value is None or not math.isfinite(value):
        return INFEASIBLE
    return f"{value:.{digits}f}"


@dataclass(frozen=True, eq=False)
class ThesisGrid:
    """One block of a thesis table: labelled rows x columns of costs.

    Attributes
    ----------
    title : str
        The header's first cell (the method, or "whole map").
    row_labels, col_labels : tuple of str
    costs : ndarray of float, shape (rows, cols)
        Cell units; nan where there is no feasible tour.
    notes : mapping of (int, int) to str, optional
        Text that replaces a cell (e.g. ``ERR`` for a tour that failed validation).
    best : (int, int), optional
        The cell to mark; default: every cell at the block's minimum cost.
    """

    title: str
    row_labels: tuple[str, ...]
    col_labels: tuple[str, ...]
    costs: np.ndarray
    notes: Mapping[tuple[int, int], str] | None = None
    best: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        costs = np.asarray(self.costs, dtype=float).reshape(len(self.row_labels), -1)
        if costs.shape[1] != len(self.col_labels):
            raise PlanInputError(
                f"costs: shape {costs.shape} does not match {len(self.row_labels)} rows x "
                f"{len(self.col_labels)} columns"
            )
        object.__setattr__(self, "costs", costs)

    @classmethod
    def from_cells(
        cls,
        title: str,
        rows: Sequence,
        cols: Sequence,
        cells: Mapping[tuple, float],
        *,
        row_label=single_label,
        col_label=pair_label,
        notes: Mapping[tuple, str] | None = None,
        best: tuple | None = None,
    ) -> ThesisGrid:
        """A grid from ``{(row key, col key): cost}``; missing cells are nan.

        ``row_label`` / ``col_label`` turn keys into labels; ``notes`` and ``best``
        are keyed like ``cells``.
        """
        rows, cols = list(rows), list(cols)
        costs = np.full((len(rows), len(cols)), np.nan)
        at = {(r, c): (i, j) for i, r in enumerate(rows) for j, c in enumerate(cols)}
        for key, value in cells.items():
            if key in at:
                costs[at[key]] = value
        return cls(
            title,
            tuple(row_label(r) for r in rows),
            tuple(col_label(c) for c in cols),
            costs,
            notes={at[k]: v for k, v in (notes or {}).items() if k in at},
            best=at.get(best) if best is not None else None,
        )

    def _marked(self) -> np.ndarray:
        marked = np.zeros(self.costs.shape, bool)
        if self.best is not None:
            marked[self.best] = True
        elif np.isfinite(self.costs).any():
            marked = self.costs == np.nanmin(self.costs)
        for cell in self.notes or {}:
            marked[cell] = False
        return marked

    def _cell(self, i: int, j: int, digits: int) -> str:
        note = (self.notes or {}).get((i, j))
        return note if note is not None else fmt_cost(self.costs[i, j], digits)

    def markdown(self, digits: int = 4) -> str:
        """A Markdown pipe table; the marked cells are bold, infeasible ones "—"."""
        marked = self._marked()
        out = [
            f"| {self.title} | " + " | ".join(self.col_labels) + " |",
            "|---|" + "---:|" * len(self.col_labels),
        ]
        for i, label in enumerate(self.row_labels):
            cells = [
                f"**{s}**" if marked[i, j] else s
                for j, s in ((j, self._cell(i, j, digits)) for j in range(len(self.col_labels)))
            ]
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        return "\n".join(out)

    def text(self, digits: int = 2) -> str:
        """Aligned console text; a ``*`` follows the marked cells."""
        marked = self._marked()
        cells = [
            [self._cell(i, j, digits) + ("*" if marked[i, j] else " ") for j in range(self.n_cols)]
            for i in range(self.n_rows)
        ]
        w0 = max(len(x) for x in self.row_labels) + 1
        w = max(8, *(len(c) for row in cells for c in row), *(len(h) + 1 for h in self.col_labels))
        out = [" " * w0 + "".join(h.rjust(w - 1) + " " for h in self.col_labels).rstrip()]
        for label, row in zip(self.row_labels, cells, strict=True):
            out.append((label.ljust(w0) + "".join(c.rjust(w) for c in row)).rstrip())
        return "\n".join(out)

    @property
    def n_rows(self) -> int:
        return len(self.row_labels)

    @property
    def n_cols(self) -> int:
        return len(self.col_labels)
