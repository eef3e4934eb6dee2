"""The report stage: read the stored results, write every table, chart and figure.

`write_report` reads only what the campaign stored below ``results_dir``, and only
of finished jobs: those whose ``done.json`` exists with ``"status": "done"`` (the
campaign writes it last, so a job folder without it was interrupted or is still
running and its files may be partial or stale). Of those it reads the result rows
and waypoints (`dicpp.campaign.store.load`, `dicpp.campaign.store.load_waypoints` with
``done_only=True``), each job's ``done.json`` (wall and stage seconds) and its
configuration (to find a custom map). The skipped job folders are named in the
README's notes. It writes, each file atomically, into
``out_dir`` (default ``results_dir/report``)::

    README.md                      what was run, machine, how long, links, findings
    comparison.md                  the thesis's numbers next to ours, the six findings
    tables/<env>_fov<a>.md|.tex    thesis Tables 5.2-5.7 layout, one per env x FOV
    tables/summary_<method>.md|.tex  thesis Tables 5.8-5.10 layout, one per method
    charts/time_<env>.png|.pdf     computational time, FOVs side by side
    tours/<env>_fov<a>_<method>.png  the optimal tour of each method (Appendix B style)

Files of an earlier run in ``tables/``, ``charts/`` and ``tours/`` that this run
did not write (a configuration no longer in the results) are removed, so the
folder always describes the results it was made from.

Examples
--------
>>> import tempfile
>>> try:
...     write_report(tempfile.mkdtemp())
... except ReportInputError as e:
...     print(str(e).split(": ", 1)[1])
no result rows (rows.parquet) of a finished job below it
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
import yaml

from dicpp._atomic import is_temp, write_text_atomic
from dicpp.campaign import store as results
from dicpp.errors import DicppError
from dicpp.report.charts import save_time_charts
from dicpp.report.comparison import comparison_markdown, findings_markdown
from dicpp.report.data import (
    METHOD_LABELS,
    METHODS,
    ReportInputError,
    alpha_label,
    config_tag,
    fmt_cost,
    prepare,
)
from dicpp.report.findings import Finding, check_findings
from dicpp.report.readme import render_readme, run_metadata
from dicpp.report.tables import (
    config_tables,
    latex_summary,
    latex_table,
    markdown_summary,
    markdown_table,
    summary_frame,
)
from dicpp.report.thesis import load_thesis
from dicpp.report.tours import save_tour_figure
from dicpp.world import BUILTIN_NAMES, load, load_builtin
from dicpp.world.environment import Environment

__all__ = ["Report", "write_report"]

_OWNED = {"tables": (".md", ".tex"), "charts": (".png", ".pdf"), "tours": (".png",)}


@dataclass(frozen=True, eq=False)
class Report:
    """What `write_report` wrote.

    Attributes
    ----------
    out_dir : Path
    files : dict of str to list of Path
        By category: "tables", "summaries", "charts", "tours", "comparison", "readme".
    summary : DataFrame
        The minimum-cost tour of every env x FOV x method (`summary_frame` plus
        ``table_seconds`` and ``merge_seconds``, see `_job_times`).
    findings : list of Finding
        The six findings on our numbers.
    notes : list of str
        Everything the README lists under "Notes" (skipped unfinished jobs, dropped
        rows, missing maps).
    levels : dict of str to int
        Number L of flight levels 1..L of each environment (finding 5).
    """

    out_dir: Path
    files: dict[str, list[Path]]
    summary: pd.DataFrame
    findings: list[Finding]
    notes: list[str] = field(default_factory=list)
    levels: dict[str, int] = field(default_factory=dict)

    @property
    def all_files(self) -> list[Path]:
        return [p for ps in self.files.values() for p in ps]


def _unfinished(results_dir: Path) -> list[Path]:
    """Job folders (holding any file a job writes) that are not finished, sorted."""
    dirs = {p.parent for name in (results.ROWS_FILE, results.WAYPOINTS_FILE,
                                  results.MCAP_FILE, results.DONE_FILE)
            for p in results.find_files(results_dir, name)}
    return sorted(d for d in dirs if not results.is_done(d))


def _skipped_note(results_dir: Path, dirs: list[Path], limit: int = 20) -> str:
    names = [d.relative_to(results_dir).as_posix() or "." for d in dirs]
    more = f" and {len(names) - limit} more" if len(names) > limit else ""
    return (f"{len(names)} unfinished job folders (no done.json with status done) were "
            f"skipped: {', '.join(names[:limit])}{more}")


def _job_dirs(results_dir: Path) -> dict[tuple[str, str], Path]:
    # Layout runs/<campaign>/<job>/rows.parquet; keyed by (campaign, job) from the path,
    # and by ("", job) as a fallback for folders laid out differently.
    out: dict[tuple[str, str], Path] = {}
    for p in results.find_files(results_dir, results.ROWS_FILE):
        d = p.parent
        if not results.is_done(d):
            continue
        out[(d.parent.name, d.name)] = d
        out.setdefault(("", d.name), d)
    return out


def _job_dir(dirs, campaign: str, job: str) -> Path | None:
    return dirs.get((campaign, job)) or dirs.get(("", job))


def _done_records(df: pd.DataFrame, dirs) -> dict[tuple[str, str], dict]:
    out = {}
    for campaign, job in df[["campaign", "job"]].drop_duplicates().itertuples(index=False):
        d = _job_dir(dirs, str(campaign), str(job))
        f = d / results.DONE_FILE if d is not None else None
        if f is None or not f.is_file():
            continue
        try:
            out[(str(campaign), str(job))] = json.loads(f.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
    return out


def _job_config(d: Path | None) -> dict | None:
    if d is None:
        return None
    hydra = d / ".hydra" / "config.yaml"
    if hydra.is_file():
        try:
            return yaml.safe_load(hydra.read_text(encoding="utf-8"))
        except (OSError, yaml.YAMLError):
            pass
    mcap = d / results.MCAP_FILE
    if mcap.is_file():
        try:
            from dicpp.io.mcap_log import read_config

            return yaml.safe_load(read_config(mcap))
        except (DicppError, OSError, yaml.YAMLError):
            return None
    return None


def _environment(name: str, d: Path | None) -> tuple[Environment | None, str]:
    """The map of a job: its configured ``env.path``, else the built-in map of that name."""
    cfg = _job_config(d) or {}
    path = (cfg.get("env") or {}).get("path") if isinstance(cfg, dict) else None
    if path:
        try:
            return load(path), ""
        except (DicppError, OSError) as e:
            return None, f"map of {name!r} at {path} could not be read ({e})"
    if name in BUILTIN_NAMES:
        return load_builtin(name), ""
    return None, f"map of {name!r} not found (not built in, no env.path in the job's config)"


def _job_times(summary: pd.DataFrame, df: pd.DataFrame, jobs) -> dict[str, list[float]]:
    """``table_seconds`` and ``merge_seconds`` of the job of every summary row.

    Table time: the sum of the job's ``stage_seconds`` (nan without ``done.json``).
    Merge time: its ``stage_seconds["merge"]``, else the sum of ``sec_merge`` over the
    job's rows (the merge stage is computed once per row). Both nan for a summary row
    without a feasible tour.
    """
    table, merge = [], []
    for r in summary.itertuples(index=False):
        if not r.row_key:
            table.append(float("nan"))
            merge.append(float("nan"))
            continue
        row = df[df["row_key"] == r.row_key].iloc[0]
        key = (str(row["campaign"]), str(row["job"]))
        st = (jobs.get(key) or {}).get("stage_seconds") or {}
        table.append(sum(float(v) for v in st.values()) if st else float("nan"))
        if "merge" in st:
            merge.append(float(st["merge"]))
        else:
            mine = df[(df["campaign"].astype(str) == key[0]) & (df["job"].astype(str) == key[1])]
            merge.append(float(mine["sec_merge"].astype(float).fillna(0.0).sum()))
    return {"table_seconds": table, "merge_seconds": merge}


def _flight_levels(df: pd.DataFrame) -> dict[str, int]:
    """L of the flight levels 1..L of each environment: the top level of any of its rows.

    Every row counts, not only the best tours (which may all avoid the top level). A
    campaign's grid runs every flight level of the map; with the heights restricted in
    the configuration, L is the top level that was run.
    """
    top = df[["single_level", "two_level"]].astype(int).max(axis=1)
    return {str(e): int(v) for e, v in top.groupby(df["env"].astype(str)).max().items()}


def _clean_stale(out_dir: Path, written: set[Path]) -> None:
    for sub, exts in _OWNED.items():
        d = out_dir / sub
        if not d.is_dir():
            continue
        for p in d.iterdir():
            if p.is_file() and p.suffix in exts and p.resolve() not in written and not is_temp(p):
                os.unlink(p)


def write_report(
    results_dir: str | os.PathLike,
    out_dir: str | os.PathLike | None = None,
    *,
    dpi: float = 150,
    tour_dpi: float = 110,
    tours: bool = True,
) -> Report:
    """Write the report of the results below ``results_dir`` (module docstring).

    Parameters
    ----------
    results_dir : path-like
        Folder holding the campaign's job folders (at any depth).
    out_dir : path-like, optional
        Default ``results_dir/report``.
    dpi, tour_dpi : float
        Resolution of the chart and tour PNGs (sizes: `dicpp.report.charts.chart_pixels`,
        `dicpp.report.tours.tour_pixels`).
    tours : bool
        Draw the tour figures (the slowest part).

    Returns
    -------
    Report

    Raises
    ------
    ReportInputError
        When there are no result rows.
    dicpp.campaign.store.ResultsFileError
        When the folder does not exist or a stored table is damaged.
    """
    results_dir = Path(results_dir)
    out_dir = Path(out_dir) if out_dir is not None else results_dir / "report"
    raw = results.load(results_dir, done_only=True)
    skipped = _unfinished(results_dir)
    if raw.empty:
        why = f" ({_skipped_note(results_dir, skipped)})" if skipped else ""
        raise ReportInputError(f"{results_dir}: no result rows (rows.parquet) of a finished "
                               f"job below it{why}")
    df, notes = prepare(raw)
    if skipped:
        notes.insert(0, _skipped_note(results_dir, skipped))
    dirs = _job_dirs(results_dir)
    jobs = _done_records(df, dirs)
    files: dict[str, list[Path]] = {k: [] for k in
                                    ("tables", "summaries", "charts", "tours", "comparison",
                                     "readme")}
    thesis = load_thesis()

    # Tables 5.2-5.7 layout.
    grids = config_tables(df)
    for t in grids:
        key = (t.env, t.alpha_deg)
        ref = f" (layout of thesis Table {thesis.table_ref[key]})" if key in thesis.table_ref \
            else ""
        head = (f"# Environment {t.env}, α = {alpha_label(t.alpha_deg)}{ref}\n\n"
                "Tour cost in cell units. Bold: minimum of each block; —: no feasible tour.\n\n")
        md = out_dir / "tables" / f"{t.tag}.md"
        write_text_atomic(md, head + markdown_table(t) + "\n")
        tex = out_dir / "tables" / f"{t.tag}.tex"
        write_text_atomic(tex, latex_table(t))
        files["tables"] += [md, tex]

    # Tables 5.8-5.10 layout, with the job's table time beside the tour time.
    summary = summary_frame(df)
    summary = summary.assign(**_job_times(summary, df, jobs))
    summaries_md = {}
    for m in METHODS:
        if not (summary["method"] == m).any():
            continue
        text = markdown_summary(summary, m)
        summaries_md[m] = text
        stem = out_dir / "tables" / f"summary_{m}"
        write_text_atomic(stem.with_suffix(".md"),
                          f"# Minimum-cost tour with {METHOD_LABELS[m]}\n\n{text}\n")
        write_text_atomic(stem.with_suffix(".tex"), latex_summary(summary, m))
        files["summaries"] += [stem.with_suffix(".md"), stem.with_suffix(".tex")]

    files["charts"] = save_time_charts(summary, out_dir / "charts", dpi=dpi)

    # Tour figures of the optimal tours.
    if tours:
        wp_all = results.load_waypoints(results_dir, done_only=True)
        groups = dict(tuple(wp_all.groupby("row_key", sort=False))) if len(wp_all) else {}
        envs: dict[tuple[str, Path | None], tuple[Environment | None, str]] = {}
        for r in summary.itertuples(index=False):
            if not r.row_key:
                continue
            wp = groups.get(r.row_key)
            if wp is None:
                notes.append(f"no waypoints stored for {r.row_key}; its tour figure is missing")
                continue
            row = df[df["row_key"] == r.row_key].iloc[0]
            d = _job_dir(dirs, str(row["campaign"]), str(row["job"]))
            if (r.env, d) not in envs:
                envs[(r.env, d)] = _environment(str(r.env), d)
            env, why = envs[(r.env, d)]
            if env is None and why and why not in notes:
                notes.append(f"{why}: its tours are drawn without the map")
            title = (f"Environment {r.env}, α = {alpha_label(r.alpha_deg)}, "
                     f"{METHOD_LABELS.get(r.method, r.method)}: cost {fmt_cost(r.cost)} cells "
                     f"({r.heights}), {r.n_points} covering points")
            path = out_dir / "tours" / f"{config_tag(r.env, r.alpha_deg)}_{r.method}.png"
            files["tours"].append(save_tour_figure(wp, env, path, title=title, dpi=tour_dpi))

    levels = _flight_levels(df)
    findings = check_findings(summary, levels=levels)
    comp = out_dir / "comparison.md"
    write_text_atomic(comp, comparison_markdown(summary, grids, findings, thesis))
    files["comparison"] = [comp]

    errors = [f"{r.row_key}: {r.message}" for r in df[df["status"] == "error"].itertuples()]
    meta = run_metadata(df, jobs)
    readme = out_dir / "README.md"
    files["readme"] = [readme]
    text = render_readme(meta, out_dir, files, summaries_md,
                         findings_markdown(findings, thesis.findings()),
                         notes, errors)
    write_text_atomic(readme, text)
    _clean_stale(out_dir, {p.resolve() for ps in files.values() for p in ps})
    return Report(out_dir, files, summary, findings, notes, levels)
