"""Compile every numba kernel ahead of the first job: ``python -m dicpp.campaign.compile``.

numba compiles a kernel on its first call and keeps the machine code in the cache of
`dicpp._jit` (a directory keyed by the kernel sources). A fresh checkout has no such
cache, so its first campaign would spend about half a minute per worker compiling the
same kernels side by side. ``make setup`` runs this module once after installing the
dependencies, so compiling belongs to setting up, like building the virtual
environment, and a campaign loads ready kernels.

It plans a toy divided map with every method (sensing, Art Gallery, Theta*, the three
merges and their re-optimised variants, the whole-map baseline, tour validation) and
solves a small TSP with every engine path (iterated local search, Held–Karp bound, HiGHS
cuts), so each kernel is compiled with the argument types the planner gives it.

Examples
--------
>>> seconds = compile_kernels()
>>> seconds >= 0.0
True
"""

from __future__ import annotations

import argparse
import logging
import time

import numpy as np

from dicpp.geometry import _sensing_kernels as _sk
from dicpp.geometry import _theta_kernels as _tk
from dicpp.geometry.grid import voxel_grid
from dicpp.planning.configuration import plan_configuration, whole_map_row
from dicpp.planning.context import planning_context
from dicpp.planning.options import ALL_MERGES
from dicpp.planning.tour import validate
from dicpp.tsp import solve_tsp
from dicpp.world.environment import Division, Environment, Zone

__all__ = ["compile_kernels", "main", "toy_map"]


def toy_map() -> Environment:
    """Two zones ``w`` and ``e`` over three levels, with a pillar that hides points from each
    other: the map every warm-up plans (this module, and `dicpp.campaign.job` before a job)."""
    occ = np.zeros((3, 6, 8), bool)
    occ[:2, 2:4, 3] = True
    west = np.zeros((6, 8), bool)
    west[:, :4] = True
    div = Division((Zone("w", 1, west), Zone("e", 1, ~west)))
    return Environment(occ, [0, 2, 4], cell_m=2.0, division=div)


def _plan_every_method(env: Environment) -> None:
    ctx = planning_context(env, 60.0)
    for merge in ALL_MERGES:  # the _opt merges run the local-search descent too
        res = plan_configuration(env, 60.0, merge, ctx=ctx)
        for tour in res.tours.values():
            validate(env, tour, env.free_ground, alpha_deg=60.0)
    whole_map_row(env, 60.0)
    grid = voxel_grid(env)
    _tk.dijkstra26_from(grid.moves, grid.z, _tk.OFFSETS, 0)
    # both evaluations of the sensing lists, whichever `coverage` picked on the toy levels
    gidx = np.where(env.free_ground, np.cumsum(env.free_ground).reshape(env.shape) - 1, -1)
    vp = np.argwhere(~env.occ[2]).astype(np.int64)
    for cast in (_sk._coverage_csr_words, _sk._coverage_csr_lists):
        cast(grid.colmask, grid.zlo, grid.zhi, vp, float(env.z[2]), 3.0, gidx.astype(np.int64))


def _solve_every_engine() -> None:
    pts = np.random.default_rng(0).random((70, 2))
    D = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    solve_tsp(D, method="highs", seed=0)


def compile_kernels() -> float:
    """Load or compile every kernel in this process; returns the seconds it took."""
    t0 = time.perf_counter()
    quiet = logging.getLogger("dicpp")
    level = quiet.level
    quiet.setLevel(logging.WARNING)  # the toy plans are no part of any job
    try:
        _plan_every_method(toy_map())
        _solve_every_engine()
    finally:
        quiet.setLevel(level)
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    """Command line: compile, then print where the kernels are cached and how long it took."""
    from dicpp._jit import kernel_cache_dir

    parser = argparse.ArgumentParser(prog="python -m dicpp.campaign.compile",
                                     description=__doc__.split("\n")[0])
    parser.parse_args(argv)
    seconds = compile_kernels()
    print(f"kernels ready in {kernel_cache_dir()} ({seconds:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
