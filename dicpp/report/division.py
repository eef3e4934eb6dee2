"""The report's section on the division searched for: drawn by hand, found, or none.

`division_section` puts side by side, for every map x FOV, the best tour of three
ways to treat the map's division, each with Merge 2 and the TSP over the union:

* **drawn**: the thesis's hand-drawn division (the thesis campaign's ``merge2`` and
  ``tsp_union`` jobs);
* **automatic**: the division `dicpp.planning.division.search_division` found (the
  ``beyond`` campaign's ``-auto`` jobs, ``campaign=beyond_division``), with a figure
  of it (the job folder's ``division_map/``, `dicpp.campaign.folder.DIVISION_FILES`);
* **none**: the whole-map baseline (the thesis campaign's ``whole_map`` job).

A division that only shaves off a strip is named as such (`is_strip`, `STRIP_RULE`):
the greedy cover reacts to one column leaving its target set, which is not a benefit
of dividing. The goal's count is given with and without such divisions.

A cost is the job's best ``ok`` row (`dicpp.report.data.job_best`); a time is the
job's whole computation, every stage once (the sum of its ``done.json`` stage
seconds): for an automatic job the whole search (scoring every candidate, planning
the best in full), for the baseline its every level. The goal, per map x FOV: the
automatic Merge 2 costs less than the whole map by more than the 1 % tie tolerance
(`dicpp.report.bootstrap.TIE_TOLERANCE`: within it the costs are the same, not a
win), in less time than the baseline's job. A sentence says whether it holds and,
where not, which number misses.

Examples
--------
>>> print(verdict("A", 85.0, auto=(320.0, 40.0), whole=(332.3, 60.0)).replace(", ", ",\\n"))
A at 85°: the goal holds: the automatic Merge 2 costs 320.00,
3.7 % below the whole map (332.30),
in 40.0 s against 60.0 s.
>>> verdict("B", 60.0, auto=(560.0, 90.0), whole=(559.1, 20.0)).split("; ")[1]
'it took 90.0 s against 20.0 s.'
>>> verdict("C", 60.0, auto=(557.0, 10.0), whole=(559.1, 20.0)).split(": ")[1]
'the goal does not hold'
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from scipy import ndimage

from dicpp.campaign.config import job_name
from dicpp.campaign.folder import JobFolder
from dicpp.planning.options import Method
from dicpp.report.bootstrap import TIE_TOLERANCE, cost_side
from dicpp.report.charts import save_figure
from dicpp.report.data import alpha_label, config_tag, fmt_seconds, job_best
from dicpp.report.stored import Stored
from dicpp.world.environment import Environment
from dicpp.world.figure import ZONE_COLOURS

__all__ = ["DIVISION_CONFIGS", "STRIP_RULE", "STRIP_SHARE", "STRIP_WIDTH", "DivisionCell",
           "division_figure", "division_section", "is_strip", "strip_reason", "verdict"]

#: The maps and FOVs of the section.
DIVISION_CONFIGS = tuple((e, a) for e in ("A", "B", "C") for a in (60.0, 85.0))
_METHODS = (Method.merge2, Method.tsp_union)
FIG_SIZE, FIG_DPI = (5.0, 4.0), 80
#: A zone at most this many cells across, or holding less than this share of the map's
#: cells, is a strip (`is_strip`).
STRIP_WIDTH, STRIP_SHARE = 3, 0.05
#: The rule in words (the report pages print it).
STRIP_RULE = (f"A searched division whose smallest zone is at most {STRIP_WIDTH} cells "
              f"across (the narrower side of its bounding box) or holds less than "
              f"{STRIP_SHARE * 100:g} % of the map's cells only shaves off a strip, and is "
              "labelled **strip**.")


def strip_reason(masks: Sequence[np.ndarray], names: Sequence[str] | None = None) -> str:
    """Why a division (one boolean mask per zone) is a strip, "" when it is not (`STRIP_RULE`).

    >>> m = np.zeros((60, 70), bool); m[:, :1] = True
    >>> strip_reason([m, ~m], ["west", "east"])
    'west: 1 cell across'
    """
    total = sum(int(np.count_nonzero(m)) for m in masks)
    names = list(names) if names is not None else [f"zone {k + 1}" for k in range(len(masks))]
    for name, m in zip(names, masks, strict=True):
        rows, cols = np.flatnonzero(m.any(axis=1)), np.flatnonzero(m.any(axis=0))
        if not len(rows):
            continue
        across = int(min(rows[-1] - rows[0] + 1, cols[-1] - cols[0] + 1))
        if across <= STRIP_WIDTH:
            return f"{name}: {across} cell{'s' if across > 1 else ''} across"
        share = np.count_nonzero(m) / total
        if share < STRIP_SHARE:
            return f"{name}: {share * 100:.1f} % of the cells"
    return ""


def is_strip(masks: Sequence[np.ndarray]) -> bool:
    """Is a division (one boolean mask per zone, all of the map's shape) a strip? (`STRIP_RULE`)

    >>> m = np.zeros((60, 70), bool); m[:, :1] = True
    >>> is_strip([m, ~m]), is_strip([m | (np.arange(70) < 35), ~(m | (np.arange(70) < 35))])
    (True, False)
    """
    return bool(strip_reason(masks))


class DivisionCell:
    """One job's best cost, its time and, for an automatic job, its division.

    Attributes
    ----------
    cost, seconds : float
        nan when the job is missing or has no ``ok`` row.
    division : str
        The ``division`` column of the best row ("" when missing).
    n_zones : int
    levels : str
        The best row's ``zone_levels``.
    job_dir : Path or None
    """

    def __init__(self, stored: Stored | None, name: str) -> None:
        self.cost = self.seconds = math.nan
        self.division, self.n_zones, self.levels, self.job_dir = "", 0, "", None
        if stored is None:
            return
        rows = stored.rows[stored.rows["job"].astype(str) == name]
        best = job_best(rows) if len(rows) else None
        if best is None:
            return
        self.cost = float(best["cost"])
        self.division, self.levels = str(best["division"]), str(best["zone_levels"])
        self.n_zones = int(best["n_zones"])
        key = (str(best["campaign"]), name)
        st = (stored.jobs.get(key) or {}).get("stage_seconds") or {}
        self.seconds = float(sum(float(v) for v in st.values())) if st else math.nan
        self.job_dir = stored.job_dir(*key)

    @property
    def strip(self) -> str:
        """Why the stored division is a strip (`strip_reason`); "" when it is not, or is
        not stored."""
        if self.job_dir is None:
            return ""
        stored = JobFolder(self.job_dir).division()
        if stored is None:
            return ""
        zones = list(stored[0].division)
        return strip_reason([z.mask for z in zones], [z.name for z in zones])

    @property
    def found(self) -> bool:
        return math.isfinite(self.cost)

    def text(self) -> str:
        """``cost (seconds s)``, or "—" when missing."""
        if not self.found:
            return "—"
        return f"{self.cost:.2f} ({fmt_seconds(self.seconds)} s)"


def _pct(a: float, b: float) -> str:
    return f"{abs(a - b) / b * 100:.1f} %"


def verdict(env: str, alpha: float, *, auto: tuple[float, float],
            whole: tuple[float, float]) -> str:  # fmt: skip
    """The goal's sentence for one map x FOV from (cost, seconds) of the two jobs."""
    where = f"{env} at {alpha_label(alpha)}"
    (ca, ta), (cw, tw) = auto, whole
    if not (math.isfinite(ca) and math.isfinite(cw)):
        missing = "automatic Merge 2" if not math.isfinite(ca) else "whole-map"
        return f"{where}: not measured (no {missing} job with a tour is stored)."
    # a cost within the evidence page's tolerance is the same cost, not a win
    cheaper = cost_side((ca / cw,) * 2) == "cheaper"
    faster = math.isfinite(ta) and math.isfinite(tw) and ta < tw
    side = "below" if ca < cw else "above"
    same = "" if cheaper or ca >= cw else f", the same cost within {TIE_TOLERANCE * 100:g} %"
    cost = (f"the automatic Merge 2 costs {ca:.2f}, {_pct(ca, cw)} "
            f"{side} the whole map ({cw:.2f}){same}")  # fmt: skip
    time = f"{fmt_seconds(ta)} s against {fmt_seconds(tw)} s"
    if cheaper and faster:
        return f"{where}: the goal holds: {cost}, in {time}."
    if cheaper:
        return f"{where}: the goal does not hold on time: {cost}, but it took {time}."
    return f"{where}: the goal does not hold: {cost}; it took {time}."


def division_figure(env: Environment, title: str) -> Figure:
    """One panel: the ground level's obstacles in black, every zone in its colour, labelled."""
    labels = env.division.labels().astype(float)
    fig = Figure(figsize=FIG_SIZE)
    ax = fig.add_subplot()
    n = len(env.division)
    colours = ListedColormap([ZONE_COLOURS[k % len(ZONE_COLOURS)] for k in range(n)])
    ax.imshow(labels, cmap=colours, vmin=-0.5, vmax=n - 0.5, alpha=0.45,
              interpolation="nearest")  # fmt: skip
    roofed = env.occ[1:].any(axis=0) & ~env.occ[0]
    ax.imshow(np.where(env.occ[0], 1.0, np.nan), cmap="Greys", vmin=0, vmax=1,
              interpolation="nearest")  # fmt: skip
    ax.contour(roofed.astype(float), levels=[0.5], colors="k", linewidths=0.6, linestyles=":")
    for z in env.division:  # at the free cell farthest from the zone's border and obstacles
        dist = ndimage.distance_transform_edt(np.pad(z.mask & ~env.occ[0], 1))[1:-1, 1:-1]
        i, j = np.unravel_index(int(np.argmax(dist)), dist.shape)
        ax.text(j, i, f"{z.name}\n(type {z.type})", ha="center", va="center", fontsize=7,
                bbox={"facecolor": "white", "alpha": 0.7, "linewidth": 0, "pad": 1})
    d = env.depot
    ax.plot(d[1], d[0], marker="*", color="red", markersize=10)
    ax.set_title(title, fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])
    return fig


def _figure(cell: DivisionCell, env: str, alpha: float, out_dir: Path) -> Path | None:
    """The automatic Merge 2 job's division as ``charts/division_<map>_fov<a>.png``."""
    if cell.job_dir is None:
        return None
    stored = JobFolder(cell.job_dir).division()
    if stored is None:  # a job stored without its division files
        return None
    found, record = stored
    title = (f"{env} at {alpha_label(alpha)}: {record['division']}\n"
             f"levels h {cell.levels} (zone order), Merge 2 cost {cell.cost:.2f}")  # fmt: skip
    path = out_dir / "charts" / f"division_{config_tag(env, alpha)}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(division_figure(found, title), path, dpi=FIG_DPI)


def _table(cells: dict, configs: Sequence[tuple[str, float]]) -> list[str]:
    head = ["Map", "FOV", "Merge 2: drawn", "Merge 2: automatic", "TSP union: drawn",
            "TSP union: automatic", "No division", "Division found (Merge 2)"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|---|---|" + "---:|" * 5 + "---|"]
    for env, alpha in configs:
        c = cells[env, alpha]
        auto = c["auto", Method.merge2]
        found = f"{auto.division} ({auto.n_zones} zones, h {auto.levels})" if auto.found else "—"
        if auto.found and auto.strip:
            found += f": **strip** ({auto.strip})"
        vals = [c["drawn", Method.merge2], auto, c["drawn", Method.tsp_union],
                c["auto", Method.tsp_union], c["none"]]  # fmt: skip
        lines.append(f"| {env} | {alpha_label(alpha)} | "
                     + " | ".join(v.text() for v in vals) + f" | {found} |")  # fmt: skip
    return lines


def division_section(thesis: Stored, beyond: Stored | None, out_dir: str | Path, *,
                     configs: Sequence[tuple[str, float]] = DIVISION_CONFIGS,
                     ) -> tuple[list[str], list[Path]]:  # fmt: skip
    """The section's markdown lines and the figures it wrote (module docstring).

    Parameters
    ----------
    thesis : Stored
        The thesis campaign (the drawn divisions and the whole map).
    beyond : Stored or None
        The campaign holding the ``-auto`` jobs.
    out_dir : path-like
        The report folder; the figures go to its ``charts/`` folder.
    configs : sequence of (str, float)
        The maps and FOVs (default `DIVISION_CONFIGS`).

    Returns
    -------
    lines : list of str
    figures : list of Path
    """
    out_dir = Path(out_dir)
    cells, figures = {}, []
    for env, alpha in configs:
        c = {(kind, m): DivisionCell(thesis if kind == "drawn" else beyond,
                                     job_name(env, alpha, m, division=kind_div))
             for kind, kind_div in (("drawn", "manual"), ("auto", "auto")) for m in _METHODS}
        c["none"] = DivisionCell(thesis, job_name(env, alpha, Method.whole_map))
        cells[env, alpha] = c  # fmt: skip
    lines = ["## 6. The division searched for (`env.division=auto`)", "",
             "Best tour cost (cells) and the job's computation (seconds, every stage once; "
             "for an automatic division the whole search) with the hand-drawn division, the "
             "division found by `search_division` (`env.division=auto`) and none (the whole "
             "map). Goal: the automatic Merge 2 below the whole map by more than the 1 % "
             "tie tolerance, in less time than the "
             "whole map's job.", "", *_table(cells, configs), ""]  # fmt: skip
    for env, alpha in configs:
        c = cells[env, alpha]
        a, w = c["auto", Method.merge2], c["none"]
        line = verdict(env, alpha, auto=(a.cost, a.seconds), whole=(w.cost, w.seconds))
        lines.append(f"- {line}")
    def holds(k) -> bool:
        a, w = cells[k]["auto", Method.merge2], cells[k]["none"]
        return bool(a.found and w.found and cost_side((a.cost / w.cost,) * 2) == "cheaper"
                    and a.seconds < w.seconds)

    strips = [k for k in configs if cells[k]["auto", Method.merge2].strip]
    rest = [k for k in configs if k not in strips]
    held = sum(holds(k) for k in configs)
    lines += ["", f"The goal holds on {held} of the {len(configs)} map x FOV pairs. "
              f"{STRIP_RULE} Strips: {len(strips)} of {len(configs)}"
              + (f" ({', '.join(f'{e} {alpha_label(a)}' for e, a in strips)})" if strips else "")
              + f"; without them the goal holds on {sum(holds(k) for k in rest)} of "
              f"{len(rest)}.", ""]
    for env, alpha in configs:
        fig = _figure(cells[env, alpha]["auto", Method.merge2], env, alpha, out_dir)
        if fig is not None:
            figures.append(fig)
            rel = fig.relative_to(out_dir).as_posix()
            lines += [f"![Division found for {env} at {alpha_label(alpha)}]({rel})", ""]
    return lines, figures
