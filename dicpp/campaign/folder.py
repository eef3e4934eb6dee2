"""The job folder: its files, ``done.json``, the stored configuration, the rows and the map.

One campaign job owns one folder (``results/runs/<campaign>/<job>/``). This module is
the only one that knows what is in it; the job runner (`dicpp.campaign.job`) writes
through it, the export (`dicpp.campaign.export`), the store (`dicpp.campaign.store`)
and the report (`dicpp.report.stored`) read through it.

* File names (`FILES`, `LOCK_FILE`; the names themselves are those of
  `dicpp.io.results`) and their paths: `JobFolder`.
* ``done.json``: the job's record, written last (`JobFolder.write_done`), read by
  `JobFolder.read_done` (None when missing, unreadable or not a mapping): no other
  module parses it.
* The stored configuration: the one the job ran with, which `run_job` writes as
  ``config.yaml`` (`CONFIG_FILE`, `JobFolder.write_config`) and records in its MCAP log
  too; `stored_config` rebuilds the whole `JobConfig` from it, every field, and refuses
  a record that does not name its map (no map is guessed). A folder written before
  ``config.yaml`` existed is read from its MCAP log (`JobFolder.config_text`).
* The job's record (`RECORD`, `JobFolder.record`): the files the report reads, and all
  it needs, without the MCAP log (`dicpp.campaign.publish` copies them to
  ``results/raw/``).
* The rows and waypoints readers (`JobFolder.rows`, `JobFolder.waypoints`,
  `JobFolder.tour`).
* The planned map: `load_map` loads a checked configuration's map, `planned_map`
  is the map the job's method flies (a survey grid flies the map with the clear level
  `dicpp.planning.lawnmower.survey_environment` adds; every other method the map as
  it is), and `job_geo` its geodetic origin with the job's ``env.geo`` overrides.
  `stored_job` reads all of it back for a finished folder (`StoredJob`), the map
  refused when it is no longer the one the job planned.

Examples
--------
>>> import tempfile
>>> folder = JobFolder(tempfile.mkdtemp())
>>> folder.read_done() is None, folder.is_done(), sorted(folder.paths())
(True, False, ['config', 'done', 'mcap', 'rows', 'waypoints'])
>>> folder.write_done({"status": "done", "config_hash": "0123"})
>>> folder.is_done(), folder.read_done()["config_hash"]
(True, '0123')
"""

from __future__ import annotations

import dataclasses
import json
import os
import typing
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from dicpp._atomic import is_temp, write_text_atomic
from dicpp.campaign.cache import env_hash
from dicpp.campaign.config import GeoConfig, JobConfig
from dicpp.errors import ConfigError, DicppError, InputError, ResultsFileError
from dicpp.io.mcap_log import read_config
from dicpp.io.results import (
    DONE_FILE,
    MCAP_FILE,
    ROWS_FILE,
    WAYPOINTS_FILE,
    JobStatus,
    read_rows,
    read_waypoints,
    tour_from_waypoints,
)
from dicpp.planning.lawnmower import survey_environment
from dicpp.planning.options import Method
from dicpp.tsp import TspMethod
from dicpp.world import NAMED_MAPS, load, load_named
from dicpp.world.environment import Environment
from dicpp.world.georef import GeoOrigin, override_origin

__all__ = [
    "CONFIG_FILE",
    "DIVISION_FILES",
    "DONE_FILE",
    "FILES",
    "LOCK_FILE",
    "MCAP_FILE",
    "RECORD",
    "ROWS_FILE",
    "WAYPOINTS_FILE",
    "JobFolder",
    "StoredJob",
    "job_geo",
    "load_map",
    "planned_map",
    "read_map",
    "stored_config",
    "stored_job",
]

#: The configuration the job ran with (`config_dict` as YAML, the text its MCAP log holds).
CONFIG_FILE = "config.yaml"

#: The files every finished job folder holds, by the key `JobFolder.paths` gives them.
FILES = {"rows": ROWS_FILE, "waypoints": WAYPOINTS_FILE, "mcap": MCAP_FILE, "done": DONE_FILE,
         "config": CONFIG_FILE}

#: The folder's lock, held from the resume check to ``done.json`` (hidden: loaders skip it).
LOCK_FILE = ".job.lock"

#: The files a job with a division searched for writes beside its rows
#: (`dicpp.campaign.planned.write_division`): the runner-up table, its data, the map.
DIVISION_FILES = {"table": "division.md", "record": "division.json", "map": "division_map"}

#: The record of a finished job: what the report reads (rows, waypoints, ``done.json``, the
#: configuration, for its map), by `FILES` key, and the `DIVISION_FILES` a job has. Not the
#: MCAP log (the tours again, the log lines and timings, for Foxglove: the largest file),
#: the mission files, Hydra's folder or run.log.
RECORD = ("rows", "waypoints", "done", "config")


@dataclass(frozen=True)
class JobFolder:
    """One job's folder and what is in it (module docstring).

    Parameters
    ----------
    path : path-like
    """

    path: Path

    def __init__(self, path: str | os.PathLike) -> None:
        object.__setattr__(self, "path", Path(path))

    def file(self, key: str) -> Path:
        """The path of one of `FILES` (``"rows"``, ``"waypoints"``, ``"mcap"``, ``"done"``,
        ``"config"``)."""
        return self.path / FILES[key]

    def paths(self) -> dict[str, Path]:
        """Every one of `FILES` by its key."""
        return {k: self.file(k) for k in FILES}

    @property
    def lock(self) -> Path:
        return self.path / LOCK_FILE

    # -- done.json ---------------------------------------------------------------------
    def read_done(self) -> dict | None:
        """The mapping in ``done.json``, or None when it is missing or unreadable."""
        try:
            data = json.loads(self.file("done").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        return data if isinstance(data, dict) else None

    def is_done(self) -> bool:
        """True when ``done.json`` is readable JSON with ``"status": "done"``.

        `dicpp.campaign.job.run_job` removes it before rewriting a job's files and writes
        it after them, so a job without it is running, interrupted or failed.
        """
        data = self.read_done()
        return data is not None and data.get("status") == JobStatus.done

    def up_to_date(self, record: dict, ignore=()) -> dict | None:
        """The parsed ``done.json`` when the job is done and it matches ``record``, else None.

        Every key of ``record`` but those in ``ignore`` must be equal (the resume check
        of `dicpp.campaign.job.run_job`), and ``rows.parquet`` must be there.
        """
        data = self.read_done()
        if data is None or data.get("status") != JobStatus.done:
            return None
        if not self.file("rows").is_file():
            return None
        same = all(data.get(k) == v for k, v in record.items() if k not in ignore)
        return data if same else None

    def drop_done(self) -> None:
        """Remove ``done.json``: from now on the folder counts as not done."""
        self.file("done").unlink(missing_ok=True)

    def write_done(self, record: dict) -> None:
        """Write ``record`` as ``done.json`` (atomically, indented, one trailing newline)."""
        write_text_atomic(self.file("done"), json.dumps(record, indent=2) + "\n")

    # -- the stored configuration --------------------------------------------------------
    def write_config(self, text: str) -> None:
        """Write ``text`` (the job's configuration as YAML) as ``config.yaml``, atomically."""
        write_text_atomic(self.file("config"), text)

    def config_text(self) -> tuple[str, Path] | None:
        """The stored configuration's YAML and the file it came from (None: there is none).

        ``config.yaml`` when there is one, else the record in the MCAP log (a folder
        written before ``config.yaml`` existed).

        Raises
        ------
        DicppError
            The MCAP log is unreadable.
        """
        cfg = self.file("config")
        if cfg.is_file():
            return cfg.read_text(encoding="utf-8"), cfg
        mcap = self.file("mcap")
        if mcap.is_file():
            return read_config(mcap), mcap
        return None

    # -- the record ----------------------------------------------------------------------
    def record(self) -> list[Path]:
        """The files of the job's record (`RECORD`) that are there, relative to the folder.

        Sorted; the division map's files one by one. ``config.yaml`` is listed only when
        the folder has it (`dicpp.campaign.publish` writes it from the MCAP log otherwise).
        """
        out = [Path(FILES[k]) for k in RECORD if self.file(k).is_file()]
        out += [Path(DIVISION_FILES[k]) for k in ("table", "record")
                if (self.path / DIVISION_FILES[k]).is_file()]
        division_map = self.path / DIVISION_FILES["map"]
        if division_map.is_dir():
            out += [p.relative_to(self.path) for p in division_map.rglob("*")
                    if p.is_file() and not is_temp(p)]
        return sorted(out)

    def division(self) -> tuple[Environment, dict] | None:
        """The division a job searched for: its map folder and ``division.json`` (None: none).

        None too when either is missing or unreadable (a job stored without them).
        """
        try:
            env = load(self.path / DIVISION_FILES["map"])
            record = json.loads((self.path / DIVISION_FILES["record"]).read_text())
        except (DicppError, OSError, ValueError):
            return None
        return (env, record) if isinstance(record, dict) else None

    # -- the tables ----------------------------------------------------------------------
    def rows(self) -> pd.DataFrame:
        """The job's result rows (`dicpp.io.results.read_rows`)."""
        return read_rows(self.file("rows"))

    def waypoints(self) -> pd.DataFrame:
        """The job's waypoint table (`dicpp.io.results.read_waypoints`)."""
        return read_waypoints(self.file("waypoints"))

    def tour(self, row_key: str, waypoints: pd.DataFrame | None = None
             ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        """The voxel polyline and kinds of one stored tour (`tour_from_waypoints`)."""
        frame = self.waypoints() if waypoints is None else waypoints
        return tour_from_waypoints(frame, row_key)


# -- the stored configuration ------------------------------------------------------------

#: Values older records spell differently, per enum: until issue 23 the TSP method that
#: certifies within 1 % was called ``auto`` (and was the default); it is ``certified``.
LEGACY_VALUES: dict[type, dict[str, Enum]] = {TspMethod: {"auto": TspMethod.certified}}


def _build(cls: type, data, where: str):
    """An instance of the dataclass ``cls`` from the plain ``data`` `config_dict` wrote."""
    if not isinstance(data, dict):
        raise ResultsFileError(f"{where}: expected a mapping, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ResultsFileError(f"{where}: unknown field {unknown[0]!r}")
    kwargs = {}
    for name, value in data.items():
        kind = hints[name]
        if dataclasses.is_dataclass(kind):
            value = _build(kind, value, f"{where}.{name}")
        elif isinstance(kind, type) and issubclass(kind, Enum):
            try:
                legacy = LEGACY_VALUES.get(kind, {})
                value = legacy.get(value) if isinstance(value, str) and value in legacy \
                    else kind(value)
            except (ValueError, TypeError):
                raise ResultsFileError(f"{where}.{name}: {value!r} is not a {kind.__name__}"
                                       ) from None  # fmt: skip
        kwargs[name] = value
    return cls(**kwargs)


def stored_config(job_dir: str | os.PathLike) -> JobConfig:
    """The whole `JobConfig` the job in ``job_dir`` ran with (`JobFolder.config_text`).

    It is the configuration `dicpp.campaign.job.run_job` checked and recorded, so its
    `config_hash` is the one ``done.json`` holds, except for a record that spells a value
    the old way (`LEGACY_VALUES`: ``tsp.method: auto`` is read as ``certified``, whose
    name and hash are today's). Fields the record lacks take the
    schema's defaults, except the map's name: a record that does not name its map is
    refused, not read as the default map.

    Raises
    ------
    ConfigError
        ``job_dir`` has neither ``config.yaml`` nor an MCAP log (not a job folder).
    DicppError
        The log is unreadable, or the configuration is not one of this schema
        (`dicpp.errors.ResultsFileError`, naming the file and the field).
    """
    found = JobFolder(job_dir).config_text()
    if found is None:
        raise ConfigError(f"{job_dir}: not a job folder (no {CONFIG_FILE} and no {MCAP_FILE})")
    text, where = found
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ResultsFileError(f"{where}: the recorded configuration is not YAML ({e})") from None
    if not isinstance(data, dict) or not isinstance(data.get("env"), dict) or not data["env"].get(
            "name"):  # fmt: skip
        raise ResultsFileError(f"{where}: the recorded configuration names no map (env.name)")
    return _build(JobConfig, data, f"{where}: configuration")


# -- the planned map ---------------------------------------------------------------------


def load_map(cfg: JobConfig) -> Environment:
    """The map of a checked configuration: a named map (`dicpp.world.family.load_named`:
    A, B, C or a family member), or the map folder ``env.path``.

    The map is named ``cfg.env.name`` (the results' ``env`` column). ``cfg`` is taken
    as checked (`JobConfig.check`): a name that is no built-in map fails in the loader.
    """
    env = load_named(cfg.env.name) if cfg.env.path is None else load(cfg.env.path)
    if env.name != cfg.env.name:
        env = env.replace(name=cfg.env.name)
    return env


def planned_map(env: Environment, method: Method | str) -> Environment:
    """The map a job of ``method`` flies: with its clear level added for a survey grid.

    The only place a campaign adds it (`dicpp.planning.lawnmower.survey_environment`):
    the job's checks, its planning and its export all use the map this returns.
    """
    return survey_environment(env) if str(method) == Method.lawnmower else env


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


@dataclass(frozen=True, eq=False)
class StoredJob:
    """A finished (or at least written) job folder read back (`stored_job`).

    Attributes
    ----------
    folder : JobFolder
    config : JobConfig
        The configuration the job ran with (`stored_config`).
    done : dict
        Its ``done.json`` ({} when missing or unreadable).
    env : Environment
        The job's map, loaded again and refused when it changed since the job ran.
    """

    folder: JobFolder
    config: JobConfig
    done: dict
    env: Environment

    def planned(self, method: Method | str) -> Environment:
        """The map a row of ``method`` flew, with the job's geodetic origin."""
        return planned_map(self.env, method).replace(geo=job_geo(self.config.env.geo, self.env))


def stored_job(job_dir: str | os.PathLike, config: JobConfig | None = None) -> StoredJob:
    """The job in ``job_dir`` read back (`StoredJob`); ``config`` replaces the stored one.

    The map is loaded again from the configuration; when ``done.json`` records the
    content hash of the map the job planned, a map that hashes differently is refused.

    Raises
    ------
    ConfigError
        Not a job folder, a configuration that does not check, or a changed map.
    DicppError
        An unreadable log or map.
    """
    folder = JobFolder(job_dir)
    cfg = (config if config is not None else stored_config(job_dir)).check()
    env = load_map(cfg)
    done = folder.read_done() or {}
    planned = done.get("env_hash")
    if planned is not None and planned != env_hash(env):
        raise ConfigError(
            f"{job_dir}: the map {env.name!r} has changed since the job ran; run the job "
            "again before exporting it"
        )
    return StoredJob(folder, cfg, done, env)


def read_map(job_dir: Path | None, name: str) -> tuple[Environment | None, str]:
    """The map of a stored job for drawing its tours: (map, "") or (None, why not).

    The map of the job's recorded configuration (`stored_config`); a folder without a
    readable record falls back to the built-in map called ``name`` (the rows' ``env``).
    """
    cfg = None
    if job_dir is not None:
        try:
            cfg = stored_config(job_dir)
        except (DicppError, OSError):
            cfg = None
    path = cfg.env.path if cfg is not None else None
    if path:
        try:
            return load(path), ""
        except (DicppError, OSError) as e:
            return None, f"map of {name!r} at {path} could not be read ({e})"
    if name in NAMED_MAPS:
        return load_named(name), ""
    return None, f"map of {name!r} not found (not built in, no env.path in the job's config)"
