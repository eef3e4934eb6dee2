"""`make bench` sections 3 and 4: Theta* against scipy's Dijkstra; sensing kernel against its twin.

Section 3 builds the 26-connected graph of the free voxels with exactly the moves of
`dicpp.geometry.grid.VoxelGrid.moves` (bit n of a voxel's mask is the straight move to
``OFFSETS[n]``, free by the shared segment test), each edge weighted by its Euclidean
length in cell units (levels at their altitudes ``env.z``), and runs
``scipy.sparse.csgraph.dijkstra`` from the same sources as
`dicpp.geometry.thetastar.theta_star`. Any-angle paths use the same free segments, so
Theta* is never longer than the 26-connected shortest path (checked on every voxel).

Section 4 computes the coverage sets of a small map with the compiled kernel and with
its plain-Python reference (``coverage(..., kernel="python")``) and checks that both
give the same matrix; then, on the built-in maps (`walk_row`), the compiled kernel's
rays cast from per-offset test lists against one walk per ray (the former kernel, kept
as `dicpp.geometry._sensing_kernels._coverage_csr_exact`), every level, same arrays,
same process, checking that both give the same CSR arrays; and (`words_row`) the
lists evaluated one viewpoint at a time (the kernel before the bit-parallel one,
`_coverage_csr_lists`) against ``coverage_csr`` as `dicpp.geometry.sensing.coverage`
calls it (64 viewpoints of a row word at once), on the built-in maps, a 100 x 100 tile
of A (`studies.scale.scaled_map`) and a generated dense city (`city_map`).
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from dicpp.geometry import _sensing_kernels
from dicpp.geometry.grid import (
    OFFSETS,  # the meaning of the move-mask bits
    voxel_grid,
)
from dicpp.geometry.sensing import coverage, ground_radius
from dicpp.geometry.thetastar import theta_star
from dicpp.world import Environment

__all__ = [
    "city_map", "crop", "dijkstra_graph", "sensing_row", "thetastar_row", "walk_row",
    "words_row",
]


def dijkstra_graph(env: Environment) -> sp.csr_matrix:
    """Directed CSR graph over the flat voxel indices: every free 26-neighbour move.

    Examples
    --------
    >>> env = Environment(np.zeros((2, 1, 2), bool), [0, 2], cell_m=2.0)
    >>> G = dijkstra_graph(env)                  # 4 voxels, every pair adjacent
    >>> G.nnz, round(float(G[0, 3]), 6)          # (0,0,0) -> (1,0,1): sqrt(1 + 1)
    (12, 1.414214)
    """
    grid = voxel_grid(env)
    nk, nr, nc = grid.shape
    moves = np.asarray(grid.moves).astype(np.int64)
    k, i, j = np.indices(grid.shape)
    src, dst, w = [], [], []
    for bit, (dk, di, dj) in enumerate(OFFSETS.tolist()):
        on = (moves >> bit) & 1 == 1
        kk, ii, jj = k[on], i[on], j[on]
        src.append(np.ravel_multi_index((kk, ii, jj), grid.shape))
        dst.append(np.ravel_multi_index((kk + dk, ii + di, jj + dj), grid.shape))
        dz = grid.z[kk + dk] - grid.z[kk]
        w.append(np.sqrt(di * di + dj * dj + dz * dz))
    n = nk * nr * nc
    src, dst, w = (np.concatenate(a) for a in (src, dst, w))
    return sp.csr_matrix((w, (src, dst)), shape=(n, n))


def random_sources(env: Environment, n: int, seed: int) -> np.ndarray:
    """The depot and ``n - 1`` distinct random free voxels at levels >= 1."""
    rng = np.random.default_rng(seed)
    free = np.argwhere(~env.occ[1:]) + np.array([1, 0, 0])
    pick = free[rng.choice(len(free), size=n - 1, replace=False)]
    return np.concatenate([[[0, *env.depot]], pick]).astype(np.int64)


def _median_time(fn, repeats: int):
    times, out = [], None
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def thetastar_row(env: Environment, n_sources: int = 8, repeats: int = 3, seed: int = 0) -> dict:
    """Per-source times of Theta* and scipy's Dijkstra, and their lengths on every voxel."""
    theta_star(env, (0, *env.depot))  # warm-up: compile or load the kernels, build the grid
    t_graph, G = _median_time(lambda: dijkstra_graph(env), 1)
    shape = env.occ.shape
    t_theta, t_dij, excess, worst, reached = [], [], [], 0.0, 0
    for src in random_sources(env, n_sources, seed):
        flat = int(np.ravel_multi_index(tuple(src), shape))
        t, res = _median_time(lambda s=tuple(src): theta_star(env, s), repeats)
        t_theta.append(t)
        t, d = _median_time(lambda f=flat: dijkstra(G, directed=True, indices=f), repeats)
        t_dij.append(t)
        g = res.g.reshape(-1)
        ok = np.isfinite(g) & np.isfinite(d) & (g > 0)
        if not np.array_equal(np.isfinite(g), np.isfinite(d)):
            raise AssertionError(f"source {tuple(src)}: Theta* and Dijkstra reach different voxels")
        worst = max(worst, float((g[ok] - d[ok]).max()))
        excess.append(d[ok] / g[ok] - 1.0)
        reached += int(ok.sum())
    ex = np.concatenate(excess)
    return {
        "map": env.name, "shape": list(shape), "free_voxels": int((~env.occ).sum()),
        "edges": int(G.nnz), "sources": n_sources, "pairs": reached,
        "graph_seconds": t_graph,
        "theta_seconds": statistics.median(t_theta), "dijkstra_seconds": statistics.median(t_dij),
        "dijkstra_excess_mean": float(ex.mean()), "dijkstra_excess_max": float(ex.max()),
        "theta_minus_dijkstra_max": worst, "theta_never_longer": bool(worst <= 1e-9),
    }  # fmt: skip


def crop(env: Environment, rows: int, cols: int) -> Environment:
    """The top-left ``rows x cols`` window of ``env`` (same levels and cell size).

    Examples
    --------
    >>> env = Environment(np.zeros((2, 5, 6), bool), [0, 2], cell_m=2.0)
    >>> crop(env, 3, 4).occ.shape
    (2, 3, 4)
    """
    return Environment(
        np.array(env.occ[:, :rows, :cols]), np.array(env.heights_m), cell_m=env.cell_m,
        depot=env.depot, name=f"{env.name}[:{rows},:{cols}]",
    )  # fmt: skip


def sensing_row(env: Environment, alpha_deg: float, levels, repeats: int = 3) -> dict:
    """Compiled and reference coverage of ``levels`` at ``alpha_deg``: times, equal output."""
    coverage(env, levels[0], alpha_deg)  # warm-up: compile or load the kernel
    t_fast, fast = _median_time(lambda: [coverage(env, k, alpha_deg) for k in levels], repeats)
    t_ref, ref = _median_time(
        lambda: [coverage(env, k, alpha_deg, kernel="python") for k in levels], 1
    )
    equal = all(
        a.matrix.shape == b.matrix.shape and (a.matrix != b.matrix).nnz == 0
        for a, b in zip(fast, ref, strict=True)
    )
    return {
        "map": env.name, "shape": list(env.occ.shape), "alpha_deg": float(alpha_deg),
        "levels": [int(k) for k in levels], "rays_seen": int(sum(c.matrix.nnz for c in fast)),
        "kernel_seconds": t_fast, "reference_seconds": t_ref, "equal": bool(equal),
    }  # fmt: skip


def walk_row(env: Environment, alpha_deg: float, repeats: int = 3) -> dict:
    """Coverage of every level from test lists against one walk per ray: times, equal CSR.

    Both run the kernels on the same arrays in one process (compiled beforehand by a
    warm-up call each), alternately, so that a load on the machine falls on both; each
    figure is the median over ``repeats`` of all levels together.

    Examples
    --------
    >>> env = Environment(np.zeros((3, 6, 6), bool), [0, 2, 4], cell_m=2.0)
    >>> row = walk_row(env, 60.0, repeats=1)
    >>> row["equal"], row["pairs_seen"] > 0
    (True, True)
    """
    grid = voxel_grid(env)
    ground = np.argwhere(env.free_ground).astype(np.int64)
    gidx = np.full(env.shape, -1, dtype=np.int64)
    gidx[ground[:, 0], ground[:, 1]] = np.arange(len(ground))
    calls = [
        (np.argwhere(~env.occ[k]).astype(np.int64), float(env.z[k]),
         ground_radius(env, k, alpha_deg))
        for k in range(1, env.n_levels)
    ]  # fmt: skip

    def run(fn):
        return [fn(grid.colmask, grid.zlo, grid.zhi, vp, z, r, gidx) for vp, z, r in calls]

    for fn in (_sensing_kernels.coverage_csr, _sensing_kernels._coverage_csr_exact):
        fn(grid.colmask, grid.zlo, grid.zhi, calls[0][0][:8], calls[0][1], calls[0][2], gidx)
    walk_times, list_times = [], []
    for _ in range(max(1, repeats)):
        t, walk = _median_time(lambda: run(_sensing_kernels._coverage_csr_exact), 1)
        walk_times.append(t)
        t, lists = _median_time(lambda: run(_sensing_kernels.coverage_csr), 1)
        list_times.append(t)
    t_walk, t_lists = statistics.median(walk_times), statistics.median(list_times)
    equal = all(
        np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
        for a, b in zip(lists, walk, strict=True)
    )
    return {
        "map": env.name, "shape": list(env.occ.shape), "alpha_deg": float(alpha_deg),
        "pairs_seen": int(sum(len(c[1]) for c in lists)),
        "walk_seconds": t_walk, "lists_seconds": t_lists, "equal": bool(equal),
    }  # fmt: skip


def city_map(n: int, seed: int = 0, levels: int = 6) -> Environment:
    """A dense n x n city: solid blocks of 1 to 5 levels on 30-50 % of the ground, and
    roofed sheds (an occupied slab over free ground) between them.

    Examples
    --------
    >>> env = city_map(40, seed=1)
    >>> env.occ.shape, bool(0.25 < env.occ[0].mean() < 0.6), bool((env.occ[2] & ~env.occ[0]).any())
    ((6, 40, 40), True, True)
    """
    rng = np.random.default_rng(seed)
    occ = np.zeros((levels, n, n), bool)
    target = rng.uniform(0.3, 0.5)
    while occ[0].mean() < target:
        h, w = rng.integers(2, 8, size=2)
        i, j = rng.integers(0, n - 1, size=2)
        occ[: int(rng.integers(2, levels)), i : i + h, j : j + w] = True
    for _ in range(max(1, n * n // 200)):  # sheds: a roof at one level, free below
        h, w = rng.integers(2, 5, size=2)
        i, j = rng.integers(0, n - 1, size=2)
        k = int(rng.integers(1, levels - 1))
        if not occ[0, i : i + h, j : j + w].any():
            occ[k, i : i + h, j : j + w] = True
    occ[:, 0, 0] = False  # the depot
    return Environment(occ, np.arange(levels, dtype=float), cell_m=2.0, name=f"city{n}")


def words_row(env: Environment, alpha_deg: float, repeats: int = 3) -> dict:
    """Every level's coverage: the lists one viewpoint at a time against 64 at once.

    As `walk_row`: the same arrays, both kernels warmed up, alternating runs in one
    process, medians over ``repeats`` of all levels together; the same CSR checked.

    Examples
    --------
    >>> env = Environment(np.zeros((3, 6, 6), bool), [0, 2, 4], cell_m=2.0)
    >>> row = words_row(env, 60.0, repeats=1)
    >>> row["equal"], row["pairs_seen"] > 0
    (True, True)
    """
    grid = voxel_grid(env)
    ground = np.argwhere(env.free_ground).astype(np.int64)
    gidx = np.full(env.shape, -1, dtype=np.int64)
    gidx[ground[:, 0], ground[:, 1]] = np.arange(len(ground))
    calls = [
        (np.argwhere(~env.occ[k]).astype(np.int64), float(env.z[k]),
         ground_radius(env, k, alpha_deg))
        for k in range(1, env.n_levels)
    ]  # fmt: skip
    kernels = {
        "lists": _sensing_kernels._coverage_csr_lists, "words": _sensing_kernels.coverage_csr
    }

    def run(fn):
        return [fn(grid.colmask, grid.zlo, grid.zhi, vp, z, r, gidx) for vp, z, r in calls]

    for fn in kernels.values():
        fn(grid.colmask, grid.zlo, grid.zhi, calls[0][0][:64], calls[0][1], calls[0][2], gidx)
    times: dict = {k: [] for k in kernels}
    out: dict = {}
    for _ in range(max(1, repeats)):
        for name, fn in kernels.items():
            t, out[name] = _median_time(lambda fn=fn: run(fn), 1)
            times[name].append(t)
    equal = all(
        np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[1].dtype == b[1].dtype
        for a, b in zip(out["lists"], out["words"], strict=True)
    )
    return {
        "map": env.name, "shape": list(env.occ.shape), "alpha_deg": float(alpha_deg),
        "occupied_ground": float(env.occ[0].mean()),
        "pairs_seen": int(sum(len(c[1]) for c in out["words"])),
        "lists_seconds": statistics.median(times["lists"]),
        "words_seconds": statistics.median(times["words"]), "equal": bool(equal),
    }  # fmt: skip
