"""The planning step of a campaign job: which planner runs, and the cells it yields.

`plan_job` picks the planner of the job's method and options -- the merges of zone
tours over the stage cache (`dicpp.planning.configuration`), the whole-map baseline,
the search pruned by bounds (``heights.prune``, `dicpp.planning.pruning`) or the survey
grid (`dicpp.planning.lawnmower`) -- and returns the planned map and one
`dicpp.campaign.rows.Cell` per (single level, two-heights pair) with the stage seconds;
`validate_cells` checks every cell's tour against the occupancy grid.
`dicpp.campaign.job` runs these steps between its checks and its writes.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dicpp.campaign.cache import StageCache
from dicpp.campaign.config import JobConfig
from dicpp.campaign.rows import WHOLE_MAP, Cell, pruned_cells
from dicpp.errors import DicppError
from dicpp.planning.configuration import plan_configuration
from dicpp.planning.lawnmower import plan_sweep, survey_environment
from dicpp.planning.options import Method, PlanOptions, Stage
from dicpp.planning.pruning import BOUND_KEY, prune_configuration, prune_whole_map
from dicpp.planning.tour import validate
from dicpp.world.environment import Environment

__all__ = ["JobSpec", "Planned", "plan_job", "validate_cells"]

logger = logging.getLogger("dicpp.campaign.job")  # one logger for a job's lines


@dataclass(frozen=True, eq=False)
class JobSpec:
    """What every step of one job reads: the checked configuration and where it goes."""

    cfg: JobConfig
    env: Environment
    method: Method
    options: PlanOptions
    out_dir: Path
    paths: dict[str, Path]
    chash: str
    record: dict
    title: str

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
    return Planned(job.env, cells, seconds)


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
    return Planned(ctx.env, cells, {s.value: float(res.seconds.get(s.value, 0.0)) for s in Stage})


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
    return Planned(ctx.env, cells, seconds)


def _lawnmower(job: JobSpec, stages: StageCache) -> Planned:
    """The survey sweeps (`dicpp.planning.lawnmower`), on the map with its clear level added."""
    env, two = survey_environment(job.env), job.cfg.heights.two
    levels = range(1, env.n_levels) if two is None else [int(two)]
    plans = [plan_sweep(env, k, job.alpha, perception=job.options.perception) for k in levels]
    stages.cold.update(s for p in plans for s in p.seconds)  # computed now, never cached
    cells = [Cell(WHOLE_MAP, p.level, p.tour, (p.zone_plan(),), False,
                  coverage=p.coverage if p.feasible else None) for p in plans]  # fmt: skip
    seconds = {s.value: sum(p.seconds.get(s.value, 0.0) for p in plans) for s in Stage}
    return Planned(env, cells, seconds)


def plan_job(job: JobSpec, stages: StageCache) -> Planned:
    logger.info(
        "planning %s at %g deg, %s, cache %s", job.env.name, job.alpha, job.method, stages.path
    )
    if job.method is Method.lawnmower:
        return _lawnmower(job, stages)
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
