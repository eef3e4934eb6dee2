"""Command line of the raw rows: ``dicpp publish`` (`dicpp.campaign.publish`). Usage::

    dicpp publish RUNS_DIR RAW_DIR [CAMPAIGN ...]

Copies the record of every finished job (rows, waypoints, ``done.json``,
``config.yaml``; not the MCAP log) of each CAMPAIGN folder of RUNS_DIR (default: every
one) to RAW_DIR/CAMPAIGN/, replacing what was there for that campaign, and rewrites
RAW_DIR/README.md, the index. Prints one line per campaign and the index's path. A
missing RUNS_DIR, or a named campaign without a finished job, is one line on stderr and
exit status 2, with nothing copied.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dicpp.cli._help import plain_help
from dicpp.errors import refusing

__all__ = ["main"]


def _parser(prog: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=prog, description=(
        "Copy the record of every finished job of the campaigns into the raw rows."))
    p.add_argument("runs_dir", type=Path, help="the campaigns' folders (results/runs)")
    p.add_argument("raw_dir", type=Path, help="where their records go (results/raw)")
    p.add_argument("campaigns", nargs="*", metavar="CAMPAIGN",
                   help="campaign folders to publish (default: every one with a finished job)")
    return plain_help(p)


@refusing
def main(argv: list[str] | None = None, prog: str = "dicpp publish") -> int:
    """Run the command line (named ``prog`` in its help and errors); return the exit status."""
    args = _parser(prog).parse_args(argv)
    from dicpp.campaign.publish import INDEX_FILE, publish

    done = publish(args.runs_dir, args.raw_dir, args.campaigns or None)
    for p in done:
        kept = f" ({len(p.kept)} more kept from before)" if p.kept else ""
        print(f"{p.campaign}: {len(p.jobs)} jobs -> {p.path}{kept}")
    print(args.raw_dir / INDEX_FILE)
    return 0
