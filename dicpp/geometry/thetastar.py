"""Theta*: any-angle shortest paths in the 3D voxel grid (thesis section 4.1.2).

Basic Theta* (Daniel et al. 2010) on the 26-neighbourhood, single source and no
goal, so one search fills a whole distance row (the thesis's "Distances with
Theta*"). Geometry follows the design note, section 1:

* a voxel (k, i, j) is the point (j + 0.5, i + 0.5, z[k]) in cell units; costs
  are Euclidean lengths in cell units (levels may be unevenly spaced);
* every move, including the 26 neighbour moves, and every line-of-sight shortcut
  is allowed only when `dicpp.geometry._segment_kernels.segment_free` says the straight segment
  touches no occupied voxel (conservative at edges and corners), so each
  returned polyline is flyable.

The searches run in `dicpp.geometry._theta_kernels` over the environment's shared
`dicpp.geometry.grid.VoxelGrid` (move masks and level tables built once).

Properties (tested): in free space the distance is the Euclidean distance; it
is never shorter than the Euclidean distance and never longer than a
26-connected Dijkstra on the same moves. The latter holds because vertices
whose ``g`` drops after their expansion are re-opened (Basic Theta* can expand
out of order; see `dicpp.geometry._theta_kernels`). ``g`` is exactly the length of the
polyline that the parents describe.

Theta* distances are slightly asymmetric (d(a, b) != d(b, a)); `distance_matrix`
keeps the shorter direction of every pair and its path.

`distance_matrix` searches only where it must. Two points whose straight segment is
free (the same conservative test as every move) are at their Euclidean distance,
which no path can beat, so their pair needs no search; a point in sight of all others
is never searched from, and a search stops as soon as no open vertex can shorten the
path to any point hidden from its source (the rule and its proof are in
`dicpp.geometry._theta_kernels`). Each distance is therefore the shorter of the
straight segment, when free, and the Theta* paths of both directions, and still
never longer than the 26-connected Dijkstra distance. Memory holds the distances and
the parent chains of the hidden pairs only: a search's parent array is dropped as
soon as its chains are read.

Progress: `distance_matrix` logs how far the Theta* table of a large point set is
(the share of sources done and the time left, through `dicpp._progress.Progress`) on
this module's logger, ``dicpp.geometry.thetastar``, at INFO.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> occ = np.zeros((2, 5, 5), bool); occ[:, 2, 2] = True      # one tall pillar
>>> env = Environment(occ, [0, 2], cell_m=2.0)
>>> res = theta_star(env, (1, 2, 0))
>>> round(float(res.g[1, 2, 4]), 6) == round(2 * 5 ** 0.5, 6)  # around its corner
True
>>> res.path_to((1, 2, 4)).tolist()
[[1, 2, 0], [1, 1, 2], [1, 2, 4]]

(The module passes 500 lines: the three public searches, one source, a table, a pair,
share their checks and chain extraction here, so their answers agree bit for bit.)
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from dicpp._progress import Progress
from dicpp._validators import check_voxel
from dicpp.errors import InputError, UnreachableCellError
from dicpp.geometry import _theta_kernels as _tk
from dicpp.geometry.grid import VoxelGrid, voxel_grid
from dicpp.world.environment import Environment

__all__ = [
    "ThetaStarResult",
    "DistanceMatrix",
    "theta_star",
    "distance_matrix",
    "pair_path",
    "path_length",
]

logger = logging.getLogger(__name__)

# Sources per parallel call. Each call ends when its slowest thread does, and searches
# vary in length (a few times the median at most), so longer calls leave threads idle
# for less of the table; the parent arrays of a call (4 bytes a voxel each) bound it,
# and the upper limit keeps the progress log moving.
_CHUNK_MIN = 32
_CHUNK_MAX = 256
_CHUNK_BYTES = 64 << 20


def _chunk(n_voxels: int) -> int:
    """Sources per parallel call on a grid of ``n_voxels``.

    Examples
    --------
    >>> _chunk(6 * 80 * 70), _chunk(6 * 200 * 200), _chunk(10 ** 8)
    (256, 69, 32)
    """
    return int(min(_CHUNK_MAX, max(_CHUNK_MIN, _CHUNK_BYTES // (4 * max(n_voxels, 1)))))


def _check_voxel(env: Environment, voxel, what: str) -> tuple[int, int, int]:
    k, i, j = check_voxel(voxel, env.occ.shape, what)
    if env.occ[k, i, j]:
        raise InputError(f"{what}: voxel ({k}, {i}, {j}) is inside an obstacle")
    return k, i, j


def _polyline(chain: np.ndarray, shape: tuple[int, int, int]) -> np.ndarray:
    # chain: flat indices from the end back to the start.
    k, i, j = np.unravel_index(chain[::-1].astype(np.int64), shape)
    return np.stack([k, i, j], axis=1).astype(np.int64)


@dataclass(frozen=True, eq=False)
class ThetaStarResult:
    """Distances and parents of one single-source Theta* search.

    Attributes
    ----------
    g : ndarray of float, shape (K, R, C)
        Length in cell units of the path from the source; inf where unreachable
        (and on obstacles).
    parent : ndarray of int32, shape (K, R, C)
        Flat index (into ``g.ravel()``) of each voxel's predecessor on its path;
        -1 for the source and for unreached voxels.
    source : (int, int, int)
        The source voxel (k, i, j).

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
    >>> res = theta_star(env, (0, 0, 0))
    >>> float(res.g[2, 0, 2]) == 8 ** 0.5           # free space: Euclidean
    True
    >>> res.path_to((2, 0, 2)).tolist()
    [[0, 0, 0], [2, 0, 2]]
    """

    g: np.ndarray
    parent: np.ndarray
    source: tuple[int, int, int]

    def _voxel(self, target) -> tuple[int, int, int]:
        return check_voxel(target, self.g.shape, "target")

    def distance(self, target) -> float:
        """Path length to ``target`` (k, i, j); inf when unreachable."""
        k, i, j = self._voxel(target)
        return float(self.g[k, i, j])

    def path_to(self, target) -> np.ndarray:
        """(p, 3) int voxels (k, i, j) from the source to ``target``.

        Consecutive voxels are joined by free straight segments; ``p == 1`` when
        ``target`` is the source.

        Raises
        ------
        UnreachableCellError
            When ``target`` cannot be reached from the source.
        """
        k, i, j = self._voxel(target)
        if not np.isfinite(self.g[k, i, j]):
            raise UnreachableCellError(
                f"target: voxel ({k}, {i}, {j}) is not reachable from {self.source}"
            )
        flat_parent = self.parent.reshape(-1)
        chain = [int(np.ravel_multi_index((k, i, j), self.g.shape))]
        while flat_parent[chain[-1]] >= 0:
            chain.append(int(flat_parent[chain[-1]]))
        return _polyline(np.asarray(chain), self.g.shape)


def theta_star(env: Environment, source) -> ThetaStarResult:
    """Basic Theta* from ``source`` (k, i, j) to every voxel of ``env``.

    Parameters
    ----------
    env : Environment
    source : (int, int, int)
        A free voxel (k, i, j); the depot is (0, *env.depot).

    Returns
    -------
    ThetaStarResult

    Raises
    ------
    dicpp.errors.InputError
        If ``source`` is outside the grid or inside an obstacle.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((2, 3, 5), bool); occ[:, :2, 2] = True  # a wall, gap in row 2
    >>> env = Environment(occ, [0, 2], cell_m=2.0)
    >>> res = theta_star(env, (1, 0, 0))
    >>> res.path_to((1, 0, 4)).tolist()
    [[1, 0, 0], [1, 2, 1], [1, 2, 3], [1, 0, 4]]
    """
    k, i, j = _check_voxel(env, source, "source")
    grid = voxel_grid(env)
    src = int(np.ravel_multi_index((k, i, j), grid.shape))
    g, parent = _tk.theta_star_from(
        grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.moves, grid.z, _tk.OFFSETS, src
    )
    g = g.reshape(grid.shape)
    parent = parent.reshape(grid.shape)
    g.setflags(write=False)
    parent.setflags(write=False)
    return ThetaStarResult(g=g, parent=parent, source=(k, i, j))


def path_length(env: Environment, path) -> float:
    """Euclidean length in cell units of a voxel polyline (p, 3) of (k, i, j).

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 2, 5), bool), [0, 2, 6], cell_m=2.0)  # z = 0, 1, 3
    >>> path_length(env, [[0, 0, 0], [2, 0, 4]])
    5.0
    """
    p = np.asarray(path)
    if p.ndim != 2 or p.shape[1] != 3 or not np.issubdtype(p.dtype, np.integer):
        raise InputError(f"path: expected an integer (p, 3) array of voxels, got shape {p.shape}")
    if len(p) < 2:
        return 0.0
    z = np.asarray(env.z, dtype=np.float64)
    d = np.stack(
        [
            np.diff(p[:, 2]).astype(np.float64),
            np.diff(p[:, 1]).astype(np.float64),
            np.diff(z[p[:, 0]]),
        ],
        axis=1,
    )
    return float(np.sqrt((d * d).sum(axis=1)).sum())


@dataclass(frozen=True, eq=False)
class DistanceMatrix:
    """Theta* distances and paths between a set of voxels.

    Attributes
    ----------
    points : ndarray of int, shape (n, 3)
        The voxels (k, i, j), in the order of the rows of ``D``.
    D : ndarray of float, shape (n, n)
        Path lengths in cell units; symmetric with a zero diagonal when
        symmetrised; inf where a pair is not connected.
    kept : ndarray of bool, shape (n, n)
        ``kept[a, b]`` is True when the path between a and b comes from the
        search started at a (with ``symmetrize="min"``, ``path(a, b)`` is then that
        search's path and ``path(b, a)`` its reverse; with ``"none"`` every pair is
        kept and ``path(b, a)`` comes from the search started at b).
    seconds : float
        Wall-clock time of the searches and path extraction.
    work : dict of str to int
        What the searches did, the same on every machine: ``"expansions"`` and
        ``"los_tests"`` summed over the searches (`dicpp.geometry._theta_kernels`,
        "Work counts"); the sight matrix's pair tests are not counted.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0)
    >>> dm = distance_matrix(env, [[0, 0, 0], [1, 2, 2]])
    >>> float(dm.D[0, 1]) == 9 ** 0.5, dm.path(1, 0).tolist()
    (True, [[1, 2, 2], [0, 0, 0]])
    """

    points: np.ndarray
    D: np.ndarray
    kept: np.ndarray
    sight: np.ndarray
    seconds: float
    _shape: tuple[int, int, int]
    _ptr: np.ndarray
    _nodes: np.ndarray
    work: dict[str, int] = field(default_factory=dict)

    def path(self, a: int, b: int) -> np.ndarray:
        """(p, 3) int voxels (k, i, j) from ``points[a]`` to ``points[b]``.

        The polyline's length is ``D[a, b]``; consecutive voxels are joined by
        free straight segments.

        Raises
        ------
        UnreachableCellError
            When the two points are not connected.
        """
        n = len(self.points)
        a, b = int(a), int(b)
        if not (0 <= a < n and 0 <= b < n):
            raise IndexError(f"point index out of range 0..{n - 1}: ({a}, {b})")
        if not np.isfinite(self.D[a, b]):
            raise UnreachableCellError(
                f"points {a} {tuple(self.points[a])} and {b} {tuple(self.points[b])} "
                "are not connected"
            )
        if self.sight[a, b]:  # a free straight segment (one point when a and b coincide)
            same = a == b or bool((self.points[a] == self.points[b]).all())
            return self.points[[a] if same else [a, b]].copy()
        src, dst = (a, b) if self.kept[a, b] else (b, a)
        q = src * n + dst
        poly = _polyline(self._nodes[self._ptr[q] : self._ptr[q + 1]], self._shape)
        return poly if src == a else poly[::-1].copy()


def distance_matrix(
    env: Environment, points, *, symmetrize: Literal["min", "none"] = "min"
) -> DistanceMatrix:
    """Theta* distances and paths between every pair of ``points``.

    One goal-less search per point (in parallel over numba's threads).

    Parameters
    ----------
    env : Environment
    points : array_like of int, shape (n, 3)
        Free voxels (k, i, j) at any level, e.g. covering points and the depot
        ``(0, *env.depot)``.
    symmetrize : {"min", "none"}
        ``"min"`` keeps, for every pair, the shorter of the two directed
        distances (both are lengths of real flyable paths) and its path;
        ``"none"`` keeps the directed distances, row a from the search at a.

    Returns
    -------
    DistanceMatrix

    Raises
    ------
    dicpp.errors.InputError
        If a point is outside the grid or inside an obstacle (the message names it),
        or ``symmetrize`` is not one of its choices.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((2, 5, 5), bool); occ[:, 2, 2] = True
    >>> env = Environment(occ, [0, 2], cell_m=2.0)
    >>> dm = distance_matrix(env, [[1, 2, 0], [1, 2, 4], [0, 0, 0]])
    >>> bool((dm.D == dm.D.T).all()), round(float(dm.D[0, 1]), 4)
    (True, 4.4721)
    """
    if symmetrize not in ("min", "none"):
        raise InputError(f"symmetrize: expected 'min' or 'none', got {symmetrize!r}")
    pts = _checked_points(env, points)
    t0 = time.perf_counter()
    grid = voxel_grid(env)
    flat = np.ravel_multi_index(tuple(pts.T), grid.shape).astype(np.int64)
    sight = _tk.sight_matrix(grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.z, pts)
    directed, counts, nodes, work = _directed_rows(grid, flat, sight)
    dist, kept = _symmetrized(directed, symmetrize)
    ptr = _chain_index(counts)
    seconds = time.perf_counter() - t0
    for a in (pts, dist, kept, sight, ptr, nodes):
        a.setflags(write=False)
    return DistanceMatrix(
        points=pts,
        D=dist,
        kept=kept,
        sight=sight,
        seconds=seconds,
        _shape=grid.shape,
        _ptr=ptr,
        _nodes=nodes,
        work=work,
    )


def pair_path(env: Environment, a, b) -> tuple[float, np.ndarray | None]:
    """``distance_matrix(env, [a, b])``'s distance and path of the pair, on one thread.

    The same bits as ``dm.D[0, 1]`` and ``dm.path(0, 1)`` of that two-point table
    (``symmetrize="min"``): the straight segment when it is free, else the shorter of the
    two goal-directed searches a -> b and b -> a (a's on a tie), made by the same
    compiled search; only numba's parallel start-up, which for two points costs more
    than the searches (tens of ms under load), is left out.

    Returns ``(length, path)``: cell units, inf when a and b (free voxels (k, i, j);
    `~dicpp.errors.InputError` otherwise) are not connected; (p, 3) int64 voxels from a
    to b (one row when a == b), None when not connected.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((2, 5, 5), bool); occ[:, 2, 2] = True
    >>> env = Environment(occ, [0, 2], cell_m=2.0)
    >>> length, path = pair_path(env, (1, 2, 0), (1, 2, 4))
    >>> round(length, 4), path.tolist()
    (4.4721, [[1, 2, 0], [1, 1, 2], [1, 2, 4]])
    """
    pts = _checked_points(env, [a, b])
    grid = voxel_grid(env)
    (ka, ia, ja), (kb, ib, jb) = pts.tolist()
    z = grid.z
    if _tk._line_of_sight(grid.colmask, grid.sat, grid.zlo, grid.zhi,
                          ia, ja, z[ka], ib, jb, z[kb]):  # fmt: skip
        # distance_matrix's euclidean_matrix entry and DistanceMatrix.path's segment
        length = float(_tk._dist(ka, ia, ja, kb, ib, jb, z))
        return length, (pts[:1] if (ka, ia, ja) == (kb, ib, jb) else pts).copy()
    flat = np.ravel_multi_index(tuple(pts.T), grid.shape).astype(np.int64)
    n = grid.moves.size
    dist, parents = [], []
    for s in (0, 1):  # theta_star_rows' two rows, each with the other point as its goal
        g, parent = np.empty(n, dtype=np.float64), np.empty(n, dtype=np.int32)
        _tk._theta_search(grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.moves, grid.z,
                          _tk.OFFSETS, int(flat[s]), g, parent, flat[1 - s : 2 - s],
                          np.zeros(2, dtype=np.int64))  # fmt: skip
        dist.append(float(g[flat[1 - s]]))
        parents.append(parent)
    kept_a = dist[0] <= dist[1]  # _symmetrized: a tie goes to the lower-indexed source
    length = min(dist[0], dist[1])
    if not np.isfinite(length):
        return length, None
    src = 0 if kept_a else 1
    chain = [int(flat[1 - src])]
    while parents[src][chain[-1]] >= 0:
        chain.append(int(parents[src][chain[-1]]))
    poly = _polyline(np.asarray(chain, dtype=np.int64), grid.shape)  # from src to the other
    return length, (poly if kept_a else poly[::-1].copy())


def _checked_points(env: Environment, points) -> np.ndarray:
    """(n, 3) int64 free voxels, or an error naming the first bad one."""
    pts = np.asarray(points)
    if pts.size == 0:
        pts = pts.reshape(0, 3).astype(np.int64)
    integer = np.issubdtype(pts.dtype, np.integer)
    if pts.ndim != 2 or pts.shape[1] != 3 or not integer:
        raise InputError(f"points: expected an integer (n, 3) array of voxels, got {pts.shape}")
    pts = np.array([_check_voxel(env, p, f"points[{n}]") for n, p in enumerate(pts)], np.int64)
    return pts.reshape(-1, 3)


def _directed_rows(
    grid: VoxelGrid, flat: np.ndarray, sight: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, int]]:
    """Directed distances (n, n), row a from the search at a, the chains it needs, the work.

    Pairs in sight of each other get their straight segment (no path is shorter); a
    source searches only when some point is hidden from it, and only until those
    points are settled. Each chunk's parent arrays are dropped as soon as the chains
    of its hidden pairs are read off, so memory holds chains, not whole searches.
    """
    n = len(flat)
    need = ~sight
    directed = _tk.euclidean_matrix(grid.z, _unravel(flat, grid.shape))
    counts = np.zeros((n, n), dtype=np.int32)
    work = np.zeros(2, dtype=np.int64)
    node_parts = []
    searched = np.flatnonzero(need.any(axis=1))
    progress = Progress(logger, f"Theta* table of {n} points", max(len(searched), 1),
                        unit="searches")
    chunk = _chunk(grid.moves.size)
    for start in range(0, len(searched), chunk):
        rows = searched[start : start + chunk]
        dist, parents, row_work = _tk.theta_star_rows(
            grid.colmask, grid.sat, grid.zlo, grid.zhi, grid.moves, grid.z, _tk.OFFSETS,
            flat[rows], flat, need[rows],
        )
        work += row_work.sum(axis=0)
        directed[rows] = np.where(need[rows], dist, directed[rows])
        cnt, nodes = _tk.path_chains(parents, flat, need[rows] & np.isfinite(dist))
        counts[rows] = cnt
        node_parts.append(nodes)
        progress.step(start + len(rows))
    nodes = np.concatenate(node_parts) if node_parts else np.zeros(0, np.int32)
    return directed, counts, nodes, {"expansions": int(work[0]), "los_tests": int(work[1])}


def _unravel(flat: np.ndarray, shape: tuple[int, int, int]) -> np.ndarray:
    return np.stack(np.unravel_index(flat, shape), axis=1).astype(np.int64)


def _symmetrized(directed: np.ndarray, symmetrize: str) -> tuple[np.ndarray, np.ndarray]:
    """Distances (zero diagonal) and the `DistanceMatrix.kept` mask of the searches used."""
    n = len(directed)
    if symmetrize == "min":
        # Ties go to the lower-indexed source so that exactly one direction is kept.
        upper = np.triu(np.ones((n, n), bool))
        kept = np.where(upper, directed <= directed.T, directed < directed.T)
        dist = np.minimum(directed, directed.T)
    else:
        kept = np.ones((n, n), bool)
        dist = directed
    kept &= np.isfinite(dist)
    np.fill_diagonal(dist, 0.0)
    return dist, kept


def _chain_index(counts: np.ndarray) -> np.ndarray:
    """CSR pointers (n * n + 1) into the chains, row-major over the directed pairs."""
    ptr = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts.reshape(-1), out=ptr[1:])
    return ptr
