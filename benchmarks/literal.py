"""`make bench` section 1: the thesis's procedure taken literally against dicpp's.

One configuration (default: C at 85 deg, Merge 2 over every pair of levels), same
inputs (the coverage sets of every level, computed once and handed to both; sensing
is timed in section 4), same seed.

*Literal* (thesis Algorithms 3, 4 and 6, §4.3): for every pair (h, h') on its own,

1. the Art Gallery covering points of both zones (a fresh context per pair, so no
   greedy run is shared between pairs; same sub-seeds as dicpp);
2. for each of the two zone tours, Theta* over its own points and the depot (one
   search per point, `dicpp.geometry.thetastar.distance_matrix`) and one TSP
   (`dicpp.tsp.solve_tsp`, dicpp's options and sub-seed);
3. Merge 2 (both roles) as nested Python loops over the external edges, the polygon
   edges and the two strategies; every distance the loops need is asked of Theta*
   inside the loops (`LazyTheta`): a single-source search from a point the first time
   the merge needs a distance from it, kept for the rest of that merge call only.
   Nothing is kept from one pair to the next.

*dicpp*: `dicpp.planning.configuration.plan_configuration` on a fresh context holding
only the coverage sets: covering points chosen once per zone and level, one Theta*
table over all of them, one TSP per zone tour, the merges on the table.

Theta* is slightly asymmetric; both sides use ``min(d(a, b), d(b, a))`` (dicpp's
table does), so the costs agree up to the order of floating-point sums. A literal
implementation running one goal-directed search per looked-up distance (the pseudo
code's ``Theta*(c_i, c'_j)``) would run one search per lookup; the row counts them.
"""

from __future__ import annotations

import itertools
import statistics
import tempfile
import time

import numpy as np

from dicpp.campaign.cache import StageCache
from dicpp.geometry.sensing import coverage
from dicpp.geometry.thetastar import distance_matrix, theta_star
from dicpp.planning import PlanningContext, PlanOptions, plan_configuration
from dicpp.planning.context import subseed
from dicpp.tsp import solve_tsp
from dicpp.world import Environment

__all__ = ["LazyTheta", "literal_merge2", "literal_configuration", "literal_row"]


class LazyTheta:
    """Theta* distances between voxels, searched on demand, for one merge call.

    ``d(a, b)`` is ``min(g_a(b), g_b(a))``, each ``g_x`` a single-source search from
    x run the first time a distance from x is asked for.

    Examples
    --------
    >>> env = Environment(np.zeros((2, 3, 3), bool), [0, 2], cell_m=2.0)
    >>> lt = LazyTheta(env)
    >>> lt.d((0, 0, 0), (1, 2, 2)) == 3.0, lt.searches, lt.lookups
    (True, 2, 1)
    """

    def __init__(self, env: Environment) -> None:
        self.env = env
        self._g: dict[tuple, np.ndarray] = {}
        self.searches = 0
        self.lookups = 0

    def _row(self, a: tuple) -> np.ndarray:
        g = self._g.get(a)
        if g is None:
            g = theta_star(self.env, a).g
            self._g[a] = g
            self.searches += 1
        return g

    def d(self, a, b) -> float:
        a, b = tuple(int(v) for v in a), tuple(int(v) for v in b)
        self.lookups += 1
        if a == b:
            return 0.0
        return float(min(self._row(a)[b], self._row(b)[a]))


def _one_role(ext: list, inner: list, depot: tuple, theta: LazyTheta) -> tuple[float, list]:
    """Best splice of polygon ``inner`` into ``depot -> ext -> depot`` (Algorithm 6).

    Returns the change of length against the two tours flown apart, with the internal
    tour's depot edges and its closing edge already accounted for, and the sequence.
    Candidate order and ties as in `dicpp.planning.merge.merge2`.
    """
    if not inner:
        return 0.0, list(ext)
    m = len(inner)
    opened = -theta.d(depot, inner[0]) - theta.d(inner[-1], depot) + theta.d(inner[-1], inner[0])
    e = [depot, *ext, depot]
    best, where = np.inf, None
    for i in range(len(e) - 1):
        removed_ext = theta.d(e[i], e[i + 1])
        for j in range(m):
            bj, bp = inner[j], inner[j - 1]  # polygon edge (b_{j-1}, b_j)
            removed = removed_ext + theta.d(bp, bj)
            s1 = theta.d(e[i], bj) + theta.d(bp, e[i + 1]) - removed
            s2 = theta.d(e[i], bp) + theta.d(bj, e[i + 1]) - removed
            for s, delta in ((0, s1), (1, s2)):
                if delta < best:
                    best, where = delta, (i, j, s)
    i, j, s = where
    path = inner[j:] + inner[:j]
    if s == 1:
        path = path[::-1]
    return opened + best, ext[:i] + path + ext[i:]


def literal_merge2(t1, t2, depot, theta: LazyTheta) -> tuple[float, list]:
    """Merge 2, both roles: (cost, sequence of voxels) of the cheaper; ``t`` = (cost, points)."""
    (c1, p1), (c2, p2) = t1, t2
    d12, seq = _one_role(p1, p2, depot, theta)
    d21, seq2 = _one_role(p2, p1, depot, theta)
    if d21 < d12:
        return c1 + c2 + d21, seq2
    return c1 + c2 + d12, seq


def _zone_tour(env, cs, options: PlanOptions):
    """(cost, points in tour order) of one covering set, on its own Theta* and TSP; or None."""
    pts = np.concatenate([[[0, *env.depot]], cs.points]).astype(np.int64)
    dm = distance_matrix(env, pts)
    if not np.isfinite(dm.D).all():
        return None
    seed = subseed(options.seed, "tsp", cs.algorithm, cs.zone.name, cs.level, cs.K)
    res = solve_tsp(dm.D, **options.tsp_kwargs(seed=seed))
    order = np.asarray(res.order, dtype=np.int64)[1:]
    return float(res.cost + options.perception * len(order)), [tuple(p) for p in pts[order]]


def literal_configuration(base: PlanningContext, options: PlanOptions, levels=None) -> dict:
    """The literal procedure over every pair (module docstring): costs and counters."""
    env = base.env
    zones = [z for t in (1, 2) for z in env.division if z.type == t]
    if len(zones) != 2:
        raise ValueError(f"env {env.name!r}: the literal procedure needs two zones")
    lvls = base.check_levels(levels)
    depot = (0, *env.depot)
    costs = np.full((len(lvls), len(lvls)), np.nan)
    counts = {"searches": 0, "lookups": 0, "tsp_solves": 0}
    for (a, h1), (b, h2) in itertools.product(enumerate(lvls), repeat=2):
        ctx = base.sibling()  # shares the coverage sets only: nothing else is reused
        cs1 = ctx.covering_set(zones[0], h1, None, seed=options.seed)
        cs2 = ctx.covering_set(zones[1], h2, options.K, seed=options.seed)
        if len(cs1.uncovered) or len(cs2.uncovered):
            continue
        t1, t2 = _zone_tour(env, cs1, options), _zone_tour(env, cs2, options)
        counts["searches"] += len(cs1.points) + len(cs2.points) + 2
        counts["tsp_solves"] += 2
        if t1 is None or t2 is None:
            continue
        theta = LazyTheta(env)
        costs[a, b], _ = literal_merge2(t1, t2, depot, theta)
        counts["searches"] += theta.searches
        counts["lookups"] += theta.lookups
    return {"costs": costs, **counts}


def _context(env: Environment, alpha_deg: float, covs: dict) -> PlanningContext:
    ctx = PlanningContext(env, alpha_deg)
    for k, (cov, sec) in covs.items():
        ctx.add_coverage(k, cov, sec)
    return ctx


def _search_seconds(env: Environment, repeats: int = 5) -> float:
    src = (0, *env.depot)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        theta_star(env, src)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _warm_cache(env: Environment, alpha_deg: float, options: PlanOptions, levels,
                repeats: int) -> tuple[float, np.ndarray]:
    """Median seconds of a re-run on a warm stage cache: read the zone stage, merge."""
    with tempfile.TemporaryDirectory(prefix="dicpp-bench-cache-") as tmp:
        StageCache(tmp).zone_stage(env, alpha_deg, levels=levels, options=options)  # cold fill
        times, res = [], None
        for _ in range(max(1, repeats)):
            t = time.perf_counter()
            ctx, _ = StageCache(tmp).zone_stage(env, alpha_deg, levels=levels, options=options)
            res = plan_configuration(ctx.env, alpha_deg, "merge2", options=options,
                                     levels=levels, ctx=ctx)  # fmt: skip
            times.append(time.perf_counter() - t)
    return statistics.median(times), res.costs


def _listed(costs: np.ndarray) -> list:
    """Cost grid as nested lists, None where infeasible (JSON has no nan)."""
    return [[None if not np.isfinite(v) else float(v) for v in row] for row in costs]


def literal_row(env: Environment, alpha_deg: float, *, seed: int = 0, repeats: int = 3,
                literal_repeats: int = 1, levels=None) -> dict:
    """Both procedures on one configuration: median wall times, ratio, cost agreement."""
    options = PlanOptions(seed=seed)
    t0 = time.perf_counter()
    covs = {}
    for k in range(1, env.n_levels):
        t = time.perf_counter()
        covs[k] = (coverage(env, k, alpha_deg), time.perf_counter() - t)
    sensing = time.perf_counter() - t0
    plan_configuration(env, alpha_deg, "merge2", options=options, levels=levels,
                       ctx=_context(env, alpha_deg, covs))  # warm-up: kernels, grid  # fmt: skip
    search = _search_seconds(env)  # also compiles the single-source kernel the literal uses
    ours, res = [], None
    for _ in range(max(1, repeats)):
        ctx = _context(env, alpha_deg, covs)
        t = time.perf_counter()
        res = plan_configuration(env, alpha_deg, "merge2", options=options, levels=levels, ctx=ctx)
        ours.append(time.perf_counter() - t)
    lit, out = [], None
    for _ in range(max(1, literal_repeats)):
        t = time.perf_counter()
        out = literal_configuration(_context(env, alpha_deg, covs), options, levels)
        lit.append(time.perf_counter() - t)
    warm, warm_costs = _warm_cache(env, alpha_deg, options, levels, repeats)
    both = np.isfinite(res.costs) & np.isfinite(out["costs"])
    diff = np.abs(res.costs - out["costs"])[both]
    return {
        "env": env.name, "alpha_deg": float(alpha_deg), "merge": "merge2", "seed": seed,
        "pairs": int(both.sum()), "sensing_seconds": sensing,
        "dicpp_seconds": statistics.median(ours), "dicpp_runs": len(ours),
        "literal_seconds": statistics.median(lit), "literal_runs": len(lit),
        "ratio": statistics.median(lit) / statistics.median(ours),
        "warm_cache_seconds": warm, "warm_ratio": statistics.median(lit) / warm,
        "warm_cache_same_costs": bool(np.array_equal(warm_costs, res.costs, equal_nan=True)),
        "dicpp_table_rows": len(res.table), "literal_searches": out["searches"],
        "literal_lookups": out["lookups"], "literal_tsp_solves": out["tsp_solves"],
        "dicpp_tsp_solves": sum(len(v) for v in res.zone_plans.values()),
        "search_seconds": search,
        "dicpp_costs": _listed(res.costs), "literal_costs": _listed(out["costs"]),
        "same_feasible": bool(np.array_equal(np.isfinite(res.costs), np.isfinite(out["costs"]))),
        "cost_max_abs_diff": float(diff.max()) if diff.size else 0.0,
        "cost_max_rel_diff": float((diff / res.costs[both]).max()) if diff.size else 0.0,
        "best_dicpp": float(np.nanmin(res.costs)), "best_literal": float(np.nanmin(out["costs"])),
    }  # fmt: skip
