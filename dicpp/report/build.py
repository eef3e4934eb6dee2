"""The report stage: read the stored results, write every table, chart and figure.

`write_report` reads only what the campaign stored below ``results_dir``, and only
of finished jobs (`dicpp.report.stored`): their result rows and waypoints, each
job's ``done.json`` (wall and stage seconds) and its configuration (to find a
custom map). The skipped job folders are named in the README's notes. It writes,
each file atomically, into ``out_dir`` (default ``results_dir/report``)::

    README.md                      what was run, machine, how long, links, findings
    comparison.md                  the thesis's numbers next to ours, the six findings
    regime.md                      the default TSP regime against tsp=certified, cell by cell
    evidence.md                    does dividing pay: verdicts with intervals, fair
                                   baselines, the thesis's anomalies (dicpp.report.evidence)
    tables/<env>_fov<a>.md|.tex    thesis Tables 5.2-5.7 layout, one per env x FOV
    tables/summary_<method>.md|.tex  thesis Tables 5.8-5.10 layout, one per method
    charts/time_<env>.png|.pdf     computational time, FOVs side by side
    tours/<env>_fov<a>_<method>.png  the optimal tour of each method (Appendix B style)

Files of an earlier run in ``tables/``, ``charts/`` and ``tours/`` that this run
did not write (a configuration no longer in the results) are removed, so the
folder always describes the results it was made from.

`write_raw_report` is `write_report` on the raw rows (`dicpp.campaign.publish`,
``results/raw/``): the campaigns of `RAW_CAMPAIGNS`, each one that is there (``make
report``). The pages hold nothing but what the stored files hold (no date, host or
path of this run), and the charts' files carry no creation date
(`dicpp.report.charts.save_figure`), so the same rows give the same report.

Examples
--------
>>> import tempfile
>>> from dicpp.errors import ReportInputError
>>> try:
...     write_report(tempfile.mkdtemp())
... except ReportInputError as e:
...     print(str(e).split(": ", 1)[1])
no result rows (rows.parquet) of a finished job below it
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
from joblib import Parallel, delayed

from dicpp._atomic import is_temp, write_text_atomic
from dicpp.campaign import store
from dicpp.errors import ReportInputError
from dicpp.io.results import RowStatus
from dicpp.planning.grid import fmt_cost
from dicpp.report.beyond import BeyondInputs, write_beyond
from dicpp.report.charts import save_time_charts
from dicpp.report.comparison import comparison_markdown, findings_markdown
from dicpp.report.data import (
    METHOD_ORDER,
    alpha_label,
    config_tag,
    method_label,
)
from dicpp.report.evidence import PAGE as EVIDENCE_PAGE
from dicpp.report.evidence import EvidenceInputs, evidence_markdown
from dicpp.report.findings import Finding, check_findings
from dicpp.report.readme import render_readme, run_metadata
from dicpp.report.regime import regime_markdown
from dicpp.report.stored import Stored, flight_levels, job_times, read_stored
from dicpp.report.tables import (
    ConfigTable,
    config_tables,
    latex_summary,
    latex_table,
    markdown_summary,
    markdown_table,
    summary_frame,
)
from dicpp.report.thesis import ThesisData, load_thesis
from dicpp.report.tours import save_tour_figure

__all__ = ["RAW_CAMPAIGNS", "Report", "write_raw_report", "write_report"]

#: Processes drawing the tour figures (at most one per core).
TOUR_WORKERS = 2

# The sub-folders the report owns, and the suffixes of its files there (`_clean_stale`).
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
        ``table_seconds`` and ``merge_seconds``, see `dicpp.report.stored.job_times`).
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


def _write_config_tables(grids: list[ConfigTable], out_dir: Path, thesis: ThesisData
                         ) -> list[Path]:
    """Tables 5.2-5.7 layout: ``tables/<env>_fov<a>.md`` and ``.tex`` of every grid."""
    written = []
    for t in grids:
        key = (t.env, t.alpha_deg)
        ref = (f" (layout of thesis Table {thesis.table_ref[key]})" if key in thesis.table_ref
               else "")
        head = (f"# Environment {t.env}, α = {alpha_label(t.alpha_deg)}{ref}\n\n"
                "Tour cost in cell units. Bold: minimum of each block; —: no feasible tour.\n\n")
        md = out_dir / "tables" / f"{t.tag}.md"
        write_text_atomic(md, head + markdown_table(t) + "\n")
        tex = out_dir / "tables" / f"{t.tag}.tex"
        write_text_atomic(tex, latex_table(t))
        written += [md, tex]
    return written


def _write_summaries(summary: pd.DataFrame, out_dir: Path
                     ) -> tuple[dict[str, str], list[Path]]:
    """Tables 5.8-5.10 layout: ``tables/summary_<method>.md`` and ``.tex`` of every method.

    Returns the Markdown table of each method (the README shows them) and the files.
    """
    tables, written = {}, []
    for m in METHOD_ORDER:
        if not (summary["method"] == m).any():
            continue
        text = markdown_summary(summary, m)
        tables[str(m)] = text
        md, tex = (out_dir / "tables" / f"summary_{m}{ext}" for ext in (".md", ".tex"))
        write_text_atomic(md, f"# Minimum-cost tour with {method_label(m)}\n\n{text}\n")
        write_text_atomic(tex, latex_summary(summary, m))
        written += [md, tex]
    return tables, written


def _write_tours(stored: Stored, summary: pd.DataFrame, out_dir: Path, *, dpi: float
                 ) -> tuple[list[Path], list[str]]:
    """The figure of every optimal tour, ``tours/<env>_fov<a>_<method>.png``.

    Returns the files and notes on what is missing (waypoints, maps), each note once.
    """
    wp_all = store.load_waypoints(stored.results_dir, done_only=True)
    groups = dict(tuple(wp_all.groupby("row_key", sort=False))) if len(wp_all) else {}
    maps: dict = {}
    figures: list[tuple] = []
    notes: list[str] = []
    for r in summary.itertuples(index=False):
        if not r.row_key:
            continue
        wp = groups.get(r.row_key)
        if wp is None:
            notes.append(f"no waypoints stored for {r.row_key}; its tour figure is missing")
            continue
        where = (r.env, stored.row_dir(r.row_key))
        if where not in maps:
            maps[where] = stored.environment(str(r.env), where[1])
        env, why = maps[where]
        note = f"{why}: its tours are drawn without the map"
        if env is None and why and note not in notes:
            notes.append(note)
        title = (f"Environment {r.env}, α = {alpha_label(r.alpha_deg)}, "
                 f"{method_label(r.method)}: cost {fmt_cost(r.cost)} cells "
                 f"({r.heights}), {r.n_points} covering points")
        path = out_dir / "tours" / f"{config_tag(r.env, r.alpha_deg)}_{r.method}.png"
        figures.append((wp, env, path, title))
    # Drawing is most of the report's time and each figure is its own file: one process
    # per core (the PNGs are the same bytes whichever process draws them).
    workers = min(TOUR_WORKERS, os.cpu_count() or 1, max(len(figures), 1))
    written = Parallel(n_jobs=workers)(
        delayed(save_tour_figure)(wp, env, path, title=title, dpi=dpi)
        for wp, env, path, title in figures)
    return list(written), notes


def _write_comparison(out_dir: Path, summary: pd.DataFrame, grids: list[ConfigTable],
                      findings: list[Finding], thesis: ThesisData) -> Path:
    """``comparison.md``: the thesis's numbers next to ours, and the findings on both."""
    path = out_dir / "comparison.md"
    write_text_atomic(path, comparison_markdown(summary, grids, findings, thesis))
    return path


def _write_readme(stored: Stored, out_dir: Path, files: dict[str, list[Path]],
                  summaries_md: dict[str, str], findings: list[Finding], thesis: ThesisData,
                  notes: list[str]) -> Path:
    """``README.md``: the run, the summaries, links to every file, the findings, the notes."""
    df = stored.rows
    errors = [f"{r.row_key}: {r.message}"
              for r in df[df["status"] == RowStatus.error].itertuples()]
    readme = out_dir / "README.md"
    text = render_readme(run_metadata(df, stored.jobs), out_dir, files, summaries_md,
                         findings_markdown(findings, thesis.findings()), notes, errors)
    write_text_atomic(readme, text)
    return readme


def _read_optional(results_dir: str | os.PathLike | None) -> Stored | None:
    return None if results_dir is None else read_stored(results_dir)


def _clean_stale(out_dir: Path, written: set[Path]) -> None:
    """Remove the files of an earlier run in the owned sub-folders that this run did not write."""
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
    beyond_dir: str | os.PathLike | None = None,
    exact_dir: str | os.PathLike | None = None,
    certified_dir: str | os.PathLike | None = None,
    seeds_dir: str | os.PathLike | None = None,
    family_dir: str | os.PathLike | None = None,
    timing_dir: str | os.PathLike | None = None,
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
    beyond_dir, exact_dir : path-like, optional
        The ``beyond`` and ``thesis_exact`` campaigns' folders: ``beyond.md`` compares
        them with these results (`dicpp.report.beyond`); a folder without finished jobs
        is a `ReportInputError`.
    certified_dir : path-like, optional
        The ``thesis_certified`` campaign's folder: ``regime.md`` compares it with these
        results cell by cell (`dicpp.report.regime`).
    seeds_dir, family_dir, timing_dir : path-like, optional
        The evidence campaigns' folders (``seeds``, ``family``, ``timing``):
        ``evidence.md`` gives its verdicts on them (`dicpp.report.evidence`); the page
        is written without them too, naming what is missing.

    Returns
    -------
    Report

    Raises
    ------
    ReportInputError
        When there are no result rows.
    dicpp.errors.ResultsFileError
        When the folder does not exist or a stored table is damaged.
    """
    stored = read_stored(results_dir)
    out = Path(out_dir) if out_dir is not None else stored.results_dir / "report"
    thesis = load_thesis()
    grids = config_tables(stored.rows)
    summary = summary_frame(stored.rows)
    # The job's table time beside the tour time (summaries, charts, findings 2-4).
    summary = summary.assign(**job_times(summary, stored))
    files = {"tables": _write_config_tables(grids, out, thesis)}
    summaries_md, files["summaries"] = _write_summaries(summary, out)
    files["charts"] = save_time_charts(summary, out / "charts", dpi=dpi)
    tour_files, tour_notes = (_write_tours(stored, summary, out, dpi=tour_dpi) if tours
                              else ([], []))
    files["tours"] = tour_files
    notes = [*stored.notes, *tour_notes]
    levels = flight_levels(stored.rows)
    findings = check_findings(summary, levels=levels)
    files["comparison"] = [_write_comparison(out, summary, grids, findings, thesis)]
    if beyond_dir is not None or exact_dir is not None:
        files["beyond"] = write_beyond(out, BeyondInputs(
            stored, _read_optional(beyond_dir), _read_optional(exact_dir)), levels, dpi=dpi)
    if certified_dir is not None:
        files["regime"] = [out / "regime.md"]
        write_text_atomic(files["regime"][0], regime_markdown(
            stored.rows, read_stored(certified_dir).rows))
    elif (out / "regime.md").is_file():
        os.unlink(out / "regime.md")  # an earlier run's page: its campaign is gone
    evidence = EvidenceInputs(
        stored, _read_optional(beyond_dir), _read_optional(exact_dir),
        *(None if d is None else read_stored(d, all_seeds=True)
          for d in (seeds_dir, family_dir, timing_dir)))
    files["evidence"] = [out / EVIDENCE_PAGE]
    write_text_atomic(files["evidence"][0], evidence_markdown(evidence, thesis))
    files["readme"] = [_write_readme(stored, out, files, summaries_md, findings, thesis, notes)]
    _clean_stale(out, {p.resolve() for ps in files.values() for p in ps})
    return Report(out, files, summary, findings, notes, levels)


#: The campaign folder of the raw rows (`write_raw_report`) behind each input of
#: `write_report`: the thesis campaign, and, when they are there, the campaigns beyond it
#: and the exact-TSP regime.
RAW_CAMPAIGNS = {"results_dir": "thesis", "beyond_dir": "beyond", "exact_dir": "thesis_exact",
                 "certified_dir": "thesis_certified", "seeds_dir": "seeds",
                 "family_dir": "family", "timing_dir": "timing"}


def write_raw_report(raw_dir: str | os.PathLike, out_dir: str | os.PathLike, **options
                     ) -> Report:  # fmt: skip
    """`write_report` of the raw rows in ``raw_dir`` (`RAW_CAMPAIGNS`) into ``out_dir``.

    ``options`` are those of `write_report` (``dpi``, ``tour_dpi``, ``tours``). A
    campaign folder that is missing is left out, but the thesis campaign's.

    Raises
    ------
    ReportInputError
        ``raw_dir`` has no thesis campaign (or no finished job in it).
    dicpp.errors.ResultsFileError
        A stored table is damaged.
    """
    raw = Path(raw_dir)
    dirs = {k: raw / name for k, name in RAW_CAMPAIGNS.items()}
    if not dirs["results_dir"].is_dir():
        raise ReportInputError(f"{raw}: no {RAW_CAMPAIGNS['results_dir']} campaign in the raw "
                               f"rows (make reproduce, or dicpp publish RUNS_DIR {raw} "
                               f"{RAW_CAMPAIGNS['results_dir']}, writes it)")
    optional = {k: d for k, d in dirs.items() if k != "results_dir" and d.is_dir()}
    return write_report(dirs["results_dir"], out_dir, **optional, **options)
