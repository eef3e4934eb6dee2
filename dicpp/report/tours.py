"""Tour figures in the style of the thesis's Appendix B.

One panel per level that holds covering points, in ascending order. In the
panel of level L:

* the map in grey shades: white where the column is free at every level, black
  where level L itself is an obstacle, otherwise a grey by the top of the
  column's obstacle (darker for lower obstacles, lighter for higher ones);
* the tour, coloured by level: every continuous stretch at one level (a run of
  consecutive waypoints at the same level) starts with a filled circle and ends
  with a diamond (where the tour changes height); the segments that change level
  are dotted, in the colour of the level they lead to, and are drawn in the
  panels of both ends;
* covering points as hollow circles numbered in the order the tour visits them.

Stretches at a level without covering points (the depot on the ground, a climb
through an intermediate level) are drawn dashed in the panel of the nearest
level that has one. Without a map (a custom map whose folder is gone) the panels
have no background and the title says so.

Examples
--------
>>> import pandas as pd
>>> wp = pd.DataFrame({"seq": [0, 1, 2, 3], "kind": ["depot", "cover", "cover", "depot"],
...                    "level": [0, 1, 1, 0], "x": [0.5, 2.5, 4.5, 0.5],
...                    "y": [0.5, 2.5, 1.5, 0.5], "z": [0.0, 1.0, 1.0, 0.0]})
>>> [(s.level, s.start, s.stop) for s in stretches(wp)]
[(0, 0, 1), (1, 1, 3), (0, 3, 4)]
>>> panel_levels(wp)
[1]
>>> fig = tour_figure(wp, None, title="tiny")
>>> len([a for a in fig.axes if a.get_visible()])
1
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from dicpp.report.charts import save_figure
from dicpp.world.environment import Environment

__all__ = [
    "LEVEL_COLOURS",
    "Stretch",
    "background",
    "panel_levels",
    "save_tour_figure",
    "stretches",
    "tour_figure",
    "tour_figure_size",
    "tour_pixels",
]

# Level k -> colour; neighbouring levels get hues far apart (blue, orange, green, red, purple).
LEVEL_COLOURS = ("tab:brown", "tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple",
                 "tab:pink", "tab:olive", "tab:cyan")
_PANEL_IN = 4.6
_TITLE_IN = 0.55   # panel title and tick labels
_TOP_IN = 0.45     # figure title
_LEGEND_IN = 0.95
_NCOLS = 3


@dataclass(frozen=True)
class Stretch:
    """Waypoints ``start`` .. ``stop - 1`` (positions in seq order), all at ``level``."""

    level: int
    start: int
    stop: int


def _sorted(wp: pd.DataFrame) -> pd.DataFrame:
    return wp.sort_values("seq", kind="stable").reset_index(drop=True)


def stretches(wp: pd.DataFrame) -> list[Stretch]:
    """The maximal runs of consecutive waypoints at one level, in flight order."""
    levels = _sorted(wp)["level"].to_numpy(dtype=np.int64)
    out, s = [], 0
    for n in range(1, len(levels) + 1):
        if n == len(levels) or levels[n] != levels[s]:
            out.append(Stretch(int(levels[s]), s, n))
            s = n
    return out


def panel_levels(wp: pd.DataFrame) -> list[int]:
    """Levels that hold covering points, ascending (the figure's panels)."""
    cover = wp[wp["kind"] == "cover"]["level"]
    levels = sorted(int(v) for v in cover.unique())
    return levels or sorted(int(v) for v in wp["level"].unique())


def tour_figure_size(n_panels: int, shape: tuple[int, int] = (1, 1)) -> tuple[float, float]:
    """(width, height) in inches of a figure with ``n_panels`` panels of a map of ``shape``.

    ``shape`` is (rows, cols) of the map; the panel height follows its aspect ratio.
    """
    ncols = min(max(n_panels, 1), _NCOLS)
    nrows = -(-max(n_panels, 1) // _NCOLS)
    ph = _panel_height(shape)
    return max(ncols * _PANEL_IN, 7.5), nrows * (ph + _TITLE_IN) + _TOP_IN + _LEGEND_IN


def _panel_height(shape: tuple[int, int]) -> float:
    r, c = shape
    return float(np.clip(_PANEL_IN * r / max(c, 1), 0.45 * _PANEL_IN, 1.5 * _PANEL_IN))


def tour_pixels(n_panels: int, dpi: float, shape: tuple[int, int] = (1, 1)) -> tuple[int, int]:
    """(width, height) in pixels of a tour PNG (see `tour_figure_size`) saved at ``dpi``."""
    w, h = tour_figure_size(n_panels, shape)
    return round(w * dpi), round(h * dpi)


def background(env: Environment, level: int) -> np.ndarray:
    """(R, C) grey values in [0, 1] of the panel of ``level`` (module docstring).

    Examples
    --------
    >>> occ = np.zeros((3, 1, 3), bool); occ[1, 0, 0] = True; occ[:2, 0, 1] = True
    >>> background(Environment(occ, [0, 2, 4]), 2).tolist()
    [[0.6, 0.6, 1.0]]
    >>> background(Environment(occ, [0, 2, 4]), 1).tolist()
    [[0.0, 0.0, 1.0]]
    """
    occ = env.occ
    top = np.where(occ.any(axis=0), occ.shape[0] - 1 - np.argmax(occ[::-1], axis=0), -1)
    span = max(occ.shape[0] - 1, 1)
    grey = np.where(top >= 0, 0.35 + 0.5 * top / span, 1.0)
    grey = np.where(occ[level], 0.0, grey)
    return np.round(grey, 6)


def _colour(level: int) -> str:
    return LEVEL_COLOURS[int(level) % len(LEVEL_COLOURS)]


def _fits(env: Environment | None, wp: pd.DataFrame) -> bool:
    if env is None:
        return False
    r, c = env.shape
    return bool(wp["x"].max() < c and wp["y"].max() < r and wp["level"].max() < env.n_levels)


@dataclass(frozen=True, eq=False)
class _Drawn:
    """One tour as the panels draw it: waypoint arrays in flight order and its stretches."""

    x: np.ndarray
    y: np.ndarray
    kind: np.ndarray
    cover_no: np.ndarray  # number of covering points visited up to each waypoint
    parts: list[Stretch]
    panels: np.ndarray  # the panel levels, ascending

    @classmethod
    def of(cls, wp: pd.DataFrame) -> _Drawn:
        kind = wp["kind"].astype(str).to_numpy()
        return cls(wp["x"].to_numpy(float), wp["y"].to_numpy(float), kind,
                   np.cumsum(kind == "cover"), stretches(wp), np.asarray(panel_levels(wp)))

    def home(self, level: int) -> int:
        """The panel a stretch at ``level`` is drawn in: the nearest panel level, ties lower."""
        arr = self.panels
        return int(arr[np.argmin(np.abs(arr - level) * 2 + (arr > level))])


def _draw_level_changes(ax, t: _Drawn, n: int) -> None:
    """The dotted segments from stretch ``n`` to its neighbours, coloured by where they lead."""
    s = t.parts[n]
    for nb in (n - 1, n + 1):
        if not 0 <= nb < len(t.parts):
            continue
        a, b = (t.parts[nb].stop - 1, s.start) if nb < n else (s.stop - 1, t.parts[nb].start)
        other = t.parts[nb].level
        ax.plot([t.x[a], t.x[b]], [t.y[a], t.y[b]], linestyle=":", linewidth=1.3,
                color=_colour(other if nb > n else s.level), zorder=2)


def _draw_stops(ax, t: _Drawn, s: Stretch) -> None:
    """The covering points (numbered in visit order) and the depot of stretch ``s``."""
    for v in range(s.start, s.stop):
        if t.kind[v] == "cover":
            ax.plot(t.x[v], t.y[v], marker="o", markersize=7, markerfacecolor="none",
                    markeredgecolor=_colour(s.level), markeredgewidth=1.2, zorder=4,
                    clip_on=False)
            ax.annotate(str(int(t.cover_no[v])), (t.x[v], t.y[v]), xytext=(3, 3),
                        textcoords="offset points", fontsize=6, zorder=6, color="black")
        elif t.kind[v] == "depot":
            # Drawn last and unclipped: the depot sits in the map's corner.
            ax.plot(t.x[v], t.y[v], marker="s", markersize=8, color="white",
                    markeredgecolor="black", markeredgewidth=1.5, zorder=7, clip_on=False)


def _draw_stretch(ax, t: _Drawn, n: int, *, own: bool) -> None:
    """Stretch ``n``: its line (dashed away from its own level), start and end markers,
    level changes and stops."""
    s = t.parts[n]
    sl = slice(s.start, s.stop)
    ax.plot(t.x[sl], t.y[sl], color=_colour(s.level), linewidth=1.4,
            linestyle="-" if own else "--", zorder=3)
    ax.plot(t.x[s.start], t.y[s.start], marker="o", color=_colour(s.level), markersize=6,
            markeredgecolor="black", markeredgewidth=0.6, zorder=5, clip_on=False)
    ax.plot(t.x[s.stop - 1], t.y[s.stop - 1], marker="D", color=_colour(s.level),
            markersize=5, markeredgecolor="black", markeredgewidth=0.6, zorder=5,
            clip_on=False)
    _draw_level_changes(ax, t, n)
    _draw_stops(ax, t, s)


def _draw_panel(ax, t: _Drawn, level: int, env: Environment | None,
                shape: tuple[int, int]) -> None:
    """The panel of ``level``: the map's background (when given) and the stretches homed here."""
    rows, cols = shape
    if env is not None:
        ax.imshow(background(env, level), cmap="gray", vmin=0, vmax=1,
                  interpolation="nearest", extent=(0, cols, rows, 0))
        where = f"h{level} = {env.heights_m[level]:g} m"
    else:
        where = f"h{level}"
    for n, s in enumerate(t.parts):
        if t.home(s.level) == level:
            _draw_stretch(ax, t, n, own=s.level == level)
    ax.set_xlim(0, cols)
    ax.set_ylim(rows, 0)
    ax.set_aspect("equal")
    ax.set_title(f"Tour at {where}", fontsize=10)
    ax.tick_params(labelsize=7)


def _legend_handles(parts: list[Stretch], has_map: bool) -> list:
    """The markers, one line per level of the tour, and the map's shades when drawn."""
    handles = [
        Line2D([], [], marker="o", color="0.4", markeredgecolor="black", linestyle="none",
               label="start of a stretch at one height"),
        Line2D([], [], marker="D", color="0.4", markeredgecolor="black", linestyle="none",
               label="end of a stretch (height change)"),
        Line2D([], [], marker="o", markerfacecolor="none", markeredgecolor="0.2",
               linestyle="none", label="covering point (visit order)"),
        Line2D([], [], marker="s", color="white", markeredgecolor="black", linestyle="none",
               label="depot"),
        Line2D([], [], color="0.3", linestyle=":", label="change of height"),
    ]
    handles += [Line2D([], [], color=_colour(lv), linewidth=2, label=f"tour at h{lv}")
                for lv in sorted({s.level for s in parts})]
    if has_map:
        handles += [Patch(facecolor="black", edgecolor="black", label="obstacle at the panel's h"),
                    Patch(facecolor="0.4", edgecolor="black", label="lower obstacle (darker)"),
                    Patch(facecolor="0.8", edgecolor="black", label="higher obstacle (lighter)")]
    return handles


def _layout(fig: Figure, shape: tuple[int, int]) -> None:
    """Margins in inches turned into figure fractions (see `tour_figure_size`)."""
    h = fig.get_figheight()
    fig.subplots_adjust(left=0.06, right=0.98, top=1 - (_TOP_IN + 0.3) / h,
                        bottom=(_LEGEND_IN + 0.25) / h, wspace=0.18,
                        hspace=_TITLE_IN / _panel_height(shape))


def tour_figure(wp: pd.DataFrame, env: Environment | None, *, title: str = "") -> Figure:
    """Draw one tour (its waypoints, columns seq, kind, level, x, y) over ``env``.

    Parameters
    ----------
    wp : DataFrame
        The waypoints of one tour (cell units: x east along the columns, y south).
    env : Environment or None
        The map; None (or a map the tour does not fit) draws no background.
    title : str
        Figure title; a note is appended when the map is missing.

    Returns
    -------
    Figure
    """
    wp = _sorted(wp)
    t = _Drawn.of(wp)
    has_map = _fits(env, wp)
    if has_map:
        shape = env.shape
    else:
        shape = (int(np.ceil(wp["y"].max() + 1)), int(np.ceil(wp["x"].max() + 1)))
    n = len(t.panels)
    fig = Figure(figsize=tour_figure_size(n, shape))
    axes = fig.subplots(-(-n // _NCOLS), max(min(n, _NCOLS), 1), squeeze=False).ravel()
    for ax, level in zip(axes, t.panels, strict=False):
        _draw_panel(ax, t, int(level), env if has_map else None, shape)
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.legend(handles=_legend_handles(t.parts, has_map), loc="lower center", ncol=4,
               fontsize=7, frameon=False)
    note = "" if has_map else "  [map not available: drawn without background]"
    fig.suptitle(title + note, fontsize=10)
    _layout(fig, shape)
    return fig


def save_tour_figure(wp: pd.DataFrame, env: Environment | None, path: str | Path, *,
                     title: str = "", dpi: float = 110) -> Path:
    """Draw with `tour_figure` and save atomically.

    The PNG is `tour_pixels` ``(len(panel_levels(wp)), dpi, env.shape)`` (without a map:
    the extent of the waypoints, ``ceil(max y + 1)`` x ``ceil(max x + 1)`` cells).
    """
    return save_figure(tour_figure(wp, env, title=title), path, dpi=dpi)
