"""The thesis tables (§5.3) from the code: A, B, C at 60 and 85 deg, Merge 1 and Merge 2.

For every configuration (environment, alpha): the whole-map TwoHeights row ("CPP on
the entire map"), the zone tours, and one table per merge method (rows SingleHeight
h1..h5 of the type-1 zone, columns TwoHeights h1, h1,2 .. h1,5 of the type-2 zone),
then the stage seconds. Every tour (zone tours, merged tours, whole-map tours) is
checked with `dicpp.planning.tour.validate` against the ground it must cover; the last line
says how many were.

Run:  .venv/bin/python studies/plan_tables.py [--envs A B C] [--alphas 60 85]
          [--merges merge1 merge2] [--tsp-time-limit 3] [--seed 0] [--out FILE]

The zone tours of a configuration are planned once and shared by the merge methods
(one `PlanningContext`); the whole-map row uses a sibling context (same coverage
sets, its own Theta* table). The printed text is also written to ``--out`` (atomically;
default ``results/studies/plan_tables.md``).
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

from dicpp._atomic import write_text_atomic
from dicpp.campaign.provenance import machine
from dicpp.planning.configuration import (
    BaselineRow,
    ConfigurationResult,
    plan_configuration,
    whole_map_row,
)
from dicpp.planning.context import PlanningContext
from dicpp.planning.grid import INFEASIBLE, fmt_cost
from dicpp.planning.options import MERGES, Method, PlanOptions
from dicpp.planning.tour import validate
from dicpp.world import load_builtin
from dicpp.world.environment import Environment

OUT = Path(__file__).resolve().parents[1] / "results" / "studies" / "plan_tables.md"


class Printer:
    """Prints lines as they come and keeps them for ``--out``."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def __call__(self, s: str = "") -> None:
        print(s, flush=True)
        self.lines.append(s)

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


def _zone_table(res: ConfigurationResult) -> str:
    """Every zone plan of ``res``: cost, covering points and TSP gap at every level."""
    head = [str(lv) for lv in res.single_levels]
    out = [
        "| zone tours (cost / points / TSP gap) | " + " | ".join(f"h={h}" for h in head) + " |",
        "|---|" + "---:|" * len(head),
    ]
    for name, typ in zip(res.zones, res.zone_types, strict=True):
        cells = []
        for lv in res.single_levels:
            p = res.zone_plans[name][lv]
            if p.feasible:
                t = p.tour
                cells.append(f"{fmt_cost(t.cost, 2)} / {t.n_points} / {100 * t.tsp_gap:.2f}%")
            else:
                cells.append(f"{INFEASIBLE} ({p.n_uncovered} unseen)")
        alg = "SingleHeight" if typ == 1 else "TwoHeights h1,h"
        out.append(f"| {name} ({alg}) | " + " | ".join(cells) + " |")
    return "\n".join(out)


def _seconds(label: str, sec: dict) -> str:
    parts = ", ".join(f"{k} {v:.2f}" for k, v in sec.items())
    return f"- {label}: {parts}"


def _baseline(env: Environment, alpha: float, ctx: PlanningContext, options: PlanOptions,
              emit: Printer) -> tuple[BaselineRow, int]:
    """The whole-map row, printed; returns it and the number of tours validated."""
    row = whole_map_row(env, alpha, options=options, ctx=ctx.sibling())
    everything = np.ones(env.shape, bool)
    n_valid = 0
    for p in row.plans.values():
        if p.feasible:
            validate(env, p.tour, everything, alpha_deg=alpha)
            n_valid += 1
    emit(row.markdown())
    pts = " ".join(f"{p.tour.n_points if p.feasible else INFEASIBLE}" for p in row.plans.values())
    gaps = max((p.tour.tsp_gap for p in row.plans.values() if p.feasible), default=0.0)
    emit(f"(points per pair: {pts}; largest TSP gap {100 * gaps:.2f}%)")
    emit()
    return row, n_valid


def _merged(env: Environment, alpha: float, merges: list[str], ctx: PlanningContext,
            options: PlanOptions) -> tuple[list[ConfigurationResult], int]:
    """One grid per merge method (sharing the zone tours of ``ctx``), every tour validated."""
    everything = np.ones(env.shape, bool)
    results, n_valid = [], 0
    for merge in merges:
        res = plan_configuration(env, alpha, merge, options=options, ctx=ctx)
        results.append(res)
        for t in res.tours.values():
            validate(env, t, everything, alpha_deg=alpha)
            n_valid += 1
    zones = {z.name: z for z in env.zones()}
    for zname in results[0].zones:
        for p in results[0].zone_plans[zname].values():
            if p.feasible:
                validate(env, p.tour, zones[zname].mask, alpha_deg=alpha)
                n_valid += 1
    return results, n_valid


def _print_merged(results: list[ConfigurationResult], emit: Printer) -> None:
    emit(_zone_table(results[0]))
    for res in results:
        emit()
        emit(res.markdown())
        key, cost = res.best if res.best else ((), math.nan)
        emit(f"best {res.merge}: {cost:.4f} at {key}")


def _configuration(env: Environment, alpha: float, args, emit: Printer) -> int:
    """Plan, validate and print one environment x FOV; returns the tours validated."""
    emit()
    emit(f"## Environment {env.name}, alpha = {alpha:g} deg")
    t_cfg = time.perf_counter()
    options = PlanOptions(tsp_time_limit=args.tsp_time_limit, seed=args.seed)
    ctx = PlanningContext(env, alpha)
    emit()
    row, n_valid = (None, 0) if args.no_baseline else _baseline(env, alpha, ctx, options, emit)
    results, n = _merged(env, alpha, args.merges, ctx, options)
    _print_merged(results, emit)
    emit()
    emit("Seconds:")
    if row is not None:
        emit(_seconds("whole map", row.seconds))
    for res in results:
        emit(_seconds(res.merge, res.seconds))
    emit(
        f"- configuration wall time {time.perf_counter() - t_cfg:.1f} s "
        f"(table rows {len(ctx.table) if ctx.table else 0}, builds {ctx.n_builds})"
    )
    return n_valid + n


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", nargs="+", default=["A", "B", "C"])
    ap.add_argument("--alphas", nargs="+", type=float, default=[60.0, 85.0])
    ap.add_argument("--merges", nargs="+", choices=[str(m) for m in MERGES],
                    default=[str(Method.merge1), str(Method.merge2)])
    ap.add_argument("--tsp-time-limit", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-baseline", action="store_true", help="skip the whole-map row")
    ap.add_argument("--out", type=Path, default=OUT,
                    help=f"the printed text goes there too (default {OUT})")
    return ap


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    emit = Printer()
    cores, cpu = machine()
    emit(
        f"# plan_tables: TSP time limit {args.tsp_time_limit:g} s, seed {args.seed}, "
        f"{platform.python_version()}, {cores} cores, {cpu}"
    )
    n_valid = 0
    t_all = time.perf_counter()
    for name in args.envs:
        env = load_builtin(name)
        for alpha in args.alphas:
            n_valid += _configuration(env, alpha, args, emit)
    emit()
    emit(f"total wall time {time.perf_counter() - t_all:.1f} s")
    emit(f"all {n_valid} tours validated")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(args.out, emit.text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
