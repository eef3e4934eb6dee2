"""Finding a map's division automatically: cheap scores for many candidates, full plans for a few.

The thesis draws the division by hand; `search_division` looks for the one whose
merged tour is cheapest, among the candidates of `dicpp.world.division_candidates`.

The search
----------
1. **Candidates.** Every grid-only candidate with at most ``max_zones`` zones (a cut at
   every row and column, the roofed regions, the corridors between buildings), then a
   beam: the ``beam`` best-scored divisions of k zones are refined into k + 1 zones
   (`dicpp.world.division_candidates.refinements`, every ``stride`` cells), for
   k + 1 = 3 .. ``max_zones``; the refinements join the k + 1 zone candidates.
2. **Score** (`score_candidate`), from one shared `PlanningContext` (coverage sets once
   per map and alpha, the Art Gallery once per zone, level and seed): for every zone
   and option (type 1: SingleHeight at each level; type 2: TwoHeights at each pair
   (h, K), as `plan_configuration` plans them), the Euclidean minimum spanning tree
   of the covering points (cell units) plus P per point. Each zone takes its cheapest
   option (the zone terms are separable: the best combination without enumerating
   any); the zones' trees are joined to each other and to the depot by the shortest
   links between their point sets (an MST over the zones and the depot). The score is
   that spanning tree of the depot and the union of the points, plus P per point. Why
   it ranks divisions: a merged tour is a closed walk through exactly those points and
   the depot, with Theta* legs no shorter than straight lines, so it is at least the
   union's MST, which this tree (a spanning tree of the same points) approximates from
   above. A zone's MST with the depot bounds its own tour from below
   (`ZoneScore.bound`). A zone no option covers makes the score inf. A zone's answer
   depends on the zone alone, and the candidates share most of their zones (a
   refinement keeps all but one of its parent's), so each distinct zone is scored
   once per search. Steps 1 and 2 are `score_divisions`; they do not depend on the
   merge method, so searches of several merges can share them (``scores``).
3. **Full plans.** Candidates in increasing score, each planned in full by
   `dicpp.planning.configuration.plan_configuration` (every zone at every option,
   every combination merged; k > 2 zones are merged nearest first by
   `dicpp.planning.merge.merge_zones`) until ``n_full`` have a finite best cell. The
   height combinations are searched exhaustively while a candidate has at most
   `EXHAUSTIVE_CELLS` of them (every k <= 3 with 5 levels); beyond (k = 4: 625), by
   `dicpp.planning.pruning.prune_configuration`, which returns exactly the exhaustive
   search's best cell while pruning the cells whose Held-Karp bound cannot beat it.
   The division whose best merged tour is cheapest wins (ties: the better score).
   A caller may hand each full plan a context that holds the merge-independent part
   already (``plan_context``: the candidate's zone tours, or its Theta* table and
   quick bounds, `dicpp.planning.pruning.quick_bounds`), as the campaign's stage cache
   does.

(The module passes 500 lines: the three steps, their records and the hooks that let a
cache share steps 2 and 3 across searches are one search, kept beside the argument of
why the score ranks divisions.)

Everything is deterministic for a seed: the candidates (the k-means of the corridor
rule is seeded), the Art Gallery tie-breaks and the TSPs (`dicpp.planning.context`).
Progress goes to this module's logger at INFO (`dicpp._progress` for the scoring loops).

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment
>>> occ = np.zeros((3, 6, 10), bool); occ[2, 1:5, 6:9] = True     # one shed in the east
>>> env = Environment(occ, [0, 2, 4], cell_m=2.0)
>>> found = search_division(env, 70.0, "merge2", max_zones=2, n_full=1)
>>> found.division.zones[-1].type, found.tour.cost == found.cost
(2, True)
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial.distance import cdist

from dicpp._progress import Progress
from dicpp._validators import check_int
from dicpp.errors import PlanInputError, PlanningError
from dicpp.planning.configuration import ConfigurationResult, plan_configuration
from dicpp.planning.context import PlanningContext, planning_context, zone_key
from dicpp.planning.options import DEFAULT_OPTIONS, Method, PlanOptions, merge_method
from dicpp.planning.pruning import PrunedResult, prune_configuration
from dicpp.planning.tour import Tour
from dicpp.planning.zones import agp_kwargs
from dicpp.world.division_candidates import (
    Candidate,
    CandidateRule,
    candidate_divisions,
    check_candidate,
    refinements,
)
from dicpp.world.environment import Division, Environment, Zone

__all__ = [
    "EXHAUSTIVE_CELLS",
    "CandidateScore",
    "DivisionScores",
    "DivisionSearch",
    "HeightSearch",
    "PlannedCandidate",
    "ZoneScore",
    "score_candidate",
    "score_divisions",
    "search_division",
]

logger = logging.getLogger(__name__)

#: Height combinations of a candidate up to which its full plan merges every one.
EXHAUSTIVE_CELLS = 125


class HeightSearch(StrEnum):
    """How a fully planned candidate's height combinations were searched."""

    exhaustive = "exhaustive"  # plan_configuration: every combination merged
    pruned = "pruned"  # prune_configuration: the same best, bounded cells skipped


@dataclass(frozen=True)
class ZoneScore:
    """The cheapest option of one zone under the score.

    Attributes
    ----------
    zone : str
    type : int
    level : int
        The option's level h (SingleHeight level, or h of the pair (h, K)).
    n_points : int
    tree : float
        Euclidean MST length of the option's covering points, plus P per point.
    bound : float
        MST of the points and the depot plus P per point: a lower bound of the cost of
        this zone's own tour at this option (a tour less one leg is a spanning path).
    """

    zone: str
    type: int
    level: int
    n_points: int
    tree: float
    bound: float


@dataclass(frozen=True, eq=False)
class CandidateScore:
    """A candidate and its score (module docstring, step 2).

    Attributes
    ----------
    candidate : Candidate
    score : float
        inf when some zone has no option that covers it.
    zones : tuple of ZoneScore
        In division order (empty when infeasible).
    links : float
        Length of the links joining the zones' trees and the depot.
    reason : str
        Why the candidate is infeasible ("" else).
    """

    candidate: Candidate
    score: float
    zones: tuple[ZoneScore, ...] = ()
    links: float = 0.0
    reason: str = ""

    feasible = property(lambda self: math.isfinite(self.score))


@dataclass(frozen=True, eq=False)
class PlannedCandidate:
    """A candidate planned in full.

    Attributes
    ----------
    scored : CandidateScore
    search : HeightSearch
    key : tuple of int or None
        The best cell's level h per axis (type-1 zones first, as
        `ConfigurationResult.zones`); None when no combination is feasible.
    cost : float
        The best merged tour's cost (nan when none).
    tour : Tour or None
    axes : tuple of str
        The zone of each entry of ``key``.
    seconds : dict of str to float
        The plan's stage seconds (``ConfigurationResult.seconds`` or
        ``PrunedResult.seconds``), "total" their sum.
    result : ConfigurationResult or PrunedResult
        The full plan itself (every cell's cost and tour, or the pruned search's cells).
    """

    scored: CandidateScore
    search: HeightSearch
    key: tuple[int, ...] | None
    cost: float
    tour: Tour | None
    axes: tuple[str, ...]
    seconds: dict[str, float] = field(default_factory=dict)
    result: ConfigurationResult | PrunedResult | None = None


@dataclass(frozen=True, eq=False)
class DivisionSearch:
    """What `search_division` found.

    Attributes
    ----------
    env : Environment
        The map with the division found.
    alpha_deg : float
    merge : Method
    best : PlannedCandidate
    planned : tuple of PlannedCandidate
        Every candidate planned in full, in score order (``best`` among them; one
        without a feasible combination has ``key`` None).
    scores : tuple of CandidateScore
        Every candidate scored, best score first (ties in generation order).
    whole_map : CandidateScore
        The undivided map's score (one zone, TwoHeights), for reference.
    seconds : dict of str to float
        "sensing" (the coverage sets, once), "score" (Art Gallery and trees of every
        candidate), "plan" (the full plans, their shared sensing aside), "total"
        (their sum) and "wall".
    """

    env: Environment
    alpha_deg: float
    merge: Method
    best: PlannedCandidate
    planned: tuple[PlannedCandidate, ...]
    scores: tuple[CandidateScore, ...]
    whole_map: CandidateScore
    seconds: dict[str, float] = field(default_factory=dict)

    division = property(lambda self: self.env.division, doc="The division found.")
    tour = property(lambda self: self.best.tour, doc="Its best merged tour.")
    cost = property(lambda self: self.best.cost, doc="That tour's cost.")

    def markdown(self, top: int = 10) -> str:
        """The runner-up table: the ``top`` best scores and every planned candidate.

        A planned candidate shows its merged cost and levels; the undivided map's score
        is the last row, for reference.
        """
        plans = {id(p.scored): p for p in self.planned}
        rows = [(n, s) for n, s in enumerate(self.scores, start=1) if n <= top or id(s) in plans]
        lines = ["| rank | candidate | rule | zones | score | merged cost | levels |",
                 "|---:|---|---|---|---:|---:|---|"]  # fmt: skip
        for n, s in [*rows, ("—", self.whole_map)]:
            p = plans.get(id(s))
            zones = ", ".join(f"{z.zone} ({z.type})" for z in s.zones) or s.reason
            done = p is not None and p.key is not None
            cost, levels = (f"{p.cost:.4f}", _levels(p)) if done else ("—", "—")
            lines.append(f"| {n} | {s.candidate.name} | {s.candidate.rule} | {zones} | "
                         f"{s.score:.2f} | {cost} | {levels} |")  # fmt: skip
        return "\n".join(lines)


def _levels(p: PlannedCandidate) -> str:
    return ", ".join(f"{z} h{lv}" for z, lv in zip(p.axes, p.key, strict=True))


# -- step 2: the score ---------------------------------------------------------------------


def _xyz(env: Environment, points: np.ndarray) -> np.ndarray:
    """(n, 3) cell coordinates of voxels (level, row, col): x = j + 0.5, y = i + 0.5, z."""
    p = np.asarray(points, dtype=np.int64).reshape(-1, 3)
    return np.stack([p[:, 2] + 0.5, p[:, 1] + 0.5, env.z[p[:, 0]]], axis=1)


def _mst(xyz: np.ndarray) -> float:
    """Euclidean minimum spanning tree length of distinct points (0 for fewer than 2)."""
    if len(xyz) < 2:
        return 0.0
    # Distinct voxels are never at distance 0, so no edge is mistaken for a missing one.
    return float(minimum_spanning_tree(cdist(xyz, xyz)).sum())


def _zone_memo_key(zone: Zone, levels, options: PlanOptions) -> tuple:
    """What `_zone_score` reads besides its context (map, alpha): the zone (its name seeds
    the Art Gallery), its type, the levels and the options but the TSP's."""
    return (zone_key(zone), int(zone.type), tuple(levels),
            options.key(without=("tsp_method", "tsp_time_limit")))  # fmt: skip


def _zone_score(ctx: PlanningContext, zone: Zone, levels, options: PlanOptions, memo=None):
    """The cheapest option of ``zone`` and its points, or None when no option covers it.

    ``memo`` (a dict, for one context) keeps each zone's answer: the candidates of one
    search share most of their zones (a refinement keeps all but one of its parent's),
    and the answer is a function of the zone, the levels and the options alone.
    """
    if memo is not None:
        key = _zone_memo_key(zone, levels, options)
        if key not in memo:
            memo[key] = _zone_score(ctx, zone, levels, options)
        return memo[key]
    K = ctx.check_level(options.K, "K")
    depot = _xyz(ctx.env, [(0, *ctx.env.depot)])
    best = None
    for lv in levels:
        cs = ctx.covering_set(zone, lv, None if zone.type == 1 else K, **agp_kwargs(options))
        if len(cs.uncovered):
            continue
        xyz, p = _xyz(ctx.env, cs.points), options.perception * len(cs.points)
        tree = _mst(xyz) + p
        if best is None or tree < best[0].tree:
            bound = _mst(np.concatenate([depot, xyz])) + p
            best = (ZoneScore(zone.name, zone.type, lv, len(xyz), tree, bound), xyz)
    return best


def _links(sets: Sequence[np.ndarray], depot: np.ndarray) -> float:
    """MST over the depot and the point sets, an edge being the shortest pair between two."""
    nodes = [depot, *sets]
    n = len(nodes)
    W = np.zeros((n, n))
    for a in range(n):
        for b in range(a + 1, n):
            W[a, b] = W[b, a] = max(float(cdist(nodes[a], nodes[b]).min()), 1e-12)
    return float(minimum_spanning_tree(W).sum())


def score_candidate(
    ctx: PlanningContext,
    candidate: Candidate,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    memo: dict | None = None,
) -> CandidateScore:
    """The score of ``candidate`` (module docstring, step 2) from ``ctx``'s coverage sets.

    Parameters
    ----------
    ctx : PlanningContext
        For the map and alpha (its division does not matter: the zones are the
        candidate's); the Art Gallery runs are cached in it across candidates.
    candidate : Candidate
    levels : sequence of int, optional
        The levels h of the options (default: every flight level).
    options : PlanOptions
        K (TwoHeights' fixed level), P and the seed.
    memo : dict, optional
        Zone answers kept across the candidates scored on ``ctx`` (start with ``{}``
        and pass the same dict for every candidate of one context): a zone shared by
        several candidates is scored once, with the same result.

    Returns
    -------
    CandidateScore

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> from dicpp.world.division_candidates import axis_cuts
    >>> env = Environment(np.zeros((3, 4, 8), bool), [0, 2, 4], cell_m=2.0)
    >>> cut = axis_cuts(env)[6]; cut.name
    'cut col 4'
    >>> s = score_candidate(PlanningContext(env, 70.0), cut)
    >>> [(z.zone, z.level, z.n_points, z.tree) for z in s.zones]   # one point each: no tree
    [('west', 2, 1, 0.0), ('east', 2, 1, 0.0)]
    >>> w, e = (float(np.hypot(z.bound, 0)) for z in s.zones)      # depot to each point
    >>> bool(np.isclose(s.score, s.links)), bool(s.links <= w + e)
    (True, True)
    """
    options = PlanOptions.check(options)
    lvls = ctx.check_levels(levels)
    zones, sets = [], []
    for z in candidate.division:
        got = _zone_score(ctx, z, lvls, options, memo)
        if got is None:
            return CandidateScore(candidate, math.inf,
                                  reason=f"zone {z.name!r} is covered at no level")  # fmt: skip
        zones.append(got[0])
        sets.append(got[1])
    links = _links(sets, _xyz(ctx.env, [(0, *ctx.env.depot)]))
    score = sum(z.tree for z in zones) + links
    return CandidateScore(candidate, float(score), tuple(zones), links)


def _score_all(ctx, cands, lvls, options, what: str, memo: dict) -> list[CandidateScore]:
    progress = Progress(logger, f"{ctx.env.name} {ctx.alpha_deg:g} deg {what}", len(cands),
                        unit="candidates")  # fmt: skip
    out = []
    for n, c in enumerate(cands, start=1):
        out.append(score_candidate(ctx, c, levels=lvls, options=options, memo=memo))
        progress.step(n)
    return out


def _ranked(scores: Sequence[CandidateScore]) -> list[CandidateScore]:
    """Best score first; ties keep the order of generation (a stable sort)."""
    return sorted(scores, key=lambda s: s.score)


def _scored_candidates(ctx, lvls, options, max_zones, beam, stride,
                       memo: dict) -> list[CandidateScore]:  # fmt: skip
    """Steps 1 and 2: every grid-only candidate and the beam's refinements, scored."""
    env = ctx.env
    grid = [c for c in candidate_divisions(env, seed=options.seed) if c.k <= max_zones]
    scores = _score_all(ctx, grid, lvls, options, "grid candidates", memo)
    seen: set[bytes] = set()
    for k in range(3, max_zones + 1):
        parents = [s.candidate for s in _ranked(scores) if s.candidate.k == k - 1 and s.feasible]
        made = [c for p in parents[:beam] for c in refinements(env, p, stride=stride, seen=seen)]
        logger.info("%s %g deg: %d refinements into %d zones", env.name, ctx.alpha_deg,
                    len(made), k)  # fmt: skip
        scores += _score_all(ctx, made, lvls, options, f"{k}-zone refinements", memo)
    return _ranked(scores)


@dataclass(frozen=True, eq=False)
class DivisionScores:
    """Steps 1 and 2 of a search: every candidate scored (`score_divisions`).

    They depend on the map, alpha, the levels, the options but the TSP's and the
    search's ``max_zones``, ``beam`` and ``stride`` -- not on the merge method nor on
    ``n_full`` -- so searches that differ only in those can share one (the campaign's
    stage cache does, `dicpp.campaign.cache.StageCache.division_scores`).

    Attributes
    ----------
    scores : tuple of CandidateScore
        Every candidate scored, best score first (ties in generation order).
    whole_map : CandidateScore
        The undivided map's score.
    seconds : float
        The scoring's seconds (Art Gallery and trees of every candidate).
    """

    scores: tuple[CandidateScore, ...]
    whole_map: CandidateScore
    seconds: float


def score_divisions(
    env: Environment,
    alpha_deg: float,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    max_zones: int = 4,
    beam: int = 3,
    stride: int = 5,
    ctx: PlanningContext | None = None,
) -> DivisionScores:
    """Steps 1 and 2 of `search_division`: the candidates and their scores.

    Parameters are those of `search_division` (``ctx`` supplies the coverage sets and
    keeps the Art Gallery runs).

    Returns
    -------
    DivisionScores

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> occ = np.zeros((3, 6, 10), bool); occ[2, 1:5, 6:9] = True
    >>> env = Environment(occ, [0, 2, 4], cell_m=2.0)
    >>> got = score_divisions(env, 70.0, max_zones=2)
    >>> found = search_division(env, 70.0, "merge2", max_zones=2, n_full=1, scores=got)
    >>> found.scores == got.scores, found.cost == search_division(env, 70.0, max_zones=2,
    ...                                                           n_full=1).cost
    (True, True)
    """
    _check_args(Method.merge2, 1, max_zones, beam, stride)
    options = PlanOptions.check(options)
    ctx = planning_context(env, alpha_deg, ctx)
    lvls = ctx.check_levels(levels)
    t0 = time.perf_counter()
    memo: dict = {}
    scores = _scored_candidates(ctx, lvls, options, max_zones, beam, stride, memo)
    whole_map = Candidate("whole map", CandidateRule.whole, Division((env.whole_zone(),)))
    whole = score_candidate(ctx, whole_map, levels=lvls, options=options, memo=memo)
    logger.info("%s %g deg: %d candidates scored, %d distinct zones", env.name, ctx.alpha_deg,
                len(scores), len(memo))  # fmt: skip
    return DivisionScores(tuple(scores), whole, time.perf_counter() - t0)


# -- step 3: the full plans ----------------------------------------------------------------


def _plan_full(env_d: Environment, scored: CandidateScore, base: PlanningContext, merge: Method,
               lvls, options: PlanOptions, plan_context=None) -> PlannedCandidate:  # fmt: skip
    """``scored``'s candidate planned in full on its own context (sharing the coverage sets),
    and the map it planned.

    ``plan_context(env_d, search)``, when given, supplies that context (its ``env`` is
    planned).
    """
    exhaustive = len(lvls) ** scored.candidate.k <= EXHAUSTIVE_CELLS
    if plan_context is not None:
        kind = HeightSearch.exhaustive if exhaustive else HeightSearch.pruned
        ctx = plan_context(env_d, kind)
        env_d = ctx.env
    else:
        ctx = PlanningContext(env_d, base.alpha_deg)
    for k in sorted(base.coverage_seconds):
        ctx.add_coverage(k, base.coverage(k), base.coverage_seconds[k])
    if exhaustive:
        res = plan_configuration(env_d, base.alpha_deg, merge, levels=lvls, options=options,
                                 ctx=ctx)  # fmt: skip
        tour = None if res.best is None else res.tours[res.best[0]]
        search, axes, best, seconds = HeightSearch.exhaustive, res.zones, res.best, res.seconds
    else:
        res = prune_configuration(env_d, base.alpha_deg, merge, levels=lvls, options=options,
                                  ctx=ctx)  # fmt: skip
        tour = None if res.best is None else res.pairs[res.best[0]].tour
        search, axes, best, seconds = HeightSearch.pruned, res.zones, res.best, res.seconds
    key, cost = (None, math.nan) if best is None else best
    return PlannedCandidate(scored, search, key, float(cost), tour, tuple(axes), dict(seconds),
                            res), env_d  # fmt: skip


def _check_args(merge, n_full, max_zones, beam, stride) -> Method:
    method = merge_method(merge)
    check_int(n_full, 1, "n_full", PlanInputError)
    check_int(beam, 1, "beam", PlanInputError)
    check_int(stride, 1, "stride", PlanInputError)
    if isinstance(max_zones, bool) or max_zones not in (2, 3, 4):
        raise PlanInputError(f"max_zones: must be 2, 3 or 4, got {max_zones!r}")
    return method


def search_division(
    env: Environment,
    alpha_deg: float,
    merge: Method | str = Method.merge2,
    *,
    levels: Sequence[int] | None = None,
    options: PlanOptions = DEFAULT_OPTIONS,
    n_full: int = 3,
    max_zones: int = 4,
    beam: int = 3,
    stride: int = 5,
    ctx: PlanningContext | None = None,
    scores: DivisionScores | None = None,
    plan_context: Callable[[Environment, HeightSearch], PlanningContext] | None = None,
) -> DivisionSearch:
    """The division of ``env`` whose best merged tour is cheapest, among scored candidates.

    Parameters
    ----------
    env : Environment
        The map (its own division, if any, is ignored).
    alpha_deg : float
        Half apex angle of the camera, degrees.
    merge : Method or str
        How zone tours are merged (any of `dicpp.planning.options.ALL_MERGES`).
    levels : sequence of int, optional
        The levels h of every zone's options (default: every flight level).
    options : PlanOptions
        As for `plan_configuration` (K, P, TSP engine, seed).
    n_full : int
        Candidates planned in full (the best-scored ones with a feasible plan).
    max_zones : {2, 3, 4}
        Most zones of a candidate.
    beam : int
        Divisions of k zones refined into k + 1 (the best-scored ones).
    stride : int
        Cells between two cuts of a refinement.
    ctx : PlanningContext, optional
        A context for ``env`` at ``alpha_deg`` whose coverage sets (computed or added)
        the search uses.
    scores : DivisionScores, optional
        Steps 1 and 2 done already: `score_divisions` of the same map, alpha, levels,
        options, ``max_zones``, ``beam`` and ``stride`` (e.g. from a cache); the
        search then plans only. Default: scored here.
    plan_context : callable, optional
        ``plan_context(env_d, search) -> PlanningContext``: the context a candidate's
        full plan starts from, for the candidate's map ``env_d`` (`check_candidate`) at
        ``alpha_deg`` and the `HeightSearch` its plan takes; it may hold its covering
        sets, Theta* table, zone plans (made with ``options``) or bounds already (e.g.
        from a cache: `dicpp.planning.pruning.quick_bounds` for a pruned one). The plan
        uses the context's own ``env`` (equal to ``env_d``). Default: a fresh context
        sharing ``ctx``'s coverage sets.

    Returns
    -------
    DivisionSearch

    Raises
    ------
    PlanInputError
        On a bad argument.
    PlanningError
        When no candidate has a feasible merged tour.
    """
    t_wall = time.perf_counter()
    method = _check_args(merge, n_full, max_zones, beam, stride)
    options = PlanOptions.check(options)
    ctx = planning_context(env, alpha_deg, ctx)
    lvls = ctx.check_levels(levels)
    for k in sorted({*lvls, ctx.check_level(options.K, "K")}):
        ctx.coverage(k)
    sensing = float(sum(ctx.coverage_seconds.values()))
    if scores is None:
        scores = score_divisions(env, alpha_deg, levels=lvls, options=options, ctx=ctx,
                                 max_zones=max_zones, beam=beam, stride=stride)
    score_s, whole = scores.seconds, scores.whole_map
    planned, feasible = [], []
    for s in scores.scores:
        if len(feasible) >= n_full or not s.feasible:
            break
        p, env_d = _plan_full(check_candidate(env, s.candidate.division), s, ctx, method, lvls,
                              options, plan_context)  # fmt: skip
        logger.info("%s %g deg %s: score %.2f, merged cost %.4f", env.name, ctx.alpha_deg,
                    s.candidate.name, s.score, p.cost)  # fmt: skip
        planned.append((p, env_d))
        if p.key is not None:
            feasible.append((p, env_d))
    if not feasible:
        raise PlanningError(f"env {env.name!r}: no candidate division has a feasible merged tour "
                            f"at {float(alpha_deg):g} deg")  # fmt: skip
    best, env_best = min(feasible, key=lambda pe: pe[0].cost)  # first minimum: the better score
    # the coverage sets are the search's, shared by every plan: counted once, above
    plan_s = sum(p.seconds.get("total", 0.0) - p.seconds.get("sensing", 0.0) for p, _ in planned)
    seconds = {"sensing": sensing, "score": score_s, "plan": float(plan_s)}
    seconds["total"] = float(sum(seconds.values()))
    seconds["wall"] = time.perf_counter() - t_wall
    return DivisionSearch(env_best, float(alpha_deg), method, best,
                          tuple(p for p, _ in planned), scores.scores, whole, seconds)  # fmt: skip
