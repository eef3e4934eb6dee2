"""Gather the results of every job of a results folder into one table.

A campaign writes ``results/runs/<campaign>/<job>/rows.parquet`` (and
``waypoints.parquet``) per job; `load` finds every ``rows.parquet`` below the
folder, at any depth, and concatenates them in path order. Temporary files of
interrupted writes (`dicpp._atomic.is_temp`) and anything under a hidden
folder (such as Hydra's ``.hydra``) are skipped. With ``done_only=True`` only the
job folders whose ``done.json`` says ``"status": "done"`` are read: a job that is
running, or was interrupted while writing, is left out.

Examples
--------
>>> import tempfile
>>> df = load(tempfile.mkdtemp())
>>> len(df), list(df.columns[:3])
(0, ['row_key', 'campaign', 'job'])
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from dicpp._atomic import is_temp
from dicpp.campaign.folder import DONE_FILE, MCAP_FILE, ROWS_FILE, WAYPOINTS_FILE, JobFolder
from dicpp.errors import ResultsFileError
from dicpp.io.results import (
    empty_rows,
    empty_waypoints,
    read_rows,
    read_waypoints,
)

__all__ = [
    "DONE_FILE",
    "MCAP_FILE",
    "ROWS_FILE",
    "WAYPOINTS_FILE",
    "find_files",
    "is_done",
    "load",
    "load_waypoints",
    "read_done",
    "up_to_date",
]


def find_files(results_dir: str | os.PathLike, name: str) -> list[Path]:
    """Every file called ``name`` below ``results_dir``, sorted, skipping temp and hidden ones.

    Raises
    ------
    ResultsFileError
        When ``results_dir`` is not a folder (a typo would otherwise look like no results).
    """
    root = Path(results_dir)
    if not root.is_dir():
        raise ResultsFileError(f"{root}: results folder does not exist")
    out = []
    for p in root.rglob(name):
        rel = p.relative_to(root).parts
        if is_temp(p) or any(part.startswith(".") for part in rel) or not p.is_file():
            continue
        out.append(p)
    return sorted(out)


def read_done(job_dir: str | os.PathLike) -> dict | None:
    """The mapping in ``job_dir/done.json``, or None (`JobFolder.read_done`)."""
    return JobFolder(job_dir).read_done()


def up_to_date(job_dir: str | os.PathLike, record: dict, ignore=()) -> dict | None:
    """The parsed ``done.json`` when it matches ``record`` (`JobFolder.up_to_date`), else None."""
    return JobFolder(job_dir).up_to_date(record, ignore)


def is_done(job_dir: str | os.PathLike) -> bool:
    """True when ``job_dir/done.json`` says the job is done (`JobFolder.is_done`)."""
    return JobFolder(job_dir).is_done()


def _job_files(results_dir, name: str, done_only: bool) -> list[Path]:
    files = find_files(results_dir, name)
    return [p for p in files if is_done(p.parent)] if done_only else files


def load(results_dir: str | os.PathLike = "results", *, done_only: bool = False) -> pd.DataFrame:
    """All result rows below ``results_dir`` as one DataFrame (schema of `dicpp.io.results`).

    Returns an empty DataFrame with the schema's columns when there are none.

    Parameters
    ----------
    results_dir : path-like
    done_only : bool
        Read only the job folders whose ``done.json`` says done (`is_done`).

    Raises
    ------
    ResultsFileError
        When the folder does not exist or a ``rows.parquet`` read is not a result table.
    """
    frames = [read_rows(p) for p in _job_files(results_dir, ROWS_FILE, done_only)]
    frames = [f for f in frames if len(f)]
    if not frames:
        return empty_rows()
    return pd.concat(frames, ignore_index=True)


def load_waypoints(
    results_dir: str | os.PathLike = "results", *, done_only: bool = False
) -> pd.DataFrame:
    """All waypoint tables below ``results_dir`` as one DataFrame (see `load`)."""
    frames = [read_waypoints(p) for p in _job_files(results_dir, WAYPOINTS_FILE, done_only)]
    frames = [f for f in frames if len(f)]
    if not frames:
        return empty_waypoints()
    return pd.concat(frames, ignore_index=True)
