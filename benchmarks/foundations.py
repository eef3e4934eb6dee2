"""Benchmark of the step-1 kernels on environment B: coverage sets and Theta*.

Run with ``python -m benchmarks.foundations`` (not part of ``make bench``). Prints a
Markdown table of median wall times (numba compilation excluded by a warm-up)
and the machine it ran on. The bars (the project's targets): coverage sets of all levels in
under 0.5 s at alpha = 60 deg and 5 s at 85 deg; one single-source Theta* in
under 20 ms; all pairs among 300 points in under 3 s on two cores.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numba
import numpy as np

from dicpp.campaign.provenance import machine
from dicpp.geometry.sensing import coverage_levels
from dicpp.geometry.thetastar import distance_matrix, theta_star
from dicpp.world.builtin import load_builtin


def median_time(fn, repeats: int) -> tuple[float, object]:
    out = fn()  # warm-up: compile and fill caches
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def random_points(env, n: int, seed: int) -> np.ndarray:
    """The depot plus n - 1 distinct random free voxels at levels >= 1."""
    rng = np.random.default_rng(seed)
    free = np.argwhere(~env.occ[1:]) + np.array([1, 0, 0])
    pick = free[rng.choice(len(free), size=n - 1, replace=False)]
    depot = np.array([[0, *env.depot]])
    return np.concatenate([depot, pick])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.foundations",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="B")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--points", type=int, default=300)
    args = ap.parse_args(argv)

    env = load_builtin(args.env)
    rows = []
    for alpha, bar in ((60.0, 0.5), (85.0, 5.0)):
        t, covs = median_time(lambda a=alpha: coverage_levels(env, a), args.repeats)
        nnz = sum(c.matrix.nnz for c in covs.values())
        rows.append((f"coverage sets, all levels, alpha = {alpha:g} deg", t, bar, f"{nnz:,} pairs"))

    sources = random_points(env, 21, seed=1)
    single = []
    for k, i, j in sources:
        theta_star(env, (k, i, j))  # warm-up
        t = time.perf_counter()
        theta_star(env, (k, i, j))
        single.append(time.perf_counter() - t)
    t_single = statistics.median(single)
    rows.append(("single-source Theta*, all voxels", t_single, 0.020, f"{len(single)} sources"))

    pts = random_points(env, args.points, seed=2)
    t, dm = median_time(lambda: distance_matrix(env, pts), max(1, args.repeats // 2))
    rows.append((f"Theta* distance matrix, {args.points} points", t, 3.0, f"{len(pts)} points"))

    free_voxels = int((~env.occ).sum())
    cores, cpu = machine()
    print(f"# dicpp step-1 benchmark, environment {env.name}")
    print(
        f"machine: {cores} cores, {cpu}, Python {platform.python_version()}, "
        f"numba {numba.__version__} with {numba.get_num_threads()} threads; "
        f"grid {env.n_levels} x {env.shape[0]} x {env.shape[1]}, {free_voxels:,} free voxels, "
        f"{int(env.free_ground.sum()):,} free ground cells"
    )
    print()
    print("| measurement | median | bar | size |")
    print("|---|---|---|---|")
    for name, t, bar, size in rows:
        ok = "ok" if t < bar else "MISSED"
        print(f"| {name} | {t * 1000:.1f} ms | < {bar * 1000:g} ms ({ok}) | {size} |")


if __name__ == "__main__":
    main()
