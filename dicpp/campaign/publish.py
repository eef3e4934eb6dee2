"""The raw rows in the repository: the record of every finished job, copied to ``results/raw/``.

A campaign writes into ``results/runs/<campaign>/<job>/`` (git-ignored): the rows, the
waypoints, ``done.json``, ``config.yaml``, the MCAP log, Hydra's folder, the run log.
`publish` copies the record of every finished job (`dicpp.campaign.folder.RECORD`:
everything the report reads, not the MCAP log) to ``<raw>/<campaign>/<job>/``, so that
the report can be rebuilt from a clone of the repository without planning anything
(``make report``), and writes the index of the raw folder (`write_index`:
``<raw>/README.md``, the campaigns, their jobs, rows and bytes).

A job is finished when its ``done.json`` says done and its rows are there
(`dicpp.campaign.folder.JobFolder.up_to_date`); an interrupted or running job is not
published. A folder written before ``config.yaml`` existed gets one from its MCAP log's
record (the same text). A published job replaces its folder in the raw campaign; the
raw campaign's other jobs stay (`Published.kept`): ``make reproduce`` and ``make
reproduce-exact`` both publish ``beyond``, whose exact covers only the latter runs, and
one must not drop what the other published. The campaign is staged in a hidden folder
beside it (``.<campaign>.new-<pid>``, which the stores skip): the kept jobs' records and
the new ones, which then takes the place of the old folder by two renames, so a reader
sees the old campaign or the new one, never a mixture; a campaign that is not published
stays as it was.

Examples
--------
>>> import tempfile, pathlib
>>> raw = pathlib.Path(tempfile.mkdtemp())
>>> print(index_markdown(raw).splitlines()[0])
# The raw rows
>>> summarise(raw)
[]
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from dicpp._atomic import write_text_atomic
from dicpp.campaign.folder import CONFIG_FILE, FILES, JobFolder
from dicpp.errors import ResultsFileError

__all__ = [
    "INDEX_FILE",
    "Published",
    "finished_jobs",
    "index_markdown",
    "publish",
    "summarise",
    "write_index",
]

#: The index of a raw folder (`write_index`), served by the manual.
INDEX_FILE = "README.md"


@dataclass(frozen=True)
class Published:
    """One campaign copied by `publish`: its name, its folder, its jobs copied and kept.

    ``kept`` are the jobs the raw campaign already held that the runs did not finish
    (left as they were), both sorted.
    """

    campaign: str
    path: Path
    jobs: tuple[str, ...]
    kept: tuple[str, ...] = ()


def finished_jobs(campaign_dir: str | os.PathLike) -> list[JobFolder]:
    """The finished job folders directly below ``campaign_dir``, sorted by name.

    Hidden folders (Hydra's ``.submitit``, a publish under way) are not jobs.
    """
    root = Path(campaign_dir)
    if not root.is_dir():
        return []
    out = []
    for d in sorted(root.iterdir()):
        if d.is_dir() and not d.name.startswith(".") and JobFolder(d).up_to_date({}) is not None:
            out.append(JobFolder(d))
    return out


def _copy_record(job: JobFolder, dest: Path) -> None:
    """The record of ``job`` into the new folder ``dest`` (contents only, no times)."""
    record = job.record()
    for rel in record:
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(job.path / rel, dest / rel)
    if Path(CONFIG_FILE) not in record:  # a folder from before config.yaml: its MCAP log's
        found = job.config_text()
        if found is None:
            raise ResultsFileError(f"{job.path}: a finished job without its configuration "
                                   f"({CONFIG_FILE} or {FILES['mcap']})")
        write_text_atomic(dest / CONFIG_FILE, found[0])


def _replace(staged: Path, target: Path) -> None:
    """Put the folder ``staged`` in the place of ``target`` (two renames; old one removed)."""
    old = target.parent / f".{target.name}.old-{os.getpid()}"
    if target.exists():
        os.replace(target, old)
    os.replace(staged, target)
    shutil.rmtree(old, ignore_errors=True)


def _publish_one(campaign_dir: Path, raw_dir: Path, jobs: list[JobFolder]) -> Published:
    name = campaign_dir.name
    for left in [*raw_dir.glob(f".{name}.new-*"), *raw_dir.glob(f".{name}.old-*")]:
        shutil.rmtree(left, ignore_errors=True)  # what an interrupted publish left
    staged = raw_dir / f".{name}.new-{os.getpid()}"
    copied = {j.path.name for j in jobs}
    kept = [j for j in finished_jobs(raw_dir / name) if j.path.name not in copied]
    try:
        for job in [*kept, *jobs]:
            _copy_record(job, staged / job.path.name)
        _replace(staged, raw_dir / name)
    except BaseException:
        shutil.rmtree(staged, ignore_errors=True)
        raise
    return Published(name, raw_dir / name, tuple(j.path.name for j in jobs),
                     tuple(j.path.name for j in kept))


def publish(runs_dir: str | os.PathLike, raw_dir: str | os.PathLike,
            campaigns: list[str] | None = None) -> list[Published]:  # fmt: skip
    """Copy the record of every finished job of ``campaigns`` from ``runs_dir`` to ``raw_dir``.

    Parameters
    ----------
    runs_dir : path-like
        The campaigns' folders (``results/runs``).
    raw_dir : path-like
        Where they go (``results/raw``); created if needed. Its index is rewritten.
    campaigns : list of str, optional
        The campaign folders to publish; default every one below ``runs_dir`` that has
        a finished job.

    Returns
    -------
    list of Published
        The campaigns copied, in the order given (default: by name).

    Raises
    ------
    ResultsFileError
        ``runs_dir`` is no folder, or a named campaign has no finished job (nothing is
        copied then).
    """
    runs, raw = Path(runs_dir), Path(raw_dir)
    if not runs.is_dir():
        raise ResultsFileError(f"{runs}: results folder does not exist")
    names = campaigns if campaigns is not None else sorted(
        d.name for d in runs.iterdir() if d.is_dir() and not d.name.startswith("."))
    found = {n: finished_jobs(runs / n) for n in names}
    if campaigns is not None:
        for n, jobs in found.items():
            if not jobs:
                raise ResultsFileError(f"{runs / n}: no finished job to publish (no done.json "
                                       "with status done beside rows.parquet)")
    raw.mkdir(parents=True, exist_ok=True)
    out = [_publish_one(runs / n, raw, jobs) for n, jobs in found.items() if jobs]
    write_index(raw)
    return out


# -- the index -----------------------------------------------------------------------------


def _count(job: JobFolder, key: str) -> int:
    path = job.file(key)
    if not path.is_file():
        return 0
    return len(job.rows() if key == "rows" else job.waypoints())


def summarise(raw_dir: str | os.PathLike) -> list[dict]:
    """Per campaign folder of ``raw_dir``: its jobs, result rows, waypoints and bytes.

    Every non-hidden folder holding finished jobs counts, sorted by name.
    """
    out = []
    root = Path(raw_dir)
    for d in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        jobs = finished_jobs(d)
        if not jobs:
            continue
        size = sum(p.stat().st_size for p in d.rglob("*") if p.is_file())
        out.append({"campaign": d.name, "jobs": len(jobs),
                    "rows": sum(_count(j, "rows") for j in jobs),
                    "waypoints": sum(_count(j, "waypoints") for j in jobs), "bytes": size})
    return out


def _size(n: int) -> str:
    return f"{n / 1e6:.2f} MB" if n >= 1e5 else f"{n / 1e3:.1f} kB"


def index_markdown(raw_dir: str | os.PathLike) -> str:
    """The index page of ``raw_dir`` (`write_index`): what is there and how large."""
    rows = summarise(raw_dir)
    head = (
        "# The raw rows\n\n"
        "Generated by `dicpp publish` (`make reproduce`, `dicpp.campaign.publish`): the "
        "record of every finished job of the campaigns below, copied from `results/runs/`. "
        "`make report` rebuilds `results/report/` from these files alone, without planning "
        "anything.\n\n"
        "Each job folder `<campaign>/<job>/` holds `rows.parquet` (the result rows, one per "
        "height pair: cost, heights, covering points, seconds per stage, provenance), "
        "`waypoints.parquet` (the polyline of every stored tour), `done.json` (the job's "
        "record: configuration hash, code version, stage seconds, counts) and "
        "`config.yaml` (the configuration it ran with); a job that searched for its "
        "division also `division.md`, `division.json` and `division_map/`. The MCAP logs, "
        "the mission files and the stage cache are not kept.\n\n"
    )
    if not rows:
        return head + "No campaign has been published yet.\n"
    lines = ["| Campaign | Jobs | Result rows | Waypoints | Size |", "|---|--:|--:|--:|--:|"]
    for r in rows:
        lines.append(f"| {r['campaign']} | {r['jobs']} | {r['rows']} | {r['waypoints']} | "
                     f"{_size(r['bytes'])} |")
    total = {k: sum(r[k] for r in rows) for k in ("jobs", "rows", "waypoints", "bytes")}
    lines.append(f"| **all** | {total['jobs']} | {total['rows']} | {total['waypoints']} | "
                 f"{_size(total['bytes'])} ({total['bytes']} bytes) |")
    return head + "\n".join(lines) + "\n"


def write_index(raw_dir: str | os.PathLike) -> Path:
    """Write `index_markdown` as ``raw_dir/README.md`` (atomically); return its path."""
    path = Path(raw_dir) / INDEX_FILE
    write_text_atomic(path, index_markdown(raw_dir))
    return path
