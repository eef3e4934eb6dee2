"""One campaign job end to end: plan, validate, write rows, waypoints and the MCAP log.

A job is one (environment, field of view, method) configuration over its height
pairs, or the one pair ``heights.single`` / ``heights.two`` select (`dicpp.campaign.config`).
`run_job` plans it through the stage cache (`dicpp.campaign.cache`), checks every tour with
`dicpp.planning.tour.validate` against the occupancy grid (a tour that fails is an ``error``
row, never a stored tour), and writes into the job's folder, each file atomically:

* ``rows.parquet``: one row per (single level, two-heights pair), the schema of
  `dicpp.io.results` (status ``ok`` / ``infeasible`` / ``error`` with a message;
  built by `dicpp.campaign.rows`);
* ``waypoints.parquet``: the polyline of every stored tour;
* ``config.yaml``: the configuration the job ran with (`dicpp.campaign.folder.stored_config`
  reads it back);
* ``log.mcap``: the levels, the tours, the progress and solver messages, the
  timings and the configuration, for Foxglove (`dicpp.io.mcap_log`);
* ``done.json`` last: the configuration hash and code version the results are for.

`run_job` holds the folder's lock (``.job.lock``, `filelock`) from the up-to-date check
to ``done.json``: two campaigns on one results folder compute each job once, and
temporary files a killed writer left (`dicpp._atomic.remove_temps`) go first.

Resume: a job whose ``done.json`` names the same configuration hash, map content,
code (version and source hash) and Gurobi availability is not run again unless
``force``; its outcome is read back from ``rows.parquet`` with status ``skipped``.
The ``export`` formats are no part of the hash: a skipped job asked for them writes
its stored best tour in them (`dicpp.campaign.export.export_stored`), without
planning anything.
The git revision is recorded (rows and ``done.json``) but not compared: a commit
that touches only documentation changes it, while the source hash already covers
every module that can change a result.

Reported seconds are those of the computation that produced each stage, also when
it came from the cache; the ``cold_stages`` column names the stages this run
computed.

Repeated timings (``repeats`` > 1, issue 25; `dicpp.campaign.repeats`): the grid is
planned that many times cold, the rows checked equal, and the rows' ``sec_*`` and
``done.json``'s ``stage_seconds`` are the medians; ``done.json`` keeps every repeat's
seconds in ``stage_seconds_repeats``.

Progress: `run_job` never prints. It logs on this module's logger and the planners
on theirs (one line per zone plan computed and per merged grid); the logging
configuration decides what a console or file shows (``run.py``: Hydra's job
logging), and the job's ``log.mcap`` keeps all of it (`dicpp.campaign.joblog`).

Examples
--------
>>> import tempfile, pathlib
>>> import numpy as np
>>> from dicpp.world import Division, Environment, Zone, save
>>> from dicpp.campaign.config import EnvConfig, FovConfig, JobConfig, MergeConfig
>>> from dicpp.planning.options import Method
>>> occ = np.zeros((3, 4, 8), bool); occ[2, 1:3, 5:7] = True     # a roof in the east
>>> west = np.zeros((4, 8), bool); west[:, :4] = True
>>> div = Division((Zone("west", 1, west), Zone("east", 2, ~west)))
>>> tmp = pathlib.Path(tempfile.mkdtemp())
>>> save(Environment(occ, [0, 2, 4], cell_m=2.0, name="tiny", division=div), tmp / "tiny")
>>> cfg = JobConfig(env=EnvConfig(name="tiny", path=str(tmp / "tiny")),
...                 fov=FovConfig(alpha_deg=70.0), merge=MergeConfig(Method.merge2))
>>> out = run_job(cfg, tmp / "job", cache_dir=tmp / "cache")
>>> str(out.status), len(out.rows), sorted(out.rows["status"].unique())
('done', 4, ['ok'])
>>> str(run_job(cfg, tmp / "job", cache_dir=tmp / "cache").status)
'skipped'
"""

from __future__ import annotations

import datetime as _dt
import logging
import os
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from filelock import FileLock

from dicpp._atomic import remove_temps
from dicpp._validators import check_level
from dicpp.campaign.cache import StageCache, env_hash, gurobi_used
from dicpp.campaign.config import JobConfig, config_dict, config_hash
from dicpp.campaign.export import export_stored, export_tours
from dicpp.campaign.folder import JobFolder, job_geo, load_map, planned_map
from dicpp.campaign.joblog import recording, silenced
from dicpp.campaign.planned import JobSpec, Planned, auto_division
from dicpp.campaign.provenance import code_version
from dicpp.campaign.repeats import plan_once, plan_repeated
from dicpp.campaign.rows import RowMaker, cell_label, grid_table
from dicpp.errors import ConfigError, PlanInputError
from dicpp.io.mcap_log import McapLog
from dicpp.io.missions import NO_GEO_HINT
from dicpp.io.results import (
    JobStatus,
    RowStatus,
    tour_waypoints_frame,
    write_rows,
    write_waypoints,
)
from dicpp.planning.options import Method, Regime, Stage
from dicpp.planning.regime import choose_regime
from dicpp.planning.tour import Tour, validate
from dicpp.world.environment import Environment

__all__ = ["JobOutcome", "check_job", "load_env", "run_job"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class JobOutcome:
    """What one `run_job` call did.

    Attributes
    ----------
    job : str
        The job's name (`dicpp.campaign.config.job_name`).
    status : JobStatus
        ``done`` (computed now) or ``skipped`` (up to date on disk).
    out_dir : Path
    rows : pandas.DataFrame
        The job's result rows (schema of `dicpp.io.results`).
    tours : dict of str to Tour
        The stored tours by row key (empty when skipped: they are in the files).
    table : str
        The thesis grid (`dicpp.campaign.rows.grid_table`).
    paths : dict of str to Path
        "rows", "waypoints", "mcap", "done".
    seconds : float
        Wall seconds of this call.
    cold_stages : tuple of str
        Stages computed in this call (empty when skipped).
    stage_seconds : dict of str to float
        Seconds per stage of the configuration (each computation once), as recorded
        when it was computed; with ``repeats`` > 1 the median over the repeats.
    stage_work : dict of str to dict of str to int
        Work counts per stage, parallel to ``stage_seconds`` (each computation once;
        `dicpp.planning.options.WORK`): the same on every machine and for cached
        stages. Empty for the steps that do not count (survey sweep, scalable regime).
    K : int
        TwoHeights' fixed level of the job (for the pair labels).
    stage_seconds_repeats : dict of str to list of float
        With ``repeats`` > 1: every repeat's seconds per stage (else empty).
    """

    job: str
    status: JobStatus
    out_dir: Path
    rows: pd.DataFrame
    tours: dict[str, Tour]
    table: str
    paths: dict[str, Path]
    seconds: float
    cold_stages: tuple[str, ...] = ()
    stage_seconds: dict[str, float] = field(default_factory=dict)
    K: int = 1
    stage_work: dict[str, dict[str, int]] = field(default_factory=dict)
    stage_seconds_repeats: dict[str, list[float]] = field(default_factory=dict)

    @property
    def best(self) -> tuple[str, float] | None:
        """(row_key, cost) of the cheapest ok row, None if there is none."""
        ok = self.rows[self.rows["status"] == RowStatus.ok]
        if ok.empty:
            return None
        n = int(np.argmin(ok["cost"].to_numpy()))
        return str(ok["row_key"].iloc[n]), float(ok["cost"].iloc[n])

    def counts(self) -> dict[str, int]:
        """Number of rows per status."""
        return {s.value: int((self.rows["status"] == s).sum()) for s in RowStatus}

    def summary(self) -> str:
        """One line: job, best cost and where, row counts, seconds, what was computed."""
        best = self.best
        if best is None:
            where = "no feasible pair"
        else:
            row = self.rows[self.rows["row_key"] == best[0]].iloc[0]
            cell = cell_label(int(row["single_level"]), int(row["two_level"]), self.K,
                              sweep=str(row["method"]) == Method.lawnmower,
                              hybrid=str(row["method"]) == Method.survey_hybrid)  # fmt: skip
            if int(row["n_zones"]) > 2:  # a division searched for: its zones' levels
                cell = f"levels {row['zone_levels']} of {row['division']}"
            where = f"best {best[1]:.2f} at {cell}"
        c = self.counts()
        state = "skipped (up to date)" if self.status == JobStatus.skipped else (
            f"cold: {','.join(self.cold_stages) or 'none'}"
        )
        return (
            f"{self.job}: {where}; {c['ok']} ok, {c['infeasible']} infeasible, "
            + (f"{c['pruned']} pruned, " if c["pruned"] else "")
            + f"{c['error']} errors; {self.seconds:.1f} s, {state}"
        )


# -- environment, kernels -------------------------------------------------------------------


@lru_cache(maxsize=1)
def warm_up_kernels() -> float:
    """Load every compiled kernel once in this process; returns the seconds it took.

    numba loads (or compiles) a kernel on its first call, which would otherwise be
    charged to the first stage that uses it (0.2-0.3 s, more than all the coverage
    sets at 60 deg). A job calls this before it starts its clocks. The toy plan it
    makes is not logged: it is no part of any job.
    """
    from dicpp.campaign.compile import toy_map
    from dicpp.planning.zones import single_height

    t0 = time.perf_counter()
    env = toy_map()
    west = next(z for z in env.division if z.name == "w").mask
    with silenced("dicpp.planning.zones"):
        plan = single_height(env, "w", 1, 60.0)
    if plan.feasible:
        validate(env, plan.tour, west & env.free_ground, alpha_deg=60.0)
    return time.perf_counter() - t0


def load_env(cfg: JobConfig) -> Environment:
    """The environment of ``cfg.env``, ``cfg`` checked first (`dicpp.campaign.folder.load_map`).

    The environment is named ``cfg.env.name`` (the results' ``env`` column). A job
    does not call this: `check_job` checks its configuration once and loads the map.

    Raises
    ------
    ConfigError
        From ``cfg.check()``: an unknown built-in name or a missing map folder.
    """
    return load_map(cfg.check())


# -- resume -----------------------------------------------------------------------------


#: Recorded in ``done.json`` for provenance but not compared on resume (module docstring).
_NOT_COMPARED = ("git_rev",)


def _done_record(cfg: JobConfig, chash: str, ehash: str) -> dict:
    return {
        "config_hash": chash,
        "env_hash": ehash,
        "gurobi": gurobi_used(cfg.tsp.method, cfg.agp.method),
        **code_version(),
    }


# -- the job's steps ------------------------------------------------------------------------


def _check_selection(cfg: JobConfig, env: Environment, plan_env: Environment) -> None:
    """The levels and the pruning the job asks for exist for its method and map."""
    h, auto = cfg.heights, auto_division(cfg)
    lawn = cfg.merge.method in (Method.lawnmower, Method.survey_hybrid)
    # the levels of the map the method flies (a survey grid's has a clear level added)
    n_levels = plan_env.n_levels
    for name in ("single", "two", "K"):
        v = getattr(h, name)
        if v is not None:
            check_level(v, n_levels, f"heights.{name} (map {env.name!r})", ConfigError)
    if h.prune and (lawn or auto):
        what = f"merge={cfg.merge.method} (a survey grid has no bound to prune by)" if lawn else (
            "a division searched for (its search prunes its own grids)")
        raise ConfigError(f"heights.prune: not with {what}")
    if auto and (h.single, h.two) != (None, None):
        raise ConfigError(f"heights: map {env.name!r} has its division searched for, which "
                          "plans every height combination; leave heights.single and "
                          "heights.two unset")


def check_job(cfg: JobConfig, out_dir: str | os.PathLike) -> JobSpec:
    """The checked job of ``cfg`` (a `JobSpec`), or a `ConfigError` before anything is computed.

    The one place a job is checked: ``cfg.check()`` runs once, the map is loaded once,
    the map the method flies and the job's geodetic origin are made once; `run_job` and
    every step after it read the value this returns.

    Raises
    ------
    ConfigError
        The configuration, its levels or pruning for the map, a merge on a map without
        two zones, an export for a map without geodetic origin.
    DicppError
        A map that cannot be loaded.
    """
    cfg.check()
    env = load_map(cfg)
    geo = job_geo(cfg.env.geo, env)
    if cfg.export and geo is None:  # a mission export needs an origin: refuse before planning
        raise ConfigError(f"export: map {env.name!r} has no geodetic origin: {NO_GEO_HINT}")
    method = cfg.merge.method
    plan_env = planned_map(env, method)
    _check_selection(cfg, env, plan_env)
    levels = sorted({int(v) for v in (cfg.heights.single, cfg.heights.two) if v is not None})
    try:
        regime = choose_regime(plan_env, float(cfg.fov.alpha_deg), cfg.regime, method=method,
                               levels=levels or None)  # fmt: skip
    except PlanInputError as e:
        raise ConfigError(str(e)) from None
    scalable = regime.regime is Regime.scalable
    if scalable and cfg.heights.prune:
        raise ConfigError("heights.prune: the scalable regime prunes each zone's levels "
                          "by its own bounds; leave heights.prune unset")  # fmt: skip
    if (method.merges and not scalable and not auto_division(cfg)
            and (env.division is None or len(env.division) != 2)):
        n = 0 if env.division is None else len(env.division)
        raise ConfigError(
            f"merge.method: {method} needs a map divided into two zones, {env.name!r} has "
            f"{n}; use merge=whole_map or env.division=auto"
        )
    chash = config_hash(cfg)
    return JobSpec(
        cfg=cfg, env=env, plan_env=plan_env, geo=geo, method=method,
        options=cfg.plan_options(), folder=JobFolder(out_dir), chash=chash,
        record=_done_record(cfg, chash, env_hash(env)),
        title=f"{env.name}, alpha {float(cfg.fov.alpha_deg):g} deg, {method}"
        + (", scalable regime" if scalable else "")
        + f" (cost in cells of {env.cell_m:g} m; * = minimum)",
        regime=regime,
    )  # fmt: skip


def _skipped(job: JobSpec, done: dict, t_wall: float) -> JobOutcome:
    rows = job.folder.rows()
    K = job.options.K
    if job.cfg.export:  # not hashed: the stored best tour in the formats asked for now
        export_stored(job.folder, job.cfg.export, rows, job.plan_env.replace(geo=job.geo),
                      job.cfg.flight_options())  # fmt: skip
    return JobOutcome(
        job=job.name, status=JobStatus.skipped, out_dir=job.out_dir, rows=rows, tours={},
        table=grid_table(rows, job.title, K), paths=job.paths,
        seconds=time.perf_counter() - t_wall, stage_seconds=done.get("stage_seconds", {}), K=K,
        stage_work=done.get("stage_work", {}),
    )  # fmt: skip


def _note_replaced(job: JobSpec) -> None:
    old = job.folder.read_done()
    if old is not None and old.get("config_hash") not in (None, job.chash):
        # job names are unique per configuration, so this is another map of the same
        # name or a hand-edited folder: every file below is replaced, none is merged
        logger.info(
            "replacing the results of configuration %s in %s", old["config_hash"], job.out_dir
        )


def _write(job: JobSpec, planned: Planned, maker: RowMaker, rows, lines, table: str) -> None:
    """Rows, waypoints and ``config.yaml``, then the MCAP log; the old ``done.json`` goes first."""
    # Planning is over, so a failure from here on is in the writing; dropping the old
    # done.json first makes a half-replaced folder count as not done (resume reruns it).
    env, paths = planned.env.replace(geo=job.geo), job.paths
    job.folder.drop_done()
    write_rows(rows, paths["rows"])
    if planned.write_files is not None:  # the division search's table and map, if any
        planned.write_files(job.out_dir)
    write_waypoints(
        [tour_waypoints_frame(env, t, k) for k, t in maker.tours.items()], paths["waypoints"]
    )
    # cfg.export: the best tour as mission files, from memory (checked in check_job)
    export_tours(job.out_dir, job.cfg.export, rows, maker.tours, env, job.cfg.flight_options())
    # config.yaml beside the rows: with them it is the job's record, which the report
    # reads without the MCAP log (dicpp.campaign.publish copies it to results/raw/)
    config_text = yaml.safe_dump(config_dict(job.cfg), sort_keys=False)
    job.folder.write_config(config_text)
    with McapLog(paths["mcap"]) as log:
        log.add_environment(env)
        for k, t in maker.tours.items():
            log.add_tour(env, t, k)
        for level, line in lines:
            log.log(level, line)
        for r in maker.rows:
            if r["status"] != RowStatus.ok:
                level = "WARNING" if r["status"] == RowStatus.infeasible else "ERROR"
                log.log(level, f"{r['row_key']}: {r['message']}")
        log.log("INFO", table)
        log.timings(planned.stage_seconds, key=job.name)
        for r in maker.rows:
            log.timings({f"sec_{s}": r[f"sec_{s}"] for s in (*Stage, "total")}, key=r["row_key"])
        log.attach_config(config_text)


def _mark_done(job: JobSpec, outcome: JobOutcome) -> None:
    """``done.json``, last: the record the next run compares (resume) and the counts."""
    done = {
        **job.record,
        "status": JobStatus.done.value,
        "job": job.name,
        "campaign": job.cfg.campaign.name,
        "counts": outcome.counts(),
        "cold_stages": list(outcome.cold_stages),
        "stage_seconds": outcome.stage_seconds,
        "stage_work": outcome.stage_work,
        **({"stage_seconds_repeats": outcome.stage_seconds_repeats}
           if outcome.stage_seconds_repeats else {}),
        "wall_seconds": outcome.seconds,
        "finished": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
    }
    job.folder.write_done(done)


# -- the job ------------------------------------------------------------------------------


def run_job(
    cfg: JobConfig | JobSpec,
    out_dir: str | os.PathLike | None = None,
    *,
    cache_dir: str | os.PathLike | None = None,
    force: bool | None = None,
) -> JobOutcome:
    """Run one job (module docstring) and write its files into ``out_dir``.

    Parameters
    ----------
    cfg : JobConfig or JobSpec
        The job's configuration, checked here (`check_job`), or a job `check_job`
        already made (then ``out_dir`` is its folder and may be left out).
    out_dir : path-like
        The job's folder (Hydra's job output directory under `run.py`).
    cache_dir : path-like, optional
        Stage cache folder; default ``cfg.cache_dir``, else `dicpp.campaign.cache.cache_dir`.
    force : bool, optional
        Recompute even when the results are up to date; default ``cfg.force``.

    Returns
    -------
    JobOutcome

    Raises
    ------
    DicppError
        On a configuration that cannot run (`ConfigError`), a bad map, or a planner
        input error; nothing is written then.
    """
    t_wall = time.perf_counter()
    if isinstance(cfg, JobSpec):
        if out_dir is not None and Path(out_dir).absolute() != cfg.out_dir.absolute():
            raise ConfigError(f"out_dir: the job was checked for {cfg.out_dir}, not {out_dir}")
        job = cfg
    else:
        if out_dir is None:
            raise ConfigError("out_dir: a job configuration needs the folder to write into")
        job = check_job(cfg, out_dir)
    job.out_dir.mkdir(parents=True, exist_ok=True)
    with FileLock(job.folder.lock):  # hidden: the result loaders skip it
        return _run_locked(job, t_wall, cache_dir, force)


def _run_locked(job: JobSpec, t_wall: float, cache_dir, force) -> JobOutcome:
    """`run_job` once the job folder's lock is held."""
    cfg = job.cfg
    force = cfg.force if force is None else bool(force)
    done = None if force else job.folder.up_to_date(job.record, _NOT_COMPARED)
    if done is not None:
        return _skipped(job, done, t_wall)
    remove_temps(job.out_dir)  # no live writer: the lock is held
    warm_up_kernels()
    repeats: dict[str, list[float]] = {}
    with recording() as records:
        _note_replaced(job)
        if cfg.repeats > 1:
            planned, maker, rows, cold_set, repeats = plan_repeated(job)
        else:
            stages = StageCache(cache_dir if cache_dir is not None else cfg.cache_dir)
            planned, maker, rows = plan_once(job, stages)
            cold_set = stages.cold
    table = grid_table(rows, job.title, job.options.K)
    _write(job, planned, maker, rows, records.lines, table)
    merged = job.method.merges
    cold = tuple(s.value for s in Stage if s.value in cold_set or (s is Stage.merge and merged))
    outcome = JobOutcome(
        job=job.name, status=JobStatus.done, out_dir=job.out_dir, rows=rows,
        tours=dict(maker.tours), table=table, paths=job.paths,
        seconds=time.perf_counter() - t_wall, cold_stages=cold,
        stage_seconds=planned.stage_seconds, K=job.options.K, stage_work=planned.stage_work,
        stage_seconds_repeats=repeats,
    )  # fmt: skip
    _mark_done(job, outcome)
    return outcome
