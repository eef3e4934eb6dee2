"""Stage caching on disk with `joblib.Memory`, shared by every job of a campaign.

Three kinds of entries, each keyed by a hash of their real inputs: the map's
content (`env_hash`: its name, arrays, heights, cell size, depot and zones -- not
the folder it was read from), the planning source code of ``dicpp``, alpha, and for
the planning entries the levels, the `dicpp.planning.options.PlanOptions` (K, the
perception cost P, the TSP method and time limit, the seed: `PlanOptions.key`) and
whether Gurobi is usable (`gurobi_used`):

* ``coverage``: the coverage sets of one level, per (environment, alpha, level);
* ``zone stage``: the `dicpp.planning.context.PlanningContext` of one (environment, alpha,
  levels, options) after every zone plan has been made
  (`dicpp.planning.configuration.plan_zone_tours`) -- the covering sets, the Theta*
  table over all of them, every zone tour. Merge 1,
  Merge 2 and the TSP over the union of one (environment, alpha) all start from
  it, so the zone tours are computed once for these three methods, within and
  across jobs; the whole-map baseline shares only the coverage sets. The zone tours
  of one configuration share one Theta* table (the merges index into it), which is
  why they are cached together and not one by one.
* ``whole map``: the `dicpp.planning.configuration.BaselineRow` of the undivided map.
* ``table stage``: the context of one (environment, alpha, levels, options but the
  TSP's and the sensing time), divided or whole map, with the covering sets and their
  Theta* table but no TSP
  (`dicpp.planning.zones.covering_sets`): what a pruned search (``heights.prune``)
  starts from, solving only the zone TSPs its bounds cannot rule out. The zone stage
  and the whole-map entry are built on it, so the Theta* table is computed once for
  pruned and exhaustive jobs alike; a pruned job whose zone stage is already on disk
  starts from that entry instead (its zone tours are then free).
* ``division scores``: the candidates of an automatic division search and their
  scores (`dicpp.planning.division.score_divisions`), per (environment, alpha, levels,
  options but the TSP's, search settings): the searches of every merge method share it.
* ``bound stage``: a candidate division's table stage with the quick bound of every
  height combination computed (`dicpp.planning.pruning.quick_bounds`), per (candidate
  map, alpha, levels, options but the TSP's): what the division search's full plan of
  that candidate starts from, for every merge method (each adds only its refined bounds,
  its zone TSPs and its merges).

(The module passes 500 lines: every entry's key sits beside its computation and the
rule of what it may leave out of that key, so one file shows why no entry can serve a
stale result.)

An entry stores the seconds its computation took (the stage seconds inside the
plans are those of the cold computation), so a job that reads it reports the same
times as the job that made it; the plans' work counts (``work``) are stored with them,
so a cached stage restores the counts of its computation (a coverage entry needs none:
its rays are counted from the sets, `dicpp.geometry.sensing.ray_counts`). Every key
holds `CACHE_FORMAT`, bumped when what an entry holds changes shape.
`StageCache.cold` collects the stages computed in this process. Two processes asking
for the same entry take a file lock (the `filelock` library: ``flock`` on POSIX,
``msvcrt`` on Windows), so the second waits and reads the first one's entry instead of
computing it again.

An entry is used only when it reads back whole and holds what its stage returns:
joblib writes each entry to a temporary file and renames it, so a killed run leaves
no half entry under the real name, and an entry damaged on disk (truncated,
unreadable, or of another type) is recomputed and replaced, with one warning line
(`StageCache` logs it on this module's logger). An entry of another code version is
never looked up: the planning sources' hash (`code_hash`) is part of every key.
The planners log each zone plan they compute (``dicpp.planning.*`` loggers), so a
stage read from disk logs nothing.

The cache folder is ``cache_dir``, else ``$DICPP_CACHE``, else ``results/cache`` (an
empty value counts as unset).

Examples
--------
>>> import tempfile
>>> import numpy as np
>>> from dicpp.world import Environment
>>> env = Environment(np.zeros((3, 4, 4), bool), [0, 2, 4], cell_m=2.0)
>>> cache = StageCache(tempfile.mkdtemp())
>>> cov, sec = cache.coverage(env, 60.0, 1)
>>> sorted(cache.cold), cov.matrix.shape
(['sensing'], (16, 16))
>>> cache.cold.clear()
>>> cov2, sec2 = cache.coverage(env, 60.0, 1)         # from disk, same seconds
>>> sorted(cache.cold), sec2 == sec, (cov2.matrix != cov.matrix).nnz
([], True, 0)
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path

import joblib
import numpy as np
from filelock import FileLock

from dicpp._validators import blank_as_none
from dicpp.geometry.sensing import Coverage, coverage
from dicpp.planning.configuration import BaselineRow, plan_zone_tours, whole_map_row
from dicpp.planning.context import PlanningContext
from dicpp.planning.division import DivisionScores, score_divisions
from dicpp.planning.options import DEFAULT_OPTIONS, AgpMethod, PlanOptions, Stage
from dicpp.planning.pruning import quick_bounds
from dicpp.planning.zones import covering_sets
from dicpp.tsp import TspMethod, gurobi_available
from dicpp.world.environment import Environment

__all__ = [
    "PLANNING_SOURCES",
    "StageCache",
    "cache_dir",
    "code_files",
    "code_hash",
    "env_hash",
    "gurobi_used",
]

logger = logging.getLogger(__name__)


class _OneLineLoadWarning(logging.Filter):
    """Shortens joblib's "Exception while loading results" warning to one line.

    joblib recomputes an entry it cannot unpickle and logs the whole traceback; the
    stage cache reports the same event as one line naming the exception.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        msg = record.getMessage()
        if "Exception while loading results" in msg:
            last = [ln.strip() for ln in msg.splitlines() if ln.strip()][-1]
            record.msg, record.args = f"stage cache: unreadable entry recomputed ({last})", ()
        return True


logging.getLogger("joblib").addFilter(_OneLineLoadWarning())


def cache_dir(path: str | os.PathLike | None = None) -> Path:
    """The cache folder: ``path``, else ``$DICPP_CACHE``, else ``results/cache``.

    An empty or blank ``path`` or variable counts as unset (`dicpp._validators.blank_as_none`,
    the rule `dicpp.campaign.config.JobConfig.check` applies too): it would otherwise put
    the cache in the working directory.

    >>> cache_dir("/scratch/c").as_posix(), cache_dir("").as_posix() == cache_dir().as_posix()
    ('/scratch/c', True)
    """
    for choice in (path, os.environ.get("DICPP_CACHE")):
        chosen = blank_as_none(choice)
        if chosen is not None:
            return Path(chosen)
    return Path("results") / "cache"


def env_hash(env: Environment) -> str:
    """SHA-256 (16 hex digits) of everything planning reads from ``env``.

    Examples
    --------
    >>> import numpy as np
    >>> from dicpp.world import Environment
    >>> a = Environment(np.zeros((2, 3, 3), bool), [0, 2])
    >>> occ = np.zeros((2, 3, 3), bool); occ[1, 0, 2] = True
    >>> env_hash(a) == env_hash(Environment(np.zeros((2, 3, 3), bool), [0, 2]))
    True
    >>> env_hash(a) == env_hash(Environment(occ, [0, 2]))
    False
    """
    h = hashlib.sha256()

    def put(*parts) -> None:
        for p in parts:
            h.update(repr(p).encode() if not isinstance(p, bytes) else p)
            h.update(b"\0")

    occ = np.ascontiguousarray(env.occ, dtype=bool)
    put(env.name, occ.shape, np.packbits(occ).tobytes())
    put(np.asarray(env.heights_m, np.float64).tobytes(), float(env.cell_m), tuple(env.depot))
    if env.division is not None:
        for z in env.division:
            put(z.name, int(z.type), np.packbits(np.asarray(z.mask, bool)).tobytes())
    return h.hexdigest()[:16]


def gurobi_used(tsp_method: TspMethod | str, agp: AgpMethod | str = AgpMethod.greedy) -> bool:
    """Whether planning with ``tsp_method`` and cover ``agp`` may run Gurobi in this process.

    True when gurobipy is importable and not disabled by ``DICPP_DISABLE_GUROBI`` and
    either the TSP method is ``local``, ``certified``, ``gurobi`` or ``exact`` or the Art
    Gallery cover is ``exact`` (which tries Gurobi first); those fall back to other engines
    otherwise, so this is part of every planning cache key and of a job's resume record.

    Examples
    --------
    >>> gurobi_used("heuristic")
    False
    """
    solvers = str(tsp_method) in (TspMethod.local, TspMethod.certified, TspMethod.gurobi,
                                  TspMethod.exact) or (
        str(agp) == AgpMethod.exact)
    return solvers and gurobi_available()


#: The layout of what an entry holds, part of every key: 2 since the plans carry their
#: work counts (``work`` dicts), so an entry written before is never read as one without.
CACHE_FORMAT = 2

#: What the cached stages run: the layers below the campaign, as whole folders (the
#: solvers' lifecycle in _solvers/ included), the top-level modules they share, and this
#: module (the contexts it makes and the entries' keys are part of what an entry holds).
#: Not dicpp/io or dicpp/report: they never change a plan.
PLANNING_SOURCES = (
    "*.py",
    "world/**/*.py",
    "geometry/**/*.py",
    "planning/**/*.py",
    "tsp/**/*.py",
    "_solvers/**/*.py",
    "campaign/cache.py",
)

#: The ``dicpp`` package folder, which `code_files` patterns start from.
_PACKAGE = Path(__file__).resolve().parent.parent


def code_files(patterns: tuple[str, ...] = PLANNING_SOURCES) -> list[str]:
    """The ``dicpp`` files matching the glob ``patterns`` (any file type), sorted.

    Paths are relative to the package folder, with ``/`` separators.

    >>> "campaign/cache.py" in code_files(), "io/results.py" in code_files()
    (True, False)
    """
    found = {p for pat in patterns for p in _PACKAGE.glob(pat) if p.is_file()}
    return sorted(p.relative_to(_PACKAGE).as_posix() for p in found)


@lru_cache(maxsize=4)
def code_hash(patterns: tuple[str, ...] = PLANNING_SOURCES) -> str:
    """SHA-256 (16 hex digits) of the ``dicpp`` files matching ``patterns`` (`code_files`).

    Part of every cache key (default: the planning sources) and of the resume check
    (`dicpp.campaign.provenance.code_version` adds the modules and data files that build
    and write the rows), so editing the code, committed or not, never serves a stale result.
    """
    h = hashlib.sha256()
    for rel in code_files(patterns):
        h.update(rel.encode() + b"\0" + (_PACKAGE / rel).read_bytes() + b"\0")
    return h.hexdigest()[:16]


# -- the cached computations (module level: joblib keys them on their own code too) ----
# ``key`` holds every input that changes the result; the other arguments are ignored by
# joblib's hash (the environment is in the key by its content hash, the options by
# `PlanOptions.key`).


def _coverage_entry(key: dict, env: Environment, cold: set) -> tuple[Coverage, float]:
    cold.add(Stage.sensing.value)
    t0 = time.perf_counter()
    cov = coverage(env, key["level"], key["alpha_deg"])
    return cov, time.perf_counter() - t0


def _table_stage_entry(
    key: dict, env: Environment, cold: set, stages: StageCache, options: PlanOptions
) -> tuple[PlanningContext, float]:
    cold.update((Stage.art_gallery.value, Stage.theta_star.value))
    t0 = time.perf_counter()
    ctx = stages.context(env, key["alpha_deg"])
    covering_sets(env, key["alpha_deg"], levels=key["levels"], options=options, ctx=ctx,
                  whole=key["whole"])  # fmt: skip
    return ctx, time.perf_counter() - t0


def _zone_stage_entry(
    key: dict, env: Environment, cold: set, stages: StageCache, options: PlanOptions
) -> tuple[PlanningContext, float]:
    t0 = time.perf_counter()
    ctx = stages._table(env, key["alpha_deg"], key["levels"], options, whole=False)
    cold.add(Stage.tsp.value)
    # the table stage's copy of the map: a context is only used with its own env object
    plan_zone_tours(ctx.env, key["alpha_deg"], levels=key["levels"], options=options, ctx=ctx)
    return ctx, time.perf_counter() - t0


def _whole_map_entry(
    key: dict, env: Environment, cold: set, stages: StageCache, options: PlanOptions
) -> tuple[BaselineRow, float]:
    t0 = time.perf_counter()
    ctx = stages._table(env, key["alpha_deg"], key["levels"], options, whole=True)
    cold.add(Stage.tsp.value)
    row = whole_map_row(ctx.env, key["alpha_deg"], levels=key["levels"], options=options,
                        ctx=ctx)  # fmt: skip
    return row, time.perf_counter() - t0


def _division_scores_entry(
    key: dict, env: Environment, cold: set, stages: StageCache, options: PlanOptions
) -> tuple[DivisionScores, float]:
    cold.add(Stage.art_gallery.value)
    t0 = time.perf_counter()
    ctx = stages.context(env, key["alpha_deg"])
    got = score_divisions(env, key["alpha_deg"], levels=key["levels"], options=options, ctx=ctx,
                          **key["search"])  # fmt: skip
    return got, time.perf_counter() - t0


def _bound_stage_entry(
    key: dict, env: Environment, cold: set, stages: StageCache, options: PlanOptions
) -> tuple[PlanningContext, float]:
    t0 = time.perf_counter()
    ctx = stages._table(env, key["alpha_deg"], key["levels"], options, whole=False)
    quick_bounds(ctx.env, key["alpha_deg"], levels=key["levels"], options=options, ctx=ctx)
    return ctx, time.perf_counter() - t0


def _untimed_tsp(options: PlanOptions) -> PlanOptions:
    """``options`` with the TSP's settings set to fixed values: for the stages that solve
    no TSP (`StageCache.division_scores`, `StageCache.bound_stage`)."""
    return options.replace(tsp_method=TspMethod.heuristic, tsp_time_limit=None)


def _table_options(options: PlanOptions) -> PlanOptions:
    """``options`` with what the table stage never reads set to fixed values
    (`StageCache._table_key`)."""
    return options.replace(perception=0.0, tsp_method=TspMethod.heuristic, tsp_time_limit=None)


def _well_formed(entry, kind: type) -> bool:
    """Whether a cache entry is what its stage returns: ``(kind, seconds)``."""
    return (
        isinstance(entry, tuple)
        and len(entry) == 2
        and isinstance(entry[0], kind)
        and isinstance(entry[1], float)
    )


class StageCache:
    """Disk cache of the planning stages (module docstring).

    Parameters
    ----------
    path : path-like, optional
        Cache folder (default: `cache_dir`).

    Attributes
    ----------
    path : Path
    cold : set of str
        Stages ("sensing", "art_gallery", "theta_star", "tsp") computed by this object
        since it was made (or since the caller cleared it).
    """

    def __init__(self, path: str | os.PathLike | None = None) -> None:
        self.path = cache_dir(path)
        self.path.mkdir(parents=True, exist_ok=True)
        self.memory = joblib.Memory(self.path, verbose=0)
        ignore = ["env", "cold", "stages", "options"]
        self._coverage = self.memory.cache(_coverage_entry, ignore=["env", "cold"])
        self._zone_stage = self.memory.cache(_zone_stage_entry, ignore=ignore)
        self._whole_map = self.memory.cache(_whole_map_entry, ignore=ignore)
        self._table_stage = self.memory.cache(_table_stage_entry, ignore=ignore)
        self._division_scores = self.memory.cache(_division_scores_entry, ignore=ignore)
        self._bound_stage = self.memory.cache(_bound_stage_entry, ignore=ignore)
        self.cold: set[str] = set()

    @contextmanager
    def _lock(self, stage: str, key: dict) -> Iterator[None]:
        locks = self.path / "locks"
        locks.mkdir(exist_ok=True)
        with FileLock(locks / f"{stage}-{joblib.hash(key)}.lock"):
            yield

    def _cached(self, stage: str, func, kind: type, key: dict, *args) -> tuple:
        """``func(key, *args)`` through the cache, under the entry's lock.

        An entry that unpickles to something other than ``(kind, seconds)`` (a file
        replaced by hand, a collision of another writer) is recomputed and stored
        again, never returned.
        """
        with self._lock(stage, key):
            out = func(key, *args)
            if not _well_formed(out, kind):
                logger.warning(
                    "stage cache: %s entry in %s holds %s, not a %s; recomputed",
                    stage, self.path, type(out).__name__, kind.__name__,
                )  # fmt: skip
                out, _ = func.call(key, *args)
            return out

    @staticmethod
    def _base(env: Environment, alpha_deg: float) -> dict:
        return {"env": env_hash(env), "alpha_deg": float(alpha_deg), "code": code_hash(),
                "format": CACHE_FORMAT}  # fmt: skip

    def coverage(self, env: Environment, alpha_deg: float, level: int) -> tuple[Coverage, float]:
        """Coverage sets of ``level`` and the seconds their computation took."""
        key = {**self._base(env, alpha_deg), "level": int(level)}
        return self._cached("coverage", self._coverage, Coverage, key, env, self.cold)

    def context(self, env: Environment, alpha_deg: float) -> PlanningContext:
        """A `PlanningContext` whose coverage sets come from this cache.

        Coverage seconds are the cached entry's (the cold computation's) seconds.
        """
        return self.attach(PlanningContext(env, alpha_deg))

    def attach(self, ctx: PlanningContext) -> PlanningContext:
        """``ctx`` (e.g. read from an entry, which stores no handle) given this cache's sets."""
        ctx.coverage_source = functools.partial(self.coverage, ctx.env, ctx.alpha_deg)
        return ctx

    def _plan_key(
        self,
        env: Environment,
        alpha_deg: float,
        levels: Sequence[int] | None,
        options: PlanOptions,
    ) -> dict:
        return {
            **self._base(env, alpha_deg),
            "levels": None if levels is None else [int(v) for v in levels],
            "options": list(options.key()),
            "gurobi": gurobi_used(options.tsp_method, options.agp),
        }

    def zone_stage(
        self,
        env: Environment,
        alpha_deg: float,
        *,
        levels: Sequence[int] | None = None,
        options: PlanOptions = DEFAULT_OPTIONS,
    ) -> tuple[PlanningContext, float]:
        """The planning context of a divided configuration with every zone plan made.

        Pass its ``env`` (``ctx.env``) and the context itself to
        `dicpp.planning.configuration.plan_configuration` for each merge method: the
        zone plans come from the context, only the merges run. When ``levels`` is a
        subset and the entry for all levels is already on disk, that entry is used
        (its zone tours at those levels are the same: sub-seeds depend on the zone
        and level only).

        Returns
        -------
        ctx : PlanningContext
        seconds : float
            Wall seconds of the cold computation.
        """
        options = PlanOptions.check(options)
        key = self._plan_key(env, alpha_deg, levels, options)
        if levels is not None:
            full = self._plan_key(env, alpha_deg, None, options)
            if self._zone_stage.check_call_in_cache(full, env, None, None, None):
                key = full
        ctx, sec = self._cached(
            "zone", self._zone_stage, PlanningContext, key, env, self.cold, self, options
        )
        self.attach(ctx)
        return ctx, sec

    def whole_map(
        self,
        env: Environment,
        alpha_deg: float,
        *,
        levels: Sequence[int] | None = None,
        options: PlanOptions = DEFAULT_OPTIONS,
    ) -> tuple[BaselineRow, float]:
        """`dicpp.planning.configuration.whole_map_row` through the cache; parameters as there."""
        options = PlanOptions.check(options)
        key = self._plan_key(env, alpha_deg, levels, options)
        return self._cached(
            "whole_map", self._whole_map, BaselineRow, key, env, self.cold, self, options
        )

    def _table_key(self, env: Environment, alpha_deg: float, levels,
                   options: PlanOptions, whole: bool) -> dict:
        """The table stage's key: the plan key without the TSP settings and the sensing
        time, which change no covering set and no distance (no TSP runs in the stage), so
        that jobs differing only in them (``tsp=exact`` beside the default) share one
        entry. Gurobi counts only for an exact cover."""
        opts = _table_options(options)
        return {**self._plan_key(env, alpha_deg, levels, opts), "whole": bool(whole)}

    def _table(
        self, env: Environment, alpha_deg: float, levels, options: PlanOptions, *, whole: bool
    ) -> PlanningContext:
        """The table stage's context (its own lock and entry), attached to this cache."""
        key = self._table_key(env, alpha_deg, levels, options, whole)
        if levels is not None and not whole:
            # as for the zone stage: the entry over every level holds the same sets
            full = self._table_key(env, alpha_deg, None, options, False)
            if self._table_stage.check_call_in_cache(full, env, None, None, None):
                key = full
        ctx, _ = self._cached(
            "table", self._table_stage, PlanningContext, key, env, self.cold, self,
            _table_options(options),
        )
        self.attach(ctx)
        return ctx

    def table_stage(
        self,
        env: Environment,
        alpha_deg: float,
        *,
        levels: Sequence[int] | None = None,
        options: PlanOptions = DEFAULT_OPTIONS,
        whole: bool = False,
    ) -> PlanningContext:
        """The context of a configuration with its covering sets and Theta* table, no TSP.

        What `dicpp.planning.pruning.prune_configuration` (``whole=False``) and
        `dicpp.planning.pruning.prune_whole_map` (``whole=True``) start from. For a
        divided map whose zone stage (`zone_stage`) is already on disk, that entry is
        returned: it holds the same sets and table, and its zone plans too.

        Pass ``ctx.env`` with the context to the planners (it is the entry's copy).
        """
        options = PlanOptions.check(options)
        if not whole:
            keys = [self._plan_key(env, alpha_deg, levels, options)]
            if levels is not None:
                keys.append(self._plan_key(env, alpha_deg, None, options))
            if any(self._zone_stage.check_call_in_cache(k, env, None, None, None) for k in keys):
                return self.zone_stage(env, alpha_deg, levels=levels, options=options)[0]
        return self._table(env, alpha_deg, levels, options, whole=whole)

    def division_scores(
        self,
        env: Environment,
        alpha_deg: float,
        *,
        levels: Sequence[int] | None = None,
        options: PlanOptions = DEFAULT_OPTIONS,
        search: dict | None = None,
    ) -> DivisionScores:
        """`dicpp.planning.division.score_divisions` through the cache.

        ``search`` holds its ``max_zones``, ``beam`` and ``stride`` (others are
        ignored: ``n_full`` changes no score). The TSP settings are not in the key
        (no TSP runs in the scoring), so the searches of every merge method and TSP
        engine share one entry.
        """
        options = _untimed_tsp(PlanOptions.check(options))
        search = {k: int(v) for k, v in (search or {}).items()
                  if k in ("max_zones", "beam", "stride")}  # fmt: skip
        key = {**self._plan_key(env, alpha_deg, levels, options), "search": search}
        got, _ = self._cached("division_scores", self._division_scores, DivisionScores, key,
                              env, self.cold, self, options)  # fmt: skip
        return got

    def bound_stage(
        self,
        env: Environment,
        alpha_deg: float,
        *,
        levels: Sequence[int] | None = None,
        options: PlanOptions = DEFAULT_OPTIONS,
    ) -> PlanningContext:
        """A divided map's table stage with every cell's quick bound (`quick_bounds`).

        What `dicpp.planning.pruning.prune_configuration` of any merge method starts
        from (with the default ``max_iter``); pass ``ctx.env`` with the context.
        Keyed without the TSP settings (the bounds solve no TSP).
        """
        options = _untimed_tsp(PlanOptions.check(options))
        key = self._plan_key(env, alpha_deg, levels, options)
        ctx, _ = self._cached("bound", self._bound_stage, PlanningContext, key, env, self.cold,
                              self, options)  # fmt: skip
        self.attach(ctx)
        return ctx
