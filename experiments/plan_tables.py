"""The thesis tables (§5.3) from the code: A, B, C at 60 and 85 deg, Merge 1 and Merge 2.

For every configuration (environment, alpha): the whole-map TwoHeights row ("CPP on
the entire map"), the zone tours, and one table per merge method (rows SingleHeight
h1..h5 of the type-1 zone, columns TwoHeights h1, h1,2 .. h1,5 of the type-2 zone),
then the stage seconds. Every tour (zone tours, merged tours, whole-map tours) is
checked with `dicpp.planning.tour.validate` against the ground it must cover; the last line
says how many were.

Run:  .venv/bin/python experiments/plan_tables.py [--envs A B C] [--alphas 60 85]
          [--merges merge1 merge2] [--tsp-time-limit 3] [--seed 0] [--out FILE]

The zone tours of a configuration are planned once and shared by the merge methods
(one `PlanningContext`); the whole-map row uses a sibling context (same coverage
sets, its own Theta* table). ``--out`` also writes the printed text to FILE
(atomically).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from dicpp.planning.configuration import plan_configuration, whole_map_row
from dicpp.planning.tour import validate
from dicpp.planning.zones import PlanningContext
from dicpp.world import load_builtin


def _zone_table(res) -> str:
    head = ["zone", *[str(lv) for lv in res.single_levels]]
    out = [
        "| zone tours (cost / points / TSP gap) | " + " | ".join(f"h={h}" for h in head[1:]) + " |",
        "|---|" + "---:|" * (len(head) - 1),
    ]
    for name, typ in zip(res.zones, res.zone_types, strict=True):
        cells = []
        for lv in res.single_levels:
            p = res.zone_plans[name][lv]
            if p.feasible:
                t = p.tour
                cells.append(f"{t.cost:.2f} / {t.n_points} / {100 * t.tsp_gap:.2f}%")
            else:
                cells.append(f"— ({p.n_uncovered} unseen)")
        alg = "SingleHeight" if typ == 1 else "TwoHeights h1,h"
        out.append(f"| {name} ({alg}) | " + " | ".join(cells) + " |")
    return "\n".join(out)


def _seconds(label: str, sec: dict) -> str:
    parts = ", ".join(f"{k} {v:.2f}" for k, v in sec.items())
    return f"- {label}: {parts}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", nargs="+", default=["A", "B", "C"])
    ap.add_argument("--alphas", nargs="+", type=float, default=[60.0, 85.0])
    ap.add_argument("--merges", nargs="+", default=["merge1", "merge2"])
    ap.add_argument("--tsp-time-limit", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-baseline", action="store_true", help="skip the whole-map row")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)

    lines: list[str] = []

    def emit(s: str = "") -> None:
        print(s, flush=True)
        lines.append(s)

    emit(
        f"# plan_tables: TSP time limit {args.tsp_time_limit:g} s, seed {args.seed}, "
        f"{platform.python_version()}, {os.cpu_count()} cores"
    )
    n_valid = 0
    t_all = time.perf_counter()
    for name in args.envs:
        env = load_builtin(name)
        everything = np.ones(env.shape, bool)
        for alpha in args.alphas:
            emit()
            emit(f"## Environment {name}, alpha = {alpha:g} deg")
            t_cfg = time.perf_counter()
            ctx = PlanningContext(env, alpha)
            emit()
            if not args.no_baseline:
                row = whole_map_row(
                    env,
                    alpha,
                    tsp_time_limit=args.tsp_time_limit,
                    seed=args.seed,
                    ctx=ctx.sibling(),
                )
                for p in row.plans.values():
                    if p.feasible:
                        validate(env, p.tour, everything, alpha_deg=alpha)
                        n_valid += 1
                emit(row.markdown())
                pts = " ".join(
                    f"{p.tour.n_points if p.feasible else '—'}" for p in row.plans.values()
                )
                gaps = max((p.tour.tsp_gap for p in row.plans.values() if p.feasible), default=0.0)
                emit(f"(points per pair: {pts}; largest TSP gap {100 * gaps:.2f}%)")
                emit()
            results = []
            for merge in args.merges:
                res = plan_configuration(
                    env,
                    alpha,
                    merge,
                    tsp_time_limit=args.tsp_time_limit,
                    seed=args.seed,
                    ctx=ctx,
                )
                results.append(res)
                for t in res.tours.values():
                    validate(env, t, everything, alpha_deg=alpha)
                    n_valid += 1
            res = results[0]
            zones = {z.name: z for z in env.zones()}
            for zname in res.zones:
                for p in res.zone_plans[zname].values():
                    if p.feasible:
                        validate(env, p.tour, zones[zname].mask, alpha_deg=alpha)
                        n_valid += 1
            emit(_zone_table(res))
            for res in results:
                emit()
                emit(res.markdown())
                key, cost = res.best if res.best else ((), math.nan)
                emit(f"best {res.merge}: {cost:.4f} at {key}")
            emit()
            emit("Seconds:")
            if not args.no_baseline:
                emit(_seconds("whole map", row.seconds))
            for res in results:
                emit(_seconds(res.merge, res.seconds))
            emit(
                f"- configuration wall time {time.perf_counter() - t_cfg:.1f} s "
                f"(table rows {len(ctx.table) if ctx.table else 0}, builds {ctx.n_builds})"
            )
    emit()
    emit(f"total wall time {time.perf_counter() - t_all:.1f} s")
    emit(f"all {n_valid} tours validated")
    if args.out is not None:
        out = args.out.resolve()
        out.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=out.name, suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write("\n".join(lines) + "\n")
        os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
