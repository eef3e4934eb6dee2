"""Where exact solving is cheap: the line behind `dicpp.tsp.TspSettings.local_exact_n`.

Every TSP the thesis campaign's divided configurations solve (each zone tour of every
zone and level, and each "TSP over the union" of a type-1 and a type-2 zone tour, on
A, B and C at 60 and 85 deg) is solved with the deterministic local search and its
Held–Karp bound (``method="heuristic"``). Where the bound does not meet the tour, the
exact engines go on from the tour: Gurobi (DFJ, lazy cuts) where its licence takes the
model (n <= 63), HiGHS branch and cut with all its MIP rounds (``method="highs"``) up
to ``--highs-max-n`` nodes. The page says, per band of sizes, how many instances the
bound alone proves, how long the proofs of the others take and how much they shorten
the tour: the default regime (``local``) runs the exact stage below the line only.

The instances come from the campaign's stage cache (``--cache``: the ``results/cache``
of a ``make reproduce``, or a temporary one that is planned first, about a minute per
map and FOV). Times are wall seconds on this machine, medians of ``--repeats`` runs for
the proofs up to 63 nodes (one run above: they take seconds to minutes); the counts
(instances, proofs, improvements) do not depend on the machine.

Run: ``python -m benchmarks.tsp_line [--cache DIR] [--out results/bench]``; writes
``tsp_line.md`` and ``tsp_line.json`` there, atomically (``--page-only`` rewrites the page
from the JSON).
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from dicpp._atomic import write_text_atomic
from dicpp.campaign.provenance import code_version, machine
from dicpp.tsp import TspSettings, gurobi_available, solve_tsp

from .instances import ENVS, FOVS, ROOT

OUT = ROOT / "results" / "bench"
#: Size bands of the page (upper ends, nodes): 63 is the licence's largest model.
BANDS = (30, 63, 100, 200, 10**9)
HIGHS_MAX_N = 100


def campaign_tsps(cache: Path, envs=ENVS, fovs=FOVS) -> list[dict]:
    """Every zone-tour and union TSP of the divided configurations (name, matrix)."""
    from dicpp.campaign.cache import StageCache
    from dicpp.planning.configuration import plan_zone_tours
    from dicpp.world.builtin import load_builtin

    stages = StageCache(cache)
    out = []
    for name in envs:
        for fov in fovs:
            print(f"  {name} {fov:g} deg: zone stage ...", flush=True)
            ctx, _ = stages.zone_stage(load_builtin(name), fov)
            zt = plan_zone_tours(ctx.env, fov, ctx=ctx)
            table = ctx.table
            (z1, z2) = zt.zones
            for z in zt.zones:
                for h in zt.levels:
                    p = zt.plans[z.name][h]
                    if p.feasible:
                        nodes = np.concatenate([[0], table.rows(p.tour.points)])
                        out.append({"name": f"{name}{fov:g}-{z.name}-h{h}", "kind": "zone",
                                    "D": np.array(table.D[np.ix_(nodes, nodes)])})
            for h1 in zt.levels:
                for h2 in zt.levels:
                    p1, p2 = zt.plans[z1.name][h1], zt.plans[z2.name][h2]
                    if p1.feasible and p2.feasible:
                        nodes = np.concatenate([[0], table.rows(p1.tour.points),
                                                table.rows(p2.tour.points)])
                        out.append({"name": f"{name}{fov:g}-h{h1}x{h2}", "kind": "union",
                                    "D": np.array(table.D[np.ix_(nodes, nodes)])})
    return out


def _timed(D, method, repeats):
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = solve_tsp(D, method=method)
        runs.append(time.perf_counter() - t0)
    return r, statistics.median(runs)


def measure(instances: list[dict], repeats: int = 3, highs_max_n: int = HIGHS_MAX_N) -> list[dict]:
    """One record per instance: the local search and bound, then the proofs where needed."""
    rows = []
    gurobi = gurobi_available()
    licence = TspSettings().local_exact_n
    for k, inst in enumerate(instances):
        D, n = inst["D"], len(inst["D"])
        h, h_s = _timed(D, "heuristic", 1)
        row = {"name": inst["name"], "kind": inst["kind"], "n": n, "heuristic_s": h_s,
               "heuristic_cost": h.cost, "bound": h.lower_bound, "gap": h.gap,
               "met": bool(h.optimal)}
        if not h.optimal:
            if gurobi and n <= licence:
                g, g_s = _timed(D, "gurobi", repeats)
                row |= {"gurobi_s": g_s, "gurobi_cost": g.cost, "gurobi_optimal": g.optimal}
            if n <= highs_max_n:
                x, x_s = _timed(D, "highs", repeats if n <= licence else 1)
                row |= {"highs_s": x_s, "highs_cost": x.cost, "highs_optimal": x.optimal,
                        "highs_gap": x.gap}
        rows.append(row)
        print(f"  [{k + 1}/{len(instances)}] {inst['name']} n={n} "
              f"{'met' if row['met'] else 'gap %.3f %%' % (100 * h.gap)}", flush=True)
    return rows


def _band(n: int) -> int:
    return next(i for i, top in enumerate(BANDS) if n <= top)


def _label(i: int) -> str:
    lo = 1 if i == 0 else BANDS[i - 1] + 1
    return f"{lo}–{BANDS[i]}" if BANDS[i] < 10**9 else f"> {BANDS[i - 1]}"


def _med(values) -> str:
    v = [x for x in values if x is not None]
    return "—" if not v else f"{statistics.median(v):.3f} (max {max(v):.3f})"


def markdown(rows: list[dict], info: dict) -> str:
    """The page: one line per size band, then the instances the bound did not prove."""
    lines = [
        "# Where exact solving is cheap (`python -m benchmarks.tsp_line`)", "",
        f"Machine: {info['machine']}; dicpp {info['code']}; Gurobi "
        f"{'available' if info['gurobi'] else 'not available'}; proofs up to 63 nodes: "
        f"medians of {info['repeats']} runs, above: one run. Generated, not edited.", "",
        "Every zone-tour and union TSP of the thesis campaign's divided configurations "
        f"({len(rows)} instances), solved first by the deterministic local search with its "
        "Held–Karp bound; where the bound does not meet the tour, by the exact engines "
        "from that tour. The Gurobi and HiGHS seconds are whole `solve_tsp` calls (the "
        "local search and its bound, then the proof). *Shorter* counts the proofs that "
        "found a shorter tour than the local search's; *gain* is the largest such saving.",
        "",
        "| nodes | instances | bound meets the tour | local search s, median (max) "
        "| to prove | Gurobi s, median (max) | HiGHS s, median (max) | shorter | gain |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for i in range(len(BANDS)):
        band = [r for r in rows if _band(r["n"]) == i]
        if not band:
            continue
        rest = [r for r in band if not r["met"]]
        best = [min(r.get("gurobi_cost", np.inf), r.get("highs_cost", np.inf)) for r in rest]
        shorter = [(r["heuristic_cost"] - b) / r["heuristic_cost"] for r, b in zip(rest, best,
                   strict=True) if b < r["heuristic_cost"] * (1 - 1e-9)]  # fmt: skip
        lines.append(
            f"| {_label(i)} | {len(band)} | {len(band) - len(rest)} "
            f"| {_med(r['heuristic_s'] for r in band)} | {len(rest)} "
            f"| {_med(r.get('gurobi_s') for r in rest)} | {_med(r.get('highs_s') for r in rest)} "
            f"| {len(shorter)} | {'—' if not shorter else f'{100 * max(shorter):.3f} %'} |")
    lines += ["", "## The instances the bound did not prove", "",
              "| instance | n | local search cost | its gap to the bound | Gurobi s | HiGHS s "
              "| best proven or found cost |", "|---|---:|---:|---:|---:|---:|---:|"]
    for r in sorted((r for r in rows if not r["met"]), key=lambda r: (r["n"], r["name"])):
        best = min(r.get("gurobi_cost", np.inf), r.get("highs_cost", np.inf))
        g = f"{r['gurobi_s']:.3f}" if "gurobi_s" in r else "—"
        x = f"{r['highs_s']:.3f}" if "highs_s" in r else "—"
        lines.append(f"| {r['name']} | {r['n']} | {r['heuristic_cost']:.4f} | "
                     f"{100 * r['gap']:.3f} % | {g} | {x} | "
                     f"{'—' if not np.isfinite(best) else f'{best:.4f}'} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.tsp_line",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=Path, help="a stage cache to read (default: a temporary one)")
    ap.add_argument("--out", type=Path, default=OUT, help="folder of tsp_line.md and .json")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--highs-max-n", type=int, default=HIGHS_MAX_N)
    ap.add_argument("--page-only", action="store_true",
                    help="rewrite tsp_line.md from the tsp_line.json in --out, solving nothing")
    a = ap.parse_args(argv)
    if a.page_only:
        data = json.loads((a.out / "tsp_line.json").read_text())
        write_text_atomic(a.out / "tsp_line.md", markdown(data["rows"], data["info"]))
        print(f"wrote {a.out / 'tsp_line.md'}")
        return
    with tempfile.TemporaryDirectory(prefix="dicpp-line-") as tmp:
        instances = campaign_tsps(a.cache or Path(tmp))
        rows = measure(instances, a.repeats, a.highs_max_n)
    cores, cpu = machine()
    info = {"machine": f"{cpu}, {cores} cores", "code": code_version()["git_rev"],
            "gurobi": gurobi_available(),
            "repeats": a.repeats}
    write_text_atomic(a.out / "tsp_line.json", json.dumps({"info": info, "rows": rows},
                                                          indent=1, default=float) + "\n")
    write_text_atomic(a.out / "tsp_line.md", markdown(rows, info))
    print(f"wrote {a.out / 'tsp_line.md'}")


if __name__ == "__main__":
    main()
