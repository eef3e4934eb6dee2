"""Repeated timings of one job (``repeats`` > 1, issue 25): the grid planned cold N times.

`plan_repeated` plans the job's grid ``cfg.repeats`` times, each time cold: a fresh,
empty stage cache in a temporary folder (`dicpp.campaign.cache.StageCache`), so nothing
is read from the job's cache or from an earlier repeat and every planning context is
made anew. Every repeat must give the same rows but for their seconds (costs, points,
the tours' solvers: every column but ``sec_*``), else the job fails with a
`dicpp.errors.PlanningError` naming it and the first cell that differs. The rows'
``sec_*`` and the stage seconds are the median over the repeats, stage by stage
(``sec_total`` the sum of the medians, as in every row); every repeat's stage seconds
are returned for ``done.json``'s ``stage_seconds_repeats``. The tours stored are the
first repeat's (the same as every other's, by the check). `plan_once` is one planning
through a given cache, what a job with ``repeats`` 1 runs (`dicpp.campaign.job`).

Why the median: the machine is shared (other jobs, other users), and a repeat slowed by
them is an outlier on one side; the median of three is robust to one such repeat.
"""

from __future__ import annotations

import dataclasses
import logging
import tempfile

import numpy as np

from dicpp.campaign.cache import StageCache
from dicpp.campaign.planned import JobSpec, plan_job, validate_cells
from dicpp.campaign.rows import RowMaker
from dicpp.errors import PlanningError
from dicpp.io.results import rows_frame
from dicpp.planning.options import Stage

__all__ = ["plan_once", "plan_repeated"]

logger = logging.getLogger("dicpp.campaign.job")  # one logger for a job's lines


def plan_once(job: JobSpec, stages: StageCache):
    """One planning of the job's grid through ``stages``: (planned, row maker, rows)."""
    planned = plan_job(job, stages)
    errors = validate_cells(job, planned)
    maker = RowMaker(job.cfg, planned.env, stages.cold, job.chash)
    for cell, error in zip(planned.cells, errors, strict=True):
        maker.add(cell, error)
    return planned, maker, rows_frame(maker.rows)  # checked against the schema


def _timed_columns(rows) -> list[str]:
    return [c for c in rows.columns if c.startswith("sec_")]


def _check_same(job: JobSpec, first, other, n: int) -> None:
    """Repeat ``n`` gave the rows of the first repeat but for their seconds, else fail."""
    a = first.drop(columns=_timed_columns(first))
    b = other.drop(columns=_timed_columns(other))
    if a.shape == b.shape and list(a.columns) == list(b.columns) and a.equals(b):
        return
    where = "the number of rows"
    if a.shape == b.shape and list(a.columns) == list(b.columns):
        for col in a.columns:
            diff = ~((a[col] == b[col]) | (a[col].isna() & b[col].isna()))
            if diff.any():
                i = int(np.flatnonzero(diff.to_numpy())[0])
                where = (f"column {col!r} of row {a['row_key'].iloc[i]!r}: "
                         f"{a[col].iloc[i]!r} then {b[col].iloc[i]!r}")
                break
    raise PlanningError(f"{job.name}: repeat {n + 1} of {job.cfg.repeats} gave other rows "
                        f"than repeat 1 ({where}); its results are not reproducible")


def _median_seconds(maker: RowMaker, frames: list, stage_runs: list[dict]):
    """The first repeat's rows with every ``sec_*`` the median over the repeats."""
    stages = [s.value for s in Stage]
    for n, row in enumerate(maker.rows):
        for st in stages:
            row[f"sec_{st}"] = float(np.median([f[f"sec_{st}"].iloc[n] for f in frames]))
        row["sec_total"] = float(sum(row[f"sec_{st}"] for st in stages))
    keys = list(stage_runs[0])
    repeats = {k: [float(r.get(k, 0.0)) for r in stage_runs] for k in keys}
    median = {k: float(np.median(v)) for k, v in repeats.items()}
    return rows_frame(maker.rows), median, repeats


def plan_repeated(job: JobSpec):
    """``repeats`` cold plannings (module docstring): planned, maker, rows, cold, repeats."""
    n = int(job.cfg.repeats)
    frames, stage_runs, first = [], [], None
    cold: set[str] = set()
    for r in range(n):
        with tempfile.TemporaryDirectory(prefix="dicpp-repeat-") as tmp:
            stages = StageCache(tmp)  # empty: nothing is read that this repeat did not make
            logger.info("repeat %d of %d, cold", r + 1, n)
            planned, maker, rows = plan_once(job, stages)
        if first is None:
            first, cold = (planned, maker), stages.cold
        else:
            _check_same(job, frames[0], rows, r)
        frames.append(rows)
        stage_runs.append(dict(planned.stage_seconds))
    planned, maker = first
    rows, median, repeats = _median_seconds(maker, frames, stage_runs)
    # the work counts are the same in every repeat (checked with the rows): the first's
    planned = dataclasses.replace(planned, stage_seconds=median)
    return planned, maker, rows, cold, repeats
