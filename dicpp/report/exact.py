"""The exact regime's numbers for ``beyond.md`` section 4: how far the TSPs got, how
their seconds grow with the number of points, and the scatter plot of that growth.

`dicpp.report.beyond` writes the section from these; they read stored rows only.

Examples
--------
>>> k, c = fit_power([10, 20], [1.0, 4.0])
>>> round(k, 6)
2.0
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

from dicpp.planning.options import Method
from dicpp.report.charts import CHART_SIZE

__all__ = ["fit_line", "fit_power", "gap_counts", "tsp_chart", "tsp_points"]


def fit_power(n: Sequence[float], seconds: Sequence[float]) -> tuple[float, float] | None:
    """Least-squares fit of ``seconds = c * n ** k`` on a log-log scale: (k, c), or None.

    Needs at least two distinct positive sizes with positive times.

    >>> k, c = fit_power([10, 20, 40], [1.0, 8.0, 64.0])
    >>> round(k, 6), round(c, 6)
    (3.0, 0.001)
    """
    x = np.asarray(n, dtype=float)
    y = np.asarray(seconds, dtype=float)
    keep = (x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y)
    if len(np.unique(x[keep])) < 2:
        return None
    k, logc = np.polyfit(np.log(x[keep]), np.log(y[keep]), 1)
    return float(k), float(np.exp(logc))


def gap_counts(rows: pd.DataFrame, gap: float) -> tuple[int, int, int, float]:
    """(tours, proven optimal, not proven but within ``gap``, largest gap) of ``ok`` rows.

    A tour stopped at the gap is certified by a bound that is the tour's cost over
    ``1 + gap`` up to rounding, so its stored gap may exceed ``gap`` in the last digits:
    those count as within it.

    >>> df = pd.DataFrame({"ok": [True] * 4 + [False], "tsp_optimal": [True] + [False] * 4,
    ...                    "tsp_gap": [0.0, 5e-5, 1e-4 * (1 + 1e-12), 2e-3, 9.0]})
    >>> gap_counts(df, 1e-4)
    (4, 1, 2, 0.002)
    """
    ok = rows[rows["ok"]]
    proven = ok["tsp_optimal"].astype(bool)
    within = ~proven & (ok["tsp_gap"] <= gap * (1 + 1e-9))
    worst = float(ok["tsp_gap"].max()) if len(ok) else 0.0
    return len(ok), int(proven.sum()), int(within.sum()), worst


def tsp_points(rows: pd.DataFrame) -> pd.DataFrame:
    """(n_points, sec_tsp, tsp_optimal) of the whole-map rows: one TSP solve each."""
    w = rows[(rows["method"].astype(str) == Method.whole_map) & rows["ok"]]
    return w[["n_points", "sec_tsp", "tsp_optimal", "alpha_deg"]].astype(
        {"n_points": float, "sec_tsp": float})


def fit_line(label: str, rows: pd.DataFrame) -> str:
    """One line of the fitted growth of ``rows``' whole-map TSP seconds (`fit_power`)."""
    pts = tsp_points(rows)
    fit = fit_power(pts["n_points"], pts["sec_tsp"])
    if fit is None:
        return f"{label}: too few whole-map tours to fit"
    k, c = fit
    return (f"{label}: k = {k:.2f} (c = {c:.3g}) over {len(pts)} tours of "
            f"{int(pts['n_points'].min())}–{int(pts['n_points'].max())} points, "
            f"{int(pts['tsp_optimal'].astype(bool).sum())} proven optimal")


def tsp_chart(series: dict[str, pd.DataFrame]) -> Figure:
    """Log-log scatter of TSP seconds against points, one series per regime, with its fit.

    >>> a = pd.DataFrame({"n_points": [10.0, 20.0], "sec_tsp": [1.0, 4.0]})
    >>> fig = tsp_chart({"default": a})
    >>> [len(line.get_xdata()) for line in fig.axes[0].get_lines()]
    [2, 2]
    """
    fig = Figure(figsize=CHART_SIZE)
    ax = fig.add_subplot()
    for (label, pts), marker in zip(series.items(), "os^", strict=False):
        x, y = pts["n_points"].to_numpy(float), pts["sec_tsp"].to_numpy(float)
        keep = (x > 0) & (y > 0)
        line, = ax.plot(x[keep], y[keep], marker, linestyle="none", fillstyle="none",
                        label=label)
        fit = fit_power(x, y)
        if fit is not None:
            k, c = fit
            xs = np.array([x[keep].min(), x[keep].max()])
            ax.plot(xs, c * xs**k, "-", color=line.get_color(), linewidth=1,
                    label=f"{label}: seconds ∝ n^{k:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    # plain point counts: the log axis's default minor labels (3x10^1, 4x10^1) overlap
    ax.xaxis.set_major_locator(FixedLocator([10, 20, 50, 100, 200, 500, 1000, 2000]))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("Covering points of the tour (whole map)")
    ax.set_ylabel("TSP seconds")
    ax.grid(color="0.85", linewidth=0.6, which="both")
    ax.legend(fontsize=8, frameon=False)
    fig.suptitle("TSP seconds against points, default and exact regimes", fontsize=11)
    fig.subplots_adjust(left=0.12, right=0.97, top=0.9, bottom=0.13)
    return fig
