"""Mission files of a job's tours: the best one after a run, any stored one later.

`export_job` reads a job folder's ``rows.parquet`` and ``waypoints.parquet``, picks a
row (the cheapest ``ok`` row by default), rebuilds its tour from the waypoint table
and writes it with `dicpp.io.missions` in each requested format, into the job folder
(or ``out_dir``): ``mission.plan``, ``mission.waypoints``, ``mission.kml``,
``mission.kmz``, ``mission.geojson`` for the best tour, ``mission-<row>.<suffix>`` for a chosen row.

The map and its origin: `dicpp.campaign.job.run_job` hands over the map it planned
and its configuration. Later, the configuration is the one the job's ``log.mcap``
recorded; the map is loaded again from it and must be the one the job planned
(its content hash is compared with ``done.json``'s). The geodetic origin is the
map's ``geo`` with the job's ``env.geo`` overrides (`job_geo`); a map without one
is refused, with one line saying how to add one. The flight-time estimate uses the
job's ``flight`` speeds.

Command line::

    python -m dicpp.campaign.export JOB_DIR [--formats plan,wpl,kml,kmz,geojson]
        [--row LABEL] [--out DIR] [--lat DEG --lon DEG] [--alt-amsl M] [--yaw-deg DEG]

``--row`` takes a row key (``B|85|merge2|4|5|0``) or the cell label the job's grid
prints (``Single h4 x h1,5``, ``whole map h3``). It prints one line per file written,
and one ``warning:`` line when the takeoff column above the depot is blocked (the
files say so too). Bad input is one ``error:`` line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
import yaml

from dicpp.campaign.cache import env_hash
from dicpp.campaign.config import EnvConfig, FlightConfig, GeoConfig, JobConfig
from dicpp.campaign.rows import cell_label
from dicpp.errors import REFUSALS, ConfigError, InputError, refuse
from dicpp.io.mcap_log import read_config
from dicpp.io.missions import FORMATS, NO_GEO_HINT, build_mission, check_formats, write_mission
from dicpp.io.results import (
    DONE_FILE,
    MCAP_FILE,
    ROWS_FILE,
    WAYPOINTS_FILE,
    RowStatus,
    read_rows,
    read_waypoints,
    tour_from_waypoints,
)
from dicpp.planning.lawnmower import survey_environment
from dicpp.planning.options import Method
from dicpp.world.environment import Environment
from dicpp.world.georef import GeoOrigin, override_origin

__all__ = ["ExportResult", "check_export", "export_job", "job_geo", "main"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class ExportResult:
    """What `export_job` wrote: the row, the files by format, the takeoff check."""

    row_key: str = ""
    paths: dict[str, Path] = field(default_factory=dict)
    takeoff_free: bool = True
    warnings: tuple[str, ...] = ()
    flight_s: float = float("nan")


def job_geo(geo: GeoConfig, env: Environment) -> GeoOrigin | None:
    """The map's origin with the job's ``env.geo`` overrides (None: the map has none).

    Raises
    ------
    ConfigError
        An override out of range, or only one of lat and lon for a map without origin.
    """
    try:
        return override_origin(env.geo, **vars(geo))
    except InputError as e:
        raise ConfigError(str(e)) from None


def check_export(cfg: JobConfig, env: Environment) -> None:
    """Refuse, before anything is planned, a job whose export cannot be written.

    Raises
    ------
    ConfigError
        ``export`` is set but the map has no geodetic origin (nor ``env.geo`` one).
    """
    formats = check_formats(cfg.export, "export", ConfigError)
    if formats and job_geo(cfg.env.geo, env) is None:
        raise ConfigError(
            f"export: map {env.name!r} has no geodetic origin: {NO_GEO_HINT}"
        )


def _label(r) -> str:
    """The grid label of a row (a named tuple or a Series)."""
    sweep = str(r.method) == Method.lawnmower
    return cell_label(int(r.single_level), int(r.two_level), sweep=sweep)


def _select(rows: pd.DataFrame, row: str | None, job_dir: Path) -> pd.Series:
    """The cheapest ok row, or the ok row whose key or grid label is ``row``."""
    ok = rows[rows["status"] == RowStatus.ok]
    if ok.empty:
        raise ConfigError(f"{job_dir}: the job has no ok row, so no tour to export")
    if row is None:
        return ok.iloc[int(ok["cost"].to_numpy().argmin())]
    labels = [_label(r) for r in ok.itertuples()]
    for n, (key, label) in enumerate(zip(ok["row_key"], labels, strict=True)):
        if row in (key, label):
            return ok.iloc[n]
    raise ConfigError(
        f"--row: {row!r} is not an ok row of {job_dir}; ok rows are {', '.join(labels[:6])}"
        + (", ..." if len(labels) > 6 else "")
    )


def _stored_config(job_dir: Path) -> JobConfig:
    """The env, fov and flight of the configuration the job's MCAP log recorded."""
    data = yaml.safe_load(read_config(job_dir / MCAP_FILE)) or {}
    env = dict(data.get("env") or {})
    geo = GeoConfig(**(env.pop("geo", None) or {}))
    cfg = JobConfig(env=EnvConfig(name=env.get("name", "B"), path=env.get("path"), geo=geo))
    cfg.flight = FlightConfig(**(data.get("flight") or {}))
    return cfg


def _stored_env(cfg: JobConfig, job_dir: Path) -> Environment:
    """The job's map loaded again, refused when it is not the map the job planned."""
    from dicpp.campaign.job import load_env  # job.py calls export_job: import on use

    env = load_env(cfg)
    try:
        done = json.loads((job_dir / DONE_FILE).read_text())
    except (OSError, ValueError):
        done = {}
    planned = done.get("env_hash") if isinstance(done, dict) else None
    if planned is not None and planned != env_hash(env):
        raise ConfigError(
            f"{job_dir}: the map {env.name!r} has changed since the job ran; run the job "
            "again before exporting it"
        )
    return env


def _file_stem(row: str | None, key: str) -> str:
    if row is None:
        return "mission"
    return "mission-" + (re.sub(r"[^A-Za-z0-9.-]+", "_", key).strip("_") or "row")


def export_job(
    job_dir: str | os.PathLike,
    formats,
    row: str | None = None,
    out_dir: str | os.PathLike | None = None,
    *,
    env: Environment | None = None,
    cfg: JobConfig | None = None,
) -> ExportResult:
    """Write one tour of a job folder as mission files (module docstring).

    Parameters
    ----------
    job_dir : path-like
        A job folder (``rows.parquet``, ``waypoints.parquet``; ``log.mcap`` and
        ``done.json`` unless ``env`` and ``cfg`` are given).
    formats : str or sequence of str
        Names of `dicpp.io.missions.FORMATS` (``"plan,kml"`` or a list); empty: nothing.
    row : str, optional
        Row key or grid label of the tour; default the cheapest ok row.
    out_dir : path-like, optional
        Where the files go (default ``job_dir``).
    env, cfg : optional
        The planned map and the job's configuration (`run_job` passes both).

    Returns
    -------
    ExportResult

    Raises
    ------
    ConfigError
        An unknown format or row, a map without geodetic origin, a changed map.
    DicppError
        A job folder whose files are missing or malformed.
    """
    fmts = check_formats(formats, "export", ConfigError)
    if not fmts:
        return ExportResult()
    job_dir = Path(job_dir)
    cfg = cfg if cfg is not None else _stored_config(job_dir)
    env = env if env is not None else _stored_env(cfg, job_dir)
    geo = job_geo(cfg.env.geo, env)
    if geo is None:
        raise ConfigError(f"{job_dir}: map {env.name!r} has no geodetic origin: {NO_GEO_HINT}")
    chosen = _select(read_rows(job_dir / ROWS_FILE), row, job_dir)
    if str(chosen["method"]) == Method.lawnmower:
        env = survey_environment(env)  # the sweep flies the clear level it adds (no-op if there)
    key = str(chosen["row_key"])
    polyline, kinds = tour_from_waypoints(read_waypoints(job_dir / WAYPOINTS_FILE), key)
    label = _label(chosen)
    meta = {"row_key": key, "job": str(chosen["job"]), "method": str(chosen["method"]),
            "cell": label, "cost_cells": float(chosen["cost"]),
            "tour_length_m": float(chosen["length"]) * env.cell_m}  # fmt: skip
    mission = build_mission(
        env, polyline, kinds, alpha_deg=float(chosen["alpha_deg"]), geo=geo,
        options=cfg.flight_options(), name=f"{chosen['job']} {label}", metadata=meta,
    )  # fmt: skip
    out = Path(out_dir) if out_dir is not None else job_dir
    stem = _file_stem(row, key)
    paths = {}
    for f in fmts:
        paths[f] = out / f"{stem}{FORMATS[f][0]}"
        write_mission(mission, f, paths[f])
    logger.info("exported %s (%s, %.0f s of flight) as %s", key, label,
                mission.flight.seconds, ", ".join(str(p) for p in paths.values()))  # fmt: skip
    return ExportResult(key, paths, mission.takeoff_free, mission.warnings, mission.flight.seconds)


# --------------------------------------------------------------------------- command line
def _parser(prog: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=prog,
        description="Write a stored tour of a job folder as mission files.",
    )
    p.add_argument("job_dir", type=Path, help="a job folder (results/runs/<campaign>/<job>)")
    p.add_argument("--formats", default=",".join(FORMATS),
                   help=f"comma-separated, of {','.join(FORMATS)} (default: all)")  # fmt: skip
    p.add_argument("--row", help="row key or grid label (default: the cheapest ok row)")
    p.add_argument("--out", type=Path, help="output folder (default: the job folder)")
    for name in ("lat", "lon", "alt-amsl", "yaw-deg"):
        p.add_argument(f"--{name}", type=float, help=f"override the map origin's {name}")
    return p


def main(argv: list[str] | None = None, prog: str = "python -m dicpp.campaign.export") -> int:
    """Run the command line (named ``prog`` in its help); return the exit status."""
    args = _parser(prog).parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    try:
        cfg = _stored_config(args.job_dir) if (args.job_dir / MCAP_FILE).exists() else None
        if cfg is None:
            raise ConfigError(f"{args.job_dir}: not a job folder (no {MCAP_FILE})")
        given = {"lat": args.lat, "lon": args.lon, "alt_amsl": args.alt_amsl,
                 "yaw_deg": args.yaw_deg}  # fmt: skip
        for k, v in given.items():
            if v is not None:
                setattr(cfg.env.geo, k, v)
        res = export_job(args.job_dir, args.formats, args.row, args.out, cfg=cfg)
    except REFUSALS as e:
        return refuse(e)
    for f, path in res.paths.items():
        print(f"{f}: {path}")
    print(f"row {res.row_key}: estimated flight {res.flight_s:.0f} s")
    for w in res.warnings:
        print(f"warning: {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
