"""How long the stored campaigns took, from their ``done.json`` files (the evidence page).

A job's ``done.json`` records its ``wall_seconds`` and the time it ``finished``; a
campaign's span runs from its first job's start to its last job's finish. The seconds
depend on the machine and its load (the work counts do not), so the page names the
machine beside them.
"""

from __future__ import annotations

import pandas as pd

from dicpp.report.data import fmt_seconds
from dicpp.report.stored import Stored

__all__ = ["campaign_span", "how_long_lines"]


def campaign_span(stored: Stored) -> tuple[int, float, float] | None:
    """(jobs, summed job wall seconds, span in seconds) of a stored campaign.

    The span runs from the earliest job start (its ``finished`` time less its
    ``wall_seconds``, both in ``done.json``) to the latest finish: the campaign's wall
    time when its jobs ran in one sweep. None without a job that records both.

    >>> from pathlib import Path
    >>> jobs = {("c", "a"): {"finished": "2026-01-01T10:00:10+00:00", "wall_seconds": 10.0},
    ...         ("c", "b"): {"finished": "2026-01-01T10:01:00+00:00", "wall_seconds": 30.0}}
    >>> campaign_span(Stored(Path("."), pd.DataFrame(), {}, jobs))
    (2, 40.0, 60.0)
    """
    starts, ends, walls = [], [], []
    for rec in stored.jobs.values():
        try:
            end = pd.Timestamp(rec["finished"]).timestamp()
            wall = float(rec["wall_seconds"])
        except (KeyError, TypeError, ValueError):
            continue
        starts.append(end - wall)
        ends.append(end)
        walls.append(wall)
    if not walls:
        return None
    return len(walls), float(sum(walls)), float(max(ends) - min(starts))


def how_long_lines(named: list[tuple[str, Stored | None]]) -> list[str]:
    """The "How long the campaigns took" section: `campaign_span` of each (name, stored)."""
    out = ["## How long the campaigns took", "",
           "From the stored `done.json` files: a campaign's span runs from its first job's "
           "start to its last job's finish (its wall time when it ran as one sweep); the "
           "machine is the rows' `machine_cpu` with `machine_cores` cores. The work counts "
           "do not depend on the machine or its load; these seconds do.", "",
           "| Campaign | Jobs | Job seconds (sum) | Span | Machine |", "|---|---:|---:|---:|---|"]
    for name, stored in named:
        span = None if stored is None else campaign_span(stored)
        if span is None:
            out.append(f"| `{name}` | not stored |  |  |  |")
            continue
        rows = stored.rows
        mach = ""
        if len(rows) and {"machine_cpu", "machine_cores"} <= set(rows.columns):
            mach = f"{rows['machine_cpu'].iloc[0]}, {int(rows['machine_cores'].iloc[0])} cores"
        n, total, wall = span
        out.append(f"| `{name}` | {n} | {fmt_seconds(total)} s | {fmt_seconds(wall)} s | {mach} |")
    return out + [""]
