"""Drawing an environment level by level, like the thesis's Figure 5.2 and Appendix A.

Matplotlib is imported here only, and this module is imported only by whoever
draws, so loading maps and planning do not pay for it. No pyplot: figures are
made with `matplotlib.figure.Figure`, which needs no GUI backend.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 4, 5), bool), [0, 2])
>>> out = save_levels_figure(env, pathlib.Path(tempfile.mkdtemp()) / "m.png", dpi=20)
>>> out.stat().st_size > 0
True
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from scipy import ndimage

from dicpp._atomic import atomic_file
from dicpp.world.environment import Environment

__all__ = ["FIGSIZE", "ZONE_COLOURS", "figure_pixels", "draw_levels", "save_levels_figure",
           "savefig_metadata"]

FIGSIZE = (12.0, 8.5)  # inches; fixed so that the pixel size is FIGSIZE * dpi
ZONE_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:cyan")
_NCOLS = 3


def savefig_metadata(fmt: str) -> dict | None:
    """The ``metadata`` of ``Figure.savefig`` that makes a file depend on the figure alone.

    Matplotlib stamps a PDF with the time it was written (``CreationDate``) and a PNG
    with its own version (``Software``); None leaves each out (Matplotlib's savefig
    documentation), so the same figure gives the same bytes on every run. Other
    formats: None (Matplotlib's defaults).

    >>> savefig_metadata("pdf"), savefig_metadata("svg")
    ({'CreationDate': None}, None)
    """
    return {"pdf": {"CreationDate": None}, "png": {"Software": None}}.get(fmt.lower())


def figure_pixels(dpi: float) -> tuple[int, int]:
    """(width, height) in pixels of a PNG written by `save_levels_figure` at ``dpi``."""
    return round(FIGSIZE[0] * dpi), round(FIGSIZE[1] * dpi)


def _outline(mask: np.ndarray) -> np.ndarray:
    """(N, 2, 2) unit segments (x, y) on the cell edges between ``mask`` and the rest."""
    p = np.pad(mask, 1, constant_values=False)
    inner = p[1:-1, 1:-1]
    segs = []
    # Horizontal edges: the top edge of cell (i, j) lies at y = i, from x = j to j + 1.
    for i, j in np.argwhere(inner & ~p[:-2, 1:-1]):
        segs.append(((j, i), (j + 1, i)))
    for i, j in np.argwhere(inner & ~p[2:, 1:-1]):
        segs.append(((j, i + 1), (j + 1, i + 1)))
    for i, j in np.argwhere(inner & ~p[1:-1, :-2]):
        segs.append(((j, i), (j, i + 1)))
    for i, j in np.argwhere(inner & ~p[1:-1, 2:]):
        segs.append(((j + 1, i), (j + 1, i + 1)))
    return np.asarray(segs, dtype=float).reshape(-1, 2, 2)


def _label_point(mask: np.ndarray) -> tuple[float, float]:
    """(x, y) of the zone cell farthest from the zone's border: inside even for odd shapes."""
    dist = ndimage.distance_transform_edt(np.pad(mask, 1))[1:-1, 1:-1]
    i, j = np.unravel_index(int(np.argmax(dist)), mask.shape)
    return j + 0.5, i + 0.5


def draw_levels(env: Environment, fig: Figure | None = None, *, note: str = "") -> Figure:
    """Draw every level of ``env`` in a grid of panels, three to a row.

    Obstacles are black and free cells white; every zone of the division is
    outlined in its own colour (the second and later zones dashed, so a shared
    border shows both) and labelled "name (type N)"; the depot is a red star.

    Parameters
    ----------
    env : Environment
    fig : Figure, optional
        Drawn into when given (it should be empty); else a new `FIGSIZE` figure.
    note : str
        A second title line, e.g. how the division was found.

    Returns
    -------
    Figure
    """
    if fig is None:
        fig = Figure(figsize=FIGSIZE)
    n = env.n_levels
    nrows = -(-n // _NCOLS)
    axes = fig.subplots(nrows, _NCOLS, squeeze=False)
    zones = env.zones()
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.set_axis_off()
            continue
        _draw_level(ax, env, k, zones)
    handles = _legend_handles(env, zones)
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    r, c = env.shape
    title = (
        f"Environment {env.name}: {r} x {c} cells of {env.cell_m:g} m, "
        f"{env.n_levels} levels (black = obstacle)"
    )
    fig.suptitle(f"{title}\n{note}" if note else title)
    fig.subplots_adjust(left=0.04, right=0.98, top=0.90, bottom=0.08, wspace=0.15, hspace=0.25)
    return fig


def _draw_level(ax, env: Environment, k: int, zones) -> None:
    """Level ``k`` in one panel: free cells white, zone outlines and labels, the depot."""
    r, c = env.shape
    free = (~env.occ[k]).astype(float)
    ax.imshow(free, cmap="gray", vmin=0, vmax=1, interpolation="nearest", extent=(0, c, r, 0))
    for z_n, zone in enumerate(zones):
        colour = ZONE_COLOURS[z_n % len(ZONE_COLOURS)]
        ax.add_collection(
            LineCollection(
                _outline(zone.mask),
                colors=colour,
                linewidths=2.2 if z_n == 0 else 1.6,
                linestyles="solid" if z_n == 0 else (0, (3, 2)),
            )
        )
        x, y = _label_point(zone.mask)
        ax.text(
            x, y, f"{zone.name} (type {zone.type})", color=colour, fontsize=7,
            ha="center", va="center",
            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": colour, "pad": 1.5},
        )
    di, dj = env.depot
    ax.plot(dj + 0.5, di + 0.5, marker="*", color="red", markersize=9, markeredgecolor="k")
    ax.set_xlim(0, c)
    ax.set_ylim(r, 0)
    ax.set_aspect("equal")
    ax.set_title(f"h{k} = {env.heights_m[k]:g} m")
    ax.tick_params(labelsize=7)


def _legend_handles(env: Environment, zones) -> list[Line2D]:
    """One legend entry per zone (solid for the first, dashed after), then the depot."""
    handles = [
        Line2D([], [], color=ZONE_COLOURS[z_n % len(ZONE_COLOURS)],
               linestyle="-" if z_n == 0 else "--", label=f"{z.name} (type {z.type})")
        for z_n, z in enumerate(zones)
    ]
    di, dj = env.depot
    handles.append(
        Line2D([], [], marker="*", color="red", markeredgecolor="k", linestyle="none",
               markersize=9, label=f"depot ({di}, {dj})")
    )
    return handles


def save_levels_figure(
    env: Environment, path: str | Path, *, dpi: float = 100, note: str = ""
) -> Path:
    """Draw ``env`` with `draw_levels` (``note`` as its second title line) and save it.

    The format follows the suffix.

    The size is fixed (no tight bounding box): a PNG is `figure_pixels` ``(dpi)``; the
    file carries no date or version (`savefig_metadata`).
    The file is written to a temporary name in the same folder, then renamed.

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    fig = draw_levels(env, note=note)
    with atomic_file(path, "wb") as fh:
        fig.savefig(fh, format=fmt, dpi=dpi, metadata=savefig_metadata(fmt))
    return path
