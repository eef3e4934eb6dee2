"""The report stage: the thesis's tables, charts and tour figures from stored results.

``python -m dicpp.report RESULTS_DIR [--out DIR]`` (or `write_report`; ``--raw
results/raw``, `write_raw_report`, the raw rows in the repository) reads only
what a campaign stored (`dicpp.campaign.store.load`, `dicpp.campaign.store.load_waypoints`,
each job's ``done.json`` and configuration) and writes ``RESULTS_DIR/report/``:
README, comparison with the thesis, Tables 5.2-5.10 in Markdown and LaTeX,
computational-time bar charts and Appendix-B style tour figures (see
`dicpp.report.build`). Matplotlib is used through `matplotlib.figure.Figure`
only (no pyplot state), so it needs no display.

Modules: `data` (method order and labels, computational time, best rows), `stored`
(what a campaign stored: finished jobs, their rows, `done.json` and maps), `tables`, `charts`,
`tours`, `thesis` (the published numbers, ``thesis_tables.yaml``), `findings`,
`comparison`, `readme`, `build`; the evidence page: `bootstrap` (paired intervals and
the verdict rules), `evidence` (does dividing pay, fair baselines), `anomalies` (the
thesis's, one owner), `links` (where pages point to each other).

Examples
--------
>>> from dicpp.report import load_thesis
>>> load_thesis().table_ref[("B", 60.0)]
'5.4'
"""

from dicpp.errors import ReportInputError
from dicpp.report.build import RAW_CAMPAIGNS, Report, write_raw_report, write_report
from dicpp.report.data import computational_time
from dicpp.report.findings import Finding, check_findings
from dicpp.report.thesis import ThesisData, load_thesis

__all__ = [
    "RAW_CAMPAIGNS",
    "Finding",
    "Report",
    "ReportInputError",
    "ThesisData",
    "check_findings",
    "computational_time",
    "load_thesis",
    "write_raw_report",
    "write_report",
]
