"""Bar charts of computational time (thesis Figures 5.4, 5.10, 5.13).

One chart per environment: a group of bars per FOV, side by side, one bar per
method (whole map, Merge 1, Merge 2, TSP over the union) giving the time the
method needed for its whole table of that environment x FOV (``table_seconds``:
every stage once, cached stages at their cold cost) when the summary has it, else
the computational time of the minimum-cost tour
(`dicpp.report.data.computational_time`). Bars are grey with a different hatch
per method, so the chart reads in greyscale; a method without a feasible tour is
marked "n/a" at the base of its slot.

No pyplot: every figure is a `matplotlib.figure.Figure`, so nothing leaks into a
global state and no GUI backend is needed.

Examples
--------
>>> import pandas as pd
>>> s = pd.DataFrame({"env": ["A"] * 2, "alpha_deg": [60.0, 85.0], "method": ["merge1"] * 2,
...                   "seconds": [2.0, 1.0]})
>>> fig = time_chart(s, "A")
>>> [float(p.get_height()) for p in fig.axes[0].patches]
[2.0, 1.0]
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from dicpp._atomic import atomic_file
from dicpp.planning.options import Method
from dicpp.report.data import METHOD_ORDER, alpha_label, method_label, safe_name
from dicpp.world.figure import savefig_metadata

__all__ = ["CHART_SIZE", "chart_pixels", "save_figure", "save_time_charts", "time_chart"]

CHART_SIZE = (7.0, 4.2)  # inches; fixed so that a PNG is CHART_SIZE * dpi pixels
# Grey fill and hatch of each method's bars: the chart reads in greyscale.
_FILL = {Method.whole_map: "0.35", Method.merge1: "0.6", Method.merge2: "0.8",
         Method.tsp_union: "1.0"}
_HATCH = {Method.whole_map: "", Method.merge1: "///", Method.merge2: "...", Method.tsp_union: "xx"}


def chart_pixels(dpi: float) -> tuple[int, int]:
    """(width, height) in pixels of a chart PNG saved at ``dpi``."""
    return round(CHART_SIZE[0] * dpi), round(CHART_SIZE[1] * dpi)


def save_figure(fig: Figure, path: str | Path, *, dpi: float) -> Path:
    """Save ``fig`` atomically; the format follows the suffix. No tight bounding box.

    No date or version goes into the file (`dicpp.world.figure.savefig_metadata`): the
    same figure gives the same bytes on every run.
    """
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    with atomic_file(path, "wb") as fh:
        fig.savefig(fh, format=fmt, dpi=dpi, metadata=savefig_metadata(fmt))
    return path


def time_chart(summary: pd.DataFrame, env: str) -> Figure:
    """The computational-time chart of ``env`` from a summary frame.

    Parameters
    ----------
    summary : DataFrame
        Columns env, alpha_deg, method, seconds (`dicpp.report.tables.summary_frame`).
    env : str

    Returns
    -------
    Figure
    """
    sub = summary[summary["env"].astype(str) == str(env)]
    per_table = "table_seconds" in sub.columns and sub["table_seconds"].notna().any()
    col = "table_seconds" if per_table else "seconds"
    alphas = sorted(float(a) for a in sub["alpha_deg"].unique())
    methods = [m for m in METHOD_ORDER if (sub["method"] == m).any()]
    fig = Figure(figsize=CHART_SIZE)
    ax = fig.add_subplot()
    width = 0.8 / max(len(methods), 1)
    top = float(np.nanmax(sub[col].to_numpy(dtype=float))) if len(sub) else 0.0
    top = top if math.isfinite(top) and top > 0 else 1.0
    for n, m in enumerate(methods):
        xs, hs = [], []
        for g, a in enumerate(alphas):
            r = sub[(sub["alpha_deg"] == a) & (sub["method"] == m)]
            v = float(r[col].iloc[0]) if len(r) else math.nan
            x = g + (n - (len(methods) - 1) / 2) * width
            if math.isfinite(v):
                xs.append(x)
                hs.append(v)
                ax.text(x, v + 0.01 * top, f"{v:.3g}", ha="center", va="bottom", fontsize=7)
            else:
                ax.text(x, 0.01 * top, "n/a", ha="center", va="bottom", fontsize=7,
                        rotation=90)
        ax.bar(xs, hs, width * 0.95, label=method_label(m), color=_FILL.get(m, "0.5"),
               hatch=_HATCH.get(m, ""), edgecolor="black", linewidth=0.8)
    ax.set_xticks(range(len(alphas)), [f"α = {alpha_label(a)}" for a in alphas])
    ax.set_xlim(-0.6, len(alphas) - 0.4)
    ax.set_ylim(0, top * 1.15)
    ax.set_xlabel("Field of view (half apex angle α)")
    ax.set_ylabel("Computational time (s)")
    what = "the whole table" if per_table else "the minimum-cost tour"
    fig.suptitle(f"Environment {env}: computational time of {what}", fontsize=11)
    # Above the axes, so that no bar can hide behind it.
    fig.legend(*ax.get_legend_handles_labels(), loc="upper center", ncol=len(methods),
               fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.93))
    ax.grid(axis="y", color="0.85", linewidth=0.6)
    ax.set_axisbelow(True)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.84, bottom=0.13)
    return fig


def save_time_charts(summary: pd.DataFrame, out_dir: str | Path, *, dpi: float = 150
                     ) -> list[Path]:
    """Write ``time_<env>.png`` and ``.pdf`` for every environment of ``summary``."""
    out_dir = Path(out_dir)
    written = []
    for env in sorted(summary["env"].astype(str).unique()):
        fig = time_chart(summary, env)
        stem = safe_name(env)
        for ext in ("png", "pdf"):
            written.append(save_figure(fig, out_dir / f"time_{stem}.{ext}", dpi=dpi))
    return written
