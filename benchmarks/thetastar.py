"""Benchmark of Theta* on a 6 x 80 x 70 grid (built-in map B, or a synthetic stand-in).

Prints median wall-clock times (numba compilation excluded by a warm-up):

* one single-source Basic Theta* over the whole grid (target < 20 ms),
* all pairs among 300 random free points at levels 1..5 plus the depot, on
  2 threads, via `dicpp.geometry.thetastar.distance_matrix` (target < 3 s),
* the same for the 26-connected Dijkstra, for comparison,
* how much longer 26-connected paths are than Theta* paths, and how asymmetric
  the raw Theta* distances are.

With ``--thesis-tables`` it times `distance_matrix` instead on the point sets of the
faithful campaign's 60-deg tables (A, B, C; zone and whole map), recorded in
``benchmarks/data/thesis_table_points.npz``: median wall-clock and CPU seconds (CPU
time shows the work when other processes share the cores).

Run: ``python -m benchmarks.thetastar [--map B] [--points 300] [--repeats 3]
[--thesis-tables]``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numba
import numpy as np

from dicpp.campaign.provenance import machine
from dicpp.geometry import _theta_kernels as tk
from dicpp.geometry.grid import VoxelGrid, voxel_grid
from dicpp.geometry.thetastar import distance_matrix, theta_star
from dicpp.world import Environment


def synthetic_map(seed: int = 0, shape=(6, 80, 70), ground_fill: float = 0.3) -> Environment:
    """Random boxes on about ``ground_fill`` of the ground; level 1 equals level 0."""
    rng = np.random.default_rng(seed)
    nk, nr, nc = shape
    occ = np.zeros(shape, bool)
    while occ[0].mean() < ground_fill:
        h, w = rng.integers(2, 10, size=2)
        i, j = rng.integers(0, nr - h), rng.integers(0, nc - w)
        top = rng.integers(2, nk + 1)
        occ[:top, i : i + h, j : j + w] = True
    occ[:, :2, :2] = False  # the depot corner
    return Environment(occ, [2.0 * k for k in range(nk)], cell_m=2.0, name="synthetic")


def load_map(name: str) -> Environment:
    if name == "synthetic":
        return synthetic_map()
    try:
        from dicpp.world.builtin import load_builtin
    except ImportError:
        return synthetic_map()
    return load_builtin(name)


def random_points(env: Environment, n: int, seed: int) -> np.ndarray:
    """The depot (level 0) followed by ``n`` random free voxels at levels 1..K-1."""
    rng = np.random.default_rng(seed)
    free = np.argwhere(~env.occ[1:]) + [1, 0, 0]
    pick = free[rng.choice(len(free), size=n, replace=False)]
    return np.vstack([[0, *env.depot], pick]).astype(np.int64)


def dijkstra_matrix(env: Environment, points: np.ndarray) -> np.ndarray:
    grid = voxel_grid(env)
    flat = np.ravel_multi_index(tuple(points.T), grid.shape).astype(np.int64)
    d, _ = tk.dijkstra26_rows(grid.moves, grid.z, tk.OFFSETS, flat, flat)
    return d


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def run(
    map_name: str = "B", n_points: int = 300, repeats: int = 3, seed: int = 0, threads: int = 2
) -> dict:
    """Measure and return the figures (seconds, ratios) as a dict."""
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    env = load_map(map_name)
    t0 = time.perf_counter()
    grid = voxel_grid(env)  # move masks: once per environment, cached
    _ = grid.moves
    first_grid = time.perf_counter() - t0
    t0 = time.perf_counter()
    _ = VoxelGrid.build(env).moves  # the same, uncached
    grid_s = time.perf_counter() - t0
    points = random_points(env, n_points, seed)
    # Warm-up: compile (or load from cache) every kernel on the real grid.
    theta_star(env, tuple(points[0]))
    distance_matrix(env, points[:3])
    dijkstra_matrix(env, points[:3])
    grid_flat = np.ravel_multi_index(tuple(points[0]), grid.shape)
    tk.dijkstra26_from(grid.moves, grid.z, tk.OFFSETS, grid_flat)

    rng = np.random.default_rng(seed + 1)
    sources = points[rng.choice(len(points), size=min(25, len(points)), replace=False)]
    single, single_dij = [], []
    for src in sources:
        t0 = time.perf_counter()
        theta_star(env, tuple(src))
        single.append(time.perf_counter() - t0)
        flat = np.ravel_multi_index(tuple(src), grid.shape)
        t0 = time.perf_counter()
        tk.dijkstra26_from(grid.moves, grid.z, tk.OFFSETS, flat)
        single_dij.append(time.perf_counter() - t0)

    all_pairs, dm = median_time(lambda: distance_matrix(env, points), repeats)
    all_dij, d26 = median_time(lambda: dijkstra_matrix(env, points), repeats)
    raw = distance_matrix(env, points, symmetrize="none").D

    off = ~np.eye(len(points), dtype=bool) & np.isfinite(dm.D) & (dm.D > 0)
    excess = d26[off] / dm.D[off] - 1.0
    lo = np.minimum(raw, raw.T)[off]
    asym = np.abs(raw - raw.T)[off] / lo
    return {
        "map": env.name,
        "shape": env.occ.shape,
        "free_voxels": int((~env.occ).sum()),
        "points": len(points),
        "threads": numba.get_num_threads(),
        "grid_first_s": first_grid,
        "grid_s": grid_s,
        "single_theta_s": float(np.median(single)),
        "single_dijkstra_s": float(np.median(single_dij)),
        "all_pairs_theta_s": all_pairs,
        "all_pairs_dijkstra_s": all_dij,
        "excess_mean": float(excess.mean()),
        "excess_max": float(excess.max()),
        "excess_min": float(excess.min()),
        "asym_mean": float(asym.mean()),
        "asym_max": float(asym.max()),
        "unreachable_pairs": int((~np.isfinite(dm.D)).sum()),
        "path_nodes": int(dm._nodes.size),
    }


def report(r: dict) -> str:
    cores, cpu = machine()
    return "\n".join(
        [
            f"machine: nproc={cores}, CPU {cpu}, numba {numba.__version__}, "
            f"{r['threads']} thread(s); load avg {os.getloadavg()[0]:.2f} (cores are shared)",
            f"map {r['map']} {r['shape'][0]}x{r['shape'][1]}x{r['shape'][2]}, "
            f"{r['free_voxels']} free voxels, {r['points']} points (depot + random at levels 1..)",
            f"move masks (once per environment): {r['grid_s'] * 1e3:.1f} ms",
            f"single-source Basic Theta*, median: {r['single_theta_s'] * 1e3:.1f} ms "
            "(target < 20 ms)",
            f"single-source Dijkstra26, median:   {r['single_dijkstra_s'] * 1e3:.1f} ms",
            f"all pairs Theta* (distance_matrix, with paths), median: "
            f"{r['all_pairs_theta_s']:.2f} s (target < 3 s)",
            f"all pairs Dijkstra26, median: {r['all_pairs_dijkstra_s']:.2f} s",
            f"Dijkstra26 path length over Theta*: mean +{r['excess_mean'] * 100:.1f} %, "
            f"max +{r['excess_max'] * 100:.1f} %, min {r['excess_min'] * 100:+.2g} % "
            "(>= 0 up to rounding: Theta* <= Dijkstra26)",
            f"Theta* asymmetry |d(a,b) - d(b,a)| / min: mean {r['asym_mean'] * 100:.2f} %, "
            f"max {r['asym_max'] * 100:.1f} %; unreachable pairs {r['unreachable_pairs']}",
        ]
    )


THESIS_POINTS = Path(__file__).parent / "data" / "thesis_table_points.npz"


def thesis_tables(repeats: int = 3, threads: int = 2) -> dict[str, dict]:
    """Median wall and CPU seconds of `distance_matrix` on each recorded thesis table."""
    from dicpp.world.builtin import load_builtin

    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    out = {}
    with np.load(THESIS_POINTS) as f:
        sets = {name: f[name].astype(np.int64) for name in f.files}
    for name, pts in sets.items():
        env = load_builtin(name[0])
        distance_matrix(env, pts[:8])  # warm-up: kernels and the move masks
        wall, cpu = [], []
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            distance_matrix(env, pts)
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        out[name] = {"points": len(pts), "wall_s": float(np.median(wall)),
                     "cpu_s": float(np.median(cpu))}  # fmt: skip
    return out


def tables_report(r: dict[str, dict]) -> str:
    cores, cpu = machine()
    lines = [f"machine: nproc={cores}, CPU {cpu}, numba {numba.__version__}, "
             f"{numba.get_num_threads()} thread(s); load avg {os.getloadavg()[0]:.2f}"]
    for name, t in r.items():
        lines.append(f"{name}: {t['points']} points, distance_matrix median "
                     f"{t['wall_s']:.2f} s wall, {t['cpu_s']:.2f} s CPU")
    return "\n".join(lines)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.thetastar",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--map", default="B", help="built-in map name, or 'synthetic'")
    ap.add_argument("--points", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--thesis-tables", action="store_true",
                    help="time distance_matrix on the recorded 60-deg thesis tables")
    args = ap.parse_args(argv)
    if args.thesis_tables:
        print(tables_report(thesis_tables(args.repeats, args.threads)))
        return
    print(report(run(args.map, args.points, args.repeats, args.seed, args.threads)))


if __name__ == "__main__":
    main()
