"""One way to make a HiGHS solver: silent, single-threaded, seeded (shared by every engine).

The TSP's branch and cut (`dicpp.tsp`) and the exact Art Gallery cover
(`dicpp.planning.setcover`) both solve with ``highspy``; results must repeat and the
library must not print, so every ``Highs`` they use comes from `new_highs`:

* HiGHS prints a copyright banner from C on its first construction in a process,
  before any option can be set, so stdout's file descriptor points at /dev/null for
  that one construction;
* one thread, because HiGHS's parallel parts may take different paths under load;
  HiGHS keeps one task scheduler per process, sized by the first solve, and a solve
  with ``threads=1`` under a scheduler sized differently refuses to run ("Not Set"),
  so the scheduler is rebuilt for one thread;
* a fixed ``random_seed``.

Examples
--------
>>> h = new_highs(seed=3)
>>> h.getOptionValue("threads")[1], h.getOptionValue("random_seed")[1]
(1, 3)
"""

from __future__ import annotations

import os
import sys

__all__ = ["available", "new_highs"]

_banner_silenced = False


def available() -> bool:
    """True when highspy can be imported."""
    try:
        import highspy  # noqa: F401
    except ImportError:
        return False
    return True


def new_highs(seed: int = 0):
    """A silent, one-thread ``highspy.Highs`` with ``random_seed`` set (module docstring)."""
    global _banner_silenced
    import highspy

    if _banner_silenced:
        h = highspy.Highs()
    else:
        sys.stdout.flush()
        saved, devnull = os.dup(1), os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 1)
            h = highspy.Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
            os.close(devnull)
        _banner_silenced = True
    h.setOptionValue("output_flag", False)
    h.setOptionValue("threads", 1)
    h.setOptionValue("random_seed", int(seed) % 2_147_483_647)
    highspy.Highs.resetGlobalScheduler(True)
    return h
