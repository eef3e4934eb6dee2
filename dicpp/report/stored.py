"""What a campaign stored, as the report reads it: rows, job folders, ``done.json``, maps.

The report reads only finished jobs: those whose ``done.json`` exists with
``"status": "done"`` (the campaign writes it last, so a job folder without it was
interrupted or is still running and its files may be partial or stale). `read_stored`
gathers, below a results folder, the prepared result rows of those jobs
(`dicpp.campaign.store.load` with ``done_only=True``, then
`dicpp.report.data.prepare`), their folders and ``done.json`` records, and the
notes the README lists (skipped unfinished folders, dropped rows). A job's map is
found from its configuration (`Stored.environment`), and the time a job took for
its whole grid from its ``done.json`` (`job_times`).

Job folders are laid out ``runs/<campaign>/<job>/``; a folder is keyed by
(campaign, job) from its path, and by ("", job) as a fallback for folders laid
out differently.

Examples
--------
>>> import tempfile
>>> try:
...     read_stored(tempfile.mkdtemp())
... except ReportInputError as e:
...     print(str(e).split(": ", 1)[1])
no result rows (rows.parquet) of a finished job below it
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from dicpp.campaign import store
from dicpp.campaign.folder import JobFolder, read_map
from dicpp.errors import ReportInputError
from dicpp.planning.options import Stage
from dicpp.report.data import prepare
from dicpp.world.environment import Environment

__all__ = ["Stored", "flight_levels", "job_times", "read_stored"]

JobKey = tuple[str, str]  # (campaign, job)


@dataclass(frozen=True, eq=False)
class Stored:
    """The finished jobs below a results folder (module docstring).

    Attributes
    ----------
    results_dir : Path
    rows : DataFrame
        Their result rows, prepared (`dicpp.report.data.prepare`).
    dirs : dict of (str, str) to Path
        Job folder by (campaign, job), and by ("", job).
    jobs : dict of (str, str) to dict
        The parsed ``done.json`` of each (campaign, job) of the rows that has one.
    notes : list of str
        What was skipped or dropped, for the README.
    """

    results_dir: Path
    rows: pd.DataFrame
    dirs: dict[JobKey, Path]
    jobs: dict[JobKey, dict]
    notes: list[str] = field(default_factory=list)

    def job_dir(self, campaign: str, job: str) -> Path | None:
        """The folder of a job, or None."""
        return _find_dir(self.dirs, campaign, job)

    def row(self, row_key: str) -> pd.Series:
        """The result row of ``row_key``."""
        return self.rows[self.rows["row_key"] == row_key].iloc[0]

    def row_dir(self, row_key: str) -> Path | None:
        """The folder of the job that stored ``row_key``."""
        r = self.row(row_key)
        return self.job_dir(str(r["campaign"]), str(r["job"]))

    def environment(self, name: str, job_dir: Path | None) -> tuple[Environment | None, str]:
        """The map of a job: its configured ``env.path``, else the built-in map of that name.

        Returns the map and "", or None and why it could not be had
        (`dicpp.campaign.folder.read_map`).
        """
        return read_map(job_dir, name)


def read_stored(results_dir: str | os.PathLike) -> Stored:
    """Read the finished jobs below ``results_dir`` (module docstring).

    Raises
    ------
    ReportInputError
        When no finished job has result rows (the message names the skipped folders).
    dicpp.errors.ResultsFileError
        When the folder does not exist or a stored table is damaged.
    """
    results_dir = Path(results_dir)
    raw = store.load(results_dir, done_only=True)
    skipped = _unfinished(results_dir)
    if raw.empty:
        why = f" ({_skipped_note(results_dir, skipped)})" if skipped else ""
        raise ReportInputError(f"{results_dir}: no result rows (rows.parquet) of a finished "
                               f"job below it{why}")
    rows, notes = prepare(raw)
    if skipped:
        notes.insert(0, _skipped_note(results_dir, skipped))
    dirs = _job_dirs(results_dir)
    return Stored(results_dir, rows, dirs, _done_records(rows, dirs), notes)


def _unfinished(results_dir: Path) -> list[Path]:
    """Job folders (holding any file a job writes) that are not finished, sorted."""
    dirs = {p.parent for name in (store.ROWS_FILE, store.WAYPOINTS_FILE,
                                  store.MCAP_FILE, store.DONE_FILE)
            for p in store.find_files(results_dir, name)}
    return sorted(d for d in dirs if not store.is_done(d))


def _skipped_note(results_dir: Path, dirs: list[Path], limit: int = 20) -> str:
    names = [d.relative_to(results_dir).as_posix() or "." for d in dirs]
    more = f" and {len(names) - limit} more" if len(names) > limit else ""
    return (f"{len(names)} unfinished job folders (no done.json with status done) were "
            f"skipped: {', '.join(names[:limit])}{more}")


def _job_dirs(results_dir: Path) -> dict[JobKey, Path]:
    out: dict[JobKey, Path] = {}
    for p in store.find_files(results_dir, store.ROWS_FILE):
        d = p.parent
        if not store.is_done(d):
            continue
        out[(d.parent.name, d.name)] = d
        out.setdefault(("", d.name), d)
    return out


def _find_dir(dirs: dict[JobKey, Path], campaign: str, job: str) -> Path | None:
    """The folder of (campaign, job), else of a job of that name laid out differently."""
    return dirs.get((campaign, job)) or dirs.get(("", job))


def _done_records(df: pd.DataFrame, dirs: dict[JobKey, Path]) -> dict[JobKey, dict]:
    out = {}
    for campaign, job in df[["campaign", "job"]].drop_duplicates().itertuples(index=False):
        key = (str(campaign), str(job))
        d = _find_dir(dirs, *key)
        done = JobFolder(d).read_done() if d is not None else None
        if done is not None:
            out[key] = done
    return out


def job_times(summary: pd.DataFrame, stored: Stored) -> dict[str, list[float]]:
    """``table_seconds`` and ``merge_seconds`` of the job of every summary row.

    Table time: the sum of the job's ``stage_seconds`` (nan without ``done.json``).
    Merge time: its ``stage_seconds["merge"]``, else the sum of ``sec_merge`` over the
    job's rows (the merge stage is computed once per row). Both nan for a summary row
    without a feasible tour.
    """
    df = stored.rows
    table, merge = [], []
    for r in summary.itertuples(index=False):
        if not r.row_key:
            table.append(float("nan"))
            merge.append(float("nan"))
            continue
        row = stored.row(r.row_key)
        key = (str(row["campaign"]), str(row["job"]))
        st = (stored.jobs.get(key) or {}).get("stage_seconds") or {}
        table.append(sum(float(v) for v in st.values()) if st else float("nan"))
        if Stage.merge in st:
            merge.append(float(st[Stage.merge]))
        else:
            mine = df[(df["campaign"].astype(str) == key[0]) & (df["job"].astype(str) == key[1])]
            merge.append(float(mine["sec_merge"].astype(float).fillna(0.0).sum()))
    return {"table_seconds": table, "merge_seconds": merge}


def flight_levels(df: pd.DataFrame) -> dict[str, int]:
    """L of the flight levels 1..L of each environment: the top level of any of its rows.

    Every row counts, not only the best tours (which may all avoid the top level). A
    campaign's grid runs every flight level of the map; with the heights restricted in
    the configuration, L is the top level that was run.

    >>> flight_levels(pd.DataFrame({"env": ["A", "A", "B"], "single_level": [2, -1, 1],
    ...                             "two_level": [1, 4, 3]}))
    {'A': 4, 'B': 3}
    """
    top = df[["single_level", "two_level"]].astype(int).max(axis=1)
    return {str(e): int(v) for e, v in top.groupby(df["env"].astype(str)).max().items()}
