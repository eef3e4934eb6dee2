"""One campaign job end to end: plan, validate, write rows, waypoints and the MCAP log.

A job is one (environment, field of view, method) configuration over its height
pairs, or the one pair ``heights.single`` / ``heights.two`` select (`dicpp.campaign.config`).
`run_job` plans it through the stage cache (`dicpp.campaign.cache`), checks every tour with
`dicpp.planning.tour.validate` against the occupancy grid (a tour that fails is an ``error``
row, never a stored tour), and writes into the job's folder, each file atomically:

* ``rows.parquet``: one row per (single level, two-heights pair), the schema of
  `dicpp.io.results` (status ``ok`` / ``infeasible`` / ``error`` with a message);
* ``waypoints.parquet``: the polyline of every stored tour;
* ``log.mcap``: the levels, the tours, the progress and solver messages, the
  timings and the configuration, for Foxglove (`dicpp.io.mcap_log`);
* ``done.json`` last: the configuration hash and code version the results are for.

Resume: a job whose ``done.json`` names the same configuration hash, map content,
code (version and source hash) and Gurobi availability is not run again unless
``force``; its outcome is read back from ``rows.parquet`` with status ``skipped``.
The git revision is recorded (rows and ``done.json``) but not compared: a commit
that touches only documentation changes it, while the source hash already covers
every module that can change a result.

Reported seconds are those of the computation that produced each stage, also when
it came from the cache; the ``cold_stages`` column names the stages this run
computed.

Examples
--------
>>> import tempfile, pathlib
>>> import numpy as np
>>> from dicpp.world import Division, Environment, Zone, save
>>> from dicpp.campaign.config import EnvConfig, FovConfig, JobConfig, MergeConfig, MergeMethod
>>> occ = np.zeros((3, 4, 8), bool); occ[2, 1:3, 5:7] = True     # a roof in the east
>>> west = np.zeros((4, 8), bool); west[:, :4] = True
>>> div = Division((Zone("west", 1, west), Zone("east", 2, ~west)))
>>> tmp = pathlib.Path(tempfile.mkdtemp())
>>> save(Environment(occ, [0, 2, 4], cell_m=2.0, name="tiny", division=div), tmp / "tiny")
>>> cfg = JobConfig(env=EnvConfig(name="tiny", path=str(tmp / "tiny")),
...                 fov=FovConfig(alpha_deg=70.0), merge=MergeConfig(MergeMethod.merge2))
>>> out = run_job(cfg, tmp / "job", cache_dir=tmp / "cache")
>>> out.status, len(out.rows), sorted(out.rows["status"].unique())
('done', 4, ['ok'])
>>> run_job(cfg, tmp / "job", cache_dir=tmp / "cache").status
'skipped'
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from dicpp._atomic import write_text_atomic
from dicpp._validators import check_level
from dicpp.campaign.cache import StageCache, env_hash, gurobi_used
from dicpp.campaign.config import ConfigError, JobConfig, config_dict, config_hash
from dicpp.campaign.provenance import code_version, machine
from dicpp.errors import DicppError
from dicpp.io.mcap_log import McapLog
from dicpp.io.results import (
    DONE_FILE,
    MCAP_FILE,
    ROWS_FILE,
    WAYPOINTS_FILE,
    read_rows,
    rows_frame,
    tour_waypoints_frame,
    write_rows,
    write_waypoints,
)
from dicpp.planning.configuration import plan_configuration
from dicpp.planning.tour import Tour, validate
from dicpp.world import load, load_builtin
from dicpp.world.environment import Environment

__all__ = ["STAGES", "JobOutcome", "grid_table", "load_env", "machine", "code_version", "run_job"]

#: Stage names, in pipeline order (row columns ``sec_<stage>``).
STAGES = ("sensing", "art_gallery", "theta_star", "tsp", "merge")


@dataclass(frozen=True, eq=False)
class JobOutcome:
    """What one `run_job` call did.

    Attributes
    ----------
    job : str
        The job's name (`dicpp.campaign.config.job_name`).
    status : str
        "done" (computed now) or "skipped" (up to date on disk).
    out_dir : Path
    rows : pandas.DataFrame
        The job's result rows (schema of `dicpp.io.results`).
    tours : dict of str to Tour
        The stored tours by row key (empty when skipped: they are in the files).
    table : str
        The thesis grid (`grid_table`).
    paths : dict of str to Path
        "rows", "waypoints", "mcap", "done".
    seconds : float
        Wall seconds of this call.
    cold_stages : tuple of str
        Stages computed in this call (empty when skipped).
    stage_seconds : dict of str to float
        Seconds per stage of the configuration (each computation once), as recorded
        when it was computed.
    """

    job: str
    status: str
    out_dir: Path
    rows: pd.DataFrame
    tours: dict[str, Tour]
    table: str
    paths: dict[str, Path]
    seconds: float
    cold_stages: tuple[str, ...] = ()
    stage_seconds: dict[str, float] = field(default_factory=dict)

    @property
    def best(self) -> tuple[str, float] | None:
        """(row_key, cost) of the cheapest ok row, None if there is none."""
        ok = self.rows[self.rows["status"] == "ok"]
        if ok.empty:
            return None
        n = int(np.argmin(ok["cost"].to_numpy()))
        return str(ok["row_key"].iloc[n]), float(ok["cost"].iloc[n])

    def counts(self) -> dict[str, int]:
        """Number of rows per status."""
        return {s: int((self.rows["status"] == s).sum()) for s in ("ok", "infeasible", "error")}

    def summary(self) -> str:
        """One line: job, best cost and where, row counts, seconds, what was computed."""
        best = self.best
        if best is None:
            where = "no feasible pair"
        else:
            row = self.rows[self.rows["row_key"] == best[0]].iloc[0]
            where = f"best {best[1]:.2f} at {_cell_label(row)}"
        c = self.counts()
        state = "skipped (up to date)" if self.status == "skipped" else (
            f"cold: {','.join(self.cold_stages) or 'none'}"
        )
        return (
            f"{self.job}: {where}; {c['ok']} ok, {c['infeasible']} infeasible, "
            f"{c['error']} errors; {self.seconds:.1f} s, {state}"
        )


# -- environment, code, machine ---------------------------------------------------------


@lru_cache(maxsize=1)
def warm_up_kernels() -> float:
    """Load every compiled kernel once in this process; returns the seconds it took.

    numba loads (or compiles) a kernel on its first call, which would otherwise be
    charged to the first stage that uses it (0.2-0.3 s, more than all the coverage
    sets at 60 deg). A job calls this before it starts its clocks.
    """
    from dicpp.planning.zones import single_height
    from dicpp.world.environment import Division, Zone

    t0 = time.perf_counter()
    occ = np.zeros((3, 4, 5), bool)
    occ[:2, 1, 2] = True
    west = np.zeros((4, 5), bool)
    west[:, :2] = True
    div = Division((Zone("w", 1, west), Zone("e", 1, ~west)))
    env = Environment(occ, [0, 2, 4], cell_m=2.0, division=div)
    plan = single_height(env, "w", 1, 60.0)
    if plan.feasible:
        validate(env, plan.tour, west & env.free_ground, alpha_deg=60.0)
    return time.perf_counter() - t0


def load_env(cfg: JobConfig) -> Environment:
    """The environment of ``cfg.env``: a built-in map, or the map folder ``cfg.env.path``.

    The environment is named ``cfg.env.name`` (the results' ``env`` column).

    Raises
    ------
    ConfigError
        From ``cfg.check()``: an unknown built-in name or a missing map folder.
    """
    cfg.check()
    env = load_builtin(cfg.env.name) if cfg.env.path is None else load(cfg.env.path)
    if env.name != cfg.env.name:
        env = env.replace(name=cfg.env.name)
    return env


# -- rows ---------------------------------------------------------------------------------


def _cell_label(row) -> str:
    two = int(row["two_level"])
    pair = "h1" if two == 1 else f"h1,{two}"
    if int(row["single_level"]) < 0:
        return f"whole map {pair}"
    return f"Single h{int(row['single_level'])} x {pair}"


def _stage_dict(seconds: dict) -> dict[str, float]:
    return {s: float(seconds.get(s, 0.0)) for s in STAGES}


class _RowMaker:
    def __init__(self, cfg: JobConfig, env: Environment, cold: set, chash: str) -> None:
        self.cfg, self.env, self.cold = cfg, env, cold
        self.ground = np.ones(env.shape, dtype=bool)
        cores, cpu = machine()
        ver = code_version()
        self.common = {
            "campaign": cfg.campaign.name,
            "job": cfg.job_name,
            "env": env.name,
            "alpha_deg": float(cfg.fov.alpha_deg),
            "method": cfg.merge.method.value,
            "seed": int(cfg.seed),
            "config_hash": chash,
            "dicpp_version": ver["dicpp_version"],
            "git_rev": ver["git_rev"],
            "machine_cores": cores,
            "machine_cpu": cpu,
        }
        self.tours: dict[str, Tour] = {}
        self.rows: list[dict] = []

    def key(self, single: int, two: int) -> str:
        return (
            f"{self.env.name}|{float(self.cfg.fov.alpha_deg):g}|{self.cfg.merge.method.value}|"
            f"{single}|{two}|{int(self.cfg.seed)}"
        )

    def add(self, single: int, two: int, tour: Tour | None, plans, *, merged: bool) -> None:
        """One row; ``plans`` are the zone plans (zone1, zone2) or (whole-map plan,)."""
        key = self.key(single, two)
        stages = [s for s in STAGES if s in self.cold or (merged and s == "merge")]
        n_zone = [p.tour.n_points if p.feasible else -1 for p in plans] if merged else [-1, -1]
        row = {
            "row_key": key,
            **self.common,
            "single_level": int(single),
            "two_level": int(two),
            "n_points_zone1": int(n_zone[0]),
            "n_points_zone2": int(n_zone[1]),
            "cold_stages": ",".join(stages),
        }
        nan = float("nan")
        if tour is None:
            reasons = [f"{p.zone} levels {p.levels}: {p.reason}" for p in plans if not p.feasible]
            seconds: dict[str, float] = {}
            for p in plans:
                for s, v in p.seconds.items():
                    seconds[s] = seconds.get(s, 0.0) + float(v)
            row.update(
                cost=nan, cost_m=nan, length=nan, feasible=False, n_points=-1,
                tsp_solver="", tsp_gap=nan, tsp_optimal=False, status="infeasible",
                message="; ".join(reasons) or "no tour",
            )
        else:
            seconds = dict(tour.seconds)
            row.update(
                n_points=tour.n_points, feasible=True, tsp_solver=tour.tsp_solver,
                tsp_gap=float(tour.tsp_gap), tsp_optimal=bool(tour.tsp_optimal),
            )
            try:
                validate(self.env, tour, self.ground, alpha_deg=float(self.cfg.fov.alpha_deg))
            except (ValueError, DicppError) as e:
                row.update(cost=nan, cost_m=nan, length=nan, status="error",
                           message=f"validation failed: {e}")
            else:
                row.update(
                    cost=float(tour.cost), cost_m=float(tour.cost) * float(self.env.cell_m),
                    length=float(tour.length), status="ok", message="",
                )
                self.tours[key] = tour
        st = _stage_dict(seconds)
        row.update({f"sec_{s}": v for s, v in st.items()})
        row["sec_total"] = float(sum(st.values()))
        self.rows.append(row)


# -- the table ---------------------------------------------------------------------------


def grid_table(rows: pd.DataFrame, title: str = "") -> str:
    """The thesis grid of one job's rows: SingleHeight rows x TwoHeights columns.

    Costs in cell units; "—" infeasible, "ERR" failed validation, ``*`` the minimum.
    The whole-map baseline is one row.

    Examples
    --------
    >>> df = pd.DataFrame({"single_level": [1, 1, 2, 2], "two_level": [1, 2, 1, 2],
    ...                    "cost": [9.0, 7.5, float("nan"), 8.0],
    ...                    "status": ["ok", "ok", "infeasible", "ok"]})
    >>> print(grid_table(df))
                   h1    h1,2
    Single h1    9.00    7.50*
    Single h2       —    8.00
    """
    singles = sorted(int(v) for v in rows["single_level"].unique())
    twos = sorted(int(v) for v in rows["two_level"].unique())
    ok = rows[rows["status"] == "ok"]
    best = float(ok["cost"].min()) if not ok.empty else math.nan
    cells: dict[tuple[int, int], str] = {}
    for _, r in rows.iterrows():
        s, t = int(r["single_level"]), int(r["two_level"])
        if r["status"] == "ok":
            c = float(r["cost"])
            cells[s, t] = f"{c:.2f}" + ("*" if c == best else " ")
        else:
            cells[s, t] = ("—" if r["status"] == "infeasible" else "ERR") + " "
    head = ["h1" if t == 1 else f"h1,{t}" for t in twos]
    labels = ["whole map" if s < 0 else f"Single h{s}" for s in singles]
    w0 = max(len(x) for x in labels) + 1
    w = max(8, *(len(c) for c in cells.values()), *(len(h) + 1 for h in head))
    out = [title] if title else []
    out.append(" " * w0 + "".join(h.rjust(w - 1) + " " for h in head).rstrip())
    for s, lab in zip(singles, labels, strict=True):
        line = lab.ljust(w0) + "".join(cells.get((s, t), "  ").rjust(w) for t in twos)
        out.append(line.rstrip())
    return "\n".join(out)


# -- resume -----------------------------------------------------------------------------


#: Recorded in ``done.json`` for provenance but not compared on resume (module docstring).
_NOT_COMPARED = ("git_rev",)


def _done_record(cfg: JobConfig, chash: str, ehash: str) -> dict:
    return {
        "config_hash": chash,
        "env_hash": ehash,
        "gurobi": gurobi_used(cfg.tsp.method.value),
        **code_version(),
    }


def _read_done(out_dir: Path) -> dict | None:
    try:
        data = json.loads((out_dir / DONE_FILE).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _up_to_date(out_dir: Path, record: dict) -> dict | None:
    """The parsed ``done.json`` when the job's results match ``record``, else None."""
    data = _read_done(out_dir)
    if data is None or not (out_dir / ROWS_FILE).is_file() or data.get("status") != "done":
        return None
    same = all(data.get(k) == v for k, v in record.items() if k not in _NOT_COMPARED)
    return data if same else None


# -- the job ------------------------------------------------------------------------------


def _levels_check(cfg: JobConfig, env: Environment) -> None:
    for name in ("single", "two", "K"):
        v = getattr(cfg.heights, name)
        if v is not None:
            check_level(v, env.n_levels, f"heights.{name} (map {env.name!r})", ConfigError)


def run_job(
    cfg: JobConfig,
    out_dir: str | os.PathLike,
    *,
    cache_dir: str | os.PathLike | None = None,
    force: bool | None = None,
    progress: Callable[[str], None] | None = None,
) -> JobOutcome:
    """Run one job (module docstring) and write its files into ``out_dir``.

    Parameters
    ----------
    cfg : JobConfig
    out_dir : path-like
        The job's folder (Hydra's job output directory under `run.py`).
    cache_dir : path-like, optional
        Stage cache folder; default ``cfg.cache_dir``, else `dicpp.campaign.cache.cache_dir`.
    force : bool, optional
        Recompute even when the results are up to date; default ``cfg.force``.
    progress : callable(str), optional
        Receives progress lines (the library never prints).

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
    cfg.check()
    out_dir = Path(out_dir)
    force = cfg.force if force is None else bool(force)
    job = cfg.job_name
    lines: list[str] = []

    def say(line: str) -> None:
        lines.append(line)
        if progress is not None:
            progress(f"[{job}] {line}")

    env = load_env(cfg)
    _levels_check(cfg, env)
    method = cfg.merge.method.value
    if method != "whole_map":
        if env.division is None or len(env.division) != 2:
            n = 0 if env.division is None else len(env.division)
            raise ConfigError(
                f"merge.method: {method} needs a map divided into two zones, {env.name!r} has "
                f"{n}; use merge=whole_map"
            )
    chash, ehash = config_hash(cfg), env_hash(env)
    record = _done_record(cfg, chash, ehash)
    paths = {
        "rows": out_dir / ROWS_FILE,
        "waypoints": out_dir / WAYPOINTS_FILE,
        "mcap": out_dir / MCAP_FILE,
        "done": out_dir / DONE_FILE,
    }
    title = (
        f"{env.name}, alpha {float(cfg.fov.alpha_deg):g} deg, {method} "
        f"(cost in cells of {env.cell_m:g} m; * = minimum)"
    )
    done = None if force else _up_to_date(out_dir, record)
    if done is not None:
        rows = read_rows(paths["rows"])
        return JobOutcome(
            job=job, status="skipped", out_dir=out_dir, rows=rows, tours={},
            table=grid_table(rows, title), paths=paths,
            seconds=time.perf_counter() - t_wall,
            stage_seconds=done.get("stage_seconds", {}),
        )

    old = _read_done(out_dir)
    if old is not None and old.get("config_hash") not in (None, chash):
        # job names are unique per configuration, so this is another map of the same
        # name or a hand-edited folder: every file below is replaced, none is merged
        say(f"replacing the results of configuration {old['config_hash']} in {out_dir}")
    warm_up_kernels()
    stages = StageCache(cache_dir if cache_dir is not None else cfg.cache_dir)
    stages.cold.clear()
    h = cfg.heights
    tsp_kw = dict(
        K=int(h.K), perception=float(cfg.perception), tsp_method=cfg.tsp.method.value,
        tsp_time_limit=cfg.tsp.time_limit, seed=int(cfg.seed),
    )
    all_levels = list(range(1, env.n_levels))
    alpha = float(cfg.fov.alpha_deg)
    say(f"planning {env.name} at {alpha:g} deg, {method}, cache {stages.path}")
    if method == "whole_map":
        levels = None if h.two is None else [int(h.two)]
        base, _ = stages.whole_map(env, alpha, levels=levels, progress=say, **tsp_kw)
        plan_env = env
        maker = _RowMaker(cfg, plan_env, stages.cold, chash)
        for lv, _k in base.pairs:
            p = base.plans[lv]
            maker.add(-1, lv, p.tour if p.feasible else None, (p,), merged=False)
        stage_seconds = {s: float(base.seconds.get(s, 0.0)) for s in STAGES[:-1]}
    else:
        singles = all_levels if h.single is None else [int(h.single)]
        twos = all_levels if h.two is None else [int(h.two)]
        levels = None if (h.single is None or h.two is None) else sorted({*singles, *twos})
        ctx, _ = stages.zone_stage(env, alpha, levels=levels, progress=say, **tsp_kw)
        say(f"zone tours {'computed' if 'tsp' in stages.cold else 'from cache'}; merging")
        plan_env = ctx.env
        res = plan_configuration(
            plan_env, alpha, method, levels=levels, ctx=ctx, **tsp_kw,
            # the zone plan lines were reported when the zone stage was computed
            progress=lambda line: say(line.strip()) if "merged tours" in line else None,
        )
        maker = _RowMaker(cfg, plan_env, stages.cold, chash)
        z1, z2 = res.zones
        for s in singles:
            for t in twos:
                plans = (res.zone_plans[z1][s], res.zone_plans[z2][t])
                maker.add(s, t, res.tours.get((s, t)), plans, merged=True)
        stage_seconds = {s: float(res.seconds.get(s, 0.0)) for s in STAGES}
    cold = tuple(s for s in STAGES if s in stages.cold or (s == "merge" and method != "whole_map"))
    rows = rows_frame(maker.rows)  # checked against the schema before any file changes
    n_err = int((rows["status"] == "error").sum())
    if n_err:
        say(f"{n_err} tours failed validation and were not stored")

    # Files: rows and waypoints, the log, then done.json (present = everything is there).
    # Planning is over, so a failure from here on is in the writing; dropping the old
    # done.json first makes a half-replaced folder count as not done (resume reruns it).
    paths["done"].unlink(missing_ok=True)
    write_rows(rows, paths["rows"])
    write_waypoints(
        [tour_waypoints_frame(plan_env, t, k) for k, t in maker.tours.items()], paths["waypoints"]
    )
    table = grid_table(rows, title)
    with McapLog(paths["mcap"]) as log:
        log.add_environment(plan_env)
        for k, t in maker.tours.items():
            log.add_tour(plan_env, t, k)
        for line in lines:
            log.log("INFO", line)
        for r in maker.rows:
            if r["status"] != "ok":
                log.log("WARNING" if r["status"] == "infeasible" else "ERROR",
                        f"{r['row_key']}: {r['message']}")
        log.log("INFO", table)
        log.timings(stage_seconds, key=job)
        for r in maker.rows:
            log.timings({f"sec_{s}": r[f"sec_{s}"] for s in (*STAGES, "total")}, key=r["row_key"])
        log.attach_config(yaml.safe_dump(config_dict(cfg), sort_keys=False))
    outcome = JobOutcome(
        job=job, status="done", out_dir=out_dir, rows=rows, tours=dict(maker.tours),
        table=table, paths=paths, seconds=time.perf_counter() - t_wall, cold_stages=cold,
        stage_seconds=stage_seconds,
    )
    done = {
        **record,
        "status": "done",
        "job": job,
        "campaign": cfg.campaign.name,
        "counts": outcome.counts(),
        "cold_stages": list(cold),
        "stage_seconds": stage_seconds,
        "wall_seconds": outcome.seconds,
        "finished": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
    }
    write_text_atomic(paths["done"], json.dumps(done, indent=2) + "\n")
    return outcome
