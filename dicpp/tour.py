"""Coverage tours a UAV can fly: covering points, the Theta* polyline, the cost.

A `Tour` is closed: it leaves the depot (ground cell ``env.depot`` at level 0),
visits its covering points in order and returns. Its polyline joins consecutive
stops by their Theta* paths, so every segment is free by the shared segment test
(design note section 1) and the UAV can fly it as it is. The cost is thesis
eq. (3.1): the polyline length in cell units plus a perception cost ``P`` per
covering point.

`PointTable` holds one Theta* distance matrix, with paths, over the depot and a set
of covering points; the planners index into it instead of searching again, so the
merges' double loops never run Theta* (issue: "no Theta* inside the double loop").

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

from dataclasses import dataclass, field

import numpy as np

from dicpp.thetastar import DistanceMatrix, distance_matrix
from dicpp.world.environment import Environment

__all__ = ["KIND_DEPOT", "KIND_COVER", "KIND_VIA", "Tour", "PointTable", "tour_from_sequence"]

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
    tsp_solver : str
        Engine that produced the order (see `dicpp.tsp.TspResult.solver`); for a
        merged tour, the engines of the parts.
    tsp_gap : float
        Certified optimality gap of the order (0 when proven optimal); for a merged
        tour, the largest gap of its parts (the merge itself has no bound).
    tsp_optimal : bool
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
) -> Tour:
    """The `Tour` visiting the table rows ``seq`` (depot excluded) in that order."""
    seq = np.asarray(seq, dtype=np.int64).reshape(-1)
    if (seq == 0).any():
        raise ValueError("seq: the depot (row 0) is implicit at both ends, do not list it")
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
    )
