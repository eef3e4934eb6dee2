"""The survey grid a ground-station tool flies, judged by dicpp's sensing model.

QGroundControl's *Survey* and Mission Planner's *Grid* draw a boustrophedon
("lawnmower") pattern over the area: parallel lines at one altitude, flown back and
forth, photos at a fixed spacing along each line. `plan_sweep` builds that pattern at
one flight level of a map and says what it would really see, so dicpp's full-coverage
tours can be compared with the pattern a pilot's ground station already draws.

The rule, in cell units (design note section 2: ground radius r = z_k tan(alpha)):

* **Spacing.** The tools space the lines and the photos by the camera footprint
  times (1 - overlap); the overlap is there for photogrammetric stitching, which this
  model does not ask for, so the footprint alone sets both spacings. The footprint is
  the square inscribed in the circular ground disc (side r sqrt 2), which tiles the
  plane with no gap. Sensing judges cell centres, so the tile is made of whole cells:
  the largest square block of (2a + 1) x (2a + 1) cells, centred on the photo cell,
  whose every cell centre lies within r of the photo's, i.e. ``a = floor(r / sqrt 2)``
  and a spacing of ``2a + 1`` cells, between lines and between photos alike. On an
  obstacle-free field every ground cell is then within r of a photo point.
* **Positions.** Along an axis of L cells the photo (or line) positions are
  ``min(a + m (2a + 1), L - 1)`` for m = 0, 1, ... while the tile's first cell
  ``m (2a + 1)`` is inside the map (``ceil(L / (2a + 1))`` positions): the lattice is
  anchored at the map's top-left corner and its last position is pulled back onto
  the far edge.
* **Orientation.** The lines run along the map's longer side (lines of constant row
  when it has at least as many columns as rows, else lines of constant column). That
  never needs more lines, so more turns, than the other way (``ceil`` is monotone).
* **Order.** The first line is the outermost one nearer the depot (the first on a
  tie); it is flown from its end nearer the depot (the low end on a tie), and the
  lines alternate direction, each turn a straight leg to the next line's first photo.
* **Flight.** From the depot on the ground, a vertical climb to the sweep level above
  the depot, a straight leg to the first photo, the lines, a straight leg back to the
  point above the depot and the vertical descent: the path an autopilot flies for
  such a mission (`dicpp.planning.flight`), so its flown path is the tour's polyline.

A level where this path touches an obstacle (the free-segment test of design note
section 1) gives an infeasible `SweepPlan` whose reason names the leg and the first
obstacle voxel on it. Otherwise the tour's covering points are the photo voxels and
`SweepPlan.coverage` is the share of the map's free ground cells that the photo points
see under the sensing rule (the kernel of `dicpp.geometry.sensing.coverage`, with
occlusion and roofs): a sweep is not made to cover everything, and it does not.

"At one altitude above the tallest obstacle": `survey_environment` adds one free
level a level step above the top when the map's top level holds an obstacle (the
thesis maps do: their buildings reach the 10 m level), since no level of the map
then clears every obstacle.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((3, 7, 12), bool), [0, 2, 4], cell_m=2.0)
>>> pattern = sweep_pattern(env, 2, 60.0)        # r = 3.46 cells: a = 2, spacing 5
>>> pattern.half, pattern.step, pattern.along_rows, pattern.lines
(2, 5, True, (2, 6))
>>> pattern.photos[:, 1:].tolist()
[[2, 2], [2, 7], [2, 11], [6, 11], [6, 7], [6, 2]]
>>> plan = plan_sweep(env, 2, 60.0)
>>> plan.feasible, plan.tour.n_points, plan.coverage
(True, 6, 1.0)
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from dicpp._validators import check_alpha, check_level
from dicpp.geometry import _sensing_kernels
from dicpp.geometry.grid import voxel_grid
from dicpp.geometry.sensing import ground_radius
from dicpp.planning import _tour_kernels as _tk
from dicpp.planning.tour import KIND_COVER, KIND_DEPOT, KIND_VIA, Tour
from dicpp.planning.zones import ZonePlan
from dicpp.world.environment import Environment

__all__ = [
    "SweepPattern",
    "SweepPlan",
    "clear_level",
    "plan_sweep",
    "survey_environment",
    "sweep_pattern",
]

logger = logging.getLogger(__name__)

#: The `Tour.zone` of a sweep (the whole map, as the baseline's "map").
ZONE = "map"


def _positions(length: int, half: int, step: int) -> list[int]:
    """Photo or line positions along an axis of ``length`` cells (module docstring)."""
    return [min(half + m * step, length - 1) for m in range(math.ceil(length / step))]


@dataclass(frozen=True, eq=False)
class SweepPattern:
    """Where the photos of one level's sweep are and in which order (module docstring).

    Attributes
    ----------
    level : int
    radius : float
        Ground radius r in cells at the level.
    half : int
        a = floor(r / sqrt 2): a photo's tile reaches ``a`` cells either side.
    step : int
        2a + 1, the spacing in cells between lines and between photos on a line.
    along_rows : bool
        True for lines of constant row (flown east-west), False for constant column.
    lines : tuple of int
        The row (or column) of every line, in flight order.
    photos : ndarray of int64, shape (n, 3)
        Photo voxels (level, row, col) in flight order.
    line_of : ndarray of int64, shape (n,)
        Index into ``lines`` of each photo's line.
    """

    level: int
    radius: float
    half: int
    step: int
    along_rows: bool
    lines: tuple[int, ...]
    photos: np.ndarray
    line_of: np.ndarray


def sweep_pattern(env: Environment, level: int, alpha_deg: float) -> SweepPattern:
    """The boustrophedon photo points of ``level`` (the rule of the module docstring).

    Parameters
    ----------
    env : Environment
    level : int
        Flight level, 1 .. n_levels - 1.
    alpha_deg : float
        Half apex angle of the camera, degrees, 0 < alpha < 90.

    Returns
    -------
    SweepPattern

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 9, 4), bool), [0, 2], cell_m=2.0, depot=(8, 0))
    >>> p = sweep_pattern(env, 1, 70.0)            # r = 2.75: a = 1, spacing 3
    >>> p.along_rows, p.lines, p.photos[:, 1:].tolist()   # depot bottom-left: from there
    (False, (1, 3), [[7, 1], [4, 1], [1, 1], [1, 3], [4, 3], [7, 3]])
    """
    check_alpha(alpha_deg)
    check_level(level, env.n_levels)
    radius = ground_radius(env, level, alpha_deg)
    half = int(math.floor(radius / math.sqrt(2.0) + 1e-9))  # the sensing rule's tolerance
    step = 2 * half + 1
    rows, cols = env.shape
    along_rows = cols >= rows
    cross_len, along_len = (rows, cols) if along_rows else (cols, rows)
    d_cross, d_along = env.depot if along_rows else env.depot[::-1]
    lines = _positions(cross_len, half, step)
    if abs(d_cross - lines[-1]) < abs(d_cross - lines[0]):
        lines = lines[::-1]
    stops = _positions(along_len, half, step)
    if abs(d_along - stops[-1]) < abs(d_along - stops[0]):
        stops = stops[::-1]
    photos, line_of = [], []
    for n, c in enumerate(lines):
        for s in stops if n % 2 == 0 else stops[::-1]:
            photos.append((level, c, s) if along_rows else (level, s, c))
            line_of.append(n)
    return SweepPattern(
        level=int(level), radius=radius, half=half, step=step, along_rows=along_rows,
        lines=tuple(lines), photos=np.array(photos, dtype=np.int64).reshape(-1, 3),
        line_of=np.array(line_of, dtype=np.int64),
    )  # fmt: skip


def _polyline(env: Environment, pattern: SweepPattern) -> tuple[np.ndarray, np.ndarray, list]:
    """Voxels, kinds and a name per segment of the flight (module docstring, *Flight*)."""
    depot = (0, *env.depot)
    above = (pattern.level, *env.depot)
    photos = [tuple(int(v) for v in p) for p in pattern.photos]
    verts = [depot] + ([above] if photos[0] != above else []) + photos
    kinds = [KIND_DEPOT] + [KIND_VIA] * (len(verts) - 1 - len(photos)) + [KIND_COVER] * len(photos)
    legs = ["the climb above the depot"] if photos[0] != above else []
    legs.append("the leg from above the depot to the first photo")
    axis = "row" if pattern.along_rows else "column"
    for q in range(1, len(photos)):
        a, b = pattern.line_of[q - 1], pattern.line_of[q]
        legs.append(
            f"sweep line {a + 1} ({axis} {pattern.lines[a]})" if a == b
            else f"the turn from line {a + 1} to line {b + 1}"
        )  # fmt: skip
    if photos[-1] != above:
        verts.append(above)
        kinds.append(KIND_VIA)
        legs.append("the leg from the last photo back above the depot")
    verts.append(depot)
    kinds.append(KIND_DEPOT)
    legs.append("the descent to the depot")
    return np.array(verts, dtype=np.int64), np.array(kinds, dtype=np.uint8), legs


def _first_obstacle(env: Environment, a: np.ndarray, b: np.ndarray) -> str:
    """The first occupied voxel on an axis-aligned segment from ``a`` to ``b`` ("" if none).

    Such a segment runs through cell centres inside one slab (or one column), so it
    touches exactly the voxels it passes through; a slanted one is named by its ends only.
    """
    diff = np.nonzero(a != b)[0]
    if len(diff) != 1:
        return ""
    ax = int(diff[0])
    sign = 1 if b[ax] > a[ax] else -1
    for t in range(int(a[ax]), int(b[ax]) + sign, sign):
        v = a.copy()
        v[ax] = t
        if env.occ[tuple(v)]:
            return f", first obstacle voxel {tuple(int(x) for x in v)}"
    return ""


def _blocked(env: Environment, poly: np.ndarray, legs: list[str]) -> str:
    """Why the flight touches an obstacle ("" when every segment is free)."""
    grid = voxel_grid(env)
    ii, jj = np.ascontiguousarray(poly[:, 1]), np.ascontiguousarray(poly[:, 2])
    zz = np.ascontiguousarray(env.z[poly[:, 0]], dtype=np.float64)
    s = int(_tk.first_blocked_segment(grid.colmask, grid.zlo, grid.zhi, ii, jj, zz))
    if s < 0:
        return ""
    a, b = poly[s], poly[s + 1]
    h = float(env.heights_m[int(max(a[0], b[0]))])
    return (
        f"the sweep at {h:g} m hits an obstacle on {legs[s]}, from voxel "
        f"{tuple(int(v) for v in a)} to {tuple(int(v) for v in b)}{_first_obstacle(env, a, b)}"
    )


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """The sweep of one level: its tour and what it sees, or where it would collide.

    Attributes
    ----------
    level : int
    pattern : SweepPattern
    tour : Tour or None
        Depot -> photos -> depot (module docstring, *Flight*); None when it collides.
    reason : str
        Where the sweep hits an obstacle ("" when feasible).
    seen : ndarray of bool, shape (R, C)
        Free ground cells some photo point sees (all False when infeasible).
    coverage : float
        ``seen`` cells / free ground cells of the map; NaN when infeasible.
    seconds : dict of str to float
        "sensing" (the coverage sets of the photos, which judge the sweep) and
        "art_gallery" (placing the photos and checking the path: the step that stands
        in for the Art Gallery and the TSP).
    """

    level: int
    pattern: SweepPattern
    tour: Tour | None
    reason: str = ""
    seen: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), bool))
    coverage: float = float("nan")
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return self.tour is not None

    @property
    def n_photos(self) -> int:
        """Number of photo points (also when infeasible: the pattern's)."""
        return int(len(self.pattern.photos))

    def zone_plan(self) -> ZonePlan:
        """The sweep as the whole-map `ZonePlan` of its level (what a result row reads)."""
        return ZonePlan(
            feasible=self.feasible, tour=self.tour, zone=ZONE, levels=(self.level,),
            reason=self.reason, seconds=dict(self.seconds), algorithm="lawnmower",
        )  # fmt: skip


def clear_level(env: Environment) -> int | None:
    """The lowest flight level with no obstacle at it or above (None: every level has one).

    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((4, 3, 3), bool); occ[:3, 1, 1] = True
    >>> clear_level(Environment(occ, [0, 2, 4, 6])), clear_level(Environment(occ[:3], [0, 2, 4]))
    (3, None)
    """
    for k in range(1, env.n_levels):
        if not env.occ[k:].any():
            return k
    return None


def survey_environment(env: Environment) -> Environment:
    """``env``, or ``env`` with one free level added above when no flight level clears it.

    The level added sits one level step (``heights_m[-1] - heights_m[-2]``) above the
    top level, so the map's voxel slabs do not move (the top slab ends at the
    midpoint between the old top and the new level, where it ended before).

    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((3, 2, 2), bool); occ[2, 0, 1] = True
    >>> env = Environment(occ, [0, 2, 4])
    >>> survey_environment(env).heights_m.tolist(), clear_level(survey_environment(env))
    ([0.0, 2.0, 4.0, 6.0], 3)
    """
    if clear_level(env) is not None:
        return env
    h = env.heights_m
    top = float(h[-1] + (h[-1] - h[-2]))
    occ = np.concatenate([env.occ, np.zeros((1, *env.shape), bool)])
    return env.replace(occ=occ, heights_m=np.append(h, top))


def _seen(env: Environment, pattern: SweepPattern) -> np.ndarray:
    """(R, C) bool: the free ground cells some photo sees (the coverage-set kernel).

    `dicpp.geometry.sensing.coverage` runs the same kernel from every free voxel of
    the level; a sweep needs the rows of its photos only (one or two hundred of the
    level's thousands of voxels), so it asks the kernel for those.
    """
    grid = voxel_grid(env)
    ground = np.argwhere(env.free_ground).astype(np.int64)
    gidx = np.full(env.shape, -1, dtype=np.int64)
    gidx[ground[:, 0], ground[:, 1]] = np.arange(len(ground))
    vp = np.ascontiguousarray(pattern.photos[:, 1:])
    z = float(env.z[pattern.level])
    _, cells = _sensing_kernels.coverage_csr(
        grid.colmask, grid.zlo, grid.zhi, vp, z, pattern.radius, gidx
    )
    seen = np.zeros(env.shape, bool)
    hit = ground[np.unique(cells)]
    seen[hit[:, 0], hit[:, 1]] = True
    return seen


def plan_sweep(
    env: Environment,
    level: int,
    alpha_deg: float,
    *,
    perception: float = 0.0,
) -> SweepPlan:
    """The survey sweep of ``level`` (module docstring): its tour and coverage, or why not.

    Parameters
    ----------
    env : Environment
        The map to fly (`survey_environment` of a map for its clear level).
    level : int
        Flight level, 1 .. n_levels - 1.
    alpha_deg : float
        Half apex angle of the camera, degrees, 0 < alpha < 90.
    perception : float
        Perception cost P per photo in the tour's cost (thesis eq. 3.1).

    Returns
    -------
    SweepPlan
    """
    t0 = time.perf_counter()
    pattern = sweep_pattern(env, level, alpha_deg)
    poly, kinds, legs = _polyline(env, pattern)
    reason = _blocked(env, poly, legs)
    placed = time.perf_counter() - t0
    if reason:
        logger.info("sweep h%d: infeasible, %s", level, reason)
        return SweepPlan(level, pattern, None, reason, seconds={"art_gallery": placed})
    t1 = time.perf_counter()
    seen = _seen(env, pattern)
    sensed = time.perf_counter() - t1
    share = float(seen.sum() / max(1, int(env.free_ground.sum())))
    xyz = np.stack([poly[:, 2] + 0.5, poly[:, 1] + 0.5, env.z[poly[:, 0]]], axis=1)
    seconds = {"sensing": float(sensed), "art_gallery": placed}
    tour = Tour(
        points=pattern.photos.copy(), polyline=poly, kinds=kinds,
        length=float(np.linalg.norm(np.diff(xyz, axis=0), axis=1).sum()),
        perception=float(perception), zone=ZONE, levels=(int(level),), seconds=seconds,
        tsp_solver="", tsp_gap=float("nan"), tsp_optimal=False,
    )  # fmt: skip
    logger.info(
        "sweep h%d: %d photos, length %.2f, sees %.1f %% of the free ground",
        level, tour.n_points, tour.length, 100 * share,
    )  # fmt: skip
    return SweepPlan(level, pattern, tour, "", seen, share, seconds)
