"""How far the thesis's greedy Art Gallery is from the fewest covering points.

    python studies/agp_gap.py                       # A, B, C at 60 and 85 deg
    python studies/agp_gap.py --envs B --fovs 85 --node-limit 1000

For every built-in map, field of view, flight level and zone (and the whole map), the
first Art Gallery call of a plan (every free ground cell of the zone that the level
sees) is solved three ways (`dicpp.planning.artgallery.set_cover`): the thesis's
``greedy``, ``reduced`` (redundant points removed, 2-for-1 swaps) and ``exact`` (the
integer programme within ``--node-limit`` branch-and-bound nodes, started from the
reduced cover). The table gives the three counts, the exact solver's proven lower
bound (at least the LP relaxation's optimum, rounded up), whether exact is proven
optimal, and the seconds of each method.

To keep the run short, exact is skipped (and says so) for a model whose presolved
size (`dicpp.planning.setcover.presolved_shape`) exceeds ``--max-model`` variables or
constraints: a count, so the same instances are skipped on every machine. At the
default 2000 (the size Gurobi's pip licence takes) the skipped ones are the whole map
at 85 deg, where HiGHS needs a minute or more per instance. Instances run in two
worker processes; on the shared 2-core machine, busy with other work (load average
4-6), the default run took 3 min 31 s wall (sensing of the 30 levels included); the
reduced cover's Python swap search (up to 9 s on a whole map at 60 deg) and Gurobi's
zone solves take most of it. Writes ``results/beyond/agp_gap.md`` and
``agp_gap.json`` atomically and prints the table.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "results" / "beyond"
METHODS = ("greedy", "reduced", "exact")


def _instances(env_name: str):
    """The map and its zones, the whole map last."""
    from dicpp.world import load_builtin

    env = load_builtin(env_name)
    return env, [*env.zones(), env.whole_zone()]


def _level(job: tuple) -> list[dict]:
    """Every zone's three covers at one (map, fov, level): one worker's share."""
    env_name, fov, level, node_limit, max_model = job
    from dicpp.geometry import coverage
    from dicpp.planning.artgallery import _as_csr, set_cover
    from dicpp.planning.setcover import presolved_shape

    env, zones = _instances(env_name)
    t0 = time.perf_counter()
    cov = coverage(env, level, fov)
    sensing = time.perf_counter() - t0
    csr = _as_csr(cov.matrix)
    rows = []
    for zone in zones:
        tgt = zone.mask[cov.ground[:, 0], cov.ground[:, 1]]
        cand = zone.mask[cov.viewpoints[:, 0], cov.viewpoints[:, 1]]
        row = {"env": env_name, "fov": fov, "level": level, "zone": zone.name,
               "targets": int(tgt.sum()), "sensing_s": sensing}  # fmt: skip
        shape = presolved_shape(csr, tgt, cand)
        row["model"] = list(shape)
        for method in METHODS:
            if method == "exact" and max(shape) > max_model:
                row.update(exact=None, bound=None, optimal=None, exact_s=None,
                           exact_solver=f"skipped: model {shape[0]} x {shape[1]}")  # fmt: skip
                continue
            t = time.perf_counter()
            r = set_cover(csr, tgt, cand, method=method, node_limit=node_limit, seed=0)
            row[f"{method}_s"] = time.perf_counter() - t
            row[method] = len(r)
            row["uncovered"] = int(r.uncovered.size)
            if method == "exact":
                row.update(bound=r.bound, optimal=bool(r.optimal), exact_solver=r.solver)
        rows.append(row)
    return rows


def _cell(v, fmt="{}"):
    return "—" if v is None else fmt.format(v)


def markdown(rows: list[dict], node_limit: int, max_model: int, seconds: float) -> str:
    """The table of ``rows`` (one line per instance) with a summary line per map and fov."""
    out = [
        "# Art Gallery: greedy against reduced and exact set covers",
        "",
        f"`python studies/agp_gap.py` (exact: node limit {node_limit}, models above "
        f"{max_model} variables or constraints skipped); {seconds:.0f} s.",
        "Counts are covering points of the zone's first Art Gallery call at the level; "
        "bound is the exact solver's proven lower bound; * = exact proven optimal.",
        "",
        "| map | fov | level | zone | targets | greedy | reduced | exact | bound | "
        "s greedy | s reduced | s exact | exact solver |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        star = "*" if r.get("optimal") else ""
        out.append(
            f"| {r['env']} | {r['fov']:g} | {r['level']} | {r['zone']} | {r['targets']} | "
            f"{r['greedy']} | {r['reduced']} | {_cell(r['exact'])}{star} | "
            f"{_cell(r['bound'])} | {r['greedy_s']:.2f} | {r['reduced_s']:.2f} | "
            f"{_cell(r['exact_s'], '{:.2f}')} | {r['exact_solver']} |"
        )
    out += ["", "## Totals over the instances exact solved", "",
            "| map | fov | instances | greedy | reduced | exact | bound | optimal |",
            "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for key in sorted({(r["env"], r["fov"]) for r in rows}):
        done = [r for r in rows if (r["env"], r["fov"]) == key and r["exact"] is not None]
        tot = {k: sum(r[k] for r in done) for k in ("greedy", "reduced", "exact", "bound")}
        n_opt = sum(bool(r["optimal"]) for r in done)
        out.append(f"| {key[0]} | {key[1]:g} | {len(done)} | {tot['greedy']} | "
                   f"{tot['reduced']} | {tot['exact']} | {tot['bound']} | {n_opt} |")  # fmt: skip
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--envs", nargs="+", default=["A", "B", "C"])
    p.add_argument("--fovs", nargs="+", type=float, default=[60.0, 85.0])
    p.add_argument("--node-limit", type=int, default=200)
    p.add_argument("--max-model", type=int, default=2000)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, default=OUT)
    args = p.parse_args(argv)
    from dicpp._atomic import write_text_atomic
    from dicpp.world import load_builtin

    jobs = [(e, f, lv, args.node_limit, args.max_model)
            for e in args.envs for f in args.fovs
            for lv in range(1, load_builtin(e).n_levels)]  # fmt: skip
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(args.workers) as pool:
        rows = [r for part in pool.map(_level, jobs, chunksize=1) for r in part]
    seconds = time.perf_counter() - t0
    text = markdown(rows, args.node_limit, args.max_model, seconds)
    args.out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(args.out / "agp_gap.md", text)
    payload = {"node_limit": args.node_limit, "max_model": args.max_model,
               "seconds": seconds, "rows": rows}  # fmt: skip
    write_text_atomic(args.out / "agp_gap.json",
                      json.dumps(payload, indent=1, allow_nan=False) + "\n")  # fmt: skip
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
