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

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from dicpp.campaign import store
from dicpp.campaign.folder import JobFolder, read_map
from dicpp.errors import DicppError, ReportInputError
from dicpp.planning.options import Stage
from dicpp.report.data import prepare
from dicpp.world.environment import Environment

__all__ = ["WORK_PREFIX", "Stored", "TableTime", "censored_seconds", "flight_levels",
           "job_times", "job_work", "read_stored", "table_time"]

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
    unfinished : list of Path
        The job folders below it that did not finish (censored runs: the evidence
        page lists them with a lower bound, `censored_seconds`).
    """

    results_dir: Path
    rows: pd.DataFrame
    dirs: dict[JobKey, Path]
    jobs: dict[JobKey, dict]
    notes: list[str] = field(default_factory=list)
    unfinished: list[Path] = field(default_factory=list)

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


def read_stored(results_dir: str | os.PathLike, *, all_seeds: bool = False) -> Stored:
    """Read the finished jobs below ``results_dir`` (module docstring).

    ``all_seeds``: keep every seed's rows (`dicpp.report.data.prepare`).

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
    rows, notes = prepare(raw, all_seeds=all_seeds)
    if skipped:
        notes.insert(0, _skipped_note(results_dir, skipped))
    dirs = _job_dirs(results_dir)
    return Stored(results_dir, rows, dirs, _done_records(rows, dirs), notes, skipped)


def censored_seconds(job_dir: str | os.PathLike) -> float:
    """A lower bound of an unfinished job's seconds: what it recorded before it stopped.

    The stage seconds of a ``done.json`` whose status is not done (a job that failed or
    was stopped after writing it), else the summed ``sec_total`` of any rows it left;
    nan when it recorded neither (its time is then known only to exceed 0).

    >>> import tempfile
    >>> censored_seconds(tempfile.mkdtemp())
    nan
    """
    folder = JobFolder(Path(job_dir))
    st = (folder.read_done() or {}).get("stage_seconds") or {}
    if st:
        return float(sum(float(v) for v in st.values()))
    try:
        rows = folder.rows()
    except (DicppError, OSError, ValueError):
        return math.nan
    if "sec_total" not in rows or rows.empty:
        return math.nan
    return float(rows["sec_total"].astype(float).fillna(0.0).sum())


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


@dataclass(frozen=True)
class TableTime:
    """A job's table time (every stage once) and the spread of its repeated timings.

    Attributes
    ----------
    seconds : float
        The median over the repeats of the summed stage seconds, or the one timing
        (nan without ``done.json`` stage seconds).
    lo, hi : float
        The smallest and largest repeat (both ``seconds`` with one timing).
    repeats : int
        Number of timings (0: none).
    """

    seconds: float
    lo: float
    hi: float
    repeats: int


def table_time(done: dict | None) -> TableTime:
    """The `TableTime` of a job's ``done.json`` record.

    With ``stage_seconds_repeats`` ({stage: [s1, s2, ...]}, campaign ``timing``) the
    job's time of repeat i is the sum over stages of their i-th timing; the median of
    those and their range are returned. Otherwise the sum of ``stage_seconds``.

    >>> t = table_time({"stage_seconds_repeats": {"tsp": [1.0, 3.0, 2.0], "merge": [1, 1, 1]}})
    >>> (t.seconds, t.lo, t.hi, t.repeats)
    (3.0, 2.0, 4.0, 3)
    >>> table_time({"stage_seconds": {"tsp": 1.5, "merge": 0.5}}).seconds
    2.0
    """
    done = done or {}
    reps = done.get("stage_seconds_repeats") or {}
    lengths = {len(v) for v in reps.values() if isinstance(v, list | tuple)}
    if reps and len(lengths) == 1 and lengths != {0}:
        n = lengths.pop()
        per = [sum(float(v[i]) for v in reps.values()) for i in range(n)]
        return TableTime(float(np.median(per)), min(per), max(per), n)
    st = done.get("stage_seconds") or {}
    if not st:
        return TableTime(math.nan, math.nan, math.nan, 0)
    s = float(sum(float(v) for v in st.values()))
    return TableTime(s, s, s, 1)


#: The prefix of the result rows' work-count columns, ``work_<stage>_<what>``.
WORK_PREFIX = "work_"


def job_work(done: dict | None, rows: pd.DataFrame | None = None) -> dict[str, int]:
    """A job's work counts by column name ``work_<stage>_<what>`` ({} when it has none).

    From ``done.json`` ``stage_work`` ({stage: {what: int}}, the job's totals, every
    stage once) when it has them, else the sum over the job's rows of their
    ``work_*`` columns that hold a value (rows of an older run have none: <NA>).

    >>> job_work({"stage_work": {"tsp": {"moves": 5}, "merge": {"evaluations": 2}}})
    {'work_merge_evaluations': 2, 'work_tsp_moves': 5}
    >>> job_work({}, pd.DataFrame({"work_tsp_moves": pd.array([None, None], dtype="Int64")}))
    {}
    """
    sw = (done or {}).get("stage_work") or {}
    out: dict[str, int] = {}
    for stage, counts in sw.items():
        for what, v in (counts or {}).items():
            if v is not None:
                out[f"{WORK_PREFIX}{stage}_{what}"] = int(v)
    if out or rows is None:
        return dict(sorted(out.items()))
    for c in sorted(c for c in rows.columns if str(c).startswith(WORK_PREFIX)):
        v = pd.to_numeric(rows[c], errors="coerce").dropna()
        if len(v):
            out[str(c)] = int(v.sum())
    return out


def job_times(summary: pd.DataFrame, stored: Stored) -> dict[str, list]:
    """``table_seconds`` (its ``_lo``, ``_hi``), ``merge_seconds`` and ``table_work`` of the
    job of every summary row.

    Table time: `table_time` of the job's ``done.json`` (the median of its repeats
    when it has them, with ``table_seconds_lo`` / ``_hi`` their range; nan without
    ``done.json``). Merge time: its ``stage_seconds["merge"]``, else the sum of
    ``sec_merge`` over the job's rows (the merge stage is computed once per row).
    Table work: `job_work` of the job (a dict, {} without work counts). Times nan and
    work {} for a summary row without a feasible tour.
    """
    df = stored.rows
    table, lo, hi, merge, work = [], [], [], [], []
    for r in summary.itertuples(index=False):
        if not r.row_key:
            for col in (table, lo, hi, merge):
                col.append(float("nan"))
            work.append({})
            continue
        row = stored.row(r.row_key)
        key = (str(row["campaign"]), str(row["job"]))
        done = stored.jobs.get(key) or {}
        st = done.get("stage_seconds") or {}
        tt = table_time(done)
        table.append(tt.seconds)
        lo.append(tt.lo)
        hi.append(tt.hi)
        mine = df[(df["campaign"].astype(str) == key[0]) & (df["job"].astype(str) == key[1])]
        work.append(job_work(done, mine))
        if Stage.merge in st:
            merge.append(float(st[Stage.merge]))
        else:
            merge.append(float(mine["sec_merge"].astype(float).fillna(0.0).sum()))
    return {"table_seconds": table, "table_seconds_lo": lo, "table_seconds_hi": hi,
            "merge_seconds": merge, "table_work": work}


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
