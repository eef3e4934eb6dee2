"""Where a result came from: the code version and the machine that computed it.

Recorded in every result row and ``done.json``; `code_version`'s ``source_hash``
also decides whether a stored job is still up to date (`dicpp.campaign.job`).

Examples
--------
>>> cores, cpu = machine()
>>> cores >= 1 and isinstance(cpu, str)
True
>>> sorted(code_version())
['dicpp_version', 'git_rev', 'source_hash']
"""

from __future__ import annotations

import os
import platform
import subprocess
from functools import lru_cache
from pathlib import Path

from dicpp import __version__
from dicpp.campaign.cache import PLANNING_SOURCES, code_hash

__all__ = ["RESULT_SOURCES", "code_version", "machine"]

#: Every file whose edit can change a stored result: the planning sources (the stage
#: cache's), and the modules and data files that build and write the rows, among them the
#: MCAP log's JSON schemas (``io/mcap_log/schemas/``).
RESULT_SOURCES = (*PLANNING_SOURCES, "io/**/*.py", "io/**/*.json", "campaign/**/*.py")


@lru_cache(maxsize=1)
def _git_rev() -> str:
    root = Path(__file__).resolve().parents[2]
    try:
        rev = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--", "dicpp"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""
    return rev + ("-dirty" if dirty else "")


def code_version() -> dict[str, str]:
    """``dicpp_version``, ``git_rev`` (``-dirty`` with local changes), ``source_hash``.

    ``source_hash`` covers `RESULT_SOURCES`: the planning sources and the modules and
    data files that build and write the results (`dicpp.campaign`, `dicpp.io`).
    """
    return {
        "dicpp_version": __version__,
        "git_rev": _git_rev(),
        "source_hash": code_hash(RESULT_SOURCES),
    }


@lru_cache(maxsize=1)
def machine() -> tuple[int, str]:
    """(cores, CPU model) of this machine."""
    cpu = ""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return int(os.cpu_count() or 1), cpu or platform.processor() or platform.machine()
