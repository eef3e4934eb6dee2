"""Command line of the mission export: ``dicpp export`` (`dicpp.campaign.export`). Usage::

    dicpp export JOB_DIR [--formats plan,wpl,kml,kmz,geojson] [--row LABEL] [--out DIR]
                 [--lat DEG --lon DEG] [--alt-amsl M] [--yaw-deg DEG]

``python -m dicpp.campaign.export`` is an alias. ``--row`` takes a row key
(``B|85|merge2|4|5|0``) or the cell label the job's grid prints (``Single h4 x h1,5``,
``whole map h3``). It prints one line per file written on stdout, and one ``warning:``
line on stderr when the takeoff column above the depot is blocked (the files say so
too). Bad input is one ``error:`` line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dicpp.cli._help import plain_help
from dicpp.errors import refusing
from dicpp.io.missions import FORMATS


def _parser(prog: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=prog, description="Write a stored tour of a job folder as mission files.")
    p.add_argument("job_dir", type=Path, help="a job folder (results/runs/<campaign>/<job>)")
    p.add_argument("--formats", default=",".join(FORMATS),
                   help=f"comma-separated, of {','.join(FORMATS)} (default: all)")  # fmt: skip
    p.add_argument("--row", help="row key or grid label (default: the cheapest ok row)")
    p.add_argument("--out", type=Path, help="output folder (default: the job folder)")
    for name in ("lat", "lon", "alt-amsl", "yaw-deg"):
        p.add_argument(f"--{name}", type=float, help=f"override the map origin's {name}")
    return plain_help(p)


@refusing
def main(argv: list[str] | None = None, prog: str = "dicpp export") -> int:
    """Run the command line (named ``prog`` in its help); return the exit status."""
    args = _parser(prog).parse_args(argv)
    # Imported here so that --help does not load pandas and the campaign.
    from dicpp.campaign.export import export_job
    from dicpp.campaign.folder import stored_config

    cfg = stored_config(args.job_dir)
    given = {"lat": args.lat, "lon": args.lon, "alt_amsl": args.alt_amsl,
             "yaw_deg": args.yaw_deg}  # fmt: skip
    for k, v in given.items():
        if v is not None:
            setattr(cfg.env.geo, k, v)
    res = export_job(args.job_dir, args.formats, args.row, args.out, cfg=cfg)
    for f, path in res.paths.items():
        print(f"{f}: {path}")
    print(f"row {res.row_key}: estimated flight {res.flight_s:.0f} s")
    for w in res.warnings:
        print(f"warning: {w}", file=sys.stderr)  # stdout carries only the results
    return 0
