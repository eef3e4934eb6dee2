"""Mission files of a job's tours: the best one after a run, any stored one later.

A row is picked (the cheapest ``ok`` row by default) and its tour written with
`dicpp.io.missions` in each requested format, into the job folder (or ``out_dir``):
``mission.plan``, ``mission.waypoints``, ``mission.kml``, ``mission.kmz``,
``mission.geojson`` for the best tour, ``mission-<row>.<suffix>`` for a chosen row.

Three entries, one way of writing: `export_tours` takes a job that has just run from
memory (`dicpp.campaign.job.run_job` hands over its rows, its tours and the map it
flew, nothing is read back); `export_stored` the tours of an up-to-date folder with
the map its job has just checked (`run_job` on a finished job asked for an
``export``: the formats are no part of the configuration hash, so the job is not
planned again, its stored tour is written in them); `export_job` a stored job
folder later, read through `dicpp.campaign.folder` (`stored_job`): the
configuration the job's ``log.mcap`` recorded, the map loaded again from it and
refused unless it is the one the job planned (its content hash against
``done.json``'s), the tour rebuilt from the waypoint table. The geodetic origin is
the map's ``geo`` with the job's ``env.geo`` overrides
(`dicpp.campaign.folder.job_geo`); a map without one is refused, with one line saying
how to add one. The flight-time estimate uses the job's ``flight`` speeds.

Its command line is `dicpp.cli.export` (``dicpp export JOB_DIR``, also ``python -m
dicpp.campaign.export``).
"""

from __future__ import annotations

import logging
import os
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from dicpp.campaign.config import JobConfig
from dicpp.campaign.folder import JobFolder, stored_job
from dicpp.campaign.rows import cell_label
from dicpp.errors import ConfigError
from dicpp.io.missions import FORMATS, NO_GEO_HINT, build_mission, check_formats, write_mission
from dicpp.io.results import RowStatus
from dicpp.planning.flight import FlightOptions
from dicpp.planning.options import Method
from dicpp.planning.tour import Tour
from dicpp.world.environment import Environment

__all__ = ["ExportResult", "export_job", "export_stored", "export_tours"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class ExportResult:
    """What `export_job` wrote: the row, the files by format, the takeoff check."""

    row_key: str = ""
    paths: dict[str, Path] = field(default_factory=dict)
    takeoff_free: bool = True
    warnings: tuple[str, ...] = ()
    flight_s: float = float("nan")


def _label(r) -> str:
    """The grid label of a row (a named tuple or a Series)."""
    sweep, hybrid = str(r.method) == Method.lawnmower, str(r.method) == Method.survey_hybrid
    return cell_label(int(r.single_level), int(r.two_level), sweep=sweep, hybrid=hybrid)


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


def _file_stem(row: str | None, key: str) -> str:
    if row is None:
        return "mission"
    return "mission-" + (re.sub(r"[^A-Za-z0-9.-]+", "_", key).strip("_") or "row")


def _export(
    rows: pd.DataFrame,
    tour_of: Callable[[str], tuple[np.ndarray, np.ndarray]],
    env_of: Callable[[str], Environment],
    formats: tuple[str, ...],
    flight: FlightOptions,
    row: str | None,
    out: Path,
    where: Path,
) -> ExportResult:
    """The one way a tour becomes mission files, from memory or from a folder."""
    chosen = _select(rows, row, where)
    env = env_of(str(chosen["method"]))  # the map the row flew, with the job's origin
    if env.geo is None:
        raise ConfigError(f"{where}: map {env.name!r} has no geodetic origin: {NO_GEO_HINT}")
    key = str(chosen["row_key"])
    polyline, kinds = tour_of(key)
    label = _label(chosen)
    meta = {"row_key": key, "job": str(chosen["job"]), "method": str(chosen["method"]),
            "cell": label, "cost_cells": float(chosen["cost"]),
            "tour_length_m": float(chosen["length"]) * env.cell_m}  # fmt: skip
    mission = build_mission(
        env, polyline, kinds, alpha_deg=float(chosen["alpha_deg"]), geo=env.geo,
        options=flight, name=f"{chosen['job']} {label}", metadata=meta,
    )  # fmt: skip
    stem = _file_stem(row, key)
    paths = {}
    for f in formats:
        paths[f] = out / f"{stem}{FORMATS[f][0]}"
        write_mission(mission, f, paths[f])
    logger.info("exported %s (%s, %.0f s of flight) as %s", key, label,
                mission.flight.seconds, ", ".join(str(p) for p in paths.values()))  # fmt: skip
    return ExportResult(key, paths, mission.takeoff_free, mission.warnings, mission.flight.seconds)


def export_tours(
    out_dir: str | os.PathLike,
    formats: tuple[str, ...] | list[str],
    rows: pd.DataFrame,
    tours: Mapping[str, Tour],
    env: Environment,
    flight: FlightOptions,
    row: str | None = None,
) -> ExportResult:
    """Write the best (or ``row``'s) tour of a job that has just run, from memory.

    What `dicpp.campaign.job.run_job` calls after writing the rows: nothing is read back.

    Parameters
    ----------
    out_dir : path-like
        The job folder (the files go there).
    formats : sequence of str
        Names of `dicpp.io.missions.FORMATS`, checked (`dicpp.campaign.config.JobConfig.check`
        checked the job's ``export``); empty: nothing is written.
    rows : DataFrame
        The job's result rows.
    tours : mapping of str to Tour
        The stored tours by row key.
    env : Environment
        The map the tours flew (`dicpp.campaign.folder.planned_map`) with the job's origin.
    flight : FlightOptions
        The flight-time estimate's speeds (`JobConfig.flight_options`).
    row : str, optional
        Row key or grid label; default the cheapest ok row.

    Returns
    -------
    ExportResult

    Raises
    ------
    ConfigError
        An unknown row, a map without geodetic origin.
    """
    if not formats:
        return ExportResult()
    out = Path(out_dir)
    return _export(rows, lambda k: (tours[k].polyline, tours[k].kinds), lambda _m: env,
                   tuple(formats), flight, row, out, out)  # fmt: skip


def export_stored(
    folder: JobFolder,
    formats: tuple[str, ...] | list[str],
    rows: pd.DataFrame,
    env: Environment,
    flight: FlightOptions,
    row: str | None = None,
) -> ExportResult:
    """Write the best (or ``row``'s) stored tour of an up-to-date job folder into it.

    What `dicpp.campaign.job.run_job` calls when it skips a finished job whose
    configuration asks for an ``export``: the tours come from the folder's waypoint
    table, the map is the one the job has just checked (its content hash is the one
    ``done.json`` records), so nothing is loaded again.

    Parameters
    ----------
    folder : JobFolder
        The job's folder (the files go there).
    formats : sequence of str
        Names of `dicpp.io.missions.FORMATS`, checked; empty: nothing is written.
    rows : DataFrame
        The job's result rows, as read back.
    env : Environment
        The map the tours flew (`dicpp.campaign.folder.planned_map`) with the job's origin.
    flight : FlightOptions
        The flight-time estimate's speeds (`JobConfig.flight_options`).
    row : str, optional
        Row key or grid label; default the cheapest ok row.

    Returns
    -------
    ExportResult

    Raises
    ------
    ConfigError
        An unknown row, a map without geodetic origin.
    """
    if not formats:
        return ExportResult()
    waypoints = folder.waypoints()
    return _export(rows, lambda k: folder.tour(k, waypoints), lambda _m: env, tuple(formats),
                   flight, row, folder.path, folder.path)  # fmt: skip


def export_job(
    job_dir: str | os.PathLike,
    formats,
    row: str | None = None,
    out_dir: str | os.PathLike | None = None,
    *,
    cfg: JobConfig | None = None,
) -> ExportResult:
    """Write one tour of a stored job folder as mission files (module docstring).

    Parameters
    ----------
    job_dir : path-like
        A job folder (``rows.parquet``, ``waypoints.parquet``, ``log.mcap``; its
        ``done.json`` names the map the job planned).
    formats : str or sequence of str
        Names of `dicpp.io.missions.FORMATS` (``"plan,kml"`` or a list); empty: nothing.
    row : str, optional
        Row key or grid label of the tour; default the cheapest ok row.
    out_dir : path-like, optional
        Where the files go (default ``job_dir``).
    cfg : JobConfig, optional
        The job's configuration, default the stored one
        (`dicpp.campaign.folder.stored_config`; the command line passes it with its
        origin overrides).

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
    job = stored_job(job_dir, cfg)
    waypoints = job.folder.waypoints()
    out = Path(out_dir) if out_dir is not None else job_dir
    return _export(job.folder.rows(), lambda k: job.folder.tour(k, waypoints), job.planned,
                   tuple(fmts), job.config.flight_options(), row, out, job_dir)  # fmt: skip


if __name__ == "__main__":  # the old spelling of ``dicpp export``, kept as its alias
    from dicpp.cli.export import main

    sys.exit(main(prog="python -m dicpp.campaign.export"))
