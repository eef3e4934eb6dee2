"""One zone planned on its own voxels: a crop of the map, its levels pruned by bounds.

`zone_task` cuts the zone's box (`dicpp.planning.scalable.divide.zone_box`), grown by a
margin, out of the map; `plan_zone` plans it there, alone, and returns a small
picklable `ZoneResult` in whole-map voxels. It is a top-level function of a crop, so
joblib (loky, or dask on a cluster) can send it to any worker.

Exactness of the crop: viewpoints anywhere in the crop (the margin included) see the
zone's free ground cells, its only targets. The segment from a viewpoint to a ground
cell lies inside the box spanned by the two cells, so inside the crop: the crop's
coverage sets are exactly the whole map's for these pairs. Theta* on the crop finds
paths that avoid the crop's obstacles, so they are flyable on the whole map; they may
be longer than the whole map's (a detour outside the crop is not seen), and when a
pair is not connected inside the crop the caller grows the margin.

Height choice without every table: for each candidate level the covering points are
chosen (sensing and Art Gallery only), and a lower bound of their cycle is the
Held-Karp bound of their Euclidean distances (between voxel centres, in cell units,
as Theta* measures; a Theta* path is never shorter than the straight line) plus
``P n``. Levels that cover everything are evaluated in increasing bound order (Theta*
table, TSP) until the next bound is not below the best cycle found: the chosen level
has the smallest cycle cost among all candidate levels, those not evaluated included.

Seeds: the Art Gallery at h uses ``subseed(seed, "art_gallery", zone, h)``, its
completion at K ``subseed(seed, "art_gallery_k", zone, h, K)``, the cycle's TSP
``subseed(seed, "scalable_tsp", zone, h, K)`` (`dicpp.planning.context.subseed`): a
zone's plan depends on its crop and its name only, never on which worker ran it.

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment, Zone
>>> env = Environment(np.zeros((3, 6, 6), bool), [0, 2, 4], cell_m=2.0)
>>> task = zone_task(env, Zone("all", 1, np.ones((6, 6), bool)), 60.0)
>>> r = plan_zone(task)
>>> r.level in (1, 2), len(r.uncovered), len(r.legs) == len(r.points)
(True, 0, True)
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from dicpp.geometry.sensing import Coverage
from dicpp.geometry.thetastar import distance_matrix
from dicpp.planning.artgallery import art_gallery
from dicpp.planning.context import PlanningContext, subseed
from dicpp.planning.options import DEFAULT_OPTIONS, PlanOptions
from dicpp.planning.scalable.divide import zone_box
from dicpp.tsp import held_karp_bound, solve_tsp
from dicpp.world.environment import Environment, Zone

__all__ = ["MARGIN", "ZoneTask", "ZoneResult", "LevelPlan", "zone_task", "plan_zone",
           "euclid_matrix", "covering_points", "cycle_bound"]  # fmt: skip

#: Default margin (cells) around a zone's box: room for viewpoints that see the zone's
#: edge from outside and for Theta* paths that bend round an obstacle at the edge.
MARGIN = 4


@dataclass(frozen=True, eq=False)
class ZoneTask:
    """Everything `plan_zone` needs, and nothing of the rest of the map.

    Attributes
    ----------
    name : str
    type : int
        Zone type (1: SingleHeight, 2: TwoHeights with ``options.K``).
    env : Environment
        The crop (depot: some free ground cell of it; unused).
    offset : (int, int)
        Row and column of the crop's (0, 0) on the map.
    targets : ndarray of bool
        The zone's free ground cells, in crop coordinates.
    alpha_deg : float
    levels : tuple of int
        Candidate flight levels h.
    options : PlanOptions
    margin : int
        The margin the crop was cut with.
    prune : bool
        False evaluates every covering level (the brute force the pruning is checked
        against).
    """

    name: str
    type: int
    env: Environment
    offset: tuple[int, int]
    targets: np.ndarray
    alpha_deg: float
    levels: tuple[int, ...]
    options: PlanOptions = DEFAULT_OPTIONS
    margin: int = MARGIN
    prune: bool = True


@dataclass(frozen=True)
class LevelPlan:
    """What one candidate level gave: its points, bound and (when evaluated) cycle cost."""

    level: int
    n_points: int
    n_uncovered: int
    bound: float
    cost: float | None = None


@dataclass(frozen=True, eq=False)
class ZoneResult:
    """A zone's cycle in whole-map voxels, small enough to send back from a worker.

    Attributes
    ----------
    name, type : str, int
    level : int
        The chosen level h (TwoHeights adds ``options.K`` where h leaves cells).
    levels : tuple of int
        The levels of the cycle's points.
    points : ndarray of int64, shape (m, 3)
        Covering voxels in cycle order (whole map).
    legs : tuple of ndarray
        ``legs[i]``: Theta* path (whole-map voxels) from ``points[i]`` to
        ``points[(i + 1) % m]``.
    leg_lengths : ndarray of float, shape (m,)
    cost : float
        Cycle length + P m.
    uncovered : ndarray of int64, shape (u, 2)
        Zone cells no viewpoint of the crop sees at the chosen level(s) (whole map).
    unreachable : bool
        Some pair of points is not connected inside the crop: plan again with a larger
        margin (the other fields are then empty).
    seconds : dict
        "sensing", "art_gallery", "theta_star", "tsp".
    table_points : int
        Points of the largest table built.
    per_level : tuple of LevelPlan
    seen : tuple of ndarray
        ``seen[i]``: (s, 2) whole-map ground cells ``points[i]`` sees inside the crop
        (exact there; it may see more outside), for the redundancy pass of the merge.
    table : ndarray of float, shape (m, m)
        The zone's Theta* distances between ``points`` (in cycle order), so the merge's
        local search reads them instead of searching again (`LazyDistances.add_zone`).
    box : (int, int, int, int)
        The crop (r0, r1, c0, c1) the table was built on, whole-map rows and columns.
    """

    name: str
    type: int
    level: int
    levels: tuple[int, ...]
    points: np.ndarray
    legs: tuple[np.ndarray, ...]
    leg_lengths: np.ndarray
    cost: float
    uncovered: np.ndarray
    unreachable: bool = False
    seconds: dict[str, float] = field(default_factory=dict)
    table_points: int = 0
    per_level: tuple[LevelPlan, ...] = ()
    seen: tuple[np.ndarray, ...] = ()
    table: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    box: tuple[int, int, int, int] = (0, 0, 0, 0)

    @property
    def pruned(self) -> tuple[int, ...]:
        """Levels whose table was never built."""
        return tuple(p.level for p in self.per_level if p.cost is None)


def zone_task(
    env: Environment,
    zone: Zone,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions | None = None,
    margin: int = MARGIN,
    prune: bool = True,
) -> ZoneTask:
    """The crop of ``zone``'s box grown by ``margin`` cells, as a `ZoneTask`.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment, Zone
    >>> env = Environment(np.zeros((2, 20, 20), bool), [0, 2])
    >>> m = np.zeros((20, 20), bool); m[5:8, 10:12] = True
    >>> t = zone_task(env, Zone("z", 1, m), 60.0, margin=2)
    >>> t.env.shape, t.offset, int(t.targets.sum())
    ((7, 6), (3, 8), 6)
    """
    cells = np.asarray(zone.mask) & env.free_ground
    r0, r1, c0, c1 = zone_box(cells)
    R, C = env.shape
    r0, c0 = max(0, r0 - margin), max(0, c0 - margin)
    r1, c1 = min(R, r1 + margin), min(C, c1 + margin)
    occ = env.occ[:, r0:r1, c0:c1]
    targets = cells[r0:r1, c0:c1]
    depot = tuple(int(v) for v in np.argwhere(targets)[0])
    crop = Environment(occ, env.heights_m, cell_m=env.cell_m, depot=depot,
                       name=f"{env.name}:{zone.name}")  # fmt: skip
    lv = tuple(range(1, env.n_levels)) if levels is None else tuple(int(v) for v in levels)
    return ZoneTask(zone.name, zone.type, crop, (r0, c0), targets, float(alpha_deg), lv,
                    PlanOptions.check(options), int(margin), bool(prune))  # fmt: skip


def euclid_matrix(env: Environment, points: np.ndarray) -> np.ndarray:
    """Straight-line distances between voxel centres (cell units), a bound of Theta*'s.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0)
    >>> float(euclid_matrix(env, np.array([[0, 0, 0], [1, 2, 2]]))[0, 1])
    3.0
    """
    p = np.asarray(points, dtype=np.int64).reshape(-1, 3)
    xyz = np.stack([p[:, 2].astype(float), p[:, 1].astype(float), env.z[p[:, 0]]], axis=1)
    return np.sqrt(((xyz[:, None, :] - xyz[None, :, :]) ** 2).sum(axis=-1))


def cycle_bound(env: Environment, points: np.ndarray, perception: float) -> float:
    """Lower bound of any cycle's cost through ``points``: Held-Karp on Euclid + P n."""
    n = len(points)
    if n <= 1:
        return perception * n
    return float(held_karp_bound(euclid_matrix(env, points)).value) + perception * n


def connected_voxels(env: Environment) -> np.ndarray:
    """(K, R, C) bool: the largest face-connected set of free voxels of ``env``.

    Two voxels joined by face moves are joined by a Theta* path (its moves include the
    six axis moves), so covering points chosen in this set are all connected inside the
    crop: no pair needs a larger crop. A pocket the crop cuts off (a courtyard reached
    round its walls outside the crop) is left out; the cells only it sees go to the
    clean-up, which works on the whole map.

    Examples
    --------
    >>> occ = np.zeros((2, 1, 5), bool); occ[:, 0, 2] = True     # a wall cuts the row
    >>> connected_voxels(Environment(occ, [0, 2], cell_m=2.0))[1, 0].tolist()
    [True, True, False, False, False]
    """
    labels, n = ndimage.label(~env.occ)  # the default structure: face neighbours
    if n <= 1:
        return labels > 0
    sizes = np.bincount(labels.ravel())[1:]
    return labels == 1 + int(np.argmax(sizes))  # ties: the first label, so it repeats


def _reachable_only(cov: Coverage, reach: np.ndarray) -> Coverage:
    """``cov`` with only the viewpoints inside ``reach`` (the same object when all are)."""
    keep = reach[cov.level][cov.viewpoints[:, 0], cov.viewpoints[:, 1]]
    if keep.all():
        return cov
    return Coverage(cov.level, cov.alpha_deg, cov.radius, cov.viewpoints[keep], cov.ground,
                    cov.matrix[keep])  # fmt: skip


def covering_points(
    task: ZoneTask, ctx: PlanningContext, h: int
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Covering points (crop voxels) of level ``h``, the cells left, and stage seconds.

    SingleHeight (type 1) or TwoHeights at (h, K) (type 2), with candidates anywhere
    in the crop's connected free space (`connected_voxels`) and the zone's cells as
    targets.
    """
    opt = task.options
    whole = np.ones(task.env.shape, dtype=bool)
    secs = {"sensing": 0.0, "art_gallery": 0.0}
    agp = {"method": opt.agp, "node_limit": opt.agp_node_limit}
    reach = connected_voxels(task.env)

    def run(level, targets, seed):
        t0 = time.perf_counter()
        cov = _reachable_only(ctx.coverage(level), reach)
        t1 = time.perf_counter()
        res = art_gallery(cov, whole, targets=targets, seed=seed, **agp)
        secs["sensing"] += t1 - t0
        secs["art_gallery"] += time.perf_counter() - t1
        return res

    first = run(h, task.targets, subseed(opt.seed, "art_gallery", task.name, h))
    points, left = [first.viewpoints], first.uncovered
    K = opt.K if task.type == 2 else None
    if K is not None and K != h and len(left) and K < task.env.n_levels:
        rest = np.zeros(task.env.shape, dtype=bool)
        rest[left[:, 0], left[:, 1]] = True
        second = run(K, rest, subseed(opt.seed, "art_gallery_k", task.name, h, K))
        points.append(second.viewpoints)
        left = second.uncovered
    pts = np.concatenate(points).astype(np.int64).reshape(-1, 3)
    return pts, np.asarray(left, dtype=np.int64).reshape(-1, 2), secs


def _cycle(task: ZoneTask, pts: np.ndarray, h: int, secs: dict):
    """Theta* table and TSP cycle over ``pts``; None when some pair is not connected."""
    n = len(pts)
    if n == 1:
        return np.zeros(1, dtype=np.int64), 0.0, None
    dm = distance_matrix(task.env, pts)
    secs["theta_star"] += dm.seconds
    if not np.isfinite(dm.D).all():
        return None
    t0 = time.perf_counter()
    K = task.options.K if task.type == 2 else 0
    seed = subseed(task.options.seed, "scalable_tsp", task.name, h, K)
    res = solve_tsp(dm.D, **task.options.tsp_kwargs(seed=seed))
    secs["tsp"] += time.perf_counter() - t0
    return np.asarray(res.order, dtype=np.int64), float(res.cost), dm


def _choose(task: ZoneTask, plans: dict[int, tuple], secs: dict):
    """Evaluate levels in bound order until no bound is below the best; see module doc."""
    order = sorted(plans, key=lambda h: (len(plans[h][1]), plans[h][2], h))
    full = [h for h in order if not len(plans[h][1])]
    todo = full if full else order[:1]
    best, per = None, {}
    for h in todo:
        pts, _, bound = plans[h]
        if task.prune and best is not None and bound >= best[1]:
            break
        got = _cycle(task, pts, h, secs)
        if got is None:
            return None, per
        cyc, length, dm = got
        cost = length + task.options.perception * len(pts)
        per[h] = cost
        if best is None or cost < best[1]:
            best = (h, cost, cyc, dm, length)
    return best, per


def _shifted(task: ZoneTask, voxels: np.ndarray) -> np.ndarray:
    out = np.array(voxels, dtype=np.int64).reshape(-1, voxels.shape[-1])
    out[:, -2] += task.offset[0]
    out[:, -1] += task.offset[1]
    return out


def _seen(ctx: PlanningContext, points: np.ndarray) -> list[np.ndarray]:
    """Crop ground cells (s, 2) each of ``points`` sees (from the coverage sets built)."""
    out = []
    for k, i, j in points:
        cov = ctx.coverage(int(k))
        row = cov.viewpoint_index(ctx.env.shape)[i, j]
        cells = cov.ground[cov.matrix.indices[cov.matrix.indptr[row] : cov.matrix.indptr[row + 1]]]
        out.append(cells.astype(np.int32))
    return out


def plan_zone(task: ZoneTask) -> ZoneResult:
    """The zone's best cycle over its candidate levels, on its crop alone (module doc).

    Parameters
    ----------
    task : ZoneTask
        From `zone_task`.

    Returns
    -------
    ZoneResult
        In whole-map voxels; ``unreachable`` when the crop is too tight for Theta*.
    """
    secs = {"sensing": 0.0, "art_gallery": 0.0, "theta_star": 0.0, "tsp": 0.0}
    ctx = PlanningContext(task.env, task.alpha_deg)
    plans: dict[int, tuple] = {}
    for h in task.levels:
        pts, left, s = covering_points(task, ctx, h)
        secs["sensing"] += s["sensing"]
        secs["art_gallery"] += s["art_gallery"]
        plans[h] = (pts, left, cycle_bound(task.env, pts, task.options.perception))
    best, per = _choose(task, plans, secs)
    per_level = tuple(
        LevelPlan(h, len(plans[h][0]), len(plans[h][1]), plans[h][2], per.get(h))
        for h in task.levels
    )
    if best is None:
        empty = np.zeros((0, 3), dtype=np.int64)
        return ZoneResult(task.name, task.type, 0, (), empty, (), np.zeros(0), 0.0,
                          np.zeros((0, 2), np.int64), True, secs, 0, per_level)  # fmt: skip
    h, cost, cyc, dm, _ = best
    pts, left, _ = plans[h]
    m = len(cyc)
    legs, lengths = [], np.zeros(m)
    for i in range(m):
        a, b = int(cyc[i]), int(cyc[(i + 1) % m])
        if dm is None or a == b:
            legs.append(_shifted(task, pts[[a]]))
        else:
            legs.append(_shifted(task, dm.path(a, b)))
            lengths[i] = float(dm.D[a, b])
    built = [plans[lv][0] for lv in per if len(plans[lv][0]) > 1]
    return ZoneResult(
        name=task.name,
        type=task.type,
        level=int(h),
        levels=tuple(sorted({int(k) for k in pts[:, 0]})),
        points=_shifted(task, pts[cyc]),
        legs=tuple(legs),
        leg_lengths=lengths,
        cost=float(cost),
        uncovered=_shifted(task, left),
        seconds=secs,
        table_points=max((len(p) for p in built), default=0),
        seen=tuple(_shifted(task, c) for c in _seen(ctx, pts[cyc])),
        per_level=per_level,
        table=np.zeros((1, 1)) if dm is None else np.asarray(dm.D)[np.ix_(cyc, cyc)],
        box=(task.offset[0], task.offset[0] + task.env.shape[0],
             task.offset[1], task.offset[1] + task.env.shape[1]),
    )
