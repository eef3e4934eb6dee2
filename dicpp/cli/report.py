"""Command line of the report stage.

``dicpp report`` and ``python -m dicpp.report`` (an alias of this module). Usage::

    dicpp report RESULTS_DIR [--out DIR] [--dpi 150] [--tour-dpi 110] [--no-tours]
                 [--beyond DIR] [--exact DIR]
    dicpp report --raw RAW_DIR --out DIR [--dpi 150] [--tour-dpi 110] [--no-tours]

Reads the stored results below RESULTS_DIR (nothing is recomputed) and writes the
report into DIR (default RESULTS_DIR/report); prints the README's path and the
number of files. With ``--beyond`` (and ``--exact``) it also writes ``beyond.md``, the
options beyond the thesis next to these results (`dicpp.report.beyond`). With ``--raw``
it reads the raw rows instead (`dicpp.campaign.publish`, ``results/raw``: its
``thesis``, ``beyond`` and ``thesis_exact`` campaigns, `dicpp.report.build.write_raw_report`).
Bad input
(no results, a damaged table) is one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dicpp.cli._help import plain_help
from dicpp.errors import refusing


def _parser(prog: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n")[0])
    p.add_argument("results_dir", type=Path, nargs="?", default=None,
                   help="folder holding the campaign's job folders")
    p.add_argument("--raw", type=Path, default=None, metavar="RAW_DIR",
                   help="the raw rows (results/raw): RESULTS_DIR, --beyond and --exact are "
                        "its thesis, beyond and thesis_exact campaigns")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default RESULTS_DIR/report)")
    p.add_argument("--dpi", type=float, default=150.0, help="resolution of the charts")
    p.add_argument("--tour-dpi", type=float, default=110.0, help="resolution of the tour figures")
    p.add_argument("--no-tours", action="store_true", help="skip the tour figures")
    p.add_argument("--beyond", type=Path, default=None, metavar="DIR",
                   help="the beyond campaign's folder: write beyond.md against RESULTS_DIR")
    p.add_argument("--exact", type=Path, default=None, metavar="DIR",
                   help="the thesis_exact campaign's folder (the exact-TSP regime in beyond.md)")
    return plain_help(p)


@refusing
def main(argv: list[str] | None = None, prog: str = "python -m dicpp.report") -> int:
    """Run the command line (named ``prog`` in its help and errors); return the exit status."""
    parser = _parser(prog)
    args = parser.parse_args(argv)
    if args.raw is None and args.results_dir is None:
        parser.error("give RESULTS_DIR or --raw RAW_DIR")
    if args.raw is not None and (args.results_dir, args.beyond, args.exact) != (None,) * 3:
        parser.error("--raw reads its own campaigns: no RESULTS_DIR, --beyond or --exact")
    if args.raw is not None and args.out is None:
        parser.error("--raw needs --out (the report does not go into the raw rows)")
    # Imported here so that --help does not load matplotlib and pandas.
    from dicpp.report.build import write_raw_report, write_report

    options = {"dpi": args.dpi, "tour_dpi": args.tour_dpi, "tours": not args.no_tours}
    if args.raw is not None:
        rep = write_raw_report(args.raw, args.out, **options)
    else:
        rep = write_report(args.results_dir, args.out, beyond_dir=args.beyond,
                           exact_dir=args.exact, **options)
    print(f"{rep.files['readme'][0]} ({len(rep.all_files)} files)")
    for n in rep.notes:
        print(f"note: {n}")
    return 0
