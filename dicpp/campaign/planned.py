"""The planning step of a campaign job: which planner runs, and the cells it yields.

`plan_job` picks the planner of the job's method and options -- the merges of zone
tours over the stage cache (`dicpp.planning.configuration`), the whole-map baseline,
the search pruned by bounds (``heights.prune``, `dicpp.planning.pruning`), the survey
grid (`dicpp.planning.lawnmower`) or the survey grid completed to full coverage by the
Art Gallery (`dicpp.planning.hybrid`) -- and returns the planned map and one
`dicpp.campaign.rows.Cell` per (single level, two-heights pair) with the stage seconds;
`validate_cells` checks every cell's tour against the occupancy grid.
`dicpp.campaign.job` runs these steps between its checks and its writes.

A merging job on a map whose division is to be found (``env.division=auto``, or
``zones: auto`` in map.yaml: `auto_division`) first searches for it
(`dicpp.planning.division.search_division`, with `AUTO_SEARCH`, over the coverage sets
of the stage cache), then stores the best division's every height combination as its
cells (`dicpp.campaign.rows`, "Divisions into k zones"), and beside the rows the
search's files (`DIVISION_FILES`, each written atomically by `write_division`): the
runner-up table ``division.md``, its data ``division.json`` and the map with the
division found, a map folder ``division_map/`` (`dicpp.world.save`; ``zones.png`` when a
zone is not a rectangle) that `dicpp.world.load` reads back.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import logging
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import joblib
import numpy as np

from dicpp._atomic import write_text_atomic
from dicpp.campaign.cache import StageCache
from dicpp.campaign.config import JobConfig
from dicpp.campaign.folder import DIVISION_FILES, JobFolder
from dicpp.campaign.rows import WHOLE_MAP, Cell, axis_roles, pruned_cells
from dicpp.errors import ConfigError, DicppError, MapFormatError
from dicpp.planning.configuration import ConfigurationResult, plan_configuration
from dicpp.planning.context import PlanningContext
from dicpp.planning.division import DivisionSearch, HeightSearch, search_division
from dicpp.planning.hybrid import plan_survey_hybrids
from dicpp.planning.lawnmower import plan_sweep
from dicpp.planning.options import WORK, Method, PlanOptions, Regime, Stage
from dicpp.planning.pruning import (
    BOUND_KEY,
    PairStatus,
    PrunedResult,
    prune_configuration,
    prune_whole_map,
)
from dicpp.planning.regime import RegimeChoice
from dicpp.planning.scalable import ScalableResult, plan_scalable
from dicpp.planning.tour import validate
from dicpp.world.environment import Environment
from dicpp.world.georef import GeoOrigin
from dicpp.world.mapfolder import save, zones_auto

__all__ = [
    "AUTO_SEARCH", "DIVISION_FILES", "SCORE_KEY", "ZONES_FILE", "JobSpec", "Planned",
    "auto_division", "division_record", "plan_job", "scalable_record", "validate_cells",
    "write_division",
]  # fmt: skip

#: `search_division`'s settings in a campaign job: the search is the same for every
#: merge method; two full plans (not three) keep a job on a thesis map at 60 deg to a few
#: minutes on two cores (a pruned four-zone plan takes about a minute with Merge 2, two
#: with the TSP over the union).
AUTO_SEARCH = {"n_full": 2, "max_zones": 4, "beam": 3, "stride": 5}


#: The stage-seconds key of the division search's scoring of every candidate.
SCORE_KEY = "division_score"

logger = logging.getLogger("dicpp.campaign.job")  # one logger for a job's lines


@dataclass(frozen=True, eq=False)
class JobSpec:
    """What every step of one job reads: the checked configuration and where it goes.

    Made once per job, by `dicpp.campaign.job.check_job`, before anything is computed:
    ``cfg`` is checked, ``env`` is its map as loaded (what the hashes and the stage
    cache see), ``plan_env`` the map the method flies (`dicpp.campaign.folder.planned_map`:
    a survey grid's with its clear level added) and ``geo`` the origin the job's files
    and missions use (`dicpp.campaign.folder.job_geo`).
    """

    cfg: JobConfig
    env: Environment
    plan_env: Environment
    geo: GeoOrigin | None
    method: Method
    options: PlanOptions
    folder: JobFolder
    chash: str
    record: dict
    title: str
    # the regime the job runs under and why (`dicpp.planning.regime.choose_regime`)
    regime: RegimeChoice | None = None

    @property
    def scalable(self) -> bool:
        """Whether the job is planned by the scalable regime (`dicpp.planning.scalable`)."""
        return self.regime is not None and self.regime.regime is Regime.scalable

    @property
    def out_dir(self) -> Path:
        return self.folder.path

    @property
    def paths(self) -> dict[str, Path]:
        return self.folder.paths()

    @property
    def name(self) -> str:
        return self.cfg.job_name

    @property
    def alpha(self) -> float:
        return float(self.cfg.fov.alpha_deg)


@dataclass(frozen=True, eq=False)
class Planned:
    env: Environment  # the planned map (the cached stage's copy)
    cells: list[Cell]
    stage_seconds: dict[str, float]
    # the step's own files, written into the job folder with the rows (None: none)
    write_files: Callable[[Path], None] | None = None
    # work counts per stage, each computation once (`PlanningContext.stage_work`); empty
    # for the steps that do not count them (survey sweep, scalable regime)
    stage_work: dict[str, dict[str, int]] = field(default_factory=dict)


def auto_division(cfg: JobConfig) -> bool:
    """Whether the job's division is searched for: ``env.division=auto`` or ``zones: auto``."""
    if cfg.env.division == "auto":
        return True
    if cfg.env.path is None:
        return False
    try:
        return zones_auto(cfg.env.path)
    except MapFormatError:  # no map.yaml to ask (the loader reports what is wrong with it)
        return False


def _whole_map(job: JobSpec, stages: StageCache) -> Planned:
    two = job.cfg.heights.two
    levels = None if two is None else [int(two)]
    if job.cfg.heights.prune:
        return _pruned(job, stages, levels, None)
    base, _ = stages.whole_map(job.env, job.alpha, levels=levels, options=job.options)
    cells = []
    for lv, _k in base.pairs:
        p = base.plans[lv]
        cells.append(Cell(WHOLE_MAP, lv, p.tour if p.feasible else None, (p,), merged=False))
    seconds = {s.value: float(base.seconds.get(s.value, 0.0)) for s in Stage if s != Stage.merge}
    return Planned(job.env, cells, seconds, stage_work=base.work)


def _merges(job: JobSpec, stages: StageCache) -> Planned:
    h = job.cfg.heights
    all_levels = list(range(1, job.env.n_levels))
    singles = all_levels if h.single is None else [int(h.single)]
    twos = all_levels if h.two is None else [int(h.two)]
    levels = None if (h.single is None or h.two is None) else sorted({*singles, *twos})
    if h.prune:
        return _pruned(job, stages, levels, [(s, t) for s in singles for t in twos])
    ctx, _ = stages.zone_stage(job.env, job.alpha, levels=levels, options=job.options)
    computed = Stage.tsp.value in stages.cold
    logger.info("zone tours %s; merging", "computed" if computed else "from cache")
    res = plan_configuration(
        ctx.env, job.alpha, job.method, levels=levels, options=job.options, ctx=ctx
    )
    z1, z2 = res.zones
    cells = [
        Cell(s, t, res.tours.get((s, t)), (res.zone_plans[z1][s], res.zone_plans[z2][t]), True)
        for s in singles
        for t in twos
    ]
    seconds = {s.value: float(res.seconds.get(s.value, 0.0)) for s in Stage}
    return Planned(ctx.env, cells, seconds, stage_work=res.work)


def _pruned(job: JobSpec, stages: StageCache, levels, keys) -> Planned:
    """``heights.prune``: the cells ``keys`` (None: the whole-map pairs) searched by bounds."""
    whole, opts = keys is None, job.options
    ctx = stages.table_stage(job.env, job.alpha, levels=levels, options=opts, whole=whole)
    if whole:
        res = prune_whole_map(ctx.env, job.alpha, levels=levels, options=opts, ctx=ctx)
    else:
        res = prune_configuration(ctx.env, job.alpha, job.method, levels=levels, keys=keys,
                                  options=opts, ctx=ctx)  # fmt: skip
    if res.n_solved:
        stages.cold.add(Stage.tsp.value)  # zone TSPs solved now (they are not cached alone)
    used = [s for s in Stage if not (whole and s is Stage.merge)]  # as the exhaustive jobs
    seconds = {s.value: float(res.seconds[s.value]) for s in used}
    seconds[BOUND_KEY] = float(res.seconds[BOUND_KEY])
    cells = pruned_cells(res, list(res.pairs) if whole else keys, merged=not whole)
    return Planned(ctx.env, cells, seconds, stage_work=res.work)


def _lawnmower(job: JobSpec, stages: StageCache) -> Planned:
    """The survey sweeps (`dicpp.planning.lawnmower`), on the map with its clear level added."""
    env, two = job.plan_env, job.cfg.heights.two
    levels = range(1, env.n_levels) if two is None else [int(two)]
    plans = [plan_sweep(env, k, job.alpha, perception=job.options.perception) for k in levels]
    stages.cold.update(s for p in plans for s in p.seconds)  # computed now, never cached
    cells = [Cell(WHOLE_MAP, p.level, p.tour, (p.zone_plan(),), False,
                  coverage=p.coverage if p.feasible else None) for p in plans]  # fmt: skip
    seconds = {s.value: sum(p.seconds.get(s.value, 0.0) for p in plans) for s in Stage}
    return Planned(env, cells, seconds)


def _survey_hybrid(job: JobSpec, stages: StageCache) -> Planned:
    """Survey lines at each of the map's own levels plus Art Gallery over what they miss.

    `dicpp.planning.hybrid`: one cell per survey level h, like the whole-map baseline's
    (``single_level`` -1, ``two_level`` h), its two parts as the cell's plans (the
    row's ``n_points_zone1`` the survey photos, ``n_points_zone2`` the Art Gallery
    points) and one zone (``zone_levels`` h, division ``none``). The coverage sets come
    from the stage cache; the rest is computed now.
    """
    two = job.cfg.heights.two
    levels = None if two is None else [int(two)]
    ctx = stages.context(job.env, job.alpha)
    plans = plan_survey_hybrids(job.env, job.alpha, levels=levels, options=job.options, ctx=ctx)
    stages.cold.update(s.value for s in Stage if s is not Stage.sensing)  # never cached
    # its survey photos' sensing and its own Theta* table are not counted: no partial
    # work counts in its rows (<NA>, as the survey sweep's)
    cells = [Cell(WHOLE_MAP, h, p.tour, (p.survey, p.agp), True, zone_levels=(h,),
                  division="none", counts_work=False) for h, p in plans.items()]  # fmt: skip
    seconds = {s.value: 0.0 for s in Stage}
    used = sorted({k for p in plans.values() if p.tour is not None for k in p.tour.levels}
                  | set(plans))
    seconds[Stage.sensing.value] = float(sum(ctx.coverage_seconds.get(k, 0.0) for k in used))
    for p in plans.values():
        for s in (Stage.art_gallery, Stage.tsp, Stage.merge):
            seconds[s.value] += float(p.seconds.get(s.value, 0.0))
    seconds[Stage.theta_star.value] = float(ctx.theta_seconds)
    return Planned(job.env, cells, seconds)


def _axis_levels(res: ConfigurationResult, axis: int) -> list[int]:
    return [p if res.zone_types[axis] == 1 else p[0] for p in res.options(axis)]


def _search_cells(found: DivisionSearch) -> list[Cell]:
    """Every height combination of the best division as a cell (`dicpp.campaign.rows`)."""
    best, env = found.best, found.env
    types = {z.name: z.type for z in env.division}
    order = [z.name for z in env.division]
    roles = axis_roles([types[a] for a in best.axes])
    name, res, cells = best.scored.candidate.name, best.result, []

    def cell(key, tour, plans, pruned=None) -> Cell:
        at = dict(zip(best.axes, key, strict=True))
        first = [plans[r] for r in roles] if plans else []
        rest = [p for n, p in enumerate(plans) if n not in roles]
        return Cell(int(key[roles[0]]), int(key[roles[1]]), tour, (*first, *rest), True,
                    pruned=pruned, zone_levels=tuple(int(at[z]) for z in order),
                    division=name, roles=roles if pruned is not None else (0, 1))  # fmt: skip

    if isinstance(res, ConfigurationResult):
        axes = [_axis_levels(res, a) for a in range(len(res.zones))]
        for key in itertools.product(*axes):
            plans = tuple(res.zone_plans[z][lv] for z, lv in zip(res.zones, key, strict=True))
            cells.append(cell(key, res.tours.get(key), plans))
    else:
        for key, o in res.pairs.items():
            cells.append(cell(key, o.tour, o.plans,
                              o if o.status is PairStatus.pruned else None))  # fmt: skip
    return cells


def division_record(found: DivisionSearch) -> dict:
    """The ``division.json`` of a search: the division found, its best cell and the plans."""
    best = found.best

    def num(x: float) -> float | None:
        return float(x) if math.isfinite(x) else None

    def levels(p) -> dict[str, int] | None:
        return None if p.key is None else dict(zip(p.axes, map(int, p.key), strict=True))

    def planned(p) -> dict:
        c = p.scored.candidate
        return {"candidate": c.name, "rule": str(c.rule), "n_zones": c.k,
                "score": num(p.scored.score), "cost": num(p.cost), "search": str(p.search),
                "levels": levels(p)}  # fmt: skip

    return {
        "division": best.scored.candidate.name, "rule": str(best.scored.candidate.rule),
        "merge": str(found.merge), "alpha_deg": found.alpha_deg, "cost": num(best.cost),
        "zones": [{"name": z.name, "type": int(z.type), "cells": int(z.mask.sum()),
                   "level": levels(best)[z.name]}
                  for z in found.division],
        "search": str(best.search), "settings": dict(AUTO_SEARCH),
        "n_scored": len(found.scores), "whole_map_score": num(found.whole_map.score),
        "planned": [planned(p) for p in found.planned], "seconds": dict(found.seconds),
    }  # fmt: skip


def write_division(found: DivisionSearch, out_dir: Path) -> None:
    """`DIVISION_FILES` of ``found`` into ``out_dir``, each atomically."""
    title = (f"# Division of {found.env.name} at {found.alpha_deg:g} deg, {found.merge}: "
             f"{found.best.scored.candidate.name}\n\n")  # fmt: skip
    write_text_atomic(out_dir / DIVISION_FILES["table"], title + found.markdown() + "\n")
    text = json.dumps(division_record(found), indent=2) + "\n"
    write_text_atomic(out_dir / DIVISION_FILES["record"], text)
    save(found.env, out_dir / DIVISION_FILES["map"])


def _auto(job: JobSpec, stages: StageCache) -> Planned:
    """The division searched for (module docstring), its every height combination a cell."""
    logger.info("searching for a division of %s at %g deg for %s (%s)", job.env.name,
                job.alpha, job.method, ", ".join(f"{k}={v}" for k, v in AUTO_SEARCH.items()))
    ctx = stages.context(job.env, job.alpha)  # coverage sets from the stage cache
    opts = job.options
    # the scores and each candidate's table, zone tours or quick bounds depend on no merge
    # method: from the stage cache, shared by the searches of every merge
    scores = stages.division_scores(job.env, job.alpha, options=opts, search=AUTO_SEARCH)

    def plan_context(env_d: Environment, search: HeightSearch) -> PlanningContext:
        if search is HeightSearch.pruned:
            return stages.bound_stage(env_d, job.alpha, options=opts)
        return stages.zone_stage(env_d, job.alpha, options=opts)[0]

    found = search_division(job.env, job.alpha, job.method, options=opts, ctx=ctx,
                            scores=scores, plan_context=plan_context, **AUTO_SEARCH)  # fmt: skip
    # the merges always run; zone TSPs of a pruned plan are solved now (the cached stages
    # add what they computed themselves)
    stages.cold.add(Stage.merge.value)
    if any(isinstance(p.result, PrunedResult) and p.result.n_solved for p in found.planned):
        stages.cold.add(Stage.tsp.value)
    logger.info("division found: %s (%d zones), merged cost %.4f; %d candidates scored, "
                "%d planned", found.best.scored.candidate.name, len(found.division),
                found.cost, len(found.scores), len(found.planned))  # fmt: skip
    seconds = {s.value: 0.0 for s in Stage}
    seconds[Stage.sensing.value] = float(found.seconds["sensing"])
    for p in found.planned:  # every full plan's stages, their shared sensing counted once
        for s in Stage:
            if s is not Stage.sensing:
                seconds[s.value] += float(p.seconds.get(s.value, 0.0))
        seconds[BOUND_KEY] = seconds.get(BOUND_KEY, 0.0) + float(p.seconds.get(BOUND_KEY, 0.0))
    seconds[SCORE_KEY] = float(found.seconds["score"])
    env = found.env.replace(name=job.env.name)
    return Planned(env, _search_cells(found), seconds, lambda out: write_division(found, out),
                   stage_work=_search_work(found, ctx))  # fmt: skip


def _search_work(found: DivisionSearch, ctx: PlanningContext) -> dict[str, dict[str, int]]:
    """A division search's work per stage, as its seconds: the coverage sets' rays once (of
    every level the search computed), every full plan's other stages (the scoring of the
    candidates is not counted)."""
    if not all(p.result is not None and p.result.work for p in found.planned):
        return {}
    out = {s.value: {w: 0 for w in WORK[s]} for s in Stage}
    for p in found.planned:
        for s, counts in p.result.work.items():
            if s != Stage.sensing.value:
                for w, v in counts.items():
                    out[s][w] += int(v)
    levels = [k for k in range(1, ctx.env.n_levels) if ctx.has_coverage(k)]
    out[Stage.sensing.value]["rays"] = sum(ctx.sensing_rays(None, k) for k in levels)
    return out


#: The scalable plan's record beside the rows: its zones, their levels, seconds and counts.
ZONES_FILE = "scalable.json"


def scalable_record(res: ScalableResult, choice: RegimeChoice) -> dict:
    """The ``scalable.json`` of a scalable plan: why it ran, its zones, seconds and work."""
    return {
        "regime": str(choice.regime), "reason": choice.reason,
        "forecast": {"points": choice.forecast.points, "seconds": choice.forecast.seconds,
                     "table_gib": choice.forecast.table_gib, "rays": choice.forecast.rays},
        "cost": float(res.cost), "peak_table_points": int(res.peak_table_points),
        "seconds": {k: float(v) for k, v in res.seconds.items()},
        "work": {k: int(v) for k, v in res.work.items()},
        "zones": [{"name": z.name, "type": int(z.type), "bbox": [int(v) for v in z.bbox],
                   "level": int(z.level), "levels": [int(v) for v in z.levels],
                   "n_points": int(z.n_points), "cycle_cost": float(z.cycle_cost),
                   "levels_pruned": [int(v) for v in z.levels_pruned],
                   "theta_star_points": int(z.theta_star_points), "margin": int(z.margin),
                   "n_uncovered": int(z.n_uncovered),
                   "seconds": {k: float(v) for k, v in z.seconds.items()}}
                  for z in res.zone_plans],
    }  # fmt: skip


@contextlib.contextmanager
def _zone_backend(scheduler: str | None) -> Iterator[None]:
    """Where the zones run: joblib's own processes, or a dask.distributed scheduler.

    With ``scalable.scheduler`` set, a ``distributed.Client`` connects to it and joblib's
    Dask backend sends the zone tasks there (joblib's documented way; the tasks and
    their results are the same, so the plan is too).
    """
    if scheduler is None:
        yield
        return
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError("scalable.scheduler: dask.distributed is not installed; "
                          "pip install 'dicpp-uav[cluster]'") from None  # fmt: skip
    try:
        client = Client(scheduler, timeout=10)
    except (OSError, ValueError, TimeoutError) as e:
        raise ConfigError(f"scalable.scheduler: cannot connect to {scheduler!r}: {e}") from None
    logger.info("zones on the dask scheduler %s (%d workers)", scheduler,
                len(client.scheduler_info()["workers"]))  # fmt: skip
    try:
        with joblib.parallel_config(backend="dask"):
            yield
    finally:
        client.close()


def _scalable(job: JobSpec, stages: StageCache) -> Planned:
    """The scalable regime's one tour (`dicpp.planning.scalable`) as the job's one cell.

    Its row names the division ``scalable`` and the level of every zone (``zone_levels``,
    in the zones' order); ``single_level`` and ``two_level`` are the levels of the first
    zone and of the first type-2 zone after it (`dicpp.campaign.rows.axis_roles`).
    """
    cfg, h = job.cfg, job.cfg.heights
    levels = sorted({int(v) for v in (h.single, h.two) if v is not None}) or None
    if auto_division(cfg):
        logger.info("the scalable regime divides the map itself: env.division=auto is not "
                    "searched for")  # fmt: skip
    with _zone_backend(cfg.scalable.scheduler):
        res = plan_scalable(job.env, job.alpha, options=job.options,
                            zone_cells=cfg.scalable.zone_cells, n_jobs=cfg.scalable.n_jobs,
                            levels=levels)  # fmt: skip
    stages.cold.update(s.value for s in Stage)  # computed now: no stage of it is cached
    zl = tuple(int(z.level) for z in res.zone_plans)
    roles = axis_roles([z.type for z in res.zone_plans]) if len(zl) > 1 else (0, 0)
    cell = Cell(zl[roles[0]], zl[roles[1]], res.tour, (), True, zone_levels=zl,
                division="scalable")  # fmt: skip
    seconds = {s.value: float(res.seconds.get(s.value, 0.0)) for s in Stage}
    record = scalable_record(res, job.regime)
    return Planned(job.env, [cell], seconds, lambda out: write_text_atomic(
        out / ZONES_FILE, json.dumps(record, indent=2) + "\n"))


def plan_job(job: JobSpec, stages: StageCache) -> Planned:
    logger.info(
        "planning %s at %g deg, %s, cache %s", job.env.name, job.alpha, job.method, stages.path
    )
    if job.regime is not None:
        logger.info("regime %s (%s)", job.regime.regime, job.regime.reason)
    if job.scalable:
        return _scalable(job, stages)
    # `dicpp -v`: what identifies the job's results (its folder, its configuration hash)
    logger.debug("job %s: configuration hash %s, folder %s", job.name, job.chash, job.out_dir)
    if job.method is Method.lawnmower:
        return _lawnmower(job, stages)
    if job.method is Method.survey_hybrid:
        return _survey_hybrid(job, stages)
    if job.method.merges and auto_division(job.cfg):
        return _auto(job, stages)
    return _merges(job, stages) if job.method.merges else _whole_map(job, stages)


def validate_cells(job: JobSpec, planned: Planned) -> list[str | None]:
    """Why each cell's tour fails `validate` against the occupancy grid (None: it passes)."""
    # every cell must be seen, but by a sweep (its rows recount what it sees): path checks only
    ground = np.full(planned.env.shape, job.method is not Method.lawnmower, dtype=bool)
    errors: list[str | None] = []
    for cell in planned.cells:
        error = None
        if cell.tour is not None:
            try:
                validate(planned.env, cell.tour, ground, alpha_deg=job.alpha)
            except (ValueError, DicppError) as e:
                error = str(e)
        errors.append(error)
    n_err = sum(e is not None for e in errors)
    if n_err:
        logger.info("%d tours failed validation and were not stored", n_err)
    return errors
