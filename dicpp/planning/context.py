"""What every plan of one configuration shares: coverage sets, Art Gallery runs, one Theta* table.

`PlanningContext` belongs to one environment and one field of view. The zone
planners of `dicpp.planning.zones` and the grid of `dicpp.planning.configuration`
ask it for a level's coverage sets, for the covering points of a zone plan
(`CoveringSet`) and for the Theta* distances between them; it computes each once.
A cache outside the planning layer hands it precomputed coverage sets through
`PlanningContext.add_coverage`, or gives it a ``coverage_source`` to ask for a
level's sets before computing them (the campaign's stage cache does): planning calls
whatever it is given and knows nothing of where the sets come from.

Seeds
-----
One ``seed`` drives every random choice. Each random step gets its own sub-seed,
``subseed(seed, *parts)`` = the first 32-bit word of
``np.random.SeedSequence([seed, *parts])``, where string parts enter as their
CRC-32. The Art Gallery at level ``h`` of zone ``z`` uses
``subseed(seed, "art_gallery", z, h)`` (so TwoHeights at (h, K) starts from exactly
the points SingleHeight chooses at ``h``); its completion at ``K`` uses
``subseed(seed, "art_gallery_k", z, h, K)``; the TSP of the tour uses
``subseed(seed, "tsp", algorithm, z, h, K)``. The same seed therefore gives the same
covering points and, when the TSPs are proven optimal, the same tours; an unproven
TSP (a heuristic stopped by its clock) may differ between runs.

(The module passes 500 lines: one class owns every cache of a configuration, so that
each is computed once and its keys are spelled in one place, and the rules charging
seconds and work counts to a tour sit beside the caches they read.)

Examples
--------
>>> import numpy as np
>>> from dicpp.world import Environment, Zone
>>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
>>> ctx = planning_context(env, 60.0)
>>> cs = ctx.covering_set(Zone("all", 1, np.ones((4, 4), bool)), 2)
>>> cs.levels, len(cs.uncovered), planning_context(env, 60.0, ctx) is ctx
((2,), 0, True)
"""

from __future__ import annotations

import logging
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from dicpp._validators import check_alpha, check_choice, check_int, check_level
from dicpp.errors import PlanInputError
from dicpp.geometry.sensing import Coverage, coverage, ray_counts
from dicpp.planning.artgallery import ArtGalleryResult, art_gallery
from dicpp.planning.options import AGP_NODE_LIMIT, AgpMethod, Stage, add_work, stage_work
from dicpp.planning.tour import PointTable
from dicpp.world.environment import Environment, Zone

if TYPE_CHECKING:  # the zone planners import this module: their ZonePlan is for hints only
    from dicpp.planning.zones import ZonePlan

__all__ = ["CoveringSet", "PlanningContext", "planning_context", "subseed", "zone_key"]

logger = logging.getLogger(__name__)


def subseed(seed: int, *parts: int | str) -> int:
    """Deterministic 32-bit sub-seed of ``seed`` for the step named by ``parts``.

    Examples
    --------
    >>> subseed(0, "tsp", "west", 3) == subseed(0, "tsp", "west", 3)
    True
    >>> subseed(0, "tsp", "west", 3) != subseed(1, "tsp", "west", 3)
    True
    """
    words = [int(seed)]
    for p in parts:
        words.append(zlib.crc32(p.encode()) if isinstance(p, str) else int(p))
    return int(np.random.SeedSequence(words).generate_state(1)[0])


def zone_key(zone: Zone) -> tuple[str, int]:
    """A hashable key of a zone: its name and the CRC-32 of its mask."""
    return zone.name, zlib.crc32(np.packbits(zone.mask).tobytes())


@dataclass(frozen=True, eq=False)
class CoveringSet:
    """The covering points of one zone plan before ordering (the Art Gallery phase).

    Attributes
    ----------
    zone : Zone
    algorithm : str
        "single_height" or "two_heights".
    level, K : int
        The plan's level and (TwoHeights) fixed level; ``K`` is 0 for SingleHeight.
    levels : tuple of int
    points : ndarray of int64, shape (n, 3)
        (level, row, col), level-``h`` points first, in Art Gallery choice order.
    uncovered : ndarray of int64, shape (u, 2)
        Free ground cells of the zone that no chosen point sees.
    seconds : dict
        "sensing" (amortised share, see `PlanningContext`) and "art_gallery".
    agp : str
        The Art Gallery set cover that chose the points (`AgpMethod`).
    optimal : bool
        True when every set cover behind the points is proven minimal (``exact``
        within its node limit); False for ``greedy`` and ``reduced``.
    work : dict of str to int
        "sensing_rays" (the rays cast from the zone's viewpoints, see `PlanningContext`),
        "art_gallery_gain_updates" and "art_gallery_nodes" of the set covers behind it.
    """

    zone: Zone
    algorithm: str
    level: int
    K: int
    levels: tuple[int, ...]
    points: np.ndarray
    uncovered: np.ndarray
    seconds: dict[str, float]
    agp: str = AgpMethod.greedy.value
    optimal: bool = False
    work: dict[str, int] = field(default_factory=dict)


class PlanningContext:
    """Caches shared by every plan of one configuration (one environment, one alpha).

    * Coverage sets per level, computed on first use (or handed in by
      `add_coverage`); ``coverage_seconds[level]`` records how long each took.
    * Art Gallery results per (zone, level, targets), with the seconds of each call.
    * One `PointTable` over the depot and every covering point asked for so far
      (`ensure_points`). Points already in the table cost nothing; when new points
      appear the whole table is rebuilt over the union, rerunning Theta* from every
      point, old ones included (``n_builds`` counts builds, ``theta_seconds`` sums
      their time), so callers that know all their points first (as
      `dicpp.planning.configuration.plan_configuration` does) build it once.
    * Finished zone plans (`dicpp.planning.zones.ZonePlan`) per (algorithm, zone,
      levels, options), so a plan asked for twice is the same object with the same
      `dicpp.planning.tour.Tour`.
    * ``bounds``: the lower bounds `dicpp.planning.pruning` computed over point sets of
      the table (its key, its value), so a bound asked for twice (or computed before
      the context was stored, `dicpp.planning.pruning.quick_bounds`) is computed once.

    Stage seconds charged to one tour:

    * ``sensing``: a level's coverage is one whole-map computation; a zone's tour is
      charged, for each level it uses, the share ``n_zone / n_level`` of that level's
      seconds, where ``n_zone`` is the number of the level's viewpoints inside the
      zone and ``n_level`` all of them (the Art Gallery uses the zone's rows only).
      A whole-map tour is charged the full seconds; the shares of complementary
      zones add up to the full seconds.
    * ``art_gallery``: the seconds of the greedy calls the tour's points come from
      (a call reused by several tours is charged to each of them).
    * ``theta_star``: (points of the tour + 1) x the table's mean seconds per row.
    * ``tsp``: the tour's own TSP solve.

    Work counts charged to one tour (``work``, `dicpp.planning.options.WORK_KEYS`),
    integers that are the same on every machine and for stages read from a cache:

    * ``sensing_rays``: for each level the tour uses, the rays (segment tests,
      `dicpp.geometry.sensing.ray_counts`) cast from the level's viewpoints inside the
      zone: the integer counterpart of the seconds' share, so complementary zones add
      up to the level's rays exactly and a whole-map tour is charged them all.
    * ``art_gallery_gain_updates`` / ``art_gallery_nodes``: those of the set covers
      the tour's points come from (`dicpp.planning.artgallery.SetCoverResult`).
    * ``theta_star_expansions`` / ``theta_star_los_tests``: the whole table's searches
      (every plan of a configuration shares it; merged tours take it once,
      `dicpp.planning.options.SHARED_WORK`).
    * ``tsp_*``: the tour's own TSP solve (`dicpp.tsp.TspResult.work`).

    Parameters
    ----------
    env : Environment
    alpha_deg : float
        Half apex angle of the camera cone, degrees.
    coverage_source : callable, optional
        ``coverage_source(level) -> (Coverage, seconds)``: where a level's coverage sets
        come from before they are computed here (e.g. a disk cache); the sets it gives
        go through `add_coverage`. Not pickled: it is a handle of this process.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
    >>> ctx = PlanningContext(env, 60.0)
    >>> ctx.coverage(1) is ctx.coverage(1), sorted(ctx.coverage_seconds)
    (True, [1])
    >>> len(ctx.ensure_points([[1, 0, 1], [2, 3, 3]])), ctx.n_builds
    (3, 1)
    >>> _ = ctx.ensure_points([[2, 3, 3]]); ctx.n_builds        # already there
    1
    """

    def __init__(
        self,
        env: Environment,
        alpha_deg: float,
        coverage_source: Callable[[int], tuple[Coverage, float]] | None = None,
    ) -> None:
        if not isinstance(env, Environment):
            raise PlanInputError(f"env: expected an Environment, got {type(env).__name__}")
        a = check_alpha(alpha_deg, error=PlanInputError)
        self.env = env
        self.alpha_deg = a
        self.coverage_source = coverage_source
        self._coverage: dict[int, Coverage] = {}
        self.coverage_seconds: dict[int, float] = {}
        # rays cast from each viewpoint of a level (`ray_counts`), computed on first use
        self._rays: dict[int, np.ndarray] = {}
        self._ag: dict[tuple, tuple[ArtGalleryResult, float]] = {}
        self._sets: dict[tuple, CoveringSet] = {}
        self.plans: dict[tuple, ZonePlan] = {}
        self.table: PointTable | None = None
        self.n_builds = 0
        self.theta_seconds = 0.0
        # lower bounds over point sets of the table (`dicpp.planning.pruning`), with the
        # seconds each took: emptied when the table is rebuilt
        self.bounds: dict[tuple, tuple[float, int, float]] = {}

    def sibling(self) -> PlanningContext:
        """A context sharing this one's coverage sets, with its own table and plans.

        For planning a different point set (e.g. the whole-map baseline beside a
        divided configuration) without rebuilding one table over both.
        """
        other = PlanningContext(self.env, self.alpha_deg)
        other._coverage = self._coverage
        other.coverage_seconds = self.coverage_seconds
        other._rays = self._rays
        return other

    # -- sensing ---------------------------------------------------------------
    def check_level(self, level, what: str = "level") -> int:
        """``level`` as an int in 1 .. K-1, else `PlanInputError`."""
        return check_level(level, self.env.n_levels, what, PlanInputError)

    def check_levels(self, levels) -> tuple[int, ...]:
        """The levels h of a grid: distinct flight levels; None is every flight level."""
        if levels is None:
            return tuple(range(1, self.env.n_levels))
        out = [self.check_level(lv, "levels") for lv in levels]
        if not out or len(set(out)) != len(out):
            raise PlanInputError(f"levels: need distinct flight levels, got {list(levels)}")
        return tuple(out)

    def has_coverage(self, level: int) -> bool:
        """Whether ``level``'s coverage sets are already here (computed or added)."""
        return int(level) in self._coverage

    def add_coverage(self, level: int, cov: Coverage, seconds: float) -> Coverage:
        """Use ``cov``, computed elsewhere in ``seconds`` (e.g. read from a cache), as ``level``'s.

        A level already present keeps its sets (plans made from them stay
        consistent); returns the level's coverage sets either way.

        Raises
        ------
        PlanInputError
            When ``cov`` is not the coverage of ``level`` at this context's alpha.

        Examples
        --------
        >>> import numpy as np
        >>> from dicpp.geometry.sensing import coverage
        >>> from dicpp.world import Environment
        >>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
        >>> ctx = PlanningContext(env, 60.0)
        >>> cov = ctx.add_coverage(2, coverage(env, 2, 60.0), 0.5)
        >>> ctx.coverage(2) is cov, ctx.coverage_seconds[2]
        (True, 0.5)
        """
        k = self.check_level(level)
        if not isinstance(cov, Coverage) or cov.level != k or cov.alpha_deg != self.alpha_deg:
            got = type(cov).__name__
            if isinstance(cov, Coverage):
                got = f"level {cov.level} at {cov.alpha_deg:g} deg"
            raise PlanInputError(
                f"cov: expected the coverage of level {k} at {self.alpha_deg:g} deg, got {got}"
            )
        if k not in self._coverage:
            self._coverage[k] = cov
            self.coverage_seconds[k] = float(seconds)
        return self._coverage[k]

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state["coverage_source"] = None  # a handle of this process, never stored
        return state

    def coverage(self, level: int) -> Coverage:
        """Coverage sets of ``level`` (from ``coverage_source`` or computed on first use)."""
        k = self.check_level(level)
        cov = self._coverage.get(k)
        if cov is None and self.coverage_source is not None:
            return self.add_coverage(k, *self.coverage_source(k))
        if cov is None:
            t0 = time.perf_counter()
            cov = coverage(self.env, k, self.alpha_deg)
            self.coverage_seconds[k] = time.perf_counter() - t0
            self._coverage[k] = cov
        return cov

    def sensing_seconds(self, zone: Zone, level: int) -> float:
        """Share of ``level``'s coverage seconds charged to a tour of ``zone`` (class doc)."""
        cov = self.coverage(level)
        n = len(cov.viewpoints)
        if n == 0:
            return 0.0
        inside = int(zone.mask[cov.viewpoints[:, 0], cov.viewpoints[:, 1]].sum())
        return self.coverage_seconds[int(level)] * inside / n

    def sensing_rays(self, zone: Zone | None, level: int) -> int:
        """Rays of ``level``'s coverage cast from viewpoints inside ``zone`` (None: all)."""
        cov = self.coverage(level)
        k = int(level)
        rays = self._rays.get(k)
        if rays is None:
            rays = self._rays[k] = ray_counts(self.env, cov)
        if zone is None:
            return int(rays.sum())
        return int(rays[zone.mask[cov.viewpoints[:, 0], cov.viewpoints[:, 1]]].sum())

    # -- Art Gallery -----------------------------------------------------------
    def _art_gallery(self, zone: Zone, level: int, targets, seed: int, key, agp: tuple) -> tuple:
        # ``agp`` is (method, node limit): part of the key, as it changes the points.
        full = (zone_key(zone), level, key, seed, agp)
        hit = self._ag.get(full)
        if hit is None:
            cov = self.coverage(level)
            t0 = time.perf_counter()
            res = art_gallery(
                cov, zone.mask, targets=targets, seed=seed, method=agp[0], node_limit=agp[1]
            )
            hit = (res, time.perf_counter() - t0)
            self._ag[full] = hit
        return hit

    def covering_set(
        self,
        zone: Zone,
        level: int,
        K: int | None = None,
        *,
        seed: int = 0,
        agp: AgpMethod | str = AgpMethod.greedy,
        agp_node_limit: int = AGP_NODE_LIMIT,
    ) -> CoveringSet:
        """Covering points of SingleHeight (``K=None``) or TwoHeights (h=level, K) on ``zone``.

        Cached; see the module docstring for the sub-seeds. ``agp`` and
        ``agp_node_limit`` choose the set cover (`dicpp.planning.artgallery.set_cover`;
        the node limit matters only for ``exact``); both are part of the cache keys.

        Returns
        -------
        CoveringSet
        """
        h = self.check_level(level)
        k = None if K is None else self.check_level(K, "K")
        seed = check_int(seed, 0, "seed", PlanInputError)
        how = AgpMethod(str(check_choice(agp, tuple(AgpMethod), "agp", PlanInputError)))
        limit = check_int(agp_node_limit, 1, "agp_node_limit", PlanInputError)
        cover = (how.value, limit if how is AgpMethod.exact else None)
        key = (zone_key(zone), h, k, seed, cover)
        cs = self._sets.get(key)
        if cs is None:
            cs = self._covering_set(zone, h, k, seed, cover)
            self._sets[key] = cs
        return cs

    def targeted_set(
        self,
        zone: Zone,
        targets: np.ndarray,
        level: int,
        K: int,
        *,
        step: str,
        seed: int = 0,
        agp: AgpMethod | str = AgpMethod.greedy,
        agp_node_limit: int = AGP_NODE_LIMIT,
    ) -> CoveringSet:
        """TwoHeights' covering points of ``zone`` for the ground cells ``targets`` only.

        Art Gallery at ``level`` over the free ground cells of the zone that are True in
        ``targets``, then at ``K`` over what ``level`` leaves uncovered (Algorithm 4 with
        a given target set): what a planner that has covered the rest some other way
        asks for (`dicpp.planning.hybrid`: the cells a survey grid misses). ``step``
        names the planner: it is the covering set's ``algorithm`` and enters the
        sub-seeds (``subseed(seed, step, zone, level)``, then ``step + "_k"``) and the
        cache keys, with the CRC-32 of ``targets``. No target cell gives no point.

        Examples
        --------
        >>> import numpy as np
        >>> from dicpp.world import Environment
        >>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
        >>> ctx = PlanningContext(env, 60.0)
        >>> few = np.zeros((4, 4), bool); few[3, 3] = True
        >>> cs = ctx.targeted_set(env.whole_zone(), few, 2, 1, step="demo")
        >>> cs.algorithm, len(cs.points), len(cs.uncovered)
        ('demo', 1, 0)
        """
        h = self.check_level(level)
        k = self.check_level(K, "K")
        seed = check_int(seed, 0, "seed", PlanInputError)
        how = AgpMethod(str(check_choice(agp, tuple(AgpMethod), "agp", PlanInputError)))
        limit = check_int(agp_node_limit, 1, "agp_node_limit", PlanInputError)
        mask = np.asarray(targets, dtype=bool)
        if mask.shape != self.env.shape:
            raise PlanInputError(f"targets: mask is {mask.shape}, map is {self.env.shape}")
        cover = (how.value, limit if how is AgpMethod.exact else None)
        tkey = (str(step), zlib.crc32(np.packbits(mask).tobytes()))
        key = (zone_key(zone), h, k, seed, cover, tkey)
        cs = self._sets.get(key)
        if cs is None:
            cs = self._covering_set(zone, h, k, seed, cover, targets=mask, step=str(step))
            self._sets[key] = cs
        return cs

    def _covering_set(
        self, zone: Zone, h: int, k: int | None, seed: int, cover: tuple = ("greedy", None),
        *, targets: np.ndarray | None = None, step: str = "art_gallery",
    ) -> CoveringSet:
        agp = (cover[0], cover[1] or 1)
        if targets is not None:  # `targeted_set`: its own seeds and keys, none of the thesis's
            tkey = (step, zlib.crc32(np.packbits(targets).tobytes()))
            wanted = targets & zone.mask & self.env.free_ground
            if not wanted.any():  # nothing to cover: no Art Gallery call, no point
                return CoveringSet(
                    zone=zone, algorithm=step, level=h, K=int(k), levels=tuple(sorted({h, k})),
                    points=np.zeros((0, 3), np.int64), uncovered=np.zeros((0, 2), np.int64),
                    seconds={"sensing": 0.0, "art_gallery": 0.0}, agp=cover[0], optimal=True,
                )  # fmt: skip
            first, t_first = self._art_gallery(
                zone, h, wanted, subseed(seed, step, zone.name, h), tkey, agp
            )
        else:
            tkey = "all"
            first, t_first = self._art_gallery(
                zone, h, None, subseed(seed, "art_gallery", zone.name, h), "all", agp
            )
        calls = [first]
        points = [first.viewpoints]
        ag_seconds = t_first
        sensing = self.sensing_seconds(zone, h)
        rays = self.sensing_rays(zone, h)
        uncovered = first.uncovered
        if k is None:
            algorithm, kk, levels = "single_height", 0, (h,)
        else:
            algorithm = "two_heights" if targets is None else step
            kk, levels = k, tuple(sorted({h, k}))
            if k != h and len(first.uncovered):
                # Algorithm 4: U = F(0) \ C(S), covered at K.
                left = np.zeros(self.env.shape, dtype=bool)
                left[first.uncovered[:, 0], first.uncovered[:, 1]] = True
                left_key = ("left", h) if targets is None else ("left", h, tkey)
                second, t_second = self._art_gallery(
                    zone, k, left, subseed(seed, f"{step}_k", zone.name, h, k), left_key, agp,
                )  # fmt: skip
                calls.append(second)
                points.append(second.viewpoints)
                ag_seconds += t_second
                sensing += self.sensing_seconds(zone, k)
                rays += self.sensing_rays(zone, k)
                uncovered = second.uncovered
        return CoveringSet(
            zone=zone,
            algorithm=algorithm,
            level=h,
            K=kk,
            levels=levels,
            points=np.concatenate(points).astype(np.int64).reshape(-1, 3),
            uncovered=np.asarray(uncovered, dtype=np.int64).reshape(-1, 2),
            seconds={"sensing": sensing, "art_gallery": ag_seconds},
            agp=cover[0],
            optimal=all(c.optimal for c in calls),
            work={
                "sensing_rays": rays,
                "art_gallery_gain_updates": sum(int(c.gain_updates) for c in calls),
                "art_gallery_nodes": sum(int(c.nodes) for c in calls),
            },
        )

    # -- Theta* ----------------------------------------------------------------
    def ensure_points(self, points) -> PointTable:
        """The table, rebuilt over the union if some of ``points`` are not in it yet."""
        pts = np.asarray(points, dtype=np.int64).reshape(-1, 3)
        table = self.table
        if table is not None and all((int(p[0]), int(p[1]), int(p[2])) in table.index for p in pts):
            return table
        old = table.dm.points if table is not None else np.zeros((0, 3), np.int64)
        table = PointTable.build(self.env, np.concatenate([old, pts]))
        self.table = table
        self.bounds = {}
        self.n_builds += 1
        self.theta_seconds += table.seconds
        return table

    def table_for(self, sets: Sequence[CoveringSet]) -> PointTable | None:
        """One table over the points of every feasible covering set of ``sets``.

        Building it before any tour is ordered makes it the only build (see the
        class docstring); a build is logged at INFO with the table's size.
        """
        points = [cs.points for cs in sets if not len(cs.uncovered)]
        if points:
            builds = self.n_builds
            self.ensure_points(np.concatenate(points))
            if self.n_builds != builds:
                n = len(self.table)
                logger.info("%s %g deg: %d table rows", self.env.name, self.alpha_deg, n)
        return self.table

    def stage_seconds(
        self, sets: Sequence[CoveringSet], plans: Sequence[ZonePlan]
    ) -> dict[str, float]:
        """Seconds per stage of the plans of ``sets`` (each computation once, class docstring).

        "sensing": the coverage of every level the sets use; "art_gallery": the sets'
        greedy calls; "theta_star": the table; "tsp": the solves of ``plans`` (zone
        plans, `dicpp.planning.zones.ZonePlan`).
        """
        # No Art Gallery call is shared between the covering sets of one configuration
        # (each zone has one algorithm), so their seconds add up without double counting.
        used = sorted({k for cs in sets for k in cs.levels})
        return {
            Stage.sensing.value: float(sum(self.coverage_seconds.get(k, 0.0) for k in used)),
            Stage.art_gallery.value: float(sum(cs.seconds["art_gallery"] for cs in sets)),
            Stage.theta_star.value: float(self.table.seconds) if self.table is not None else 0.0,
            Stage.tsp.value: float(sum(p.seconds.get("tsp", 0.0) for p in plans)),
        }

    def stage_work(
        self, sets: Sequence[CoveringSet], plans: Sequence[ZonePlan], extra: dict | None = None
    ) -> dict[str, dict[str, int]]:
        """Work counts per stage of the plans of ``sets``, each computation once, as
        `stage_seconds`: every used level's rays, the sets' covers, the table, the
        plans' TSPs; ``extra`` (flat work keys) adds the merges' own work."""
        used = sorted({k for cs in sets for k in cs.levels})
        flat = add_work(
            {"sensing_rays": sum(self.sensing_rays(None, k) for k in used)},
            *({k: v for k, v in cs.work.items() if k.startswith("art_gallery")} for cs in sets),
            self.table.work if self.table is not None else {},
            *({k: v for k, v in p.work.items() if k.startswith("tsp")} for p in plans),
            extra or {},
        )
        return stage_work(flat)

    def row_seconds(self) -> float:
        """Mean Theta* seconds per row of the current table (0 before any build)."""
        if self.table is None or len(self.table) == 0:
            return 0.0
        return self.table.seconds / len(self.table)


def planning_context(
    env: Environment, alpha_deg: float, ctx: PlanningContext | None = None
) -> PlanningContext:
    """``ctx`` checked to be for ``env`` at ``alpha_deg``, or a fresh context when None.

    Every planner starts with this, so plans of one configuration can share a context
    and a context is never used for another map or field of view.

    Raises
    ------
    PlanInputError
        When ``ctx`` is not a `PlanningContext` or is for another map or alpha.
    """
    if ctx is None:
        return PlanningContext(env, alpha_deg)
    if not isinstance(ctx, PlanningContext):
        raise PlanInputError(f"ctx: expected a PlanningContext, got {type(ctx).__name__}")
    if ctx.env is not env or ctx.alpha_deg != float(alpha_deg):
        raise PlanInputError(
            f"ctx: the context is for environment {ctx.env.name!r} at {ctx.alpha_deg:g} deg, "
            f"not {env.name!r} at {float(alpha_deg):g} deg"
        )
    return ctx
