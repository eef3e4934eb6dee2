"""``README.md`` of the report folder: what was run, on what, how long, where everything is.

Examples
--------
>>> import pandas as pd
>>> rows = pd.DataFrame({"campaign": ["t"], "job": ["A-fov60-merge1"], "env": ["A"],
...                      "alpha_deg": [60.0], "method": ["merge1"], "status": ["ok"],
...                      "dicpp_version": ["0.1.0"], "git_rev": ["abc"], "machine_cores": [2],
...                      "machine_cpu": ["CPU"], "tsp_solver": ["gurobi+gurobi"],
...                      "tsp_optimal": [True]})
>>> m = run_metadata(rows, {})
>>> m["machines"], m["versions"], m["statuses"]
(['CPU (2 cores)'], ['dicpp 0.1.0, git abc'], {'ok': 1})
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from dicpp.io.results import RowStatus
from dicpp.report.data import METHOD_ORDER, alpha_label, method_label

__all__ = ["TIME_DEFINITION", "cell_sizes", "render_readme", "run_metadata"]

TIME_DEFINITION = (
    "**Computational time** of a tour (summary tables) is the "
    "sum of the stage seconds of everything that tour needed: coverage sets of its "
    "levels (`sec_sensing`), Art Gallery (`sec_art_gallery`), the Theta* table "
    "(`sec_theta_star`), the TSPs of its zone tours (`sec_tsp`; for the TSP over the union "
    "also the union's TSP) and the merge itself (`sec_merge`; in `done.json` the union's "
    "TSP is the job's merge stage). A stage served from the "
    "cache counts with the seconds its computation took, so the number does not depend on "
    "what an earlier job had already computed. **Table time** (summary tables, bar "
    "charts, findings 3-4) is the sum of the job's `stage_seconds` in `done.json`: "
    "everything the method needed for the whole grid of that environment x FOV, each "
    "computation once. The findings and charts compare table times because a single "
    "tour's time is mostly its share of stages every method shares (sensing, Theta*). "
    "Finding 2 (Merge 1 faster than Merge 2) compares the two jobs' merge stage "
    "(`stage_seconds[\"merge\"]`) only: they share every other stage through the cache, "
    "so their table times differ by that stage alone. Finding 3 (dividing is faster) "
    "compares the divided map (the Merge 2 job) with the whole map once per environment "
    "x FOV: on the jobs' work counts when both have them, else on table times, a "
    "difference inside the spread of repeated timings being a tie. **Flight time** "
    "(summary tables) is the tour's estimated time in the air (`flight_s`, "
    "`dicpp.planning.flight`: vertical takeoff and landing, 5 m/s horizontally, 3 m/s "
    "up, 1.5 m/s down, 1 s per photo)."
)


def cell_sizes(df: pd.DataFrame) -> dict[str, float]:
    """Cell size in metres of each environment, from its rows' ``cost_m / cost``.

    Every feasible row of an environment has the same ratio (the cost in metres is the
    cost in cells times the cell size); the median of the rows with a positive cost is
    taken, rounded to 1e-6 m. Environments without such a row are left out.

    >>> cell_sizes(pd.DataFrame({"env": ["A", "A", "B"], "cost": [2.0, 3.0, 4.0],
    ...                          "cost_m": [4.0, 6.0, 2.0], "status": ["ok"] * 3}))
    {'A': 2.0, 'B': 0.5}
    """
    if not {"cost", "cost_m", "env"} <= set(df.columns):
        return {}
    cost = df["cost"].astype(float)
    ratio = df["cost_m"].astype(float) / cost.where(cost > 0)
    ok = ratio.notna() & np.isfinite(ratio) & (df["status"].astype(str) == RowStatus.ok)
    out = {}
    for env, r in ratio[ok].groupby(df.loc[ok, "env"].astype(str)):
        out[str(env)] = round(float(r.median()), 6)
    return dict(sorted(out.items()))


def _cell_text(cell_m: dict[str, float]) -> str:
    sizes = set(cell_m.values())
    if len(sizes) == 1:
        return f"multiply by the cell size, {sizes.pop():g} m, for metres"
    if not sizes:
        return "multiply by the environment's cell size for metres"
    per = ", ".join(f"{e} {v:g} m" for e, v in cell_m.items())
    return f"multiply by the cell size per environment ({per}) for metres"


def run_metadata(df: pd.DataFrame, jobs: dict) -> dict:
    """Facts for the README from the rows and the jobs' ``done.json`` records.

    ``jobs`` maps (campaign, job) to the parsed ``done.json`` (may be empty).
    """
    def uniq(col):
        return sorted({str(v) for v in df[col]}) if col in df.columns else []

    machines = sorted({f"{cpu} ({int(c)} cores)"
                       for cpu, c in zip(df["machine_cpu"], df["machine_cores"], strict=True)})
    versions = sorted({f"dicpp {v}, git {g or 'unknown'}"
                       for v, g in zip(df["dicpp_version"], df["git_rev"], strict=True)})
    statuses = {str(s): int((df["status"] == s).sum()) for s in RowStatus
                if (df["status"] == s).any()}
    wall = [float(r["wall_seconds"]) for r in jobs.values() if "wall_seconds" in r]
    stage = [sum(float(v) for v in r.get("stage_seconds", {}).values()) for r in jobs.values()]
    finished = sorted(str(r["finished"]) for r in jobs.values() if "finished" in r)
    solvers: dict[str, int] = {}
    if "tsp_solver" in df.columns:
        # One count per stored tour: "a+a" (both zones solved by a) is one tour using a.
        for s in df.loc[df["status"] == RowStatus.ok, "tsp_solver"]:
            for part in {p for p in str(s).split("+") if p}:
                solvers[part] = solvers.get(part, 0) + 1
    return {
        "campaigns": uniq("campaign"),
        "n_jobs": int(df[["campaign", "job"]].drop_duplicates().shape[0]),
        "envs": uniq("env"),
        "alphas": sorted({float(a) for a in df["alpha_deg"]}),
        "methods": [str(m) for m in METHOD_ORDER if (df["method"] == m).any()],
        "n_rows": len(df),
        "statuses": statuses,
        "machines": machines,
        "versions": versions,
        "jobs_wall_seconds": sum(wall) if wall else None,
        "jobs_stage_seconds": sum(stage) if jobs else None,
        "n_done": len(jobs),
        "finished": (finished[0], finished[-1]) if finished else None,
        "tsp_solvers": solvers,
        "cell_m": cell_sizes(df),
        "n_unproven": int(((df["status"] == RowStatus.ok) & ~df["tsp_optimal"].astype(bool)).sum())
        if "tsp_optimal" in df.columns else 0,
    }


def _link(path: Path, base: Path) -> str:
    rel = path.relative_to(base).as_posix()
    return f"[{rel}]({rel})"


def _run_section(meta: dict) -> list[str]:
    """Title, introduction and "What was run"."""
    st = ", ".join(f"{n} {s}" for s, n in meta["statuses"].items())
    lines = [
        "# dicpp results report",
        "",
        "Generated by `python -m dicpp.report` from the stored results only (the rows and "
        "waypoints Parquet files of every job); re-running it takes seconds and computes "
        f"no tour. Costs are in cell units ({_cell_text(meta.get('cell_m', {}))}).",
        "",
        "## What was run",
        "",
        f"- Campaigns: {', '.join(meta['campaigns']) or '—'}; {meta['n_jobs']} jobs, "
        f"{meta['n_rows']} result rows ({st}).",
        f"- Environments: {', '.join(meta['envs'])}; FOV (half apex angle α): "
        f"{', '.join(alpha_label(a) for a in meta['alphas'])}; methods: "
        f"{', '.join(method_label(m) for m in meta['methods'])}.",
        f"- Code: {'; '.join(meta['versions'])}.",
        f"- Machine: {'; '.join(meta['machines'])}.",
    ]
    if meta["jobs_wall_seconds"] is not None:
        lines.append(
            f"- How long: the {meta['n_done']} jobs took {meta['jobs_wall_seconds']:.1f} s of "
            f"wall time in total (summed over jobs; with parallel workers the campaign took "
            f"less), and {meta['jobs_stage_seconds']:.1f} s of recorded stage computation "
            "(each job's stages once, cached stages at their cold cost)."
        )
    else:
        lines.append("- How long: no `done.json` records were found, so the jobs' wall time "
                     "is not known.")
    if meta["finished"]:
        lines.append(f"- Jobs finished between {meta['finished'][0]} and {meta['finished'][1]}.")
    if meta["tsp_solvers"]:
        sol = ", ".join(f"{k} ({v})" for k, v in sorted(meta["tsp_solvers"].items()))
        lines.append(f"- TSP solvers (number of stored tours whose zone or union TSP used "
                     f"each): {sol}; {meta['n_unproven']} stored tours have a TSP not proven "
                     "optimal.")
    return lines + ["", TIME_DEFINITION, ""]


def _summaries_section(out_dir: Path, files: dict[str, list[Path]],
                       summaries_md: dict[str, str]) -> list[str]:
    """The summary table of each method, then links to their files."""
    lines = ["## Minimum-cost tours (thesis Tables 5.8-5.10)", ""]
    for m, md in summaries_md.items():
        lines += [f"### {method_label(m)}", "", md, ""]
    for ext, what in ((".md", "Markdown"), (".tex", "LaTeX")):
        links = [_link(p, out_dir) for p in files.get("summaries", []) if p.suffix == ext]
        lines.append(f"{what}: {', '.join(links)}" + ("  " if ext == ".md" else ""))
    return lines + [""]


def _tables_section(out_dir: Path, files: dict[str, list[Path]]) -> list[str]:
    """Links to the cost tables and how to read them."""
    lines = ["## Cost tables per environment x FOV (thesis Tables 5.2-5.7)", ""]
    for p in (p for p in files.get("tables", []) if p.suffix == ".md"):
        lines.append(f"- {_link(p, out_dir)} (LaTeX: {_link(p.with_suffix('.tex'), out_dir)})")
    return lines + [
        "", "Each has the whole-map row, then one grid per merge method (rows SingleHeight "
        "level of the type-1 zone, columns TwoHeights pair of the type-2 zone); the "
        "minimum of each block is bold, \"—\" marks a cell without a feasible tour. "
        "The `.tex` files are booktabs `table` floats without preamble: `\\input` them "
        "in a document that loads `booktabs`.", ""]


def _charts_section(out_dir: Path, files: dict[str, list[Path]]) -> list[str]:
    """Every chart inline, with a link to its PDF."""
    lines = ["## Computational time (thesis Figures 5.4, 5.10, 5.13)", ""]
    for p in files.get("charts", []):
        if p.suffix == ".png":
            rel = p.relative_to(out_dir).as_posix()
            lines += [f"![{p.stem}]({rel})", "",
                      f"PDF: {_link(p.with_suffix('.pdf'), out_dir)}", ""]
    return lines


def _tours_section(out_dir: Path, files: dict[str, list[Path]]) -> list[str]:
    """How to read the tour figures, and links to them."""
    lines = ["## Tour figures (thesis Appendix B)", "",
             "The optimal tour of every method and environment x FOV, one panel per level "
             "with covering points: map in grey by obstacle height (black: obstacle at the "
             "panel's level), tour coloured by level, filled circle where a stretch at one "
             "height begins, diamond where it ends, hollow numbered circles for the covering "
             "points in visit order.", ""]
    return lines + ([f"- {_link(p, out_dir)}" for p in files.get("tours", [])] or ["- none"])


def _comparison_section(out_dir: Path, files: dict[str, list[Path]], findings_md: str
                        ) -> list[str]:
    """The link to the comparison page and the findings."""
    return ["", "## Comparison with the thesis", "",
            f"Full comparison (the thesis's numbers next to ours): "
            f"{', '.join(_link(p, out_dir) for p in files.get('comparison', []))}. The maps "
            "are re-creations, so costs are not expected to match; the findings are "
            "checked instead:", "", findings_md, ""]


def _beyond_section(out_dir: Path, files: dict[str, list[Path]]) -> list[str]:
    """The link to the "Beyond the thesis" page (nothing when it was not written)."""
    pages = files.get("beyond", [])
    if not pages:
        return []
    return ["## Beyond the thesis", "",
            "Re-optimised merges, height pairs pruned by certified bounds, the exact Art "
            "Gallery cover, the exact-TSP regime and the survey grid a ground station "
            f"draws, each next to the plain methods: {_link(pages[0], out_dir)}.", ""]


def _regime_section(out_dir: Path, files: dict[str, list[Path]]) -> list[str]:
    """The link to the page comparing the TSP regimes (nothing when it was not written)."""
    pages = files.get("regime", [])
    if not pages:
        return []
    return ["## The default TSP regime", "",
            "The best costs of the summary tables and every grid cell that differs between "
            "the default regime (`tsp=local`) and the 1 % certificate (`tsp=certified`): "
            f"{_link(pages[0], out_dir)}.", ""]


def _evidence_section(out_dir: Path, files: dict[str, list[Path]]) -> list[str]:
    """The link to the evidence page (nothing when it was not written)."""
    pages = files.get("evidence", [])
    if not pages:
        return []
    return ["## Does dividing pay? The evidence", "",
            "One verdict per environment x FOV (pays, does not pay, tie) with 95 % intervals "
            "over seeds and maps, the division search against a whole map given the same "
            "compute, strip divisions, and the thesis's anomalies in one place: "
            f"{_link(pages[0], out_dir)}.", ""]


def _notes_section(notes: list[str], errors: list[str], limit: int = 20) -> list[str]:
    """The notes and the first ``limit`` rows with status error (nothing when neither)."""
    if not (notes or errors):
        return []
    lines = ["## Notes", ""] + [f"- {n}" for n in notes]
    if errors:
        lines += [f"- {len(errors)} rows with status error:"]
        lines += [f"  - {e}" for e in errors[:limit]]
        if len(errors) > limit:
            lines.append(f"  - ... and {len(errors) - limit} more")
    return lines + [""]


def render_readme(
    meta: dict,
    out_dir: Path,
    files: dict[str, list[Path]],
    summaries_md: dict[str, str],
    findings_md: str,
    notes: list[str],
    errors: list[str],
) -> str:
    """The README text, section by section.

    Parameters
    ----------
    meta : dict
        `run_metadata` of the rows.
    out_dir : Path
        The report folder; links are relative to it.
    files : dict of str to list of Path
        By category ("tables", "summaries", "charts", "tours", "comparison", "beyond",
        "regime").
    summaries_md : dict of str to str
        The Markdown summary table of each method.
    findings_md : str
        The findings (`dicpp.report.comparison.findings_markdown`).
    notes, errors : list of str
        The notes of the run and the rows with status error.
    """
    lines = _run_section(meta)
    lines += _summaries_section(out_dir, files, summaries_md)
    lines += _tables_section(out_dir, files)
    lines += _charts_section(out_dir, files)
    lines += _tours_section(out_dir, files)
    lines += _comparison_section(out_dir, files, findings_md)
    lines += _beyond_section(out_dir, files)
    lines += _regime_section(out_dir, files)
    lines += _evidence_section(out_dir, files)
    lines += _notes_section(notes, errors)
    return "\n".join(lines)
