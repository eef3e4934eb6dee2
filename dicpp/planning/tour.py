"""Coverage tours a UAV can fly: covering points, the Theta* polyline, the cost.

A `Tour` is closed: it leaves the depot (ground cell ``env.depot`` at level 0),
visits its covering points in order and returns. Its polyline joins consecutive
stops by their Theta* paths, so every segment is free by the shared segment test
(design note section 1) and the UAV can fly it as it is. The cost is thesis
eq. (3.1): the polyline length in cell units plus a perception cost ``P`` per
covering point.

`PointTable` holds one Theta* distance matrix, with paths, over the depot and a set
of covering points; the planners index into it instead of searching again, so the
merges' double loops never run Theta*: each pair costs a table look-up.

`validate` checks a finished tour against the occupancy grid alone (coverage,
free segments, depot, order, length), independently of the caches that built it.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0)
>>> table = PointTable.build(env, [[1, 0, 2], [1, 2, 2]])
>>> tour = tour_from_sequence(table, [1, 2], zone="all", levels=(1,))
>>> round(tour.cost, 6)   # sqrt(5) out, 2 across, 3 back: free space is Euclidean
7.236068
>>> tour.kinds.tolist()
[0, 1, 1, 0]
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NoReturn

import numpy as np

from dicpp._validators import check_alpha
from dicpp.errors import InputError, TourValidationError
from dicpp.geometry.grid import VoxelGrid, voxel_grid
from dicpp.geometry.thetastar import DistanceMatrix, distance_matrix
from dicpp.planning import _tour_kernels as _tk
from dicpp.world.environment import Environment

__all__ = [
    "KIND_DEPOT",
    "KIND_COVER",
    "KIND_VIA",
    "Tour",
    "PointTable",
    "tour_from_sequence",
    "validate",
]

KIND_DEPOT = 0
KIND_COVER = 1
KIND_VIA = 2


@dataclass(frozen=True, eq=False)
class Tour:
    """A closed coverage tour, depot -> covering points -> depot.

    Attributes
    ----------
    points : ndarray of int64, shape (n, 3)
        Covering voxels (level, row, col) in visit order; the depot is not included.
    polyline : ndarray of int64, shape (p, 3)
        Every vertex of the flight path as voxels (level, row, col), from the depot
        back to the depot: covering points and the Theta* bend points between them.
        ``Tour.xyz(env)`` gives the same vertices in cell coordinates.
    kinds : ndarray of uint8, shape (p,)
        `KIND_DEPOT`, `KIND_COVER` or `KIND_VIA` for every polyline vertex.
    length : float
        Length of the polyline in cell units.
    perception : float
        Perception cost P per covering point.
    zone : str
        Name of the zone (or "map", or "a+b" for a merged tour).
    levels : tuple of int
        Flight levels the covering points were planned at (e.g. (1, 4) for h1,4).
    seconds : dict of str to float
        Time of each stage that produced the tour: "sensing", "art_gallery",
        "theta_star", "tsp", "merge" (absent stages are 0).
    work : dict of str to int
        Deterministic work counts of the same stages, keyed as
        `dicpp.planning.options.WORK_KEYS` (charged as `dicpp.planning.context`
        describes); a key absent is a count not known.
    tsp_solver : str
        Engine that produced the order (see `dicpp.tsp.TspResult.solver`); for a
        merged tour, the engines of the parts.
    tsp_gap : float
        Certified optimality gap of the order (0 when proven optimal); for a merged
        tour, the largest gap of its parts (the merge itself has no bound).
    tsp_optimal : bool
    tsp_clock : bool
        Whether a TSP behind the order was stopped by its wall-clock safety net
        (`dicpp.tsp.TspResult.stopped_by_clock`): such a tour may differ between runs.
    """

    points: np.ndarray
    polyline: np.ndarray
    kinds: np.ndarray
    length: float
    perception: float = 0.0
    zone: str = ""
    levels: tuple[int, ...] = ()
    seconds: dict[str, float] = field(default_factory=dict)
    tsp_solver: str = ""
    tsp_gap: float = 0.0
    tsp_optimal: bool = False
    tsp_clock: bool = False
    work: dict[str, int] = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        """Number of covering points."""
        return int(len(self.points))

    @property
    def cost(self) -> float:
        """Thesis eq. (3.1): polyline length + P x number of covering points."""
        return float(self.length + self.perception * self.n_points)

    @property
    def total_seconds(self) -> float:
        return float(sum(self.seconds.values()))

    def xyz(self, env: Environment) -> np.ndarray:
        """(p, 3) float polyline vertices in cell coordinates (x = j + 0.5, y = i + 0.5, z)."""
        p = self.polyline
        return np.stack([p[:, 2] + 0.5, p[:, 1] + 0.5, env.z[p[:, 0]]], axis=1)


@dataclass(frozen=True, eq=False)
class PointTable:
    """Theta* distances and paths over the depot (row 0) and a set of covering points.

    Attributes
    ----------
    dm : DistanceMatrix
        ``dm.points[0]`` is the depot voxel ``(0, *env.depot)``.
    index : dict of (int, int, int) to int
        Row of every voxel in ``dm``.
    """

    dm: DistanceMatrix
    index: dict[tuple[int, int, int], int]

    @classmethod
    def build(cls, env: Environment, points) -> PointTable:
        """One Theta* search per distinct point (and the depot), in parallel.

        Duplicate points and the depot itself among ``points`` are kept once.
        """
        depot = (0, int(env.depot[0]), int(env.depot[1]))
        uniq: dict[tuple[int, int, int], int] = {depot: 0}
        for p in np.asarray(points, dtype=np.int64).reshape(-1, 3):
            uniq.setdefault((int(p[0]), int(p[1]), int(p[2])), len(uniq))
        pts = np.array(list(uniq), dtype=np.int64).reshape(-1, 3)
        return cls(distance_matrix(env, pts), uniq)

    @property
    def D(self) -> np.ndarray:
        return self.dm.D

    @property
    def seconds(self) -> float:
        return self.dm.seconds

    @property
    def work(self) -> dict[str, int]:
        """The Theta* searches' work counts (`DistanceMatrix.work`), as work keys."""
        return {f"theta_star_{k}": int(v) for k, v in self.dm.work.items()}

    def __len__(self) -> int:
        return len(self.index)

    def rows(self, points) -> np.ndarray:
        """Row indices of the given voxels; KeyError names a voxel that is missing."""
        out = []
        for p in np.asarray(points, dtype=np.int64).reshape(-1, 3):
            key = (int(p[0]), int(p[1]), int(p[2]))
            if key not in self.index:
                raise KeyError(f"voxel {key} is not in the distance table")
            out.append(self.index[key])
        return np.array(out, dtype=np.int64)

    def cycle_length(self, seq) -> float:
        """Length of the closed walk depot -> seq... -> depot (``seq`` are row indices)."""
        s = np.concatenate([[0], np.asarray(seq, dtype=np.int64), [0]])
        return float(self.D[s[:-1], s[1:]].sum())

    def polyline(self, seq) -> tuple[np.ndarray, np.ndarray, float]:
        """Polyline voxels, kinds and length of depot -> seq... -> depot."""
        s = np.concatenate([[0], np.asarray(seq, dtype=np.int64), [0]])
        verts = [self.dm.points[0][None, :]]
        kinds = [np.array([KIND_DEPOT], dtype=np.uint8)]
        length = 0.0
        for a, b in zip(s[:-1], s[1:], strict=True):
            if a == b:
                continue  # a duplicate stop adds no flight
            path = self.dm.path(int(a), int(b))
            length += float(self.D[a, b])
            kind = np.full(len(path) - 1, KIND_VIA, dtype=np.uint8)
            kind[-1] = KIND_DEPOT if b == 0 else KIND_COVER
            verts.append(path[1:])
            kinds.append(kind)
        return np.concatenate(verts).astype(np.int64), np.concatenate(kinds), length


def tour_from_sequence(
    table: PointTable,
    seq,
    *,
    perception: float = 0.0,
    zone: str = "",
    levels: tuple[int, ...] = (),
    seconds: dict[str, float] | None = None,
    tsp_solver: str = "",
    tsp_gap: float = 0.0,
    tsp_optimal: bool = False,
    tsp_clock: bool = False,
    work: dict[str, int] | None = None,
) -> Tour:
    """The `Tour` visiting the table rows ``seq`` (depot excluded) in that order."""
    seq = np.asarray(seq, dtype=np.int64).reshape(-1)
    if (seq == 0).any():
        raise InputError("seq: the depot (row 0) is implicit at both ends, do not list it")
    polyline, kinds, length = table.polyline(seq)
    return Tour(
        points=table.dm.points[seq].astype(np.int64).reshape(-1, 3),
        polyline=polyline,
        kinds=kinds,
        length=length,
        perception=float(perception),
        zone=zone,
        levels=tuple(int(k) for k in levels),
        seconds=dict(seconds or {}),
        tsp_solver=tsp_solver,
        tsp_gap=float(tsp_gap),
        tsp_optimal=bool(tsp_optimal),
        tsp_clock=bool(tsp_clock),
        work=dict(work or {}),
    )


def _vox(v) -> str:
    return "(" + ", ".join(str(int(c)) for c in v) + ")"


def validate(
    env: Environment,
    tour: Tour,
    ground_cells,
    *,
    alpha_deg: float,
    atol: float = 1e-6,
) -> None:
    """Check a tour against the occupancy grid alone; raise on the first failure.

    Everything is recomputed from the occupancy grid (the column masks of
    `dicpp.geometry.grid.voxel_grid`) with `dicpp.geometry._segment_kernels.segment_free`
    (own ray casts, not the planner's coverage matrices or distance table):

    1. the covering points are voxels of the map at a flight level (>= 1), free,
       and at one of ``tour.levels`` when that is given;
    2. the polyline lies in the map on free voxels, every segment between
       consecutive vertices is free, and consecutive vertices differ unless they
       are the same stop (both cover or both depot);
    3. it starts and ends at the depot voxel ``(0, *env.depot)``, marked
       `KIND_DEPOT`, and no other vertex is marked depot;
    4. the `KIND_COVER` vertices are the covering points, in order (a stop listed
       twice in a row may appear once, as `tour_from_sequence` builds it);
    5. ``tour.length`` is the recomputed polyline length and ``tour.cost`` that
       length + P x n, both within ``atol`` relative to the value (absolute
       below 1);
    6. every required ground cell is seen by some covering point under the
       sensing rule (design note section 2): horizontal distance between cell
       centres <= z_k tan(alpha) + 1e-9 and the segment from the viewpoint to the
       ground point (j' + 0.5, i' + 0.5, 0) free.

    Parameters
    ----------
    env : Environment
    tour : Tour
    ground_cells : array_like of bool, shape (R, C)
        Cells the tour must cover, e.g. a zone's mask. Cells that are obstacles
        at the ground are ignored: there is no ground there to see.
    alpha_deg : float
        Half apex angle of the camera, degrees, 0 < alpha < 90.
    atol : float
        Tolerance of the length and cost checks.

    Raises
    ------
    TourValidationError
        Naming the check and the offending cell, point, vertex or segment.

    Examples
    --------
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0)
    >>> table = PointTable.build(env, [[1, 1, 1]])
    >>> tour = tour_from_sequence(table, [1], zone="all")
    >>> validate(env, tour, np.ones((3, 3), bool), alpha_deg=60.0)   # r = 1.73 cells
    >>> validate(env, tour, np.ones((3, 3), bool), alpha_deg=45.0)
    Traceback (most recent call last):
    ...
    dicpp.errors.TourValidationError: tour all: ground cell (0, 0) is not covered by any \
of its 1 covering points (0 within range, 4 required cells uncovered)
    """
    check_alpha(alpha_deg)
    ground = np.asarray(ground_cells, dtype=bool)
    if ground.shape != env.shape:
        raise InputError(f"ground_cells: shape {ground.shape} is not the map's {env.shape}")
    fail = _failure(tour)
    points, poly, kinds = _tour_arrays(tour, fail)
    grid = voxel_grid(env)
    _check_points(env, points, tour.levels, fail)  # 1.
    _check_polyline(env, poly, kinds, fail)  # 2. and 3.
    _check_segments(env, grid, poly, fail)  # 2.
    _check_order(points, poly, kinds, fail)  # 4.
    _check_length_and_cost(env, tour, points, poly, atol, fail)  # 5.
    _check_coverage(env, grid, points, ground, alpha_deg, fail)  # 6.


Fail = Callable[[str], NoReturn]


def _failure(tour: Tour) -> Fail:
    """The function that raises `TourValidationError` with the tour's name in front."""
    prefix = f"tour {tour.zone}: " if tour.zone else "tour: "

    def fail(msg: str) -> NoReturn:
        raise TourValidationError(prefix + msg)

    return fail


def _tour_arrays(tour: Tour, fail: Fail) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(points, polyline, kinds) of the tour, int64, once their shapes are checked."""
    points = np.asarray(tour.points)
    poly = np.asarray(tour.polyline)
    kinds = np.asarray(tour.kinds)
    if points.ndim != 2 or points.shape[1] != 3:
        fail(f"points: expected shape (n, 3), got {points.shape}")
    if poly.ndim != 2 or poly.shape[1] != 3 or len(poly) == 0:
        fail(f"polyline: expected shape (p, 3) with p >= 1, got {poly.shape}")
    if kinds.shape != (len(poly),):
        fail(f"kinds: shape {kinds.shape} does not match the {len(poly)} polyline vertices")
    return points.astype(np.int64), poly.astype(np.int64), kinds


def _vertex_coords(env: Environment, poly: np.ndarray):
    """Contiguous (rows, cols, altitudes) of the polyline vertices, for the kernels."""
    ii = np.ascontiguousarray(poly[:, 1])
    jj = np.ascontiguousarray(poly[:, 2])
    zz = np.ascontiguousarray(env.z[poly[:, 0]], dtype=np.float64)
    return ii, jj, zz


def _check_segments(env: Environment, grid: VoxelGrid, poly: np.ndarray, fail: Fail) -> None:
    # The vertices are known to be in the grid, so the kernel never reads outside it.
    ii, jj, zz = _vertex_coords(env, poly)
    s = int(_tk.first_blocked_segment(grid.colmask, grid.zlo, grid.zhi, ii, jj, zz))
    if s >= 0:
        fail(f"segment {s} from {_vox(poly[s])} to {_vox(poly[s + 1])} crosses an obstacle")


def _check_length_and_cost(
    env: Environment, tour: Tour, points: np.ndarray, poly: np.ndarray, atol: float, fail: Fail
) -> None:
    ii, jj, zz = _vertex_coords(env, poly)
    xyz = np.stack([jj + 0.5, ii + 0.5, zz], axis=1)
    length = float(np.sqrt((np.diff(xyz, axis=0) ** 2).sum(axis=1)).sum())
    if not abs(float(tour.length) - length) <= atol * max(1.0, length):
        fail(f"length {float(tour.length)!r} differs from the polyline's length {length!r}")
    if not np.isfinite(tour.perception):
        fail(f"perception {tour.perception!r} is not finite")
    cost = length + float(tour.perception) * len(points)
    if not abs(float(tour.cost) - cost) <= atol * max(1.0, abs(cost)):
        fail(f"cost {float(tour.cost)!r} differs from length + P x n = {cost!r}")


def _check_coverage(
    env: Environment,
    grid: VoxelGrid,
    points: np.ndarray,
    ground: np.ndarray,
    alpha_deg: float,
    fail: Fail,
) -> None:
    # Own ray casts from the covering points, over the required free ground cells.
    required = np.ascontiguousarray(ground & env.free_ground)
    zs = np.ascontiguousarray(env.z[points[:, 0]], dtype=np.float64)
    radii = zs * np.tan(np.radians(float(alpha_deg)))
    pts = np.ascontiguousarray(points[:, 1:])
    covered = _tk.covered_mask(grid.colmask, grid.zlo, grid.zhi, pts, zs, radii, required)
    missing = np.argwhere(required & ~covered)
    if len(missing):
        i, j = (int(v) for v in missing[0])
        near = int((np.hypot(pts[:, 0] - i, pts[:, 1] - j) <= radii + _tk.R_EPS).sum())
        what = f"{near} within range, all blocked" if near else "0 within range"
        fail(
            f"ground cell ({i}, {j}) is not covered by any of its {len(points)} covering points "
            f"({what}, {len(missing)} required cells uncovered)"
        )


def _check_points(env: Environment, points: np.ndarray, levels, fail: Fail) -> None:
    k_n, r_n, c_n = env.occ.shape
    for q, (k, i, j) in enumerate(points.tolist()):
        if not (0 <= i < r_n and 0 <= j < c_n):
            fail(f"covering point {q} {_vox((k, i, j))} is outside the {r_n}x{c_n} map")
        if not 1 <= k < k_n:
            fail(f"covering point {q} {_vox((k, i, j))} is not at a flight level 1..{k_n - 1}")
        if env.occ[k, i, j]:
            fail(f"covering point {q} {_vox((k, i, j))} is inside an obstacle")
        if levels and k not in levels:
            fail(
                f"covering point {q} {_vox((k, i, j))} is not at one of the tour's levels "
                f"{tuple(levels)}"
            )


def _check_polyline(env: Environment, poly: np.ndarray, kinds: np.ndarray, fail: Fail) -> None:
    k_n, r_n, c_n = env.occ.shape
    bad = np.nonzero(~np.isin(kinds, (KIND_DEPOT, KIND_COVER, KIND_VIA)))[0]
    if bad.size:
        fail(f"kinds: vertex {int(bad[0])} has unknown kind {int(kinds[bad[0]])}")
    inside = (
        (poly[:, 0] >= 0)
        & (poly[:, 0] < k_n)
        & (poly[:, 1] >= 0)
        & (poly[:, 1] < r_n)
        & (poly[:, 2] >= 0)
        & (poly[:, 2] < c_n)
    )
    if not inside.all():
        v = int(np.argmin(inside))
        fail(f"polyline vertex {v} {_vox(poly[v])} is outside the {k_n}x{r_n}x{c_n} grid")
    blocked = np.nonzero(env.occ[poly[:, 0], poly[:, 1], poly[:, 2]])[0]
    if blocked.size:
        v = int(blocked[0])
        fail(f"polyline vertex {v} {_vox(poly[v])} is inside an obstacle")
    depot = np.array([0, *env.depot], dtype=np.int64)
    for v, where in ((0, "starts"), (len(poly) - 1, "ends")):
        if not (poly[v] == depot).all():
            fail(f"the polyline {where} at {_vox(poly[v])}, not at the depot {_vox(depot)}")
        if kinds[v] != KIND_DEPOT:
            fail(
                f"polyline vertex {v} is the depot but is marked kind {int(kinds[v])}, "
                f"not KIND_DEPOT"
            )
    inner = np.nonzero(kinds[1:-1] == KIND_DEPOT)[0]
    if inner.size:
        fail(
            f"polyline vertex {int(inner[0]) + 1} is marked depot; only the first and last "
            "vertices may be"
        )
    same = np.nonzero((poly[1:] == poly[:-1]).all(axis=1))[0]
    for s in same.tolist():
        if kinds[s] != kinds[s + 1] or kinds[s] == KIND_VIA:
            fail(f"segment {s} repeats vertex {_vox(poly[s])} and is not a repeated stop")


def _dedup_consecutive(a: np.ndarray) -> np.ndarray:
    # Indices of the rows that differ from the row before them.
    if len(a) == 0:
        return np.zeros(0, dtype=np.int64)
    keep = np.ones(len(a), dtype=bool)
    keep[1:] = (a[1:] != a[:-1]).any(axis=1)
    return np.nonzero(keep)[0]


def _check_order(points: np.ndarray, poly: np.ndarray, kinds: np.ndarray, fail: Fail) -> None:
    cv = np.nonzero(kinds == KIND_COVER)[0]
    cv = cv[_dedup_consecutive(poly[cv])]
    pq = _dedup_consecutive(points)
    for q, v in zip(pq.tolist(), cv.tolist(), strict=False):
        if not (points[q] == poly[v]).all():
            fail(
                f"covering point {q} {_vox(points[q])} is not the next cover vertex of the "
                f"polyline (vertex {v} is {_vox(poly[v])})"
            )
    if len(pq) != len(cv):
        fail(
            f"the polyline has {len(cv)} cover stops but the tour lists {len(pq)} "
            "(repeats in a row counted once)"
        )
