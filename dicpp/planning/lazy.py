"""Merging many zone cycles without a whole-map distance table (issue 24, "divide et impera").

The scalable regime plans each zone of a big map on its own cropped voxels and then
has to join k zone cycles into one tour. `dicpp.planning.merge` does that on one dense
`~dicpp.planning.tour.PointTable` over every point, which a 1000 x 1000 map cannot
afford. Here the distances between whole-map voxels come from `LazyDistances`, which
runs a two-point Theta* search (`dicpp.geometry.thetastar.pair_path`) on a crop
of the map around the pair only when a distance is asked for, and caches it:

- `merge_cycles` is thesis Merge 2 (`dicpp.planning.merge._insertion`, candidate for
  candidate and tie for tie) with a best-first search over the candidates: the two
  edges a candidate removes are known tour edges, the two it adds are bounded below by
  their Euclidean length, so exact distances are asked only for candidates whose bound
  can still beat the best exact change found so far;
- `reoptimise_order` is a 2-opt + Or-opt descent whose moves are restricted to each
  point's nearest neighbours (the merged order is long, a dense local search is not);
- `lazy_tour` builds the `~dicpp.planning.tour.Tour` from the cached paths, exactly as
  `~dicpp.planning.tour.tour_from_sequence` builds it from a table.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((2, 3, 5), bool), [0, 2], cell_m=2.0)
>>> dist = LazyDistances(env)
>>> cycles = [np.array([[1, 0, 4], [1, 2, 4]]), np.array([[1, 0, 2], [1, 2, 2]])]
>>> order = merge_cycles(cycles, (0, 0, 0), dist)
>>> order.tolist()
[[1, 0, 2], [1, 0, 4], [1, 2, 4], [1, 2, 2]]
>>> tour = lazy_tour(env, order, dist, zone="map")
>>> round(tour.length, 4), tour.kinds.tolist()
(11.2361, [0, 1, 1, 1, 1, 0])
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence

import numpy as np

from dicpp.errors import InputError, UnreachableCellError
from dicpp.geometry.grid import voxel_grid
from dicpp.geometry.thetastar import pair_path
from dicpp.planning import _tour_kernels as _tk
from dicpp.planning._lazy_search import descend, merge_pair
from dicpp.planning.tour import KIND_COVER, KIND_DEPOT, KIND_VIA, Tour
from dicpp.world.environment import Environment

__all__ = ["Voxel", "LazyDistances", "merge_cycles", "reoptimise_order", "lazy_tour"]

logger = logging.getLogger(__name__)

Voxel = tuple[int, int, int]

# Seconds between two progress lines of `merge_cycles` (also one every 10 cycles).
_LOG_SECONDS = 5.0


def _key(v) -> Voxel:
    return (int(v[0]), int(v[1]), int(v[2]))


class LazyDistances:
    """Theta* distances and paths between whole-map voxels, computed on demand and cached.

    An unknown pair ``(a, b)`` is searched by `dicpp.geometry.thetastar.pair_path` (the
    pair of ``distance_matrix(crop, [a, b])``, ``symmetrize="min"`` as the faithful
    table, bit for bit, without its parallel start-up) on the crop of the map to the bounding
    box of a and b grown by ``margin`` cells on every side (clipped to the map). When the
    pair is not connected inside the crop the margin doubles until the crop is the whole
    map; a pair still unconnected has distance inf and `path` raises
    `~dicpp.errors.UnreachableCellError`.

    A path found in a crop is made of the same voxels and the same free segments in the
    whole map, so it is a real flyable path there: its length is never shorter than the
    whole-map Theta* distance of the pair (it is equal when the crop holds the whole-map
    path, e.g. whenever the straight segment is free, and always when the crop is the
    whole map).

    A pair whose straight segment is free (the shared segment test, on the whole map's
    column masks) is at its Euclidean distance, which no path beats and which the
    two-point table gives too (same float operations): it is answered without a crop
    or a search, and counted in ``n_sight``.

    Only the asked pairs are kept (both directions, one entry): the length and the
    path's inner bend points (none for a straight segment).

    Parameters
    ----------
    env : Environment
        The whole map.
    margin : int
        Cells added on every side of a pair's bounding box, >= 1.

    Attributes
    ----------
    n_searches : int
        Theta* searches run (one per crop, so retries count).
    n_sight : int
        Pairs answered by the straight segment alone.
    seconds : float
        Wall time of those searches.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((2, 5, 5), bool); occ[:, 2, 2] = True      # one tall pillar
    >>> dist = LazyDistances(Environment(occ, [0, 2], cell_m=2.0), margin=2)
    >>> round(dist.distance((1, 2, 0), (1, 2, 4)), 4), dist.n_searches
    (4.4721, 1)
    >>> dist.distance((1, 0, 0), (1, 0, 4)), dist.n_searches, dist.n_sight   # in sight
    (4.0, 1, 1)
    >>> dist.path((1, 2, 4), (1, 2, 0)).tolist()
    [[1, 2, 4], [1, 1, 2], [1, 2, 0]]
    >>> round(dist.lower_bound((1, 2, 0), (1, 2, 4)), 4)
    4.0
    """

    def __init__(self, env: Environment, *, margin: int = 8) -> None:
        if int(margin) != margin or margin < 1:
            raise InputError(f"margin: expected a whole number of cells >= 1, got {margin!r}")
        self.env = env
        self.margin = int(margin)
        self.n_searches = 0
        self.n_sight = 0
        self.seconds = 0.0
        self._z = np.asarray(env.z, dtype=np.float64)
        # (a, b) with a <= b -> (length, inner vertices from a to b, (q, 3) int32)
        self._cache: dict[tuple[Voxel, Voxel], tuple[float, np.ndarray | None]] = {}
        # zone tables (`add_zone`): voxel -> (zone, row); per zone its distances and crop
        self._zone_of: dict[Voxel, tuple[int, int]] = {}
        self._zones: list[tuple[np.ndarray, tuple[int, int, int, int]]] = []

    def __len__(self) -> int:
        """Number of cached pairs."""
        return len(self._cache)

    def xyz(self, voxels) -> np.ndarray:
        """(n, 3) cell coordinates (x = col, y = row, z = env.z[level]); offsets cancel."""
        v = np.asarray(voxels, dtype=np.int64).reshape(-1, 3)
        return np.stack([v[:, 2].astype(np.float64), v[:, 1].astype(np.float64),
                         self._z[v[:, 0]]], axis=1)  # fmt: skip

    def lower_bound(self, a: Voxel, b: Voxel) -> float:
        """Euclidean distance in cell units, a lower bound of any path between a and b."""
        d = self.xyz([a, b])
        return float(np.sqrt(((d[0] - d[1]) ** 2).sum()))

    def add_known(self, a: Voxel, b: Voxel, length: float, path: np.ndarray) -> None:
        """Register a leg computed elsewhere (e.g. from a zone's own table).

        ``path`` is (p, 3) int whole-map voxels from a to b (first row a, last row b);
        it is stored for both directions.
        """
        a, b = _key(a), _key(b)
        p = np.asarray(path, dtype=np.int64).reshape(-1, 3)
        if len(p) == 0 or _key(p[0]) != a or _key(p[-1]) != b:
            raise InputError(f"path: must run from {a} to {b}, got {len(p)} vertices")
        self._store(a, b, float(length), p)

    def add_zone(self, points, table, box: tuple[int, int, int, int]) -> None:
        """Register a zone's whole Theta* table: its distances are read, not searched.

        ``table[i, j]`` is the distance between ``points[i]`` and ``points[j]`` on the crop
        ``box`` = (r0, r1, c0, c1) of the whole map; a path asked for later is searched on
        that same crop, which gives the same length (a voxel already in another zone's
        table keeps that one).
        """
        pts = np.asarray(points, dtype=np.int64).reshape(-1, 3)
        D = np.asarray(table, dtype=np.float64)
        if D.shape != (len(pts), len(pts)):
            raise InputError(f"table: shape {D.shape} is not that of {len(pts)} points")
        z = len(self._zones)
        self._zones.append((D, tuple(int(v) for v in box)))
        for i, p in enumerate(pts):
            self._zone_of.setdefault(_key(p), (z, i))

    def _zone_pair(self, a: Voxel, b: Voxel) -> tuple[float, tuple[int, int, int, int]] | None:
        za, zb = self._zone_of.get(a), self._zone_of.get(b)
        if za is None or zb is None or za[0] != zb[0]:
            return None
        D, box = self._zones[za[0]]
        return float(D[za[1], zb[1]]), box

    def _store(self, a: Voxel, b: Voxel, length: float, path: np.ndarray | None) -> None:
        inner = None
        if path is not None and len(path) > 2:
            inner = np.ascontiguousarray(path[1:-1], dtype=np.int32)
        if a <= b:
            self._cache[(a, b)] = (length, inner)
        else:
            self._cache[(b, a)] = (length, None if inner is None else inner[::-1].copy())

    def _get(self, a: Voxel, b: Voxel) -> tuple[float, np.ndarray | None]:
        if a == b:
            return 0.0, None
        key = (a, b) if a <= b else (b, a)
        hit = self._cache.get(key)
        if hit is None:
            length, path = self._search(a, b)
            self._store(a, b, length, path)
            hit = self._cache[key]
        return hit

    def distance(self, a: Voxel, b: Voxel) -> float:
        """Length in cell units of the cached (or now searched) path; inf if unconnected."""
        a, b = _key(a), _key(b)
        if a != b and ((a, b) if a <= b else (b, a)) not in self._cache:
            known = self._zone_pair(a, b)
            if known is not None:
                return known[0]  # its path is searched on the zone's crop when asked for
        return self._get(a, b)[0]

    def path(self, a: Voxel, b: Voxel) -> np.ndarray:
        """(p, 3) int64 whole-map voxels from a to b (one row when a == b).

        Raises
        ------
        UnreachableCellError
            When the two voxels are not connected.
        """
        a, b = _key(a), _key(b)
        key = (a, b) if a <= b else (b, a)
        known = None if a == b or key in self._cache else self._zone_pair(a, b)
        if known is not None:  # the zone's crop: the same search as its table's
            length, path = self._search_crop(a, b, *known[1])
            self._store(a, b, length, path)
        length, inner = self._get(a, b)
        if not np.isfinite(length):
            raise UnreachableCellError(f"voxels {a} and {b} are not connected")
        if a == b:
            return np.array([a], dtype=np.int64)
        if inner is None:
            mid = np.zeros((0, 3), np.int64)
        else:
            mid = inner.astype(np.int64) if a <= b else inner[::-1].astype(np.int64)
        return np.concatenate([[a], mid, [b]]).astype(np.int64)

    def _sight(self, a: Voxel, b: Voxel) -> float | None:
        """The Euclidean length when the segment a-b is free, else None."""
        grid = voxel_grid(self.env)  # column masks only: cheap even for a big map
        ii = np.array([a[1], b[1]], dtype=np.int64)
        jj = np.array([a[2], b[2]], dtype=np.int64)
        zz = np.ascontiguousarray(self._z[[a[0], b[0]]])
        if _tk.first_blocked_segment(grid.colmask, grid.zlo, grid.zhi, ii, jj, zz) >= 0:
            return None
        # the float operations of the Theta* kernels' own Euclidean distance
        dx, dy, dz = float(b[2] - a[2]), float(b[1] - a[1]), float(self._z[b[0]] - self._z[a[0]])
        return math.sqrt(dx * dx + dy * dy + dz * dz)

    def _search(self, a: Voxel, b: Voxel) -> tuple[float, np.ndarray | None]:
        """Theta* on growing crops until the pair connects or the crop is the whole map."""
        for v in (a, b):
            if not all(0 <= c < n for c, n in zip(v, self.env.occ.shape, strict=True)):
                raise InputError(f"voxel {v} is outside the {self.env.occ.shape} grid")
            if self.env.occ[v]:
                raise InputError(f"voxel {v} is inside an obstacle")
        t0 = time.perf_counter()
        straight = self._sight(a, b)
        self.seconds += time.perf_counter() - t0
        if straight is not None:
            self.n_sight += 1
            return straight, None
        occ = self.env.occ
        _, n_r, n_c = occ.shape
        margin = self.margin
        while True:
            r0, r1 = max(0, min(a[1], b[1]) - margin), min(n_r, max(a[1], b[1]) + margin + 1)
            c0, c1 = max(0, min(a[2], b[2]) - margin), min(n_c, max(a[2], b[2]) + margin + 1)
            whole = r0 == 0 and c0 == 0 and r1 == n_r and c1 == n_c
            length, path = self._search_crop(a, b, r0, r1, c0, c1)
            if np.isfinite(length) or whole:
                return length, path
            margin *= 2

    def _search_crop(self, a, b, r0, r1, c0, c1) -> tuple[float, np.ndarray | None]:
        t0 = time.perf_counter()
        crop = self.env.occ[:, r0:r1, c0:c1]
        free = np.argwhere(~crop[0])
        if len(free):  # the depot only has to be a free ground cell: the search ignores it
            env = Environment(crop, self.env.heights_m, cell_m=self.env.cell_m,
                              depot=(int(free[0][0]), int(free[0][1])))  # fmt: skip
            off = np.array([0, r0, c0], dtype=np.int64)
        else:  # no free ground in the crop (rare): search the whole map instead
            env, off = self.env, np.zeros(3, dtype=np.int64)
        length, path = pair_path(env, np.array(a) - off, np.array(b) - off)
        self.n_searches += 1
        path = path + off if path is not None else None
        self.seconds += time.perf_counter() - t0
        return length, path


# -- Merge 2 over the zone cycles ----------------------------------------------------------


def merge_cycles(
    cycles: Sequence[np.ndarray],
    depot: Voxel,
    dist: LazyDistances,
    *,
    both_roles: bool = True,
) -> np.ndarray:
    """Merge closed zone cycles into one depot tour order with thesis Merge 2.

    Each merge is `dicpp.planning.merge.merge2` on the running tour (external) and the
    next cycle (internal, the cycle as its polygon ``b1..bm``): the same candidates
    (external edges from the depot edge on, including both depot edges; polygon edges
    from the closing one ``(bm, b1)`` on; strategy 1 then 2), the same tie rule (the
    first minimum in that order) and, with ``both_roles``, the roles swapped and kept
    when strictly cheaper. The first merge starts from the depot alone (one external
    edge ``(d, d)``), so it inserts the depot into the first cycle. For the same
    distances the result is that of the dense `dicpp.planning.merge._insertion`; only
    the candidates whose Euclidean lower bound can still win are measured with Theta*
    (and the swapped roles only when their bound can beat the given roles' cost).

    Order: by the Euclidean distance (`LazyDistances.lower_bound`) from the depot to a
    cycle's nearest point, nearest first, empty cycles last, ties in input order. This
    differs from `dicpp.planning.merge.merge_zones`, which sorts by Theta* distances
    from its table: the cheap bound avoids k x m searches for an order that only decides
    which cycle the running tour grows from.

    Parameters
    ----------
    cycles : sequence of ndarray, each (m_i, 3) int
        Whole-map covering voxels of every zone in cyclic order, no depot, disjoint.
    depot : (int, int, int)
        The depot voxel, ``(0, *env.depot)``.
    dist : LazyDistances
    both_roles : bool

    Returns
    -------
    ndarray of int64, shape (n, 3)
        Every point once, in flight order from the depot (depot excluded).

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> dist = LazyDistances(Environment(np.zeros((2, 1, 7), bool), [0, 2], cell_m=2.0))
    >>> merge_cycles([np.array([[1, 0, 6]]), np.array([[1, 0, 2], [1, 0, 4]])],
    ...              (0, 0, 0), dist)[:, 2].tolist()
    [2, 4, 6]
    """
    depot = _key(depot)
    parts = [np.asarray(c, dtype=np.int64).reshape(-1, 3) for c in cycles]
    pts = np.concatenate([np.array([depot], np.int64), *parts])
    keys = [_key(p) for p in pts]
    if len(set(keys)) != len(keys):
        raise InputError("cycles: a voxel appears twice (or is the depot)")
    xyz = dist.xyz(pts)
    starts = np.cumsum([1] + [len(p) for p in parts])
    rows = [np.arange(s, s + len(p)) for s, p in zip(starts, parts, strict=False)]
    near = [float(np.sqrt(((xyz[r] - xyz[0]) ** 2).sum(axis=1)).min()) if len(r) else np.inf
            for r in rows]  # fmt: skip
    order = sorted(range(len(rows)), key=lambda n: near[n])  # stable: ties keep input order

    def d(u: int, v: int) -> float:
        return dist._get(keys[u], keys[v])[0]  # keys are normalised already

    seq, edges = np.zeros(0, np.int64), np.zeros(1)  # the depot alone: edge (d, d)
    t0 = last = time.perf_counter()
    for done, n in enumerate(order, start=1):
        seq, edges = merge_pair(seq, edges, rows[n], xyz, d, both_roles)
        now = time.perf_counter()
        if done % 10 == 0 or now - last > _LOG_SECONDS or done == len(order):
            logger.info("merged %d of %d cycles (%d points), %d Theta* searches, %.1f s",
                        done, len(order), len(seq), dist.n_searches, now - t0)  # fmt: skip
            last = now
    return pts[seq].astype(np.int64).reshape(-1, 3)


def reoptimise_order(
    order: np.ndarray, depot: Voxel, dist: LazyDistances, *, neighbours: int = 8
) -> np.ndarray:
    """A deterministic 2-opt + Or-opt descent on a depot tour order, on lazy distances.

    Moves (2-opt, and Or-opt of segments of 1 to 3 points, either way round) only join
    a point to one of its ``neighbours`` Euclidean-nearest points (`scipy.spatial.cKDTree`
    over the depot and the points); a move is scanned in the neighbours' order and stops
    as soon as the Euclidean bound shows that no further neighbour can gain, so Theta* is
    asked only for promising pairs. The descent ends when no move gains more than 1e-9.

    Parameters
    ----------
    order : ndarray, shape (n, 3)
        Whole-map covering voxels in flight order from the depot (depot excluded).
    depot : (int, int, int)
    dist : LazyDistances
    neighbours : int
        Neighbour list length, >= 1.

    Returns
    -------
    ndarray of int64, shape (n, 3)
        The same points, in an order whose closed length on ``dist`` is never longer
        (``order`` itself when nothing shorter is found).

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> dist = LazyDistances(Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0))
    >>> crossed = np.array([[1, 2, 0], [1, 0, 2], [1, 2, 2]])
    >>> reoptimise_order(crossed, (0, 0, 0), dist)[:, 1:].tolist()
    [[2, 0], [2, 2], [0, 2]]
    """
    if int(neighbours) != neighbours or neighbours < 1:
        raise InputError(f"neighbours: expected a whole number >= 1, got {neighbours!r}")
    order = np.asarray(order, dtype=np.int64).reshape(-1, 3)
    pts = np.concatenate([np.array([_key(depot)], np.int64), order])
    keys = [_key(p) for p in pts]

    def d(u: int, v: int) -> float:
        return dist._get(keys[u], keys[v])[0]  # keys are normalised already

    def length(t: np.ndarray) -> float:
        c = np.concatenate([t, t[:1]])
        return float(np.sum([d(int(u), int(v)) for u, v in zip(c[:-1], c[1:], strict=True)]))

    start = np.arange(len(pts), dtype=np.int64)
    if len(pts) < 4:
        return order.copy()
    t = descend(start, dist.xyz(pts), d, int(neighbours))
    t = np.roll(t, -int(np.flatnonzero(t == 0)[0]))  # the depot first again
    if length(t) >= length(start):
        return order.copy()
    return pts[t[1:]].astype(np.int64)


def lazy_tour(
    env: Environment,
    order: np.ndarray,
    dist: LazyDistances,
    *,
    perception: float = 0.0,
    zone: str = "",
    levels: tuple[int, ...] = (),
    seconds: dict | None = None,
    **tsp_fields,
) -> Tour:
    """The `Tour` depot -> ``order`` -> depot, its polyline from ``dist``'s paths.

    Built leg by leg as `~dicpp.planning.tour.PointTable.polyline` does (a stop equal to
    the previous one adds nothing; bend points are `KIND_VIA`, the stops `KIND_COVER`,
    both ends `KIND_DEPOT`; the length sums the legs' distances in flight order), so
    `dicpp.planning.tour.validate` accepts it. ``tsp_fields`` are `Tour`'s
    ``tsp_solver``, ``tsp_gap``, ``tsp_optimal``, ``tsp_clock``.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0)
    >>> t = lazy_tour(env, np.array([[1, 0, 2], [1, 2, 2]]), LazyDistances(env))
    >>> round(t.cost, 6), t.kinds.tolist()
    (7.236068, [0, 1, 1, 0])
    """
    allowed = {"tsp_solver", "tsp_gap", "tsp_optimal", "tsp_clock"}
    if set(tsp_fields) - allowed:
        raise InputError(f"lazy_tour: unexpected keyword(s) {sorted(set(tsp_fields) - allowed)}")
    order = np.asarray(order, dtype=np.int64).reshape(-1, 3)
    depot = (0, int(env.depot[0]), int(env.depot[1]))
    stops = [depot, *(_key(p) for p in order), depot]
    verts = [np.array([depot], np.int64)]
    kinds = [np.array([KIND_DEPOT], np.uint8)]
    length = 0.0
    for n, (a, b) in enumerate(zip(stops[:-1], stops[1:], strict=True)):
        if a == b:
            continue  # a duplicate stop adds no flight
        path = dist.path(a, b)
        length += dist.distance(a, b)
        kind = np.full(len(path) - 1, KIND_VIA, dtype=np.uint8)
        kind[-1] = KIND_DEPOT if n == len(stops) - 2 else KIND_COVER
        verts.append(path[1:])
        kinds.append(kind)
    return Tour(
        points=order.copy(),
        polyline=np.concatenate(verts).astype(np.int64),
        kinds=np.concatenate(kinds),
        length=length,
        perception=float(perception),
        zone=zone,
        levels=tuple(int(k) for k in levels),
        seconds=dict(seconds or {}),
        tsp_solver=str(tsp_fields.get("tsp_solver", "")),
        tsp_gap=float(tsp_fields.get("tsp_gap", 0.0)),
        tsp_optimal=bool(tsp_fields.get("tsp_optimal", False)),
        tsp_clock=bool(tsp_fields.get("tsp_clock", False)),
    )
