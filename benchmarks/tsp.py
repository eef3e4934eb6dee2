"""Benchmark of the TSP engines: time and certified gap per method, as a Markdown table.

Instances: random Euclidean points in a 70 x 70 square, and "grid" instances shaped
like dicpp's covering points: free cells of an 80 x 70 grid with rectangular buildings,
distances = 8-connected shortest paths around the buildings (many equal distances).

Engines side by side: the deterministic ILS (``heuristic``), the old clock-stopped
fast_tsp (``fast_tsp``, 2 s clock, as the default once ran it), ``highs`` and
``gurobi`` under their default work limits (``--highs-limit`` adds a clock safety net),
and ``certified``. The ``repeat`` column says whether a second run of ``certified`` gave the same
tour and bound (it must, without a clock).

Run:  ``make bench-tsp`` or ``python -m benchmarks.tsp [--seeds 3] [--highs-limit 60]``
(long: the exact columns run up to their limits on the larger sizes). Writes
``results/bench/tsp.md`` (atomically) and prints the same table.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from dicpp._atomic import write_text_atomic
from dicpp.campaign.provenance import machine
from dicpp.tsp import TspSettings, solve_tsp

SIZES = (30, 63, 100, 150, 250, 400)
OUT = Path(__file__).resolve().parents[1] / "results" / "bench" / "tsp.md"


def euclid_instance(n: int, seed: int) -> np.ndarray:
    P = np.random.default_rng(seed).random((n, 2)) * 70.0
    return np.linalg.norm(P[:, None] - P[None], axis=-1)


def grid_instance(n: int, seed: int, rows: int = 70, cols: int = 80) -> np.ndarray:
    rng = np.random.default_rng(seed)
    occ = np.zeros((rows, cols), dtype=bool)
    for _ in range(14):
        h, w = rng.integers(4, 14, size=2)
        i, j = rng.integers(0, rows - h), rng.integers(0, cols - w)
        occ[i : i + h, j : j + w] = True
    occ[0, 0] = False  # the depot cell
    idx = -np.ones((rows, cols), dtype=np.int64)
    free = np.argwhere(~occ)
    idx[free[:, 0], free[:, 1]] = np.arange(len(free))
    src, dst, w = [], [], []
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        for i, j in free:
            a, b = i + di, j + dj
            if 0 <= a < rows and 0 <= b < cols and not occ[a, b]:
                # diagonal moves only when both side cells are free (no corner cutting)
                if di and dj and (occ[i, b] or occ[a, j]):
                    continue
                src.append(idx[i, j])
                dst.append(idx[a, b])
                w.append(np.hypot(di, dj))
    G = coo_matrix((w, (src, dst)), shape=(len(free),) * 2).tocsr()
    _, lab = connected_components(G, directed=False)
    pool = np.flatnonzero(lab == lab[idx[0, 0]])
    pool = pool[pool != idx[0, 0]]
    nodes = np.concatenate([[idx[0, 0]], rng.choice(pool, size=n - 1, replace=False)])
    D = dijkstra(G, directed=False, indices=nodes)[:, nodes]
    return (D + D.T) / 2


def run(seeds: int, highs_limit: float | None, sizes) -> str:
    methods = [
        ("fast_tsp", dict(method="heuristic", time_limit=2.0,
                          settings=TspSettings(heuristic="fast_tsp"))),
        ("heuristic", dict(method="heuristic")),
        ("gurobi", dict(method="gurobi")),
        ("highs", dict(method="highs", time_limit=highs_limit)),
        ("certified", dict(method="certified")),
    ]
    cores, cpu = machine()
    lines = [
        f"Machine: {cores} cores, {cpu}, Python {platform.python_version()}; "
        "other jobs shared the cores while this ran.",
        f"Medians over {seeds} seeds of wall time (s) and certified gap "
        "((cost - bound) / bound, %); `opt` = proven optimal / runs; `vs fast_tsp` = median "
        "of (heuristic cost / fast_tsp cost - 1), %. `fast_tsp` stops on a 2 s clock "
        "(not reproducible); the others on their default work limits (TspSettings()), "
        f"`highs` with a {highs_limit} s clock safety net. `gurobi` beyond the pip licence "
        "(n >= 64) falls back to the heuristic tour with its bound. `repeat`: runs of "
        "`certified` whose second run gave the same tour and bound.",
        "",
        "| instance | n | " + " | ".join(f"{m} s | {m} gap % | {m} opt" for m, _ in methods)
        + " | vs fast_tsp % | repeat |",
        "|---|---|" + "---|---|---|" * len(methods) + "---|---|",
    ]
    for shape, make in (("euclid", euclid_instance), ("grid", grid_instance)):
        for n in sizes:
            cells = []
            costs: dict[str, list[float]] = {}
            same = 0
            for name, kw in methods:
                ts, gaps, opts = [], [], 0
                for s in range(seeds):
                    D = make(n, 1000 * n + s)
                    r = solve_tsp(D, seed=s, **kw)
                    costs.setdefault(name, []).append(r.cost)
                    if name == "certified":
                        r2 = solve_tsp(D, seed=s, **kw)
                        same += bool(np.array_equal(r.order, r2.order)
                                     and r.lower_bound == r2.lower_bound)
                    ts.append(r.seconds)
                    gaps.append(100 * r.gap)
                    opts += r.optimal
                    print(
                        f"  {shape} n={n} seed={s} {name}: {r.seconds:.2f} s, "
                        f"gap {100 * r.gap:.3f} %, {r.solver}, {r.status}",
                        flush=True,
                    )
                cells += [
                    f"{statistics.median(ts):.2f}",
                    f"{statistics.median(gaps):.3f}",
                    f"{opts}/{seeds}",
                ]
            rel = [100 * (h / f - 1) for h, f in zip(costs["heuristic"], costs["fast_tsp"],
                                                        strict=True)]
            cells += [f"{statistics.median(rel):+.3f}", f"{same}/{seeds}"]
            lines.append(f"| {shape} | {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.tsp",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--highs-limit", type=float, default=None,
                    help="clock safety net of the highs column, seconds (default none)")
    ap.add_argument("--sizes", type=int, nargs="*", default=list(SIZES))
    ap.add_argument("--out", type=Path, default=OUT)
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    table = run(a.seeds, a.highs_limit, a.sizes)
    table += f"\nTotal benchmark time: {time.perf_counter() - t0:.0f} s.\n"
    write_text_atomic(a.out, table)
    print()
    print(table)


if __name__ == "__main__":
    main()
